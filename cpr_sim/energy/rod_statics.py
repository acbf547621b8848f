"""Static equilibrium of a single clamped rod: Newton with exact Hessian.

``solve_rod`` finds q_e with ∇_q V = 0 (optionally with tip constraints
Φ = 0 enforced by Lagrange multipliers, ∇_q V + ∇_qΦᵀ λ = 0) and reports the
stability of the equilibrium from the eigenvalues of the (reduced) Hessian.

Globalisation: a Newton homotopy r_τ(x) = r(x) − (1 − τ) r(x_0) for
τ: 0 → 1, which is solved exactly by the initial guess at τ = 0 and is the
true problem at τ = 1.  The first attempt takes τ = 1 directly
(``settings.load_steps`` = 1); a failed increment is halved (down to
``settings.min_load_step``) and successful ones grow again.  Every Newton
step is limited to ``max_step_rad`` of curvature change times L and
backtracked on the merit ‖r_τ‖² — which, unlike an energy line search,
also converges to unstable equilibria (the stability is then reported, not
hidden).
"""

from __future__ import annotations

import enum
import math
import dataclasses
from dataclasses import dataclass

import numpy as np

from .rod import Rod, RodLoads, check_q, evaluate_kinematics, rod_energy

__all__ = ["RodSolveStatus", "RodSolveSettings", "TipConstraint", "RodEquilibrium",
           "RodSolveError", "solve_rod", "rod_residual"]


class RodSolveStatus(enum.Enum):
    """Outcome of :func:`solve_rod`; ``.message`` says what to try."""

    SUCCESS = 0
    MAX_ITERATIONS = 1
    LOAD_STEP_TOO_SMALL = 2
    NONFINITE = 3

    @property
    def message(self) -> str:
        return {
            RodSolveStatus.SUCCESS: "converged",
            RodSolveStatus.MAX_ITERATIONS: (
                "Newton did not converge within max_iterations; raise "
                "RodSolveSettings.max_iterations or give a better initial guess q0"),
            RodSolveStatus.LOAD_STEP_TOO_SMALL: (
                "load continuation stalled (increment below min_load_step): the load may exceed a "
                "limit point or the start may be far from any equilibrium; try more load_steps, a "
                "smaller min_load_step, a better q0 or more modes"),
            RodSolveStatus.NONFINITE: (
                "non-finite residual (inf/nan): check the loads and stiffness for overflow"),
        }[self]


class RodSolveError(RuntimeError):
    """Raised by :func:`solve_rod` on failure when ``settings.throw`` is True."""

    def __init__(self, result: "RodEquilibrium"):
        super().__init__(result.message)
        self.result = result


@dataclass(frozen=True)
class RodSolveSettings:
    """Frozen Newton settings.

    tolerance : on the scaled residual max(|∇L|_∞ / K_max, |Φ|_∞ / L) (dimensionless).
    max_iterations : per load increment.
    load_steps : initial number of homotopy increments (1 = try the full load first).
    min_load_step : smallest increment before giving up.
    max_step_rad : cap on L·max|Δq| per Newton step (rad of rotation).
    stability_tolerance : stable iff λ_min(H_r) > stability_tolerance · max diag(K_el).
    throw : raise :class:`RodSolveError` on failure (default, like diffrax) or
        return ``success=False``.
    """

    tolerance: float = 1e-10
    max_iterations: int = 30
    load_steps: int = 1
    min_load_step: float = 1.0 / 4096
    max_step_rad: float = 1.0
    stability_tolerance: float = 1e-10
    throw: bool = True

    def __post_init__(self):
        if not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise ValueError(f"RodSolveSettings.tolerance must be > 0, got {self.tolerance!r}")
        if int(self.max_iterations) < 1 or int(self.load_steps) < 1:
            raise ValueError("RodSolveSettings.max_iterations and load_steps must be >= 1")
        if not (0 < self.min_load_step <= 1):
            raise ValueError(f"RodSolveSettings.min_load_step must be in (0, 1], got {self.min_load_step!r}")
        if not self.max_step_rad > 0:
            raise ValueError(f"RodSolveSettings.max_step_rad must be > 0, got {self.max_step_rad!r}")


