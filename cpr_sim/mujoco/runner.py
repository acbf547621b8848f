"""Slow motor ramps and settling in the detailed MuJoCo model.

:func:`run_ramp` starts from the assembly pose (both motors at -90 deg, rods
straight and hanging), drives the motors through the optional ``approach``
waypoints to ``ramp.start`` at ``settings.approach_rate_rad_per_s``, holds
there until the model is at rest (at least ``ramp.hold_s``), runs the ramp
at its rate, dwells ``ramp.dwell_s`` at the end, and records one
:class:`~cpr_sim.ramps.History` row every ``settings.record_interval_s``:
the measured motor angles, the EE pose, kinetic energy and the weld
violation, plus the extra columns ``phase`` (0 approach, 1 hold, 2 ramp,
3 dwell; named in ``history.phase_names``), ``q_cmd_rad``, ``ee_joint_rad``
(E_B/E_C relative to E_A) and ``max_bending_strain``; with ``record_state``
(the default) also ``engine_state`` (the full ``qpos``) and
``rod_centrelines_m`` (every rod's node points, base to tip, rods in
``metadata["rods"]``), so that :func:`cpr_sim.mujoco.render_history`
re-renders a saved run without simulating it again. Events are detected on the ramp and dwell phases with
the shared detectors (:func:`~cpr_sim.ramps.detect_snap`,
:func:`~cpr_sim.ramps.detect_out_of_plane`).

A run that goes numerically unstable (NaN, MuJoCo's bad-acceleration
warning, or a weld open beyond ``settings.max_weld_violation_*``) stops:
``history.status = "failed"`` with a message saying what and when, a
``"failure"`` event, and everything recorded so far kept (and written to
``checkpoint`` if given). ``history.status`` is ``"completed"`` otherwise.
"""

from __future__ import annotations

import math
import platform
import time
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..progress import progress_bar
from ..params import RobotParams
from ..paths import ASSEMBLY_Q_RAD, resolve_approach
from ..ramps import History, Ramp, RampError, SettledState, detect_out_of_plane, detect_snap
from .generator import MOTOR_CTRL_RANGE_RAD, MujocoModel, build_model
from .settings import MujocoSettings

__all__ = ["MujocoRun", "run_ramp", "settle", "PHASES", "PHASE_NAMES"]

#: Values of the ``phase`` column.
PHASES = {"approach": 0, "hold": 1, "ramp": 2, "dwell": 3}
PHASE_NAMES = tuple(sorted(PHASES, key=PHASES.get))


