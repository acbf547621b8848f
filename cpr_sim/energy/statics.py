"""Forward and inverse geometrico-static problems (FGSP, IGSP), paper Eq. 6–7.

Both are Newton's method on the full square system

    F = [ ∇_x V + ∇_xΦᵀ λ ;  Φ ]    (with e_p: q_a fixed for the FGSP, q_p for the IGSP)

with the exact Jacobian from :func:`~cpr_sim.energy.assembly.evaluate`. The
system is solved in scaled (dimensionless) variables: curvatures × L,
lengths / L, energies / (EI_ref / L), so that tolerances and condition
numbers mean the same for any robot size.

* Warm start: pass ``initial=`` a previous :class:`Equilibrium`.
* Cold start: continuation from the unstressed assembly pose (all motors at
  −90°, legs straight and hanging, an exact equilibrium) along a straight
  joint-space line (FGSP) or along a straight EE line from the equilibrium
  reached there (IGSP), with step halving when Newton fails.

A failed solve returns ``success=False`` with a :class:`Status` and a
message saying what happened and what to try; it never returns a wrong
state as a success. Pass ``settings=SolverSettings(throw=True)`` to raise
:class:`SolveError` instead.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from .assembly import Evaluation, assembly_state, evaluate, platform_pose, platform_position
from ..continuation import JumpGuard, march
from ..paths import ASSEMBLY_ANGLE_RAD, motor_range_error, resolve_approach
from ..settings import flag, integer, positive, setting, validate
from .robot import CprModel, Scales
from .rod import centerline

__all__ = ["Status", "SolverSettings", "Equilibrium", "SolveError", "solve_fgsp", "solve_igsp", "gravity_number",
           "equilibrium_from_state", "newton", "leg_centerlines", "problem_indices", "state_tangent"]

_IGSP_SEED_OPENING = np.radians([20.0, -20.0])


class Status(enum.IntEnum):
    SUCCESS = 0
    MAX_ITERATIONS = 1
    SINGULAR_JACOBIAN = 2
    NON_FINITE = 3
    CONTINUATION_STALLED = 4
    BAD_INPUT = 5
    BRANCH_JUMP = 6

    @property
    def text(self) -> str:
        return {
            0: "converged",
            1: "Newton did not converge within the iteration limit",
            2: "the Jacobian is singular (a Type-2 / Type-1 singularity or a bifurcation at this state)",
            3: "a non-finite value appeared (the iterate left the model's domain)",
            4: "continuation stalled: the step became smaller than the minimum (a singularity, "
               "the workspace boundary, or no solution on this branch)",
            5: "bad input",
            6: "Newton converged to another equilibrium branch (the EE jumped far more than the motors moved)",
        }[int(self)]


class SolveError(RuntimeError):
    """Raised by the solvers when ``settings.throw`` is True and the solve fails."""

    def __init__(self, result: "Equilibrium"):
        super().__init__(result.message)
        self.result = result


@dataclass(frozen=True)
class SolverSettings:
    """Newton and continuation settings (frozen; solvers never modify them).

    ``tol`` bounds the scaled residual ∞-norm (dimensionless: force and
    moment balance in units of EI_ref/L², closure in units of L).
    """

    tol: float = setting(1e-10, positive())
    max_iterations: int = setting(25, integer(minimum=1))
    line_search: bool = setting(True, flag())
    max_step_rad: float = setting(math.radians(4.0), positive())   # FGSP continuation step (largest motor increment)
    max_step_m: float = setting(0.02, positive())                  # IGSP continuation step (EE displacement)
    min_step_fraction: float = setting(1.0 / 2048, positive())
    throw: bool = setting(False, flag())

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True, repr=False)
class Equilibrium:
    """A solved (or failed) geometrico-static configuration.

    ``z = [q_a, q_e, q_u, q_p]`` (see :class:`~cpr_sim.energy.robot.Layout`),
    ``lam`` the Lagrange multipliers (SI: N for position rows, N m for
    orientation rows). ``residual_history`` holds the scaled residual norm
    after every Newton iteration of the last solve.
    """

    model: CprModel = field(repr=False, compare=False)
    z: np.ndarray
    lam: np.ndarray
    success: bool
    status: Status
    message: str
    iterations: int
    residual_norm: float
    residual_history: tuple[float, ...] = ()
    problem: str = "fgsp"
    #: the solver's order-2 evaluation at exactly (z, λ), reused by analyse(); None if not made
    evaluation: Evaluation | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        if not self.success:
            return f"Equilibrium({self.problem}, {self.model.variant}, failed ({self.status.name}): {self.message})"
        q = ", ".join(f"{v:.3f}" for v in self.q_a_deg)
        p = ", ".join(f"{v * 1e3:.2f}" for v in self.ee_position)
        return (f"Equilibrium({self.problem}, {self.model.variant}: q_a = ({q}) deg, EE = ({p}) mm, "
                f"{self.iterations} Newton iterations, residual {self.residual_norm:.1e}; {self.message})")

    @property
    def q_a(self) -> np.ndarray:
        return self.z[: self.model.n_motors].copy()

    @property
    def q_a_deg(self) -> np.ndarray:
        return np.degrees(self.q_a)

    @property
    def x(self) -> np.ndarray:
        return self.z[self.model.layout.x].copy()

    def q_e(self, leg: int | str) -> np.ndarray:
        """The modal coordinates of one leg: by index (0 ... legs − 1) or by name."""
        names = [l.name for l in self.model.legs]
        if isinstance(leg, str) and leg in names:
            j = names.index(leg)
        elif isinstance(leg, (int, np.integer)) and not isinstance(leg, bool) and 0 <= leg < len(names):
            j = int(leg)
        else:
            raise ValueError(f"q_e(leg): leg must be an index 0..{len(names) - 1} or a name ({', '.join(names)}), "
                             f"got {leg!r}")
        return self.z[self.model.layout.leg_slices[j]].copy()

    @property
    def ee_position(self) -> np.ndarray:
        """Platform origin (the EE joint axis point) in F0, (3,) [m]."""
        return platform_position(self.model, self.z)

    @property
    def ee_rotation(self) -> np.ndarray:
        return platform_pose(self.model, self.z)[1]

    @property
    def ee_angle(self) -> float:
        """In-plane platform angle φ [rad]."""
        return float(self.z[self.model.layout.pose_index[2 if self.model.planar else 3]])


def leg_centerlines(eq: Equilibrium, num_points: int = 101) -> dict[str, np.ndarray]:
    """Centre-line points (num_points + 2, 3) of every leg of ``eq``: motor axis, flexible part, attachment point."""
    if isinstance(num_points, bool) or not isinstance(num_points, (int, np.integer)) or num_points < 2:
        raise ValueError(f"leg_centerlines: num_points must be a whole number >= 2, got {num_points!r}")
    m = eq.model
    out = {}
    for j, leg in enumerate(m.legs):
        qa = eq.z[leg.motor]
        _, p, R = centerline(leg.rod, eq.q_e(j), qa, leg.clamp_position_m, None, num_points)
        axis_pt = np.array([0.0, 0.0, leg.clamp_position_m[2]])
        tip = p[-1] + R[-1] @ np.asarray(leg.tip_offset_m)
        out[leg.name] = np.vstack([axis_pt, p, tip])
    return out


# --------------------------------------------------------------------------- #
# Newton on the square system
# --------------------------------------------------------------------------- #
def _system(model: CprModel, z: np.ndarray, lam: np.ndarray, unknown_z: np.ndarray, sc: Scales,
            order: int = 2, platform_force_n=None):
    """Scaled residual and Jacobian for unknowns [z[unknown_z], λ]."""
    ev = evaluate(model, z, lam, order=order, platform_force_n=platform_force_n)
    lay = model.layout
    xs = lay.x
    gl = ev.gradient + ev.constraint_jacobian.T @ lam
    F = np.concatenate((gl[xs] * sc.grad_rows[xs], ev.constraints * sc.con_rows))
    if order < 2:
        return F, None, ev
    nx = lay.n_x
    nc = lay.n_constraints
    J = np.zeros((nx + nc, unknown_z.size + nc))
    Hs = ev.hessian[xs][:, unknown_z]
    J[:nx, : unknown_z.size] = Hs * sc.grad_rows[xs][:, None] * sc.z[unknown_z][None, :]
    J[:nx, unknown_z.size:] = ev.constraint_jacobian[:, xs].T * sc.grad_rows[xs][:, None] * sc.lam[None, :]
    J[nx:, : unknown_z.size] = ev.constraint_jacobian[:, unknown_z] * sc.con_rows[:, None] * sc.z[unknown_z][None, :]
    return F, J, ev


_TINY = 1e-100


def _flush_tiny(v: np.ndarray) -> None:
    """Set |v_i| < 1e-100 to 0 in place.

    On a symmetric branch the out-of-plane unknowns are exactly zero and
    Newton squares their round-off each iteration (1e-16, 1e-32, ...,
    1e-256): products of such numbers become subnormal, which slows the
    compiled kernels by more than an order of magnitude (benchmarks/NOTES.md).
    1e-100 is far below any physical value in
    SI units, so flushing changes no result.
    """
    v[np.abs(v) < _TINY] = 0.0


class NewtonResult(NamedTuple):
    """What :func:`newton` returns. ``evaluation`` is the order-2 evaluation at the returned (z, λ)
    (None under a platform force), which :func:`~cpr_sim.energy.stability.analyse` reuses."""

    z: np.ndarray
    lam: np.ndarray
    status: Status
    iterations: int
    history: list[float]
    evaluation: Evaluation | None


def newton(model: CprModel, z0: np.ndarray, lam0: np.ndarray, unknown_z: np.ndarray,
           settings: SolverSettings, platform_force_n=None, *, compiled: bool = True) -> NewtonResult:
    """Newton's method with a backtracking line search on ½‖F̃‖².

    ``compiled=True`` (default) runs the whole iteration in one numba call
    (:func:`~cpr_sim.energy.kernels.newton.newton_kernel`) when every leg has
    data of the same shapes; ``compiled=False`` (or heterogeneous legs) runs
    the Python loop below. Both give the same iterates to round-off.
    """
    if compiled:
        stacked = model.stacked_assembly_data
        if stacked is not None:
            return _newton_compiled(model, stacked, z0, lam0, unknown_z, settings, platform_force_n)
    sc = model.scales
    z, lam = z0.copy(), lam0.copy()
    history: list[float] = []
    F, J, ev = _system(model, z, lam, unknown_z, sc, platform_force_n=platform_force_n)
    r = float(np.max(np.abs(F)))
    history.append(r)
    if not np.isfinite(r):
        return _result(z, lam, Status.NON_FINITE, 0, history, ev, platform_force_n)
    for it in range(1, settings.max_iterations + 1):
        if r < settings.tol:
            return _result(z, lam, Status.SUCCESS, it - 1, history, ev, platform_force_n)
        try:
            step = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return _result(z, lam, Status.SINGULAR_JACOBIAN, it, history, ev, platform_force_n)
        if not np.all(np.isfinite(step)):
            return _result(z, lam, Status.SINGULAR_JACOBIAN, it, history, ev, platform_force_n)
        nu = unknown_z.size
        dz = step[:nu] * sc.z[unknown_z]
        dl = step[nu:] * sc.lam
        t = 1.0
        merit0 = 0.5 * float(F @ F)
        while True:
            zt = z.copy()
            zt[unknown_z] += t * dz
            lt = lam + t * dl
            _flush_tiny(zt)
            _flush_tiny(lt)
            try:
                Ft, Jt, evt = _system(model, zt, lt, unknown_z, sc, platform_force_n=platform_force_n)
                ok = bool(np.all(np.isfinite(Ft)))
            except (ValueError, FloatingPointError):
                ok = False
            if ok and (not settings.line_search or 0.5 * float(Ft @ Ft) <= (1.0 - 1e-4 * t) * merit0
                       or float(np.max(np.abs(Ft))) < settings.tol):
                break
            t *= 0.5
            if t < 1.0 / 64:
                if not ok:
                    return _result(z, lam, Status.NON_FINITE, it, history, ev, platform_force_n)
                break  # accept a small step; the iteration limit guards the loop
        z, lam, F, J, ev = zt, lt, Ft, Jt, evt
        r = float(np.max(np.abs(F)))
        history.append(r)
        # Newton from a good start contracts every iteration; six iterations
        # without a 2x decrease mean it is not converging here (a singularity
        # or no nearby solution): give up early and let the caller shorten
        # its continuation step.
        if len(history) > 6 and r > 0.5 * history[-7] and r > settings.tol:
            return _result(z, lam, Status.MAX_ITERATIONS, it, history, ev, platform_force_n)
    if r < settings.tol:
        return _result(z, lam, Status.SUCCESS, settings.max_iterations, history, ev, platform_force_n)
    return _result(z, lam, Status.MAX_ITERATIONS, settings.max_iterations, history, ev, platform_force_n)


def _result(z, lam, status, iterations, history, ev, platform_force_n) -> NewtonResult:
    return NewtonResult(z, lam, status, iterations, history, ev if platform_force_n is None else None)


def _newton_compiled(model: CprModel, stacked, z0, lam0, unknown_z, settings: SolverSettings, platform_force_n):
    from .kernels.newton import newton_kernel

    sc = model.scales
    lay = model.layout
    fp = np.zeros(3) if platform_force_n is None else np.asarray(platform_force_n, dtype=float).reshape(3).copy()
    if model.planar:
        fp[2] = 0.0
    z0 = np.ascontiguousarray(z0, dtype=float)
    if z0.shape != (lay.n_z,):
        raise ValueError(f"z must have {lay.n_z} entries for {model.name}, got {z0.shape}")
    lam0 = np.ascontiguousarray(lam0, dtype=float)
    unknown_z = np.ascontiguousarray(unknown_z, dtype=np.int64)
    xs = lay.x
    (z, lam, st, it, hist, nh, energy, grad, H, phi, dphi, Wz) = newton_kernel(
        model.planar, *stacked, fp, z0, lam0, unknown_z, sc.z, sc.lam, sc.grad_rows, sc.con_rows,
        xs.start, xs.stop, float(settings.tol), int(settings.max_iterations), bool(settings.line_search))
    ev = Evaluation(float(energy), grad, phi, dphi, H, Wz, ())
    return _result(z, lam, Status(int(st)), int(it), hist[:nh].tolist(), ev, platform_force_n)


def state_tangent(model: CprModel, problem: str, z: np.ndarray, lam: np.ndarray) -> np.ndarray | None:
    """d[z; λ]/dp at a solution (z, λ) of the FGSP (p = motor angles) or IGSP (p = EE x, y): (n_z + n_c, 2), SI.

    The tangent of the solution set: J̃ X = −∂F̃/∂p with the Newton Jacobian at (z, λ)
    (:func:`~cpr_sim.energy.kernels.newton.tangent_kernel`; the flood's first-order predictor). The
    rows of the imposed parameters are the identity. None if the Jacobian is singular there or the legs
    are not homogeneous (no compiled kernel).
    """
    from .kernels.newton import tangent_kernel

    stacked = model.stacked_assembly_data
    if stacked is None:
        return None
    param, unknown = problem_indices(model, problem)
    sc = model.scales
    xs = model.layout.x
    tan, ok = tangent_kernel(model.planar, *stacked, np.zeros(3), np.ascontiguousarray(z, dtype=float),
                             np.ascontiguousarray(lam, dtype=float), unknown, sc.z, sc.lam, sc.grad_rows, sc.con_rows,
                             xs.start, xs.stop, param)
    return tan if ok else None


def _initial_multipliers(model: CprModel, z: np.ndarray) -> np.ndarray:
    """Least-squares λ with ∇_x V + Φ_xᵀ λ = 0 at ``z`` (exact at an equilibrium)."""
    ev = evaluate(model, z, None, order=1)
    xs = model.layout.x
    lam, *_ = np.linalg.lstsq(ev.constraint_jacobian[:, xs].T, -ev.gradient[xs], rcond=None)
    return lam


def equilibrium_from_state(model: CprModel, z: np.ndarray, lam: np.ndarray | None = None) -> Equilibrium:
    """Wrap a known state (e.g. the assembly pose) as an :class:`Equilibrium`, checking its residual."""
    z = np.asarray(z, float).copy()
    lam = _initial_multipliers(model, z) if lam is None else np.asarray(lam, float)
    sc = model.scales
    F, _, _ = _system(model, z, lam, np.arange(0), sc, order=1)
    r = float(np.max(np.abs(F)))
    ok = r < 1e-8
    return Equilibrium(model, z, lam, ok, Status.SUCCESS if ok else Status.BAD_INPUT,
                       "given state is an equilibrium" if ok else f"given state is not an equilibrium (residual {r:.2e})",
                       0, r)


def _assembly(model: CprModel) -> Equilibrium:
    return equilibrium_from_state(model, assembly_state(model, ASSEMBLY_ANGLE_RAD))


def _real_vector(value, n: int) -> tuple[np.ndarray, str]:
    """``value`` as a float vector of length ``n`` and "" — or a zero vector and a description of what is wrong
    (complex entries are refused, not truncated to their real part)."""
    try:
        raw = np.asarray(value)
        if np.iscomplexobj(raw):
            return np.zeros(n), f"complex values {_fmt_values(raw)}"
        vec = np.asarray(raw, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return np.zeros(n), f"{value!r} (not numbers)"
    if vec.shape != (n,):
        return np.zeros(n), f"{vec.size} value(s) {_fmt_values(vec)}"
    if not np.all(np.isfinite(vec)):
        return np.zeros(n), _fmt_values(vec)
    return vec, ""


def _check_call(fn: str, model, initial) -> None:
    """TypeErrors (one line) for a ``model`` that is not a :class:`CprModel`, an ``initial`` that is not an
    :class:`Equilibrium` of it."""
    if not isinstance(model, CprModel):
        raise TypeError(f"{fn} takes the reference model (cpr_sim.energy.build_model(robot)), got "
                        f"{type(model).__name__}")
    if initial is None:
        return
    if not isinstance(initial, Equilibrium):
        raise TypeError(f"{fn}(initial=) takes a solved Equilibrium (a neighbour's solve_fgsp/solve_igsp result), "
                        f"got {type(initial).__name__}")
    if initial.status == Status.BAD_INPUT:
        raise ValueError(f"{fn}(initial=) is a refused solve ({initial.message}); warm-start from a solved one")
    if initial.model is not model and (initial.model.variant, initial.model.layout.n_z) != (model.variant,
                                                                                              model.layout.n_z):
        raise ValueError(f"{fn}(initial=) is an equilibrium of another model ({initial.model.variant}, "
                         f"{initial.model.layout.n_z} unknowns; this one: {model.variant}, {model.layout.n_z})")


def _fmt_values(a) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in np.ravel(a)) + "]"


def _fail(model, z, lam, status, message, it, hist, problem, settings) -> Equilibrium:
    eq = Equilibrium(model, z, lam, False, status, message, it, hist[-1] if hist else math.nan, tuple(hist), problem)
    if settings.throw:
        raise SolveError(eq)
    return eq


# --------------------------------------------------------------------------- #
# FGSP
# --------------------------------------------------------------------------- #
def solve_fgsp(model: CprModel, q_a: Sequence[float], *, initial: Equilibrium | None = None,
               approach: Sequence[Sequence[float]] | None = None,
               settings: SolverSettings = SolverSettings(), platform_force_n=None,
               continuation: bool = True, warm_newton: bool = True,
               waypoints: Sequence[Sequence[float]] | None = None) -> Equilibrium:
    """Forward geometrico-static problem: the equilibrium at motor angles ``q_a`` (rad).

    ``initial``: warm start (a nearby solved equilibrium); if Newton from it
    fails, a continuation from its motor angles is tried (unless
    ``continuation=False``: bisections near a fold want a quick "no"). Without
    ``initial``, continuation from the assembly pose along straight
    joint-space segments through the waypoints ``approach`` (rad) to ``q_a``:
    None takes :func:`cpr_sim.paths.default_approach`, the path the MuJoCo
    and Exudyn engines take too (so all land on the same branch; their
    ``settle``/``run_ramp`` take the same ``approach=``), ``()`` the straight
    segment. ``warm_newton=False``: the caller has already tried Newton from
    ``initial`` at ``q_a`` (or from a predictor) and it failed; go straight
    to the continuation from ``initial``, starting at half a step, as after a
    failed warm start. ``waypoints``: the former name of ``approach``
    (accepted; not both).
    """
    _check_call("solve_fgsp", model, initial)
    if waypoints is not None:
        if approach is not None:
            raise TypeError("solve_fgsp: give the path as approach= (waypoints= is its former name), not both")
        approach = waypoints
    waypoints = approach
    q_a, bad = _real_vector(q_a, model.n_motors)
    if bad:
        bad = f"q_a must be {model.n_motors} finite real motor angles (rad), got {bad}"
    else:
        bad = motor_range_error(q_a, "q_a")
    if not bad and (initial is None or waypoints is not None):    # the path, checked once
        try:
            waypoints = resolve_approach(q_a, waypoints)
        except ValueError as exc:
            bad = str(exc)
    if bad:     # no state: NaN, so that nothing reads a refused solve as a configuration
        return _fail(model, np.full(model.layout.n_z, np.nan), np.full(model.layout.n_constraints, np.nan),
                     Status.BAD_INPUT, bad, 0, [], "fgsp", settings)
    first_step = 1.0
    if initial is not None:
        done, first_step = _warm_start(model, initial, q_a, "fgsp", settings, platform_force_n, continuation,
                                       warm_newton)
        if done is not None:
            return done
        start = initial
    else:
        start = _assembly(model)
    path = [start.q_a] + [np.asarray(w, float) for w in (waypoints or [])] + [q_a]
    eq = start
    total_it = 0
    for k in range(1, len(path)):
        eq, it = _continue(model, eq, path[k], problem="fgsp", settings=settings, platform_force_n=platform_force_n,
                           first_step=first_step if k == 1 else 1.0)
        total_it += it
        if not eq.success:
            return _fail(model, eq.z, eq.lam, Status.CONTINUATION_STALLED,
                         _stall_message(model, q_a, eq, start if k == 1 else None, initial is None), total_it,
                         list(eq.residual_history), "fgsp", settings)
    return replace(eq, iterations=total_it, message="converged (continuation)")


#: the weight of a rod against its bending stiffness, ρ A g L³ / EI, above which a failed FGSP names it (a
#: continuum robot's is of order one: the packaged prototype's 0.36; a length typed in millimetres, 1e9 times it)
GRAVITY_NUMBER_NOTE = 1e4


def gravity_number(model: CprModel) -> tuple[float, float]:
    """(the largest ρ A g L³ / EI of the model's rods (in-plane bending), the length L of that rod in m)."""
    g = float(np.linalg.norm(model.gravity_m_per_s2))
    best = (0.0, 0.0)
    for leg in model.legs:
        rod = leg.rod
        best = max(best, (rod.linear_density_kg_per_m * g * rod.length_m ** 3 / rod.stiffness_nm2[0], rod.length_m))
    return best


def _gravity_note(model: CprModel) -> str:
    """A sentence for a failed solve when the rods' :func:`gravity_number` is far beyond a robot's ("" if not)."""
    gamma, length = gravity_number(model)
    if gamma <= GRAVITY_NUMBER_NOTE:
        return ""
    return (f" The rods' weight is {gamma:.2g} times their bending stiffness (rho A g L^3 / EI, L = {length:g} m; "
            "a continuum robot's is of order 1): the robot file's lengths are in metres, its masses in kg.")


def _reach_note(model: CprModel, target: np.ndarray) -> str:
    """A sentence for a failed IGSP whose target lies far beyond the robot's reach ("" if not)."""
    r = float(np.hypot(*target[:2]))
    if r <= 2.0 * model.reach_m:
        return ""
    return (f" The target is {r:.4g} m from the motor axis and the robot reaches {model.reach_m:.4g} m: EE positions "
            "are in metres.")


def _stall_message(model: CprModel, q_a: np.ndarray, eq: Equilibrium, start: Equilibrium | None,
                   from_assembly: bool) -> str:
    """What a stalled FGSP continuation says: where it stopped and why it may have (``start``: the state the
    first segment started from, when it stalled on that segment)."""
    head = f"FGSP continuation toward q_a = {np.degrees(q_a).round(3).tolist()} deg"
    q_deg = np.degrees(eq.q_a).round(3).tolist()
    note = _gravity_note(model)
    if start is not None and np.array_equal(eq.q_a, start.q_a):
        where = "the hanging assembly pose, " if from_assembly else ""
        return (f"{head} stalled at its start ({where}{q_deg} deg): {eq.message}. No equilibrium next to it could "
                "be followed." + (note or " Check the robot file (lengths, stiffnesses, masses)."))
    return (f"{head} stalled at {q_deg} deg: {eq.message}. The target lies past a fold (Type-2 singularity: a "
            "snap) on this path, or outside the workspace; approach it along another path (approach=, --via) or "
            f"from a solved neighbour (initial=).{note}")


def problem_indices(model: CprModel, problem: str) -> tuple[np.ndarray, np.ndarray]:
    """(indices in z of the imposed parameters, of the unknowns) of ``problem`` (int64 arrays):
    ``"fgsp"`` — motor angles imposed, shape and platform unknown; ``"igsp"`` — EE x, y imposed, motors and
    shape unknown."""
    lay = model.layout
    if problem == "fgsp":
        return np.arange(0, lay.n_a, dtype=np.int64), np.arange(lay.n_a, lay.n_z, dtype=np.int64)
    if problem == "igsp":
        return (np.arange(lay.p.start, lay.p.stop, dtype=np.int64),
                np.r_[np.arange(0, lay.n_a), np.arange(lay.d.start, lay.d.stop)].astype(np.int64))
    raise ValueError(f"problem must be 'fgsp' or 'igsp', got {problem!r}")


def _problem(model: CprModel, problem: str, settings: SolverSettings) -> tuple[np.ndarray, np.ndarray, float]:
    """(indices of the imposed parameter in z, indices of the unknowns in z, continuation step) of a problem
    (:func:`problem_indices`)."""
    param, unknown = problem_indices(model, problem)
    return param, unknown, settings.max_step_rad if problem == "fgsp" else settings.max_step_m


def _distance(problem: str, delta: np.ndarray) -> float:
    """Length of a parameter increment: ∞-norm of motor angles (FGSP), Euclidean EE distance (IGSP)."""
    return float(np.max(np.abs(delta))) if problem == "fgsp" else float(np.linalg.norm(delta))


def _warm_start(model: CprModel, initial: Equilibrium, target: np.ndarray, problem: str, settings: SolverSettings,
                platform_force_n, continuation: bool, warm_newton: bool = True) -> tuple[Equilibrium | None, float]:
    """One Newton solve from ``initial`` if ``target`` is within one continuation step of it.

    (A long jump can converge to another equilibrium branch, so farther
    targets go to the continuation at once.) Returns (the result if it is
    final — converged, or failed with no continuation allowed — else None;
    the continuation's first step: half of one if the full step was just
    tried, here or by the caller: ``warm_newton=False``).
    """
    param, unknown, max_step = _problem(model, problem, settings)
    if _distance(problem, target - initial.z[param]) > max_step:
        return None, 1.0
    if not warm_newton:
        return None, 0.5
    z0 = initial.z.copy()
    z0[param] = target
    z, lam, st, it, hist, ev = newton(model, z0, initial.lam, unknown, settings, platform_force_n)
    if st == Status.SUCCESS:
        return Equilibrium(model, z, lam, True, st, "converged (warm start)", it, hist[-1], tuple(hist), problem,
                           ev), 1.0
    if not continuation or settings.min_step_fraction > 0.5:
        return _fail(model, z, lam, st, f"Newton from the warm start failed: {st.text}", it, hist, problem,
                     settings), 1.0
    return None, 0.5


def _continue(model: CprModel, start: Equilibrium, target: np.ndarray, *, problem: str, settings: SolverSettings,
              platform_force_n, first_step: float = 1.0) -> tuple[Equilibrium, int]:
    """Continuation of the FGSP (parameter: motor angles) or IGSP (parameter: EE x, y) from ``start`` to ``target``.

    Equal steps of at most ``settings.max_step_rad`` (FGSP, ∞-norm) or
    ``max_step_m`` (IGSP, Euclidean), starting at ``first_step`` of one;
    after a success the next step grows by 1.5 up to one step, after a
    failure it is halved, and the continuation stalls below
    ``min_step_fraction`` of a step. FGSP steps start Newton from the secant
    extrapolation of the last two states (for the IGSP it was not needed).
    Returns (equilibrium (success=False with the last good state if stalled),
    Newton iterations).
    """
    param, unknown, max_step = _problem(model, problem, settings)
    p0 = start.z[param].copy()
    delta = np.asarray(target, float) - p0
    dist = _distance(problem, delta)
    n = max(1, math.ceil(dist / max_step))
    # the accepted state (z, λ, its evaluation once a step has converged), the one before it, the last solve
    cur = {"z": start.z.copy(), "lam": start.lam.copy(), "ev": None, "z_prev": None, "last_h": 1.0,
           "total": 0, "hist": [], "status": Status.SUCCESS}

    guard = JumpGuard(model.reach_m) if problem == "fgsp" else None

    def attempt(frac: float, h: float) -> bool:
        z = cur["z"]
        z_try = z.copy()
        z_try[param] = p0 + (frac + h) * delta
        if problem == "fgsp" and cur["z_prev"] is not None:  # secant predictor
            z_try[unknown] += (z[unknown] - cur["z_prev"][unknown]) * (h / cur["last_h"])
        zn, ln, st, it, cur["hist"], evn = newton(model, z_try, cur["lam"], unknown, settings, platform_force_n)
        cur["total"] += it
        cur["status"] = st
        if st == Status.SUCCESS and guard is not None and not guard.accept(
                float(np.linalg.norm(platform_position(model, zn) - platform_position(model, z))),
                h * float(np.max(np.abs(delta)))):
            st = cur["status"] = Status.BRANCH_JUMP
        if st != Status.SUCCESS:
            return False
        cur.update(z_prev=z, last_h=h, z=zn, lam=ln, ev=evn)
        return True

    res = march(attempt, first_step=first_step / n, max_step=1.0 / n, min_step=settings.min_step_fraction / n,
                grow=1.5, end_tol=1e-15)
    z, lam, ev, total, hist = cur["z"], cur["lam"], cur["ev"], cur["total"], cur["hist"]
    if not res.reached:
        return Equilibrium(model, z, lam, False, Status.CONTINUATION_STALLED,
                           f"Newton failed ({cur['status'].text}) with the smallest step", total,
                           hist[-1] if hist else math.nan, tuple(hist), problem, ev), total
    return Equilibrium(model, z, lam, True, Status.SUCCESS, "converged", total, hist[-1] if hist else 0.0,
                       tuple(hist), problem, ev), total


# --------------------------------------------------------------------------- #
# IGSP
# --------------------------------------------------------------------------- #
def solve_igsp(model: CprModel, ee_xy: Sequence[float], *, initial: Equilibrium | None = None,
               settings: SolverSettings = SolverSettings(), platform_force_n=None,
               warm_newton: bool = True) -> Equilibrium:
    """Inverse geometrico-static problem: motor angles and shape for the EE at ``ee_xy`` (m).

    ``initial``: warm start; without it, continuation along the straight EE
    line from the assembly pose's EE position. An unreachable target (outside
    the workspace, beyond a Type-1 singularity) gives ``success=False``.
    ``warm_newton``: as for :func:`solve_fgsp`.
    """
    _check_call("solve_igsp", model, initial)
    target, bad = _real_vector(ee_xy, 2)
    lay = model.layout
    if bad:
        return _fail(model, np.full(lay.n_z, np.nan), np.full(lay.n_constraints, np.nan), Status.BAD_INPUT,
                     f"ee_xy must be two finite real coordinates (m), got {bad}", 0, [], "igsp", settings)
    pi = np.arange(lay.p.start, lay.p.stop)
    first_step = 1.0
    if initial is not None:
        done, first_step = _warm_start(model, initial, target, "igsp", settings, platform_force_n, True, warm_newton)
        if done is not None:
            return done
        start = initial
    else:
        # The assembly pose is fully stretched (Type-1 singular: the EE cannot
        # move radially), so the IGSP starts from the FGSP at a slightly
        # opened pose instead.
        start = solve_fgsp(model, np.full(lay.n_a, ASSEMBLY_ANGLE_RAD) + _IGSP_SEED_OPENING, approach=(),
                           settings=replace(settings, throw=False), platform_force_n=platform_force_n)
        if not start.success:
            return _fail(model, start.z, start.lam, start.status, "IGSP cold start failed: " + start.message,
                         start.iterations, list(start.residual_history), "igsp", settings)
    eq, total = _continue(model, start, target, problem="igsp", settings=settings, platform_force_n=platform_force_n,
                          first_step=first_step)
    if not eq.success:
        reached = eq.z[pi]
        return _fail(model, eq.z, eq.lam, Status.CONTINUATION_STALLED,
                     f"IGSP toward EE ({target[0]:.4f}, {target[1]:.4f}) m stalled at ({reached[0]:.4f}, "
                     f"{reached[1]:.4f}) m ({eq.message}): the target is outside the workspace reachable "
                     "on this branch (Type-1 singularity / no solution); try another initial "
                     "configuration." + _reach_note(model, target) + _gravity_note(model), total,
                     list(eq.residual_history), "igsp", settings)
    return replace(eq, message="converged (continuation)")
