"""Quasi-static MuJoCo ramps on the in-plane path: T2a and TL as crossings of the linearised stability test.

TL is a symmetry-breaking bifurcation of the in-plane equilibrium path, T2a
a fold of it; the reference model and Exudyn find both on that path. A
dynamic MuJoCo ramp cannot stay on it: its imperfection (and the soft welds'
own asymmetry, ~9e-3 N of equivalent EE force) pulls it out of the plane
before the critical angle, so that the lowest out-of-plane eigenvalue along
the *imperfect* path dips and rises again instead of crossing zero, at an
angle that moves with the imperfection. Here the path is settled in the
**in-plane model** (:class:`InPlaneModel`): the generated model with every
rod's twist and out-of-plane bending hinge removed, i.e. the perfect robot
held in its plane (nv 147 instead of 435; a step is 5–7 times cheaper).
Each settled state is mapped into the full model and its linearised
stability evaluated there (:func:`~cpr_sim.mujoco.stability.robot_stability`,
all 3-D modes, constraint-force stiffness included). No imperfection and no
displacement threshold enters.

:func:`run_quasistatic_ramp`: from the assembly pose through ``approach`` to
``ramp.start`` (at ``settings.approach_rate_rad_per_s``), then ``ramp.steps``
equal steps, each moved at the ramp's rate and held until at rest
(``settings.settle_*``), one History row per settled state with
``lowest_eigenvalue``, ``lowest_in_plane_eigenvalue``,
``lowest_out_of_plane_eigenvalue`` (ω², rad²/s²), ``load_step`` (fraction of
the ramp) and ``residual_norm``. Events:

* ``bifurcation`` (mode ``out_of_plane``: TL; ``in_plane``: recorded too) when
  a lowest eigenvalue changes sign between two rows: the step is bisected
  (:func:`cpr_sim.continuation.last_good`) until the bracket is shorter than
  ``settings.crossing_tolerance_deg``; the event is the last state with a
  positive eigenvalue, and its detail gives the linear zero crossing inside
  the final bracket.
* ``limit_point`` (T2a) when the settled state jumps to another branch or does
  not come to rest. A jump is recognised by hysteresis: when the EE moved more
  than 1.5 times as fast (per ramp fraction) as on the previous step, the
  motors go back, and a state that does not return within
  ``settings.branch_tolerance_m`` of the previous one has snapped. The step is
  bisected in the same way; it counts as a fold when the
  lowest in-plane ω² of the last good state fell below 25 % of its largest
  value on the ramp, or (ω²)² (linear in the distance to a fold)
  extrapolated from the last two good rows vanishes within two nominal steps;
  otherwise the ramp ends with status ``failed``. The ramp stops there.

Rows carry a pseudo-time ``hold_s + f · travel_s`` (f the ramp fraction), as
Exudyn's static rows do; :func:`with_linearised_crossings` appends them, with
their events, to the dynamic history of the same ramp.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ..continuation import last_good
from ..params import RobotParams
from ..paths import ASSEMBLY_Q_RAD, motor_path
from ..ramps import History, Mode, Ramp, RampError
from .generator import MOTOR_CTRL_RANGE_RAD, MujocoModel, build_model, build_spec
from .settings import MujocoSettings
from .stability import StabilityResult, robot_stability

__all__ = ["InPlaneModel", "run_quasistatic_ramp", "in_plane_stability", "reach_in_plane", "with_linearised_crossings",
           "STATIC_PHASE", "OUT_OF_PLANE_HINGES"]

#: Hinges removed in the in-plane model (every rod node's twist and out-of-plane bending).
OUT_OF_PLANE_HINGES = ("twist", "bend_y")
#: Phase name of the quasi-static rows appended to a dynamic history.
STATIC_PHASE = "static"
_FOLD_RATIO = 0.25
#: A step whose EE moves this many times faster (per ramp fraction) than the previous one is checked for a jump.
_SUSPECT_RATE = 1.5


@dataclass(frozen=True)
class _Snapshot:
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    time: float


class InPlaneModel:
    """The generated robot held in its plane, and the map of its state into the full model.

    ``model``/``data``: the in-plane MjModel (out-of-plane hinges removed) and its state; ``full``: the
    full :class:`~cpr_sim.mujoco.MujocoModel` in which stability is evaluated.
    """

    def __init__(self, robot: RobotParams, settings: MujocoSettings | None = None) -> None:
        self.settings = settings or MujocoSettings()
        self.full: MujocoModel = build_model(robot, self.settings)
        spec, handles = build_spec(robot, self.settings)
        for j in list(spec.joints):
            if j.name.rsplit("/", 1)[-1] in OUT_OF_PLANE_HINGES:
                spec.delete(j)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m, fm = self.model, self.full.model
        names = [m.joint(i).name for i in range(m.njnt)]
        self._to_full = np.array([fm.jnt_qposadr[fm.joint(n).id] for n in names])
        self._qadr = m.jnt_qposadr[np.arange(m.njnt)]
        self.actuators = np.array([m.actuator(a).id for a in handles.motor_actuators])
        self.motor_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in handles.motor_joints])
        self.motor_dof = np.array([m.jnt_dofadr[m.joint(j).id] for j in handles.motor_joints])
        self.ee_site = m.site(handles.ee_site).id
        self.ee_body = m.body(handles.ee_body).id
        self._arm = m.dof_armature[self.motor_dof].copy()
        self._mv = np.zeros(m.nv)
        self.data.ctrl[self.actuators] = ASSEMBLY_Q_RAD
        mujoco.mj_forward(m, self.data)

    # -- state ------------------------------------------------------------------------------------------
    def snapshot(self) -> _Snapshot:
        d = self.data
        return _Snapshot(d.qpos.copy(), d.qvel.copy(), d.ctrl.copy(), float(d.time))

    def restore(self, s: _Snapshot) -> None:
        d = self.data
        d.qpos[:], d.qvel[:], d.ctrl[:], d.time = s.qpos, s.qvel, s.ctrl, s.time
        mujoco.mj_forward(self.model, d)

    @property
    def q_a_rad(self) -> np.ndarray:
        return self.data.qpos[self.motor_qpos].copy()

    def ee_position(self) -> np.ndarray:
        return self.data.site_xpos[self.ee_site].copy()

    def kinetic_energy(self) -> float:
        """Kinetic energy (J) without the motor rotors' armature share (as the full runner's)."""
        m, d = self.model, self.data
        mujoco.mj_mulM(m, d, self._mv, d.qvel)
        w = d.qvel[self.motor_dof]
        return float(0.5 * d.qvel @ self._mv - 0.5 * np.sum(self._arm * w * w))

    def full_data_qpos(self, s: _Snapshot | None = None) -> np.ndarray:
        """The full model's ``qpos`` of the in-plane state (the current one, or snapshot ``s``)."""
        q = self.full.model.qpos0.copy()
        q[self._to_full] = (self.data.qpos if s is None else s.qpos)[self._qadr]
        return q

    def full_data(self) -> mujoco.MjData:
        """The full model's data at the in-plane state (out-of-plane hinges at zero, no imperfection load)."""
        fm = self.full.model
        fd = mujoco.MjData(fm)
        fd.qpos[:] = self.full_data_qpos()
        fd.ctrl[:] = self.data.ctrl
        mujoco.mj_forward(fm, fd)
        return fd

    # -- motion -----------------------------------------------------------------------------------------
    def move(self, q_to: Sequence[float], rate_rad_per_s: float) -> None:
        """Drive the motor commands in a straight line to ``q_to`` at ``rate_rad_per_s``."""
        lo, hi = MOTOR_CTRL_RANGE_RAD
        q_to = np.asarray(q_to, float)
        if not np.all((q_to >= lo) & (q_to <= hi)):
            raise RampError(f"motor command {np.degrees(q_to).round(1).tolist()} deg is outside the servos' range "
                            f"[{math.degrees(lo):.0f}, {math.degrees(hi):.0f}] deg")
        m, d = self.model, self.data
        q0 = d.ctrl[self.actuators].copy()
        n = max(1, int(math.ceil(float(np.max(np.abs(q_to - q0))) / rate_rad_per_s / m.opt.timestep)))
        for k in range(1, n + 1):
            d.ctrl[self.actuators] = q0 + (k / n) * (q_to - q0)
            mujoco.mj_step(m, d)

    def settle(self) -> tuple[bool, float, float]:
        """Hold the commands until at rest: (at rest, kinetic energy J, simulated hold s)."""
        s, m, d = self.settings, self.model, self.data
        t0 = d.time
        chunk = s.steps_per_record
        while True:
            mujoco.mj_step(m, d, nstep=chunk)
            if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
                return False, math.nan, d.time - t0
            ke = self.kinetic_energy()
            held = d.time - t0
            if held >= s.settle_min_s and ke <= s.static_settle_kinetic_energy_j:
                mujoco.mj_forward(m, d)
                return True, ke, held
            if held >= s.settle_max_s:
                mujoco.mj_forward(m, d)
                return False, ke, held


