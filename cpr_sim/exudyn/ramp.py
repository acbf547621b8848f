"""Motor ramps in Exudyn: static load steps with stability eigenvalues, then dynamics through a snap.

:func:`run_ramp` (the entry point the ``cpr-sim ramp --engine exudyn`` command calls):

1. build the model at the assembly pose and reach ``ramp.start`` through the
   ``approach`` waypoints (static steps <= ``approach_step_deg``); the static
   part (1-3) runs the perfect model, without the imperfection force (below);
2. static continuation along ``ramp.static_path()``: each step warm-started
   from the last solution, halved on Newton failure; after every accepted step
   the corrected stability eigenvalues (:mod:`.stability`) are recorded
   (``lowest_eigenvalue``, ``lowest_in_plane_eigenvalue``,
   ``lowest_out_of_plane_eigenvalue``, in rad²/s², and ``load_step``);
3. events: an eigenvalue crossing zero while Newton still converges is a
   ``bifurcation`` (out of plane: TL; in plane: recorded too); Newton failing
   with the step shrunk below ``ramp_min_step_fraction`` of the nominal step
   is a ``limit_point`` (T2a) when the lowest in-plane eigenvalue shows the
   fold signature: near a fold ω² ∝ √(q_c − q), so (ω²)² falls linearly to
   zero; extrapolated from the last two accepted steps it must vanish within
   two nominal steps of the last accepted state (or ω² must have dropped below
   25 % of its largest value on the ramp);
   otherwise the ramp stops with status ``failed`` and its message (the rows so
   far are kept);
4. after a limit point, ``SolveDynamic`` (generalized-alpha, rods with
   stiffness-proportional damping) from the last stable state while the
   motors keep moving at the ramp rate by ``motor_increment_dynamic_deg``
   and then hold: the jump to the post-snap state is recorded in the same
   history (``phase`` = 1) and ``detect_snap`` marks it.

Why the static part is perfect: TL is a pitchfork bifurcation out of the
plane. On the perfect, z-symmetric model the in-plane branch continues through
it and the lowest out-of-plane ω² crosses zero there, linearly in q: an
eigenvalue crossing that depends on neither an imperfection nor the step. With
the imperfection force the pitchfork unfolds: the branch Newton follows leans
out of plane, stays stable (ω² dips to a positive minimum and rises again),
and its z grows by millimetres over hundredths of a degree near the critical
angle. The crossing was then seen only when a 0.5° step happened to land on
the unstable near-plane branch of the unfolded pitchfork (at σ = 81.4° of the
full validation one step took the EE's z from +2.9 to -0.95 mm);
at σ = 90° the halved steps stayed on the leaning branch, whose fast
out-of-plane growth the branch-jump check (:class:`cpr_sim.continuation.JumpGuard`) rejected
as a jump until the step fell below the minimum: "static solution lost ...
without a fold signature". The imperfection is applied for the dynamic run
after a limit point, which must be able to leave the plane.

Static rows carry a pseudo-time (arc length along the ramp / rate), so static
and dynamic rows share one time axis; their kinetic energy is 0.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..progress import progress_bar
from ..params import RobotParams
from ..ramps import History, Mode, Ramp, SettledState, detect_sign_change, detect_snap
from ._quiet import no_solution_file
from .builder import ExudynModel, build_model
from .settings import ExudynSettings
from .stability import mass_matrix, stability_eigenvalues, static_residual
from ..paths import motor_path, resolve_approach
from .statics import StaticSolver, newton_absolute_tolerance
from ..continuation import JumpGuard, march

__all__ = ["run_ramp", "settle", "run_dynamic", "reach", "RAMP_MODES"]

_FOLD_RATIO = 0.25

#: Eigenpairs per stability evaluation of a ramp row. A row records the lowest, the lowest in-plane and the
#: lowest out-of-plane ω²; the sparse path widens the set until it holds both kinds (the k lowest of all
#: then contain the lowest of each), so 4 give the same three values as 12 (cost: benchmarks/NOTES.md).
RAMP_MODES = 4


def _fold_extrapolates(h: History, nominal: float) -> bool:
    """(ω²)² of the last two accepted rows, extrapolated in the ramp fraction, vanishes within 2 nominal steps."""
    lam = h["lowest_in_plane_eigenvalue"]
    f = h["load_step"]
    if len(lam) < 2 or not np.all(np.isfinite(lam[-2:])) or not np.all(np.isfinite(f[-2:])):
        return False
    s1, s2 = lam[-2] ** 2 * np.sign(lam[-2]), lam[-1] ** 2 * np.sign(lam[-1])
    df = f[-1] - f[-2]
    if df <= 0 or s2 >= s1:
        return False
    f_zero = f[-1] + s2 * df / (s1 - s2)
    return bool(f_zero - f[-1] <= 2.0 * nominal)


def _check_inputs(robot: Any, settings: Any) -> ExudynSettings:
    if not isinstance(robot, RobotParams):
        raise TypeError(f"robot must be a cpr_sim.params.RobotParams (use load_robot), got {type(robot).__name__}")
    if settings is None:
        return ExudynSettings()
    if not isinstance(settings, ExudynSettings):
        raise TypeError(f"settings must be an ExudynSettings, got {type(settings).__name__}")
    return settings


def _joint_violation(model: ExudynModel) -> tuple[float, float]:
    """Revolute EE joint: distance of the two joint points (m), angle between their z axes (rad)."""
    import exudyn as exu
    ot = exu.OutputVariableType
    pe = np.asarray(model.mbs.GetNodeOutput(model.ee_node, ot.Position))
    po = np.asarray(model.mbs.GetNodeOutput(model.outer_tip_node, ot.Position))
    re = np.asarray(model.mbs.GetNodeOutput(model.ee_node, ot.RotationMatrix)).reshape(3, 3)
    ro = np.asarray(model.mbs.GetNodeOutput(model.outer_tip_node, ot.RotationMatrix)).reshape(3, 3)
    c = float(np.clip(re[:, 2] @ ro[:, 2], -1.0, 1.0))
    return float(np.linalg.norm(pe - po)), math.acos(c)


def reach(model: ExudynModel, q_a_rad: Sequence[float], approach: Sequence[Sequence[float]] | None = None,
          solver: StaticSolver | None = None) -> tuple[StaticSolver, bool, str]:
    """Statically bring ``model`` from the assembly pose through ``approach`` to ``q_a_rad``."""
    solver = solver or StaticSolver(model)
    s = model.settings
    pts = motor_path(q_a_rad, approach)
    res = solver.solve(pts[0])
    if not res.success:
        return solver, False, f"assembly pose did not solve: {res.message}"
    for a, b in zip(pts[:-1], pts[1:]):
        res = solver.march(a, b, math.radians(s.approach_step_deg), math.radians(s.approach_step_deg)
                           * s.ramp_min_step_fraction)
        if not res.success:
            return solver, False, res.message
    return solver, True, "converged"


def settle(robot: RobotParams, q_a_rad: Sequence[float], *, approach: Sequence[Sequence[float]] | None = None,
           settings: ExudynSettings | None = None) -> SettledState:
    """Static equilibrium at motor angles ``q_a_rad`` (rad) reached from the assembly pose via ``approach``.

    ``approach``: waypoints (rad); None takes :func:`cpr_sim.paths.default_approach`, ``()`` the straight path.

    ``residual`` is the norm of the static ODE2 residual (N); the message says
    whether the state is stable (corrected eigenvalues) and its lowest ω².
    """
    settings = _check_inputs(robot, settings)
    approach = resolve_approach(q_a_rad, approach)      # bad angles: one line, before the model is built
    model = build_model(robot, settings)
    _, ok, msg = reach(model, q_a_rad, approach)
    q = tuple(float(v) for v in q_a_rad)
    if not ok:
        return SettledState("exudyn", q, tuple(map(float, model.ee_position())),
                            tuple(map(tuple, model.ee_rotation())), False, msg)
    st = stability_eigenvalues(model.mbs, out_of_plane_mask=model.out_of_plane_mask(), fd_step=settings.fd_step,
                               out_of_plane_fraction=settings.out_of_plane_fraction)
    r2, _ = static_residual(model.mbs)
    msg = (f"static equilibrium, {'stable' if st.stable else 'UNSTABLE'}: lowest omega^2 = {st.lowest:.4g} rad^2/s^2 "
           f"(in plane {st.lowest_in_plane:.4g}, out of plane {st.lowest_out_of_plane:.4g})")
    return SettledState("exudyn", q, tuple(float(v) for v in model.ee_position()),
                        tuple(tuple(float(v) for v in row) for row in model.ee_rotation()), True, msg, r2,
                        bool(st.stable))


#: Values of the ``phase`` column of an Exudyn history.
PHASE_NAMES = ("static", "dynamic")


def _state(model: ExudynModel, record: bool) -> dict:
    """``engine_state`` (ODE2 coordinates) and ``rod_centrelines_m`` (rods, nodes, 3) if ``record``."""
    if not record:
        return {}
    import exudyn as exu

    mbs = model.mbs
    lines = np.array([[mbs.GetNodeOutput(n, exu.OutputVariableType.Position) for n in nodes]
                      for nodes in model.rod_nodes.values()], dtype=float)
    return {"engine_state": np.asarray(mbs.systemData.GetODE2Coordinates(), dtype=float),
            "rod_centrelines_m": lines}


def _record_static(h: History, model: ExudynModel, t: float, q, step: float, st, record_state: bool = False) -> None:
    dv, dr = _joint_violation(model)
    h.append(**_state(model, record_state), time_s=t, q_a_rad=q, ee_position_m=model.ee_position(), ee_rotation=model.ee_rotation(),
             kinetic_energy_j=0.0, constraint_violation_m=dv, constraint_violation_rad=dr,
             lowest_eigenvalue=st.lowest, lowest_in_plane_eigenvalue=st.lowest_in_plane,
             lowest_out_of_plane_eigenvalue=st.lowest_out_of_plane, load_step=step, phase=0.0,
             eigen_time_s=st.elapsed_s)


def _linear_crossing(h: History, column: str, ev) -> np.ndarray:
    """Motor angles (rad) where ``column`` crosses zero, linearly between the event's row and the next."""
    v = h[column]
    i = ev.index
    a, b = v[i], v[i + 1]
    f = a / (a - b)
    return h["q_a_rad"][i] + f * (h["q_a_rad"][i + 1] - h["q_a_rad"][i])


