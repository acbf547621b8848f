"""Young's modulus from cantilever bending tests (paper Section 4.1, Eq. 17–23).

The test
--------
A straight rod of circular section (diameter d, density ρ) is clamped
horizontally at the origin with its tangent along +x, gravity along −y.  A
known dead load F = (F_x, F_y) is applied at the tip (a hung weight gives
F_y < 0) and the tip position p_e = (x, y) is measured.  ``n_L`` such load
cases (any mix of rod lengths) determine E through the nonlinear least
squares problem (Eq. 17)

    E = argmin_E Σ_j ‖p_m,j(E) − p_e,j‖²,

i.e. the root of G(E) = 2 Σ_j (p_m,j − p_e,j)ᵀ J_m,j = 0 (Eq. 18) with the
model Jacobian J_m,j = ∂p_m,j/∂E.  The model is the planar assumed-strain-mode
rod of :mod:`cpr_sim.energy.rod` (Kirchhoff, inextensible, N_f Legendre
curvature modes, large deflection) with stiffness E·I, I = π d⁴/64, loaded by
the tip force and (optionally) its own weight ρ A g.

Data file (CSV)
---------------
One header line, then one row per load case; lines starting with ``#`` are
comments (anywhere), extra columns are ignored, column order is free::

    rod_length_m,tip_force_x_n,tip_force_y_n,tip_x_m,tip_y_m
    0.300,0.0,-0.2943,0.2844,-0.0878

``rod_length_m`` is the free (flexible) length from the clamp to the loaded
tip, the forces are in newtons (world frame, y up), the measured tip position
in metres (the clamp is at the origin, so an unloaded weightless rod has its
tip at (L, 0)).  Every value must be finite, every length positive, and at
least one row is required.  Errors name the file, the line and the column.

Derivatives (exact unless stated)
---------------------------------
With K = E K̂ the energy gradient is g(q, E) = E (d̂ ∘ q) + ∇V_loads(q), where
d̂ is the diagonal of the elastic Hessian per unit E.  At an equilibrium
g = 0, implicit differentiation gives

    q_E = ∂q/∂E = −H⁻¹ (d̂ ∘ q),           H = ∂g/∂q (exact, from rod_energy)
    J_m = P_q q_E,                          P_q = ∂p_tip/∂q_e (exact kinematics)

The Newton derivative ∂G/∂E (Eq. 20) also needs ∂J_m/∂E.  Differentiating
g = 0 twice,

    ∂J_m/∂E = P_qq[q_E, q_E] + P_q q_EE,
    H q_EE  = −(2 d̂ ∘ q_E + (D_q H · q_E) q_E),

where D_q H · q_E is the directional derivative of the Hessian of the load
potential along q_E, a *third* derivative of the kinematics that the rod
module does not provide.  This one term is computed by a central difference
of the exact Hessian along q_E at fixed E (step ε with ‖ε q_E‖_∞ L = 1e-4,
truncation error O(ε²) ≈ 1e-8 relative).  It is preferred over a central
difference of J_m in E because it needs no equilibrium re-solves (two
kinematics evaluations per case, no convergence risk, no solver tolerance in
the difference quotient).  The term enters ∂G/∂E only multiplied by the
residuals p_m − p_e, which are small at a good fit, so its approximation
error has no visible effect on E, on the Newton rate or on W.

Measurement sensitivity (Eq. 19–23)
-----------------------------------
Linearising G(E, p_mes) = 0 in the measurements,

    dE = −(∂G/∂E)⁻¹ (∂G/∂p_mes) dp_mes = W dp_mes,   ∂G/∂p_mes = −2 [J_m,1ᵀ … J_m,nᵀ],

W ∈ R^{1×2n_L} (ordered x₁, y₁, x₂, y₂, …), w = √(W Wᵀ) and, for independent
measurement errors N(0, σ_x²) on every coordinate, σ_E = w σ_x.

Solver
------
Newton on G(E) = 0 in θ = ln E (E stays positive and the scale is O(1)), with
the full second derivative when it is positive and the Gauss–Newton one
otherwise, steps capped at |Δθ| ≤ 0.5 and backtracked until the sum of
squares decreases (a trial E at which a load case fails to converge counts as
an increase).  Equilibria are warm started from the previous E with the
first-order predictor q + ΔE q_E and polished by exact Newton steps, so the
model positions carry no solver tolerance.  It stops when |ΔE|/E < ``rtol``
(default 1e-11).  Without ``e0`` the start is the small-deflection
(Euler–Bernoulli) least-squares estimate of the vertical tip deflections.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .energy.rod import Rod, RodLoads, evaluate_kinematics, rod_energy
from .energy.rod_statics import RodSolveSettings, solve_rod

__all__ = ["BendingTest", "CalibrationResult", "CalibrationError", "load_bending_tests",
           "calibrate_youngs_modulus", "predict_tip_positions", "CSV_COLUMNS", "STANDARD_GRAVITY"]

#: Required CSV columns, in the documented order.
CSV_COLUMNS = ("rod_length_m", "tip_force_x_n", "tip_force_y_n", "tip_x_m", "tip_y_m")

#: Gravity of the test bench [m/s²], along −y.
STANDARD_GRAVITY = 9.81


#: a measured tip may lie this factor beyond the rod's length from the clamp (measurement error) before the case
#: is refused as impossible for an inextensible rod (a tip position in mm read as m lands 1000x too far)
TIP_REACH_TOLERANCE = 1.05


class CalibrationError(ValueError):
    """Bad calibration input (names the file, row and column) or an unusable load case."""


@dataclass(frozen=True)
class BendingTest:
    """One load case: rod length, tip force (F_x, F_y) [N], measured tip (x, y) [m].

    ``source`` says where the case came from (e.g. ``"tests.csv line 4"``)
    and is used in error messages.
    """

    rod_length_m: float
    tip_force_n: tuple
    tip_position_m: tuple
    source: str = ""

    def __post_init__(self):
        where = f"{self.source}: " if self.source else ""
        L = float(self.rod_length_m)
        if not (math.isfinite(L) and L > 0.0):
            raise CalibrationError(f"{where}rod_length_m must be a positive finite length (m), "
                                   f"got {self.rod_length_m!r}")
        f = np.asarray(self.tip_force_n, dtype=float).reshape(-1)
        p = np.asarray(self.tip_position_m, dtype=float).reshape(-1)
        if f.shape != (2,) or not np.all(np.isfinite(f)):
            raise CalibrationError(f"{where}tip_force_n must be two finite numbers (F_x, F_y) in N, "
                                   f"got {self.tip_force_n!r}")
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise CalibrationError(f"{where}tip_position_m must be two finite numbers (x, y) in m, "
                                   f"got {self.tip_position_m!r}")
        reach = float(np.hypot(*p))
        if reach > TIP_REACH_TOLERANCE * L:    # an inextensible rod clamped at the origin cannot reach there
            raise CalibrationError(f"{where}the tip ({p[0]:g}, {p[1]:g}) m lies {reach:g} m from the clamp, beyond "
                                   f"the rod's length {L:g} m; are the positions in metres, measured from the clamp?")
        object.__setattr__(self, "rod_length_m", L)
        object.__setattr__(self, "tip_force_n", (float(f[0]), float(f[1])))
        object.__setattr__(self, "tip_position_m", (float(p[0]), float(p[1])))

    def label(self, index: int) -> str:
        return self.source or f"load case {index + 1}"


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """Outcome of :func:`calibrate_youngs_modulus` (SI units).

    youngs_modulus_pa : calibrated E.
    iterations : Newton iterations on G(E) = 0.
    residual_rms_m : √(Σ‖p_m − p_e‖² / (2 n_L)), RMS residual per coordinate.
    sigma_x_residual_m : √(Σ‖p_m − p_e‖² / (2 n_L − 1)), the measurement
        noise the residuals suggest (one parameter fitted); NaN if n_L·2 = 1.
    w_pa_per_m : w = √(W Wᵀ) [Pa/m] (Eq. 23).
    W : (1, 2 n_L) sensitivity dE/dp_mes, columns (x₁, y₁, x₂, y₂, …).
    sigma_x_m, sigma_e_pa : the given measurement σ_x and σ_E = w σ_x (None if
        no σ_x was given).
    dG_dE : ∂G/∂E at the solution (Eq. 20) [m²/Pa²]; dG_dE_gauss_newton its
        Gauss–Newton part 2 Σ J_mᵀ J_m.
    predicted_tip_positions_m, measured_tip_positions_m, jacobian_m_per_pa :
        (n_L, 2) p_m, p_e and J_m = ∂p_m/∂E at the solution.
    q_e : (n_L, N_f) equilibrium coordinates at the solution.
    history : E at each iterate (start first).
    """

    youngs_modulus_pa: float
    iterations: int
    residual_rms_m: float
    sigma_x_residual_m: float
    w_pa_per_m: float
    W: np.ndarray
    sigma_x_m: float | None
    sigma_e_pa: float | None
    success: bool
    message: str
    dG_dE: float
    dG_dE_gauss_newton: float
    predicted_tip_positions_m: np.ndarray
    measured_tip_positions_m: np.ndarray
    jacobian_m_per_pa: np.ndarray
    q_e: np.ndarray
    history: tuple = field(default=())

    @property
    def w_gpa_per_mm(self) -> float:
        """w in the paper's unit GPa/mm."""
        return self.w_pa_per_m * 1e-9 * 1e-3

    @property
    def residuals_m(self) -> np.ndarray:
        """(n_L, 2) p_m − p_e."""
        return self.predicted_tip_positions_m - self.measured_tip_positions_m