def _evaluate(ipm: InPlaneModel) -> tuple[StabilityResult, mujoco.MjData]:
    s = ipm.settings
    fd = ipm.full_data()
    return robot_stability(ipm.full, fd, fd_step=s.stability_fd_step_rad, rank_tol=s.stability_rank_tol), fd


def reach_in_plane(ipm: InPlaneModel, q_rad: Sequence[float],
                   approach: Sequence[Sequence[float]] | None) -> tuple[bool, str]:
    """Drive ``ipm`` from its current state through ``approach`` to ``q_rad`` and settle: (at rest, message)."""
    pts = motor_path(q_rad, approach)
    for p in pts[1:]:
        ipm.move(p, ipm.settings.approach_rate_rad_per_s)
    ok, ke, held = ipm.settle()
    if not ok:
        return False, (f"the in-plane model did not come to rest at {np.degrees(q_rad).round(2).tolist()} deg "
                       f"(kinetic energy {ke:.3g} J after {held:.1f} s; raise settle_max_s)")
    return True, "at rest"


def in_plane_stability(robot: RobotParams, q_a_rad: Sequence[float], *,
                       approach: Sequence[Sequence[float]] | None = None,
                       settings: MujocoSettings | None = None) -> tuple[StabilityResult | None, np.ndarray, str]:
    """Settle the in-plane model at ``q_a_rad`` (via ``approach``) and evaluate its linearised stability.

    Returns (the :class:`~cpr_sim.mujoco.stability.StabilityResult`, or None when the model did not come
    to rest; the EE position (m); a message).
    """
    ipm = InPlaneModel(robot, settings)
    ok, msg = reach_in_plane(ipm, q_a_rad, approach)
    if not ok:
        return None, ipm.ee_position(), msg
    res, _ = _evaluate(ipm)
    return res, ipm.ee_position(), (f"in-plane state at rest; lowest omega^2 {res.lowest:.4g} rad^2/s^2 "
                                    f"(in plane {res.lowest_in_plane:.4g}, out of plane "
                                    f"{res.lowest_out_of_plane:.4g})")