@dataclass(frozen=True)
class TipConstraint:
    """Fix some world components of the tip position (a pinned / guided tip).

    position_m : target tip position (x, y, z) [m].
    components : which components are imposed, e.g. (0, 1, 2) pinned in
        space, (1,) roller (tip y fixed, x free).  Planar rods accept only 0
        and 1.
    """

    position_m: tuple = (0.0, 0.0, 0.0)
    components: tuple = (0, 1, 2)

    def __post_init__(self):
        p = np.asarray(self.position_m, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"TipConstraint.position_m must be three finite numbers, got {self.position_m!r}")
        comps = tuple(int(c) for c in self.components)
        if not comps or len(set(comps)) != len(comps) or any(c not in (0, 1, 2) for c in comps):
            raise ValueError("TipConstraint.components must be distinct indices among 0, 1, 2 "
                             f"(x, y, z), got {self.components!r}")
        object.__setattr__(self, "position_m", tuple(float(v) for v in p))
        object.__setattr__(self, "components", comps)


@dataclass(frozen=True)
class RodEquilibrium:
    """Result of :func:`solve_rod` (all arrays are copies)."""

    success: bool
    status: RodSolveStatus
    message: str
    iterations: int
    residual_norm: float
    residual_history: tuple
    q_e: np.ndarray
    multipliers: np.ndarray
    tip_position: np.ndarray
    tip_rotation: np.ndarray
    hessian_eigenvalues: np.ndarray
    stable: bool
    load_factor: float
    energy: float


def _null_space(a: np.ndarray, n: int) -> np.ndarray:
    if a.shape[0] == 0:
        return np.eye(n)
    _, s, vt = np.linalg.svd(a)
    rank = int(np.sum(s > 1e-12 * max(s.max(), 1e-300)))
    return vt[rank:].T


def rod_residual(rod, loads, q_e, multipliers=None, constraint=None, clamp_angle=0.0,
                 clamp_position=(0.0, 0.0, 0.0), clamp_rotation=None):
    """Lagrange residual r = [∇_q V + Aᵀλ, Φ], its Jacobian, energy and the parts.

    Returns (r, jac, energy, hess_qq_of_L, A) with A = ∂Φ/∂q_e.
    """
    q = check_q(rod, q_e)
    kin = evaluate_kinematics(rod, q, clamp_angle, clamp_position, clamp_rotation, order=2,
                              points=loads.force_points)
    e = rod_energy(rod, loads, q, clamp_angle, clamp_position, clamp_rotation, kin=kin)
    ne = rod.n_elastic
    g = e.gradient[:ne]
    H = e.hessian[:ne, :ne]
    if constraint is None:
        return g, H, e.value, H, np.zeros((0, ne))
    comps = list(constraint.components)
    lam = np.asarray(multipliers, dtype=float)
    A = kin.d_tip_position[comps, :ne]
    phi = kin.tip_position[comps] - np.asarray(constraint.position_m)[comps]
    HL = H + np.einsum("i,ikl->kl", lam, kin.dd_tip_position[comps][:, :ne, :ne])
    m = len(comps)
    jac = np.zeros((ne + m, ne + m))
    jac[:ne, :ne] = HL
    jac[:ne, ne:] = A.T
    jac[ne:, :ne] = A
    return np.concatenate([g + A.T @ lam, phi]), jac, e.value, HL, A