# ----------------------------------------------------------------------------- data
def load_bending_tests(path) -> list[BendingTest]:
    """Read a bending-test CSV (format in the module docstring).

    Raises :class:`CalibrationError` naming the file, line and column on a
    missing file or column, a non-numeric or non-finite value, a
    non-positive length, or a file without data rows.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise CalibrationError(f"{p}: bending-test file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CalibrationError(f"{p}: cannot read the bending-test file ({exc})") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise CalibrationError(f"{p}: empty file; expected a header line with the columns "
                               f"{', '.join(CSV_COLUMNS)} and at least one data row")
    rows = list(csv.reader([ln for _, ln in lines]))
    header = [h.strip() for h in rows[0]]
    header_line = lines[0][0]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise CalibrationError(f"{p} line {header_line}: missing column(s) {', '.join(missing)} in the header "
                               f"{','.join(header)!r}; required: {','.join(CSV_COLUMNS)}")
    dup = sorted({c for c in CSV_COLUMNS if header.count(c) > 1})
    if dup:
        raise CalibrationError(f"{p} line {header_line}: column(s) {', '.join(dup)} appear more than once")
    index = {c: header.index(c) for c in CSV_COLUMNS}
    cases = []
    for (lineno, _), row in zip(lines[1:], rows[1:]):
        where = f"{p} line {lineno}"
        vals = {}
        for c in CSV_COLUMNS:
            k = index[c]
            if k >= len(row) or not row[k].strip():
                raise CalibrationError(f"{where}, column {c}: value missing")
            try:
                v = float(row[k])
            except ValueError:
                raise CalibrationError(f"{where}, column {c}: {row[k].strip()!r} is not a number") from None
            if not math.isfinite(v):
                raise CalibrationError(f"{where}, column {c}: value must be finite, got {row[k].strip()!r}")
            vals[c] = v
        if vals["rod_length_m"] <= 0.0:
            raise CalibrationError(f"{where}, column rod_length_m: the rod length must be positive (m), "
                                   f"got {vals['rod_length_m']!r}")
        cases.append(BendingTest(vals["rod_length_m"], (vals["tip_force_x_n"], vals["tip_force_y_n"]),
                                 (vals["tip_x_m"], vals["tip_y_m"]), source=where))
    if not cases:
        raise CalibrationError(f"{p}: no data rows after the header; at least one load case is required")
    return cases


# ----------------------------------------------------------------------------- model
class _Case:
    """Model of one load case with E-independent parts cached (E = 1 rod)."""

    def __init__(self, test: BendingTest, diameter_m, linear_density, gravity, modes, index):
        self.test = test
        self.label = test.label(index)
        second_moment = math.pi * diameter_m ** 4 / 64.0
        self.second_moment = second_moment
        self.modes = modes
        self.linear_density = linear_density
        self.loads = RodLoads(tip_force_n=(test.tip_force_n[0], test.tip_force_n[1], 0.0),
                              gravity_m_per_s2=(0.0, -gravity, 0.0))
        self.d_hat = Rod(test.rod_length_m, (second_moment,) * 3, modes=modes, planar=True).elastic_diagonal()
        self.measured = np.array(test.tip_position_m)
        self.q = None

    def rod(self, E):
        ei = E * self.second_moment
        return Rod(self.test.rod_length_m, (ei, ei, ei), modes=self.modes, planar=True,
                   linear_density_kg_per_m=self.linear_density)


_POLISH_TOL = 1e-14


def _equilibrium(case: _Case, E: float, q0):
    """Equilibrium q at E (warm start q0), polished by exact Newton; None if it fails."""
    rod = case.rod(E)
    res = solve_rod(rod, case.loads, q0=q0, settings=RodSolveSettings(throw=False))
    if not res.success and q0 is not None:  # warm start failed: cold start with continuation
        res = solve_rod(rod, case.loads, settings=RodSolveSettings(throw=False, load_steps=4))
    if not res.success:
        return None, res.message
    q = res.q_e.copy()
    scale = E * float(np.max(case.d_hat))
    for _ in range(4):  # quadratic: one or two steps reach round-off
        e = rod_energy(rod, case.loads, q)
        g = e.gradient[:-1]
        if float(np.max(np.abs(g))) <= _POLISH_TOL * scale:
            break
        q = q - np.linalg.solve(e.hessian[:-1, :-1], g)
    if not res.stable:
        return None, "the equilibrium found is unstable (the load may exceed a buckling load)"
    return q, ""


def _derivatives(case: _Case, E: float, q, second: bool):
    """p_m, J_m = ∂p/∂E and (if ``second``) ∂J_m/∂E at the equilibrium q (module docstring)."""
    rod = case.rod(E)
    kin = evaluate_kinematics(rod, q, order=2 if second else 1)
    H = rod_energy(rod, case.loads, q, kin=kin if second else None).hessian[:-1, :-1]
    Pq = kin.d_tip_position[:2, :-1]
    rhs = case.d_hat * q
    q_E = -np.linalg.solve(H, rhs)
    p = kin.tip_position[:2].copy()
    J = Pq @ q_E
    if not second:
        return p, J, None, q_E
    # directional derivative of the load-potential Hessian along q_E (the only
    # finite difference outside the tests; see the module docstring)
    L = case.test.rod_length_m
    nq = float(np.max(np.abs(q_E)))
    if nq == 0.0:
        dHq = np.zeros_like(H)
    else:
        eps = 1e-4 / (L * nq)
        Hp = rod_energy(rod, case.loads, q + eps * q_E).hessian[:-1, :-1]
        Hm = rod_energy(rod, case.loads, q - eps * q_E).hessian[:-1, :-1]
        dHq = (Hp - Hm) / (2.0 * eps)  # elastic part is constant in q and cancels
    q_EE = -np.linalg.solve(H, 2.0 * case.d_hat * q_E + dHq @ q_E)
    Pqq = kin.dd_tip_position[:2, :-1, :-1]
    dJ = np.einsum("ikl,k,l->i", Pqq, q_E, q_E) + Pq @ q_EE
    return p, J, dJ, q_E


def _small_deflection_estimate(cases: list[_Case]) -> float | None:
    """E from Euler–Bernoulli tip deflections: y ≈ c/E, c = (F_y L³/3 − ρAg L⁴/8)/I."""
    c = np.empty(len(cases))
    y = np.empty(len(cases))
    for j, k in enumerate(cases):
        L = k.test.rod_length_m
        w = k.linear_density * (-k.loads.gravity_m_per_s2[1])
        c[j] = (k.test.tip_force_n[1] * L ** 3 / 3.0 - w * L ** 4 / 8.0) / k.second_moment
        y[j] = k.test.tip_position_m[1]
    den = float(c @ y)
    if not (den > 0.0):
        return None
    e = float(c @ c) / den
    return e if math.isfinite(e) and e > 0.0 else None


def _check_material(diameter_m, density_kg_per_m3, modes):
    d = float(diameter_m)
    rho = float(density_kg_per_m3)
    if not (math.isfinite(d) and d > 0.0):
        raise CalibrationError(f"diameter_m must be a positive finite diameter (m), got {diameter_m!r}")
    if not (math.isfinite(rho) and rho >= 0.0):
        raise CalibrationError(f"density_kg_per_m3 must be finite and >= 0, got {density_kg_per_m3!r}")
    if isinstance(modes, bool) or int(modes) != modes or int(modes) < 1:
        raise CalibrationError(f"modes (N_f) must be an integer >= 1, got {modes!r}")
    return d, rho, int(modes)


def _make_cases(tests, d, rho, modes, include_self_weight, gravity):
    tests = list(tests)
    if not tests:
        raise CalibrationError("at least one bending test (load case) is required")
    for t in tests:
        if not isinstance(t, BendingTest):
            raise TypeError(f"cases must be BendingTest objects, got {type(t).__name__}")
    lin = rho * math.pi * d * d / 4.0 if include_self_weight else 0.0
    return [_Case(t, d, lin, float(gravity), modes, i) for i, t in enumerate(tests)]


def predict_tip_positions(cases: Sequence[BendingTest], youngs_modulus_pa: float, *, diameter_m: float,
                          density_kg_per_m3: float, modes: int = 8, include_self_weight: bool = True,
                          gravity_m_per_s2: float = STANDARD_GRAVITY, with_jacobian: bool = False):
    """Model tip positions p_m (n_L, 2) of ``cases`` at E (and J_m = ∂p_m/∂E if asked).

    The loads and lengths of ``cases`` are used, their measured positions are
    ignored.  Raises :class:`CalibrationError` if a case does not converge.
    """
    d, rho, modes = _check_material(diameter_m, density_kg_per_m3, modes)
    E = float(youngs_modulus_pa)
    if not (math.isfinite(E) and E > 0.0):
        raise CalibrationError(f"youngs_modulus_pa must be positive and finite, got {youngs_modulus_pa!r}")
    ks = _make_cases(cases, d, rho, modes, include_self_weight, gravity_m_per_s2)
    P = np.empty((len(ks), 2))
    J = np.empty((len(ks), 2))
    for j, k in enumerate(ks):
        q, why = _equilibrium(k, E, None)
        if q is None:
            raise CalibrationError(f"{k.label}: the rod model finds no stable equilibrium for this load case "
                                   f"at E = {E / 1e9:.4g} GPa ({why})")
        P[j], J[j], _, _ = _derivatives(k, E, q, second=False)
    return (P, J) if with_jacobian else P


class _Evaluation:
    __slots__ = ("E", "ok", "S", "G", "dG", "dG_gn", "P", "J", "Q", "failed")


def _evaluate(cases, E, predictor_from=None, second=True):
    """S, G, ∂G/∂E and per-case data at E; warm starts from ``predictor_from``."""
    ev = _Evaluation()
    ev.E = E
    n = len(cases)
    ev.P, ev.J, ev.Q = np.empty((n, 2)), np.empty((n, 2)), []
    dJs = np.zeros((n, 2))
    ev.failed = None
    for j, k in enumerate(cases):
        q0 = None
        if predictor_from is not None:
            q_prev, qE_prev, E_prev = predictor_from[j]
            q0 = q_prev + (E - E_prev) * qE_prev
        q, why = _equilibrium(k, E, q0)
        if q is None:
            ev.ok = False
            ev.failed = (k.label, why)
            return ev
        p, J, dJ, q_E = _derivatives(k, E, q, second)
        ev.P[j], ev.J[j] = p, J
        if dJ is not None:
            dJs[j] = dJ
        ev.Q.append((q, q_E, E))
    ev.ok = True
    r = ev.P - np.array([k.measured for k in cases])
    ev.S = float(np.sum(r * r))
    ev.G = 2.0 * float(np.sum(r * ev.J))
    ev.dG_gn = 2.0 * float(np.sum(ev.J * ev.J))
    ev.dG = ev.dG_gn + 2.0 * float(np.sum(r * dJs))
    return ev


def _starting_modulus(ks, e0: float | None) -> float:
    """The Newton start: ``e0`` if given, else the small-deflection estimate."""
    if e0 is None:
        E = _small_deflection_estimate(ks)
        if E is None:
            raise CalibrationError(
                "cannot start: the measured vertical tip deflections do not follow the loads "
                "(Σ c_j y_j ≤ 0 in the small-deflection estimate); check the sign convention "
                "(y up, hung weight F_y < 0) or give e0")
        return E
    E = float(e0)
    if not (math.isfinite(E) and E > 0.0):
        raise CalibrationError(f"e0 must be a positive finite Young's modulus (Pa), got {e0!r}")
    return E


def _newton_on_g(ks, E: float, ev, rtol: float, max_iterations: int):
    """Newton on G(E) = 0 in θ = ln E with a backtracking line search on S.

    Returns (E, its evaluation, iterations, E history, success, message).
    """
    history = [E]
    success = False
    message = f"Newton on G(E) = 0 did not converge in {max_iterations} iterations"
    it = 0
    for it in range(1, max_iterations + 1):
        # derivatives in θ = ln E: S_θ = E G, S_θθ = E² G' + E G
        s1 = E * ev.G
        s2_full = E * E * ev.dG + E * ev.G
        s2 = s2_full if s2_full > 0.0 else E * E * ev.dG_gn
        dth = -s1 / s2
        dth = max(-0.5, min(0.5, dth))
        small = abs(dth) < 1e-6  # quadratic regime: the S decrease is below round-off, take the step
        step = 1.0
        new = None
        for _ in range(30):
            E_try = E * math.exp(step * dth)
            trial = _evaluate(ks, E_try, predictor_from=ev.Q)
            if trial.ok and (small or trial.S <= ev.S + 1e-4 * step * dth * s1):
                new = trial
                break
            step *= 0.5
        if new is None:
            message = (f"line search failed at E = {E / 1e9:.6g} GPa (no decrease of the sum of squares "
                       f"along the Newton direction)")
            break
        rel = abs(new.E - E) / E
        E, ev = new.E, new
        history.append(E)
        if rel < rtol:
            success = True
            message = f"converged: |ΔE|/E = {rel:.2e} < {rtol:.0e} after {it} Newton iterations"
            break

    return E, ev, it, history, success, message


def calibrate_youngs_modulus(cases: Sequence[BendingTest], *, diameter_m: float, density_kg_per_m3: float,
                             modes: int = 8, e0: float | None = None, include_self_weight: bool = True,
                             sigma_x_m: float | None = None, gravity_m_per_s2: float = STANDARD_GRAVITY,
                             rtol: float = 1e-11, max_iterations: int = 50) -> CalibrationResult:
    """Calibrate E from cantilever bending tests (paper Eq. 17–23); see the module docstring.

    ``cases`` are :class:`BendingTest` (e.g. from :func:`load_bending_tests`);
    ``diameter_m`` and ``density_kg_per_m3`` describe the rod (the density is
    used only with ``include_self_weight``); ``modes`` is N_f of the planar
    rod model; ``e0`` the starting E [Pa] (default: small-deflection
    estimate); ``sigma_x_m`` the measurement σ_x per coordinate for
    σ_E = w σ_x.  Raises :class:`CalibrationError` for unusable input (a load
    case the model cannot solve at the start, data without information on E);
    a Newton run that does not converge returns ``success=False`` with a
    message.
    """
    d, rho, modes = _check_material(diameter_m, density_kg_per_m3, modes)
    if sigma_x_m is not None:
        sx = float(sigma_x_m)
        if not (math.isfinite(sx) and sx >= 0.0):
            raise CalibrationError(f"sigma_x_m must be finite and >= 0 (m), got {sigma_x_m!r}")
    g = float(gravity_m_per_s2)
    if not (math.isfinite(g) and g >= 0.0):
        raise CalibrationError(f"gravity_m_per_s2 must be finite and >= 0, got {gravity_m_per_s2!r}")
    ks = _make_cases(cases, d, rho, modes, include_self_weight, g)

    E = _starting_modulus(ks, e0)

    ev = _evaluate(ks, E)
    if not ev.ok:
        label, why = ev.failed
        raise CalibrationError(f"{label}: the rod model finds no stable equilibrium for this load case at the "
                               f"starting E = {E / 1e9:.4g} GPa ({why}); check the load and length, or give e0")
    if ev.dG_gn <= 0.0:
        raise CalibrationError("the tip positions do not depend on E (all loads zero and no self weight): "
                               "the data carry no information on E")

    E, ev, it, history, success, message = _newton_on_g(ks, E, ev, rtol, max_iterations)

    n = len(ks)
    r = ev.P - np.array([k.measured for k in ks])
    S = float(np.sum(r * r))
    dG_dp = -2.0 * ev.J.reshape(1, 2 * n)
    W = -dG_dp / ev.dG
    w = float(math.sqrt(float((W @ W.T)[0, 0])))
    if ev.dG <= 0.0:
        success = False
        message += "; ∂G/∂E ≤ 0: the solution is not a minimum of the sum of squares"
    return CalibrationResult(
        youngs_modulus_pa=float(E), iterations=int(it), residual_rms_m=math.sqrt(S / (2 * n)),
        sigma_x_residual_m=math.sqrt(S / (2 * n - 1)) if 2 * n > 1 else math.nan,
        w_pa_per_m=w, W=W, sigma_x_m=None if sigma_x_m is None else float(sigma_x_m),
        sigma_e_pa=None if sigma_x_m is None else w * float(sigma_x_m), success=bool(success),
        message=message, dG_dE=float(ev.dG), dG_dE_gauss_newton=float(ev.dG_gn),
        predicted_tip_positions_m=ev.P.copy(), measured_tip_positions_m=np.array([k.measured for k in ks]),
        jacobian_m_per_pa=ev.J.copy(), q_e=np.array([q for q, _, _ in ev.Q]), history=tuple(history))