class MujocoRun:
    """A live simulation of the generated model (one MjData), with measurements.

    ``run.advance(q_cmd, nstep)`` steps with the motors commanded to
    ``q_cmd``; ``run.measure()`` returns the quantities of a History row.
    """

    def __init__(self, robot: RobotParams, settings: MujocoSettings | None = None,
                 model: MujocoModel | None = None) -> None:
        self.settings = settings or MujocoSettings()
        self.mr = model if model is not None else build_model(robot, self.settings)
        self.model = self.mr.model
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        d.ctrl[self.mr.actuators] = ASSEMBLY_Q_RAD
        # Out-of-plane imperfection: a constant z force on the EE body (its centre of mass is on the joint axis).
        d.xfrc_applied[self.mr.ee_body_id, 2] = self.settings.imperfection_force_n
        mujoco.mj_forward(m, d)
        self._motor_arm = m.dof_armature[self.mr.motor_dof].copy()
        self._Mv = np.zeros(m.nv)
        # Bending hinges: qpos addresses and the rod length each lumps (w = EI / k), for the strain column.
        ei = robot.rods.bending_stiffness_nm2
        by = [m.joint(j).id for rh in self.mr.handles.rods.values() for j in rh.joints if j.endswith("bend_y")]
        bz = [m.joint(j).id for rh in self.mr.handles.rods.values() for j in rh.joints if j.endswith("bend_z")]
        self._by, self._bz = m.jnt_qposadr[by], m.jnt_qposadr[bz]
        self._w = ei / m.jnt_stiffness[by]
        self._radius = robot.rods.radius_m
        self._weld_cache: tuple[float, tuple[float, float]] = (float("nan"), (0.0, 0.0))
        # Rod centre-lines: the origin of every piece body (a node of the rod) and the tip end point.
        self.rod_names = tuple(self.mr.handles.rods)
        self._pieces = np.array([[m.body(b).id for b in rh.pieces] for rh in self.mr.handles.rods.values()])
        L = robot.geometry.flexible_length_m
        self._tip_len = np.array([L - rh.node_s_m[-1] for rh in self.mr.handles.rods.values()])

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def advance(self, q_cmd: Sequence[float], nstep: int) -> None:
        lo, hi = MOTOR_CTRL_RANGE_RAD
        if not all(lo <= q <= hi for q in q_cmd):
            raise RampError(f"motor command ({math.degrees(q_cmd[0]):.1f}, {math.degrees(q_cmd[1]):.1f}) deg is "
                            f"outside the servos' range [{math.degrees(lo):.0f}, {math.degrees(hi):.0f}] deg; "
                            "keep ramps within one turn of zero")
        self.data.ctrl[self.mr.actuators] = q_cmd
        mujoco.mj_step(self.model, self.data, nstep=int(nstep))

    def kinetic_energy(self) -> float:
        """Kinetic energy of the robot (J), without the motor rotors' own (armature) share."""
        m, d = self.model, self.data
        mujoco.mj_mulM(m, d, self._Mv, d.qvel)
        w = d.qvel[self.mr.motor_dof]
        return float(0.5 * d.qvel @ self._Mv - 0.5 * np.sum(self._motor_arm * w * w))

    def max_bending_strain(self) -> float:
        q = self.data.qpos
        kappa = np.hypot(q[self._by], q[self._bz]) / self._w
        return float(self._radius * np.max(kappa))

    def problem(self) -> str:
        """'' if the state is sound, else why it is not (NaN, MuJoCo warning, open weld)."""
        d, s = self.data, self.settings
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            return "state is not finite (NaN/inf)"
        for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL):
            if d.warning[w].number > 0:
                return f"MuJoCo warning {w.name} (the simulation was reset)"
        e_m, e_r = self._weld()
        if e_m > s.max_weld_violation_m or e_r > s.max_weld_violation_rad:
            return (f"a weld opened to {e_m * 1e3:.3g} mm / {e_r:.3g} rad (bounds "
                    f"{s.max_weld_violation_m * 1e3:.3g} mm / {s.max_weld_violation_rad:.3g} rad)")
        return ""

    def _weld(self) -> tuple[float, float]:
        """Weld violation of the current state (cached per simulated time)."""
        if self._weld_cache[0] != self.data.time:
            self._weld_cache = (self.data.time, self.mr.weld_error(self.data))
        return self._weld_cache[1]

    def rod_centrelines(self) -> np.ndarray:
        """Points of every rod's centre-line, shape (rods, nodes + 1, 3): each node, then the tip end."""
        d = self.data
        nodes = d.xpos[self._pieces]                                         # (rods, nodes, 3)
        tips = nodes[:, -1] + d.xmat[self._pieces[:, -1]].reshape(-1, 3, 3)[:, :, 0] * self._tip_len[:, None]
        return np.concatenate([nodes, tips[:, None]], axis=1)

    def measure(self, *, state: bool = False) -> dict:
        """The quantities of one History row; ``state`` adds ``engine_state`` (qpos) and ``rod_centrelines_m``.

        After ``mj_step`` the positions in ``data`` are those of the step's start while ``qpos`` is already
        the next state; with ``state`` the kinematics are first brought up to ``qpos`` (``mj_kinematics``:
        0.1 ms against 11 ms for a step of the default model, measured on the loaded 2-core machine), so that the stored state reproduces the row's EE pose and centre-lines exactly.
        """
        d = self.data
        if state:
            mujoco.mj_kinematics(self.model, d)
            self._weld_cache = (float("nan"), (0.0, 0.0))
        e_m, e_r = self._weld()
        extra = dict(engine_state=d.qpos.copy(), rod_centrelines_m=self.rod_centrelines()) if state else {}
        return dict(**extra, time_s=float(d.time), q_a_rad=d.qpos[self.mr.motor_qpos].copy(),
                    ee_position_m=d.site_xpos[self.mr.ee_site_id].copy(),
                    ee_rotation=d.xmat[self.mr.ee_body_id].reshape(3, 3).copy(),
                    kinetic_energy_j=self.kinetic_energy(), constraint_violation_m=e_m,
                    constraint_violation_rad=e_r, q_cmd_rad=d.ctrl[self.mr.actuators].copy(),
                    ee_joint_rad=float(d.qpos[self.mr.ee_joint_qpos]), max_bending_strain=self.max_bending_strain())


@dataclass(frozen=True)
class MotionLeg:
    phase: str
    q_from: np.ndarray
    q_to: np.ndarray
    duration_s: float
    settle: bool = False  # hold: extend until at rest (up to settings.settle_max_s)