def _solve(rod, loads, q0, settings, tip_constraint, clamp_angle, clamp_position, clamp_rotation):
    if not isinstance(rod, Rod):
        raise TypeError(f"rod must be a Rod, got {type(rod).__name__}")
    if not isinstance(loads, RodLoads):
        raise TypeError(f"loads must be RodLoads, got {type(loads).__name__}")
    ne = rod.n_elastic
    q = np.zeros(ne) if q0 is None else check_q(rod, q0).copy()
    if tip_constraint is not None and rod.planar and 2 in tip_constraint.components:
        raise ValueError("TipConstraint.components: planar rods cannot constrain z (component 2)")
    m = 0 if tip_constraint is None else len(tip_constraint.components)
    x = np.concatenate([q, np.zeros(m)])
    k_max = max(rod.stiffness_nm2[: 1 if rod.planar else 3])
    length = rod.length_m
    scale = np.concatenate([np.full(ne, 1.0 / k_max), np.full(m, 1.0 / length)])
    args = (clamp_angle, clamp_position, clamp_rotation)

    def resid(xx):
        r, jac, v, HL, A = rod_residual(rod, loads, xx[:ne], xx[ne:], tip_constraint, *args)
        return r, jac, v, HL, A

    r0 = resid(x)[0]
    if not np.all(np.isfinite(r0)):
        return _finish(rod, RodSolveStatus.NONFINITE, x, 0, [math.inf], 0.0, settings, resid, ne)
    tau = 0.0
    dtau = 1.0 / int(settings.load_steps)
    total_it = 0
    history: list[float] = []
    status = RodSolveStatus.SUCCESS
    while tau < 1.0:
        tau_new = min(1.0, tau + dtau)
        shift = (1.0 - tau_new) * r0
        xt = x.copy()
        hist: list[float] = []
        ok = False
        nonfinite = False
        for it in range(int(settings.max_iterations) + 1):
            r, jac, _, _, _ = resid(xt)
            rt = r - shift
            if not np.all(np.isfinite(rt)) or not np.all(np.isfinite(jac)):
                nonfinite = True
                break
            norm = float(np.max(np.abs(rt * scale))) if rt.size else 0.0
            hist.append(norm)
            if norm <= settings.tolerance:
                ok = True
                break
            if it == int(settings.max_iterations):
                break
            total_it += 1
            try:
                dx = np.linalg.solve(jac, -rt)
            except np.linalg.LinAlgError:
                dx = np.linalg.lstsq(jac, -rt, rcond=None)[0]
            big = length * float(np.max(np.abs(dx[:ne]))) if ne else 0.0
            if big > settings.max_step_rad:
                dx *= settings.max_step_rad / big
            merit0 = float(np.sum((rt * scale) ** 2))
            step = 1.0
            for _ in range(12):
                trial = xt + step * dx
                rn = resid(trial)[0] - shift
                merit = float(np.sum((rn * scale) ** 2)) if np.all(np.isfinite(rn)) else math.inf
                if merit <= (1.0 - 1e-4 * step) * merit0:
                    break
                step *= 0.5
            else:
                break  # no descent: give up on this increment
            xt = trial
        if ok:
            x = xt
            tau = tau_new
            history = hist
            if len(hist) <= 5:
                dtau = min(2.0 * dtau, 1.0)
            continue
        if nonfinite and dtau <= settings.min_load_step:
            status = RodSolveStatus.NONFINITE
        dtau *= 0.5
        if dtau < settings.min_load_step:
            status = RodSolveStatus.LOAD_STEP_TOO_SMALL if status is RodSolveStatus.SUCCESS else status
            if len(hist) > int(settings.max_iterations):
                status = RodSolveStatus.MAX_ITERATIONS
            history = hist
            x = xt if np.all(np.isfinite(xt)) else x
            break
    return _finish(rod, status, x, total_it, history, tau, settings, resid, ne)


def _finish(rod, status, x, iterations, history, tau, settings, resid, ne):
    r, jac, value, HL, A = resid(x)
    k_el = float(np.max(rod.elastic_diagonal()))
    Z = _null_space(A, ne)
    Hr = Z.T @ HL @ Z
    eig = np.linalg.eigvalsh(0.5 * (Hr + Hr.T)) if Hr.size else np.zeros(0)
    stable = bool(eig.size == 0 or eig[0] > settings.stability_tolerance * k_el)
    success = status is RodSolveStatus.SUCCESS
    msg = status.message
    if not success:
        msg = f"solve_rod failed at load factor {tau:.4g}: {msg}"
    q = x[:ne].copy()
    result = RodEquilibrium(
        success=success, status=status, message=msg, iterations=int(iterations),
        residual_norm=float(history[-1]) if history else math.nan,
        residual_history=tuple(float(h) for h in history), q_e=q, multipliers=x[ne:].copy(),
        tip_position=np.zeros(3), tip_rotation=np.eye(3), hessian_eigenvalues=eig, stable=stable,
        load_factor=float(tau), energy=float(value))
    return result


def solve_rod(rod: Rod, loads: RodLoads, *, q0=None, settings: RodSolveSettings = RodSolveSettings(),
              tip_constraint: TipConstraint | None = None, clamp_angle: float = 0.0,
              clamp_position=(0.0, 0.0, 0.0), clamp_rotation=None) -> RodEquilibrium:
    """Equilibrium of one rod clamped at (clamp_angle, clamp_position, clamp_rotation).

    ``q0`` (default: straight rod) is the initial guess; with a tip constraint
    it need not satisfy the constraint (the homotopy starts from its residual).
    ``hessian_eigenvalues`` are those of Zᵀ ∇²_q L Z (Z spanning the null space
    of the constraint Jacobian; Z = I without constraint), ascending;
    ``stable`` means they are all positive.  ``residual_history`` is the
    scaled residual of the Newton iterations of the last (full-load)
    increment.  Raises :class:`RodSolveError` on failure if ``settings.throw``.
    """
    res = _solve(rod, loads, q0, settings, tip_constraint, clamp_angle, clamp_position, clamp_rotation)
    kin = evaluate_kinematics(rod, res.q_e, clamp_angle, clamp_position, clamp_rotation, order=0,
                              points=loads.force_points)
    res = dataclasses.replace(res, tip_position=kin.tip_position.copy(), tip_rotation=kin.tip_rotation.copy())
    if not res.success and settings.throw:
        raise RodSolveError(res)
    return res