@dataclass(frozen=True)
class _Row:
    """One settled, evaluated state of a quasi-static ramp."""

    f: float
    snap: _Snapshot
    q: np.ndarray
    ee: np.ndarray
    rot: np.ndarray
    ke: float
    held_s: float
    stab: StabilityResult | None = None
    weld: tuple[float, float] = (math.nan, math.nan)
    ee_rate: float = math.nan     # |Δ EE| / Δf of the step that led here (m per ramp fraction)

    def value(self, key: str) -> float:
        st = self.stab
        return math.nan if st is None else (st.lowest_out_of_plane if key == "out" else st.lowest_in_plane)


class _Ramp:
    """The state machine of :func:`run_quasistatic_ramp` on one :class:`InPlaneModel`."""

    def __init__(self, ipm: InPlaneModel, ramp: Ramp) -> None:
        self.ipm, self.ramp = ipm, ramp
        self.start, self.delta = np.asarray(ramp.start_rad), ramp.delta_rad
        self.span = float(np.max(np.abs(self.delta)))
        self.rows: list[_Row] = []
        # (kind, the last row before the event, detail, mode, the linear zero crossing (rad) or None)
        self.events: list[tuple[str, _Row, str, Mode | None, tuple[float, float] | None]] = []
        self.eigen_s = 0.0
        self.failure = ""       # why the path was lost, when it was lost without a fold signature

    def q_at(self, f: float) -> np.ndarray:
        return self.start + f * self.delta

    def settled_row(self, f: float) -> _Row | None:
        ipm = self.ipm
        ok, ke, held = ipm.settle()
        if not ok:
            return None
        d = ipm.data
        return _Row(f, ipm.snapshot(), ipm.q_a_rad, ipm.ee_position(), d.xmat[ipm.ee_body].reshape(3, 3).copy(),
                    ke, held)

    def evaluated(self, row: _Row) -> _Row:
        self.ipm.restore(row.snap)
        res, fd = _evaluate(self.ipm)
        self.eigen_s += res.elapsed_s
        row = dataclasses.replace(row, stab=res, weld=self.ipm.full.weld_error(fd))
        self.rows.append(row)
        return row

    def step(self, base: _Row, f: float) -> _Row | None:
        """Settle at ``f`` from ``base``; None if not at rest or on another branch.

        Another branch: when the EE moved more than :data:`_SUSPECT_RATE` times as fast (per ramp fraction)
        as on the step that led to ``base`` (or ``base`` is the first state), the motors go back to
        ``base``'s angles; a state on the same branch comes back to ``base`` within
        ``settings.branch_tolerance_m``, one that snapped stays on the other branch (hysteresis).
        """
        ipm, rate = self.ipm, self.ramp.rate_rad_per_s
        ipm.restore(base.snap)
        ipm.move(self.q_at(f), rate)
        row = self.settled_row(f)
        if row is None:
            return None
        row = dataclasses.replace(row, ee_rate=float(np.linalg.norm(row.ee - base.ee)) / abs(f - base.f))
        if not row.ee_rate <= _SUSPECT_RATE * base.ee_rate:      # also when base.ee_rate is NaN
            ipm.move(self.q_at(base.f), rate)
            back = self.settled_row(base.f)
            if back is None or np.linalg.norm(back.ee - base.ee) > ipm.settings.branch_tolerance_m:
                return None
            ipm.restore(row.snap)
        return row

    def t_tol(self, f0: float, f1: float) -> float:
        seg_deg = math.degrees(abs(f1 - f0) * self.span)
        return min(1.0, self.ipm.settings.crossing_tolerance_deg / seg_deg) if seg_deg > 0 else 1.0

    def bisect_fold(self, good: _Row, f_bad: float) -> tuple[_Row, float]:
        def solve(t: float, base: _Row) -> _Row | None:
            row = self.step(base, good.f + t * (f_bad - good.f))
            return None if row is None else self.evaluated(row)

        _, last, t_bad = last_good(solve, good, t_tol=self.t_tol(good.f, f_bad))
        return last, good.f + t_bad * (f_bad - good.f)

    def bisect_crossing(self, key: str, good: _Row, bad: _Row) -> tuple[_Row, _Row]:
        """Shrink [good, bad] (eigenvalue ``key`` positive / not) to the tolerance; returns the final bracket."""
        found = {"bad": bad}

        def solve(t: float, base: _Row) -> _Row | None:
            row = self.step(base, good.f + t * (bad.f - good.f))
            if row is None:
                return None
            row = self.evaluated(row)
            if row.value(key) > 0:
                return row
            found["bad"] = min(found["bad"], row, key=lambda r: r.f)
            return None

        _, last, _ = last_good(solve, good, t_tol=self.t_tol(good.f, bad.f))
        return last, found["bad"]

    def crossing(self, key: str, prev: _Row, row: _Row) -> None:
        lo, hi = self.bisect_crossing(key, prev, row)
        a, b = lo.value(key), hi.value(key)
        q = lo.q + a / (a - b) * (hi.q - lo.q)
        name = "out of plane" if key == "out" else "in plane"
        self.events.append(("bifurcation", lo, (
            f"{name}: lowest {name} omega^2 changed sign: {a:.4g} -> {b:.4g} rad^2/s^2 over "
            f"{math.degrees(float(np.max(np.abs(hi.q - lo.q)))):.3g} deg; linear zero crossing at q = "
            f"({math.degrees(q[0]):.3f}, {math.degrees(q[1]):.3f}) deg"),
            Mode.OUT_OF_PLANE if key == "out" else Mode.IN_PLANE, tuple(float(x) for x in q)))

    def fold(self, good: _Row, f_bad: float) -> bool:
        """The branch ends between ``good`` and ``f_bad``: a limit point (True) or a failure (False)."""
        last, f_hi = self.bisect_fold(good, f_bad)
        lam = np.array([r.value("in") for r in sorted(self.rows, key=lambda r: r.f)])
        top = float(np.nanmax(lam)) if np.any(np.isfinite(lam)) else math.nan
        fold_f = _fold_extrapolation(sorted(self.rows, key=lambda r: r.f))
        nominal = 1.0 / self.ramp.steps
        lam_last = last.value("in")
        bracket = math.degrees((f_hi - last.f) * self.span)
        if not (lam_last < _FOLD_RATIO * top or (fold_f is not None and fold_f - last.f <= 2 * nominal)):
            self.failure = (f"the in-plane path was lost beyond q = {np.degrees(last.q).round(3).tolist()} deg "
                            f"without a fold signature (lowest in-plane omega^2 {lam_last:.4g}, max {top:.4g})")
            return False
        where = "" if fold_f is None else (
            "; (omega^2)^2 of the last two rows extrapolates to zero at q = ("
            + ", ".join(f"{math.degrees(v):.3f}" for v in self.q_at(min(max(fold_f, last.f), f_hi))) + ") deg")
        self.events.append(("limit_point", last, (
            f"the in-plane state jumps to another branch (or does not come to rest) within {bracket:.3g} deg beyond "
            f"q = ({math.degrees(last.q[0]):.3f}, {math.degrees(last.q[1]):.3f}) deg; lowest in-plane omega^2 fell "
            f"to {lam_last:.4g} (max {top:.4g} on this ramp): fold (T2a-type){where}"), None, None))
        return True

    def run(self) -> tuple[bool, str]:
        """March the ramp; returns (whether it ended normally or at a fold, a message)."""
        base = self.settled_row(0.0)
        if base is None:
            return False, "the in-plane model did not come to rest at the ramp start"
        prev = self.evaluated(base)
        found = {"out": False, "in": False}
        for i in range(1, self.ramp.steps + 1):
            f = i / self.ramp.steps
            row = self.step(prev, f)
            if row is None:
                ok = self.fold(prev, f)
                return ok, (f"limit point at q = {np.degrees(self.events[-1][1].q).round(3).tolist()} deg"
                            if ok else self.failure)
            row = self.evaluated(row)
            for key in ("out", "in"):
                if not found[key] and prev.value(key) > 0 and row.value(key) <= 0:
                    found[key] = True
                    self.crossing(key, prev, row)
            prev = row
        return True, "ramp completed"