def run_dynamic(model: ExudynModel, history: History, q_from: Sequence[float], direction: Sequence[float],
                *, rate_rad_per_s: float, t0: float, record_state: bool = False,
                progress: bool = False) -> tuple[bool, str]:
    """Dynamics from the current static state: the motors move from ``q_from`` along the unit
    ``direction`` (rad) by ``motor_increment_dynamic_deg`` at ``rate_rad_per_s`` and then hold,
    for ``dynamic_duration_s``; rows (``phase`` = 1) appended to ``history`` every ``sample_interval_s``."""
    import exudyn as exu
    s = model.settings
    mbs = model.mbs
    sd = mbs.systemData
    cur, ini = exu.ConfigurationType.Current, exu.ConfigurationType.Initial
    m = mass_matrix(mbs)
    q_from = np.asarray(q_from, float)
    d = np.asarray(direction, float)
    d = d / max(np.max(np.abs(d)), 1e-300)
    inc = math.radians(s.motor_increment_dynamic_deg)
    t_move = inc / rate_rad_per_s
    state = sd.GetSystemState(cur)
    sd.SetSystemState(state, ini)
    sd.SetODE2Coordinates_t(np.zeros(sd.ODE2Size()), ini)
    sd.SetODE2Coordinates_tt(np.zeros(sd.ODE2Size()), ini)
    next_sample = [0.0]
    bar = progress_bar(int(math.ceil(s.dynamic_duration_s / s.sample_interval_s)) + 1,
                       f"exudyn dynamics through the jump ({s.dynamic_duration_s:g} s simulated)", "sample",
                       enabled=progress)

    def record(t: float) -> None:
        bar.update(1)
        v = np.asarray(sd.GetODE2Coordinates_t(cur), dtype=float)
        dv, dr = _joint_violation(model)
        q = q_from + d * inc * min(max(t / t_move, 0.0), 1.0)
        history.append(**_state(model, record_state), time_s=t0 + t, q_a_rad=q, ee_position_m=model.ee_position(), ee_rotation=model.ee_rotation(),
                       kinetic_energy_j=0.5 * float(v @ (m @ v)), constraint_violation_m=dv,
                       constraint_violation_rad=dr, phase=1.0)

    def prestep(mbs_, t):
        q = q_from + d * inc * min(max(t / t_move, 0.0), 1.0)
        model.set_motor_angles(q)
        if t >= next_sample[0] - 1e-12:
            record(t)
            next_sample[0] += s.sample_interval_s
        return True

    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = s.dynamic_duration_s
    ti.numberOfSteps = int(round(s.dynamic_duration_s / s.time_step_s))
    ti.generalizedAlpha.spectralRadius = s.spectral_radius
    ti.newton.absoluteTolerance = newton_absolute_tolerance(model.robot, s, model.n_ode2)
    ti.newton.relativeTolerance = 1e-8
    ti.newton.useModifiedNewton = False
    ti.verboseMode = 0
    ti.adaptiveStep = True
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    no_solution_file(ss)
    mbs.SetPreStepUserFunction(prestep)
    try:
        with bar:
            ok = bool(mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha))
        msg = "dynamic run completed" if ok else "SolveDynamic did not finish"
    except Exception as exc:
        ok, msg = False, f"SolveDynamic failed: {type(exc).__name__}: {str(exc).strip()[:200]}"
    finally:
        mbs.SetPreStepUserFunction(0)
    if ok:
        record(s.dynamic_duration_s)
    return ok, msg