def motion_legs(ramp: Ramp | None, waypoints: Sequence[Sequence[float]], target: Sequence[float],
                settings: MujocoSettings, hold_s: float) -> list[MotionLeg]:
    legs: list[MotionLeg] = []

    def check(value, what: str) -> np.ndarray:
        try:
            v = np.asarray(value)
            bad = np.iscomplexobj(v)
            v = np.asarray(v, float)
        except (TypeError, ValueError):
            bad = True
        if bad or v.shape != (2,) or not np.all(np.isfinite(v)):
            shown = ", ".join(f"{x:.6g}" for x in np.ravel(value)) if not isinstance(value, str) else repr(value)
            raise ValueError(f"{what} must be two finite motor angles (rad), got [{shown}]")
        return v

    pts = [np.asarray(ASSEMBLY_Q_RAD, float)] + [check(w, f"approach waypoints[{i}]")
                                                 for i, w in enumerate(waypoints)]
    pts.append(check(target, "the target motor angles"))
    for a, b in zip(pts[:-1], pts[1:]):
        # the smoothstep profile's peak speed is 1.5x its mean: the approach rate is the peak
        dur = 1.5 * float(np.max(np.abs(b - a))) / settings.approach_rate_rad_per_s
        if dur > 0:
            legs.append(MotionLeg("approach", a, b, dur))
    legs.append(MotionLeg("hold", pts[-1], pts[-1], hold_s, settle=True))
    if ramp is not None:
        legs.append(MotionLeg("ramp", np.asarray(ramp.start_rad), np.asarray(ramp.end_rad), ramp.travel_s))
        legs.append(MotionLeg("dwell", np.asarray(ramp.end_rad), np.asarray(ramp.end_rad), ramp.dwell_s))
    return legs


def drive(run: MujocoRun, legs: list[MotionLeg], history: History, *, progress: bool,
          checkpoint: Path | None, record_state: bool = False) -> Iterator[str]:
    """Step through ``legs``, appending rows to ``history``; yields the phase name after every row."""
    s = run.settings
    nsub = s.steps_per_record
    dt_row = nsub * s.timestep_s
    # in recorded samples of dt_row simulated seconds (a whole number; settling may add a few)
    total = sum(max(1, int(math.ceil(l.duration_s / dt_row - 1e-9))) for l in legs)
    bar = progress_bar(total, f"mujoco ramp ({dt_row * 1e3:g} ms samples)", "sample", enabled=progress)
    last_ckpt = time.monotonic()
    try:
        for leg in legs:
            t0 = run.time_s
            n_rows = max(1, int(math.ceil(leg.duration_s / dt_row - 1e-9)))
            k = 0
            while True:
                if k >= n_rows:
                    if not (leg.settle and run.time_s - t0 < s.settle_max_s
                            and (run.kinetic_energy() > s.settle_kinetic_energy_j or run.time_s - t0 < s.settle_min_s)):
                        break
                frac = min(1.0, (k + 1) / n_rows)
                if leg.phase == "approach":  # smoothstep: no velocity jump at a waypoint, so no swing to damp
                    frac = frac * frac * (3.0 - 2.0 * frac)
                q_cmd = leg.q_from + frac * (leg.q_to - leg.q_from)
                run.advance(q_cmd, nsub)
                k += 1
                why = run.problem()
                if why:
                    history.status = "failed"
                    history.message = (f"MuJoCo run stopped at t = {run.time_s:.3f} s in the {leg.phase} phase "
                                       f"(motors at {np.degrees(run.data.qpos[run.mr.motor_qpos]).round(2).tolist()} "
                                       f"deg): {why}. Try a smaller timestep_s or a slower ramp; the history "
                                       "recorded so far is kept.")
                    if len(history):
                        history.add_event("failure", len(history) - 1, why)
                    return
                history.append(**run.measure(state=record_state), phase=PHASES[leg.phase])
                if k <= n_rows:
                    bar.update(1)
                if checkpoint is not None and time.monotonic() - last_ckpt > s.checkpoint_interval_s:
                    history.save(checkpoint)
                    last_ckpt = time.monotonic()
                yield leg.phase
            if leg.settle:
                ke = run.kinetic_energy()
                history.metadata.setdefault("holds", []).append(
                    {"t_end_s": run.time_s, "kinetic_energy_j": ke, "at_rest": ke <= s.settle_kinetic_energy_j})
        history.status = "completed"
    finally:
        bar.close()