def _fold_extrapolation(rows: Sequence[_Row]) -> float | None:
    """Ramp fraction where (ω²_in)² of the last two rows, extrapolated linearly, vanishes (None if it rises)."""
    if len(rows) < 2:
        return None
    (f1, l1), (f2, l2) = [(r.f, r.value("in")) for r in rows[-2:]]
    if not (np.isfinite(l1) and np.isfinite(l2)) or f2 <= f1:
        return None
    s1, s2 = l1 * abs(l1), l2 * abs(l2)
    if s2 >= s1:
        return None
    return f2 + s2 * (f2 - f1) / (s1 - s2)


def _history(qr: _Ramp, robot: RobotParams, ramp: Ramp, record_state: bool) -> History:
    rows = sorted(qr.rows, key=lambda r: r.f)
    h = History("mujoco", ramp, plane_z_m=0.0, phase_names=(STATIC_PHASE,), metadata={
        "method": "quasi-static in-plane ramp with the linearised constrained stability test",
        "eigenvalue_units": "rad^2/s^2 (omega^2 of the constrained tangent, constraint-force stiffness included)",
        "settings": qr.ipm.settings.to_dict(), "robot_path": robot.path, "robot_origin": robot.origin,
        "mujoco_version": mujoco.__version__, "nv_in_plane": int(qr.ipm.model.nv), "nv": int(qr.ipm.full.model.nv)})
    index = {id(r): k for k, r in enumerate(rows)}
    for r in rows:
        st = r.stab
        extra = {"engine_state": qr.ipm.full_data_qpos(r.snap)} if record_state else {}
        h.append(**extra, time_s=ramp.hold_s + r.f * ramp.travel_s, q_a_rad=r.q, ee_position_m=r.ee,
                 ee_rotation=r.rot, kinetic_energy_j=r.ke, constraint_violation_m=r.weld[0],
                 constraint_violation_rad=r.weld[1], lowest_eigenvalue=st.lowest,
                 lowest_in_plane_eigenvalue=st.lowest_in_plane, lowest_out_of_plane_eigenvalue=st.lowest_out_of_plane,
                 load_step=r.f, residual_norm=st.residual_norm, eigen_time_s=st.elapsed_s, settle_time_s=r.held_s,
                 phase=0.0)
    for kind, r, detail, mode, q_cross in qr.events:
        h.add_event(kind, index[id(r)], detail, mode, q_cross)
    return h