def _mark_crossings(h: History, found: dict[str, bool]) -> None:
    """Name the first sign change of the lowest out-of-plane / in-plane eigenvalue as a bifurcation event."""
    for key, col in (("out", "lowest_out_of_plane_eigenvalue"), ("in", "lowest_in_plane_eigenvalue")):
        if not found[key]:
            ev = detect_sign_change(h, col, kind="bifurcation", start_index=len(h) - 1)
            if ev is not None:
                found[key] = True
                q = _linear_crossing(h, col, ev)
                h.events[-1] = type(ev)(ev.kind, ev.index, ev.time_s, ev.q_exp_rad, ev.p_exp_m,
                                        ("out of plane: " if key == "out" else "in plane: ") + ev.detail
                                        + f"; linear zero crossing at q = ({math.degrees(q[0]):.3f}, "
                                          f"{math.degrees(q[1]):.3f}) deg",
                                        Mode.OUT_OF_PLANE if key == "out" else Mode.IN_PLANE, tuple(q))


def _classify_stall(h: History, q_deg: np.ndarray, step: float, ramp: Ramp, nominal: float, message: str) -> bool:
    """The static ramp lost its solution: a fold (limit point event; True) or a failure (status; False)."""
    lam = h["lowest_in_plane_eigenvalue"]
    last, top = float(lam[-1]), float(np.nanmax(lam))
    if np.isfinite(last) and (last < _FOLD_RATIO * top or _fold_extrapolates(h, nominal)):
        h.add_event("limit_point", len(h) - 1,
                    f"Newton fails beyond q = ({q_deg[0]:.3f}, {q_deg[1]:.3f}) deg with the step halved to "
                    f"{step * ramp.steps:.3g} nominal steps; lowest in-plane omega^2 fell to {last:.4g} "
                    f"(max {top:.4g} on this ramp): fold (T2a-type)")
        return True
    h.status = "failed"
    h.message = (f"static solution lost at q = ({q_deg[0]:.3f}, {q_deg[1]:.3f}) deg without a fold signature "
                 f"(lowest in-plane omega^2 {last:.4g}, max {top:.4g}): {message}")
    return False