def run_metadata(robot: RobotParams, run: MujocoRun) -> dict:
    m = run.model
    return {"robot": robot.as_dict(), "robot_path": robot.path, "settings": run.settings.to_dict(),
            "mujoco_version": mujoco.__version__, "numpy_version": np.__version__,
            "python_version": platform.python_version(), "nv": int(m.nv), "nbody": int(m.nbody),
            "n_welds": len(run.mr.handles.welds), "segments_per_rod": run.mr.handles.segments_per_rod,
            "robot_sources": dict(robot.sources), "robot_origin": robot.origin, "rods": list(run.rod_names),
            "nq": int(m.nq)}


def detect_events(history: History, settings: MujocoSettings) -> None:
    """Run the shared snap and out-of-plane detectors on the ramp + dwell rows of ``history``."""
    if not len(history):
        return
    phase = history["phase"]
    idx = np.nonzero(phase >= PHASES["ramp"])[0]
    if idx.size == 0:
        return
    start = int(idx[0])
    with warnings.catch_warnings():  # detect_snap takes a median of an empty slice at its first row
        warnings.simplefilter("ignore", RuntimeWarning)
        detect_snap(history, factor=settings.snap_factor, window=settings.snap_window_rows, start_index=start)
    detect_out_of_plane(history, threshold_m=settings.out_of_plane_threshold_m, start_index=start)


def snap_on_path(history: History, reach_m: float, settings: MujocoSettings, window_s: float = 0.25) -> str | None:
    """Why the approach + hold rows of ``history`` (a settle, or a ramp's way to its start) snapped, or None.

    A quasi-static path moves the EE at most ``reach_m`` x the motors' rotation (rigid rotation of the robot);
    near a fold the EE outruns that bound, and past it the EE travels on with the motors at rest. Flagged: over
    any ``window_s`` the EE moved more than ``settings.settle_snap_speed_ratio`` x the bound +
    ``settings.settle_snap_slack_m``, or it travelled more than ``settings.settle_snap_travel_m`` in the hold.
    """
    if not len(history):
        return None
    keep = history["phase"] <= PHASES["hold"]          # the way to the start (a ramp's own rows are its business)
    t, p = history["time_s"][keep], history["ee_position_m"][keep]
    q, phase = history["q_cmd_rad"][keep], history["phase"][keep]
    w = max(1, int(round(window_s / max(float(np.median(np.diff(t))) if len(t) > 1 else window_s, 1e-9))))
    if len(t) > w:
        dp = np.linalg.norm(p[w:] - p[:-w], axis=1)
        dq = np.max(np.abs(q[w:] - q[:-w]), axis=1)
        hit = np.nonzero(dp > settings.settle_snap_speed_ratio * reach_m * dq + settings.settle_snap_slack_m)[0]
        if hit.size:
            i = int(hit[0])
            qd = np.degrees(q[i])
            return (f"the path crossed a fold (snap) near q = ({qd[0]:.1f}, {qd[1]:.1f}) deg: the EE moved "
                    f"{dp[i] * 1e3:.0f} mm in {window_s:g} s, more than the motors' motion allows; the target lies "
                    "past a fold on this path (approach it along another path, --via)")
    hold = np.nonzero(phase >= PHASES["hold"])[0]
    if hold.size:
        travel = float(np.max(np.linalg.norm(p[hold] - p[hold[0]], axis=1)))
        if travel > settings.settle_snap_travel_m:
            qd = np.degrees(q[hold[0]])
            return (f"the EE travelled {travel * 1e3:.0f} mm with the motors at rest at ({qd[0]:.1f}, {qd[1]:.1f}) "
                    "deg: it snapped, the target lies just past a fold on this path (approach it along another "
                    "path, --via)")
    return None