def run_quasistatic_ramp(robot: RobotParams, ramp: Ramp, *, approach: Sequence[Sequence[float]] | None = None,
                         settings: MujocoSettings | None = None, record_state: bool = True) -> History:
    """Run ``ramp`` quasi-statically on the in-plane path with the linearised stability test (module docstring).

    ``record_state``: keep each row's full-model ``qpos`` (``engine_state``). Never raises for a lost
    path: ``status`` is ``"completed"``, ``"limit_point"`` or ``"failed"`` and ``message`` says why;
    the rows so far are kept.
    """
    if not isinstance(ramp, Ramp):
        raise TypeError(f"ramp must be a cpr_sim.ramps.Ramp, got {type(ramp).__name__}")
    t0 = time.perf_counter()
    ipm = InPlaneModel(robot, settings)
    qr = _Ramp(ipm, ramp)
    ok, msg = reach_in_plane(ipm, ramp.start_rad, approach)
    if ok:
        ok, msg = qr.run()
    h = _history(qr, robot, ramp, record_state)
    limit = any(kind == "limit_point" for kind, *_ in qr.events)
    h.status = "failed" if not ok else ("limit_point" if limit else "completed")
    wall = time.perf_counter() - t0
    h.metadata.update(wall_time_s=wall, eigen_time_s=qr.eigen_s, evaluations=len(qr.rows))
    h.message = (f"{msg}; {len(qr.rows)} settled in-plane states, stability evaluated in {qr.eigen_s:.1f} s of "
                 f"{wall:.1f} s wall")
    if h.events:
        h.message += "; events: " + ", ".join(f"{e.kind} at {tuple(round(v, 3) for v in e.q_exp_deg)} deg"
                                              for e in h.events)
    return h