def _static_ramp(robot: RobotParams, ramp: Ramp, model: ExudynModel, solver: StaticSolver, h: History, eig,
                 save, settings: ExudynSettings, progress: bool, record_state: bool) -> tuple[float, bool]:
    """The static part of a ramp: steps of ``1/ramp.steps`` of the path, halved on failure or on a jump to
    another branch, each accepted state recorded with its stability eigenvalues. Returns (the last accepted
    path fraction, whether the path ended at a limit point)."""
    start, delta = np.asarray(ramp.start_rad), ramp.delta_rad
    nominal = 1.0 / ramp.steps
    found = {"out": False, "in": False}
    guard = JumpGuard(robot.geometry.link_length_m)
    last = {"message": ""}
    bar = progress_bar(ramp.steps, "exudyn ramp (static)", "step", enabled=progress)

    def attempt(f: float, step: float) -> bool:
        q = start + (f + step) * delta
        before = solver.snapshot()
        res = solver.solve(q)
        if res.success and len(h) and not guard.accept(
                float(np.linalg.norm(np.asarray(model.ee_position()) - h["ee_position_m"][-1])),
                step * float(np.max(np.abs(delta)))):
            # Newton converged, but to another branch: the EE moved far more than the motors
            # can explain (a silent snap across a fold); undo and halve the step like a failure
            solver.rollback(before)
            res = type(res)(False, res.q_a_rad, "Newton converged to another branch (EE jump)", -1)
        last["message"] = res.message
        if not res.success:
            return False
        _record_static(h, model, ramp.hold_s + (f + step) * ramp.travel_s, q, f + step, eig(), record_state)
        save()
        bar.update(int(round((f + step) * ramp.steps)) - bar.n)
        _mark_crossings(h, found)
        return True

    try:
        run = march(attempt, first_step=nominal, max_step=nominal, min_step=settings.ramp_min_step_fraction * nominal)
    finally:
        bar.close()
    if run.reached:
        return run.fraction, False
    q_deg = np.degrees(start + run.fraction * delta)
    return run.fraction, _classify_stall(h, q_deg, run.step, ramp, nominal, last["message"])