def run_ramp(robot: RobotParams, ramp: Ramp, *, approach: Sequence[Sequence[float]] | None = None,
             settings: MujocoSettings | None = None, progress: bool = True,
             checkpoint: str | Path | None = None, record_state: bool = True) -> History:
    """Run ``ramp`` in the detailed MuJoCo model of ``robot`` and return its history with events.

    ``record_state``: keep the full ``qpos`` and the rod centre-lines of every row (replayable with
    :func:`cpr_sim.mujoco.render_history`; ~7 kB per row at the default discretisation).

    ``approach``: intermediate motor-angle waypoints (rad) between the
    assembly pose and ``ramp.start`` (None: :func:`cpr_sim.paths.default_approach`,
    ``()``: straight). ``checkpoint``: the history is saved
    there every ``settings.checkpoint_interval_s`` of wall time, on failure,
    on interruption and at the end. See the module docstring for the phases,
    columns and failure handling.
    """
    settings = settings or MujocoSettings()
    approach = resolve_approach(ramp.start_rad, approach)
    run = MujocoRun(robot, settings)
    history = History("mujoco", ramp, plane_z_m=0.0, metadata=run_metadata(robot, run), phase_names=PHASE_NAMES)
    history.metadata["approach_deg"] = [list(np.degrees(w)) for w in approach]
    ckpt = None if checkpoint is None else Path(checkpoint)
    legs = motion_legs(ramp, approach, ramp.start_rad, settings, ramp.hold_s)
    t_wall = time.perf_counter()
    try:
        for _ in drive(run, legs, history, progress=progress, checkpoint=ckpt, record_state=record_state):
            pass
    except KeyboardInterrupt:
        history.status, history.message = "interrupted", f"interrupted at t = {run.time_s:.3f} s"
        if ckpt is not None:
            history.save(ckpt)
        raise
    wall = time.perf_counter() - t_wall
    history.metadata["wall_time_s"] = wall
    history.metadata["realtime_factor"] = run.time_s / wall if wall > 0 else float("nan")
    snap = snap_on_path(history, robot.geometry.link_length_m, settings)
    if snap is not None and history.status == "completed":
        # the ramp would start on another branch than the one every other engine starts on
        history.status, history.message = "failed", f"could not reach the ramp start on its branch: {snap}"
    detect_events(history, settings)
    if history.status == "failed":
        warnings.warn(history.message, RuntimeWarning, stacklevel=2)
    elif history.status == "completed" and len(history):
        ramp_rows = history["phase"] >= PHASES["ramp"]
        history.message = (
            f"{run.time_s:.1f} s simulated in {wall:.1f} s wall ({history.metadata['realtime_factor']:.1f}x real "
            f"time); largest weld violation on the ramp {history['constraint_violation_m'][ramp_rows].max() * 1e6:.2f}"
            f" um / {history['constraint_violation_rad'][ramp_rows].max():.2e} rad")
    if ckpt is not None:
        history.save(ckpt)
    return history


def settle(robot: RobotParams, q_a_rad: Sequence[float], *, approach: Sequence[Sequence[float]] | None = None,
           settings: MujocoSettings | None = None) -> SettledState:
    """Bring the model to rest at motor angles ``q_a_rad`` (reached from the assembly pose via ``approach``).

    ``approach``: waypoints (rad); None takes :func:`cpr_sim.paths.default_approach`, ``()`` the straight path.

    ``converged`` is True when the kinetic energy fell below
    ``settings.settle_kinetic_energy_j`` within ``settings.settle_max_s`` of
    holding and no numerical failure occurred; ``residual`` is that kinetic
    energy (J).
    """
    settings = settings or MujocoSettings()
    approach = resolve_approach(q_a_rad, approach)      # bad angles: one line, before the model is built
    run = MujocoRun(robot, settings)
    history = History("mujoco", None)
    legs = motion_legs(None, approach, q_a_rad, settings, settings.settle_min_s)
    for _ in drive(run, legs, history, progress=False, checkpoint=None):
        pass
    d = run.data
    ke = run.kinetic_energy()
    ok = history.status == "completed" and ke <= settings.settle_kinetic_energy_j
    msg = history.message if history.status == "failed" else (
        "at rest" if ok else f"not at rest after {settings.settle_max_s:g} s: kinetic energy {ke:.3g} J > "
                             f"{settings.settle_kinetic_energy_j:.3g} J (raise settle_max_s or rod_damping_time_s)")
    e_m, e_r = run.mr.weld_error(d)
    if ok:
        msg += f"; weld violation {e_m * 1e6:.3g} um / {e_r:.3g} rad"
    snap = snap_on_path(history, robot.geometry.link_length_m, settings) if history.status == "completed" else None
    if snap is not None:
        ok = False
        msg = f"{snap}; it came to rest on another equilibrium branch ({msg})"
    rot = d.xmat[run.mr.ee_body_id].reshape(3, 3)
    q = d.qpos[run.mr.motor_qpos]
    return SettledState("mujoco", (float(q[0]), float(q[1])), tuple(float(x) for x in d.site_xpos[run.mr.ee_site_id]),
                        tuple(tuple(float(x) for x in row) for row in rot), bool(ok), msg, ke)