#: Which linearised event each dynamic detection observes (the lag of the observation is measured against it).
OBSERVES = {"snap": ("limit_point", None), "out_of_plane": ("bifurcation", Mode.OUT_OF_PLANE)}


def _lag_deg(ramp: Ramp, q_obs: Sequence[float], q_lin: Sequence[float]) -> float:
    """Signed motor-angle distance (deg) of ``q_obs`` past ``q_lin`` along the ramp direction."""
    u = ramp.delta_rad / max(float(np.linalg.norm(ramp.delta_rad)), 1e-300)
    return math.degrees(float(np.dot(np.asarray(q_obs) - np.asarray(q_lin), u)))


def with_linearised_crossings(dynamic: History, static: History) -> History:
    """``dynamic`` (a :func:`~cpr_sim.mujoco.run_ramp` history) with the rows and events of ``static`` (a
    :func:`run_quasistatic_ramp` history of the same ramp) appended; ``dynamic`` is changed in place and returned.

    The static rows get the phase :data:`STATIC_PHASE` and the time at which the dynamic ramp commands their
    angles (end of its hold + f · travel). The dynamic detections are kept, their detail prefixed with
    "dynamic observation" and, when the linearised ramp found the crossing they observe, followed by their
    lag past it along the ramp (deg; also in ``metadata["dynamic_lag_deg"]``).
    """
    ramp = dynamic.ramp or static.ramp
    phases = dynamic.phase_names + ((STATIC_PHASE,) if STATIC_PHASE not in dynamic.phase_names else ())
    code = float(phases.index(STATIC_PHASE))
    t_hold = dynamic["time_s"][dynamic["phase"] <= 1] if len(dynamic) and "phase" in dynamic.columns else []
    t0 = float(t_hold[-1]) if len(t_hold) else (ramp.hold_s if ramp is not None else 0.0)
    n0 = len(dynamic)
    skip = {"time_s", "phase"}
    for i in range(len(static)):
        row = {k: static[k][i] for k in static.columns if k not in skip and k != "delta_pz_m"}
        dynamic.append(time_s=t0 + float(static["load_step"][i]) * (ramp.travel_s if ramp else 0.0), phase=code,
                       **row)
    dynamic.phase_names = phases
    lin = [dataclasses.replace(e, index=e.index + n0, time_s=float(dynamic["time_s"][e.index + n0]))
           for e in static.events]
    lags: dict[str, float] = {}
    observed = []
    for e in dynamic.events:
        if e.kind.value in OBSERVES:
            kind, mode = OBSERVES[e.kind.value]
            ref = next((x for x in lin if x.kind.value == kind and (mode is None or x.mode is mode)), None)
            tail = "" if ref is None or ramp is None else (
                f"; {_lag_deg(ramp, e.q_exp_rad, ref.q_critical_rad):+.3f} deg past the linearised {kind}")
            if ref is not None and ramp is not None:
                lags[e.kind.value] = _lag_deg(ramp, e.q_exp_rad, ref.q_critical_rad)
            e = dataclasses.replace(e, detail=f"dynamic observation: {e.detail}{tail}")
        observed.append(e)
    dynamic.events = observed + lin
    dynamic.metadata["linearised"] = {"status": static.status, "message": static.message,
                                      "metadata": static.metadata}
    dynamic.metadata["dynamic_lag_deg"] = lags
    dynamic.message = f"{dynamic.message}; linearised (quasi-static in-plane ramp): {static.message}"
    return dynamic