def run_ramp(robot: RobotParams, ramp: Ramp, *, approach: Sequence[Sequence[float]] | None = None,
             settings: ExudynSettings | None = None, progress: bool = True,
             checkpoint: str | Path | None = None, record_state: bool = True) -> History:
    """Run ``ramp`` on the Exudyn model of ``robot`` (module docstring); returns its :class:`History`.

    ``record_state``: keep every row's ODE2 coordinates (``engine_state``) and rod centre-lines
    (``rod_centrelines_m``; rods in ``metadata["rods"]``) for re-plotting.

    ``approach``: intermediate motor-angle waypoints (rad) between the
    assembly pose and ``ramp.start`` (None: :func:`cpr_sim.paths.default_approach`, ``()``: straight); ``checkpoint``: the history is saved
    there after every accepted step. Never raises for a solver failure: the
    history's ``status`` is ``"completed"``, ``"limit_point"`` or ``"failed"``
    and ``message`` says what happened.
    """
    settings = _check_inputs(robot, settings)
    if not isinstance(ramp, Ramp):
        raise TypeError(f"ramp must be a cpr_sim.ramps.Ramp, got {type(ramp).__name__}")
    approach = resolve_approach(ramp.start_rad, approach)
    model = build_model(robot, settings)
    h = History("exudyn", ramp, plane_z_m=0.0, metadata={
        "settings": {k: getattr(settings, k) for k in settings.__dataclass_fields__},
        "model": model.describe(), "robot": robot.path, "robot_origin": robot.origin,
        "rods": list(model.rod_nodes),
        "eigenvalue_units": "rad^2/s^2 (omega^2 of the constrained tangent, constraint-force stiffness included)",
        "approach_deg": [[math.degrees(v) for v in w] for w in approach],
        "imperfection_force_n": {"static": 0.0, "dynamic": settings.imperfection_force_n}},
        phase_names=PHASE_NAMES)

    def save() -> None:
        if checkpoint is not None:
            h.save(checkpoint)

    model.set_imperfection(0.0)   # the static continuation runs the perfect model (module docstring)
    solver, ok, msg = reach(model, ramp.start_rad, approach)
    if not ok:
        h.status, h.message = "failed", f"could not reach the ramp start: {msg}"
        save()
        return h
    mask = model.out_of_plane_mask()

    def eig():
        # at the state the solver has just accepted: its residual is known (saves recomputing it)
        return stability_eigenvalues(model.mbs, out_of_plane_mask=mask, fd_step=settings.fd_step,
                                     out_of_plane_fraction=settings.out_of_plane_fraction, n_modes=RAMP_MODES,
                                     residual_norm=solver.accepted_residual_norm)

    start, delta = np.asarray(ramp.start_rad), ramp.delta_rad
    _record_static(h, model, ramp.hold_s, ramp.start_rad, 0.0, eig(), record_state)
    save()
    f, limit = _static_ramp(robot, ramp, model, solver, h, eig, save, settings, progress, record_state)
    if limit and not settings.dynamics_after_limit_point:
        h.status = "limit_point"
        h.message = (f"limit point at q = {tuple(round(v, 3) for v in h.event('limit_point').q_exp_deg)} deg "
                     "(dynamic run after it disabled by the settings)")
    elif limit:
        n0 = len(h)
        model.set_imperfection(settings.imperfection_force_n)
        ok, msg = run_dynamic(model, h, start + f * delta, delta, rate_rad_per_s=ramp.rate_rad_per_s,
                              t0=float(h["time_s"][-1]), record_state=record_state, progress=progress)
        snap = detect_snap(h, start_index=n0 + 2, window=20) if len(h) > n0 + 2 else None
        h.status = "limit_point"
        h.message = (f"limit point at q = {tuple(round(v, 3) for v in h.event('limit_point').q_exp_deg)} deg; "
                     f"{msg}; snap {'detected' if snap else 'NOT detected'}")
        if not ok:
            h.message += " (dynamic run incomplete; rows recorded so far kept)"
    elif h.status != "failed":
        h.status, h.message = "completed", "ramp completed"
    if h.events and h.status == "completed":
        h.message += "; events: " + ", ".join(f"{e.kind} at {tuple(round(v, 2) for v in e.q_exp_deg)} deg"
                                              for e in h.events)
    save()
    return h
