"""Run a validation case: reference curves, engine ramps, stable points, confusion, stiffness, video.

Every unit of work is a *task* that writes one JSON file (atomically) into
the output folder; a task whose file exists is not run again, so an
interrupted run resumes where it stopped and loses nothing already
computed. Tasks run in local processes (all cores by default), in this
process (``jobs=1``) or on a Dask cluster (``scheduler="tcp://..."``). The
reference curves are computed first (the engine tasks need them).

Each task returns a record (:mod:`cpr_sim.validation.records`: the files
of the output folder and their format); a task that raises is written as a
:class:`~cpr_sim.validation.records.TaskFailure`. Engines are driven
through the :class:`~cpr_sim.validation.engines.Engine` protocol.
"""

from __future__ import annotations

import logging
import math
import shutil
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..progress import progress_bar
from ..io import (ResultFileError, StaleResultError, check_fingerprint, fingerprint, read_json, remove_temporaries,
                  versions, write_json)
from ..parallel import connect_scheduler, map_tasks, one_blas_thread, worker_count
from ..ramps import Event
from .cases import ValidationCase, load_case
from ..energy.curves import reference_state, trace_curves
from ..paths import APPROACH_DELTA_DEG, approach_waypoints, sd_to_q
from .convergence import model_fingerprints, model_levels
from ..video import VideoOptions
from .engines import engine
from .metrics import Summary, closest_point, e_m, e_p
from .records import (Curve, IdentifiedStiffness, Manifest, PerturbedConfiguration, RampCase, RampEvent,
                      ReferenceCurves, StablePoint, Status, StiffnessRow, StiffnessStudy, TaskFailure,
                      Variant, VideoRender)

__all__ = ["Task", "plan_tasks", "run_validation", "estimated_cost_s", "design_segments", "design_part_tasks",
           "merge_design_points", "merge_stiffness_study", "stiffness_study", "stiffness_part_tasks", "write_json",
           "read_json"]


log = logging.getLogger("cpr_sim")

# one writer and reader for the whole package (cpr_sim.io); re-exported here for the report and the CLI
__all__ += ["versions", "validation_fingerprint", "RESULT_PATHS"]

#: What a validation run and its report write into its folder (``--force`` removes exactly these before
#: recomputing, so that nothing of the former inputs stays beside the new results, even if the run is interrupted)
RESULT_PATHS = ("cases", "stable", "confusion", "videos", "design", "reference", "stiffness.json", "stiffness_parts",
                "summary.json", "error_budget.json", "manifest.json", "report.html", "report.md", "figures",
                "t2a_cases.csv", "tl_cases.csv", "stable_points.csv", "confusion.csv")


def validation_fingerprint(case: ValidationCase) -> dict:
    """Fingerprint of what a validation folder's results depend on: the case and the robot's content."""
    d = case.to_dict()
    for k in ("source", "robot_path", "name", "ref"):
        d.pop(k, None)
    fp = fingerprint(robot=case.robot(), case={"name": case.name, **d})
    fp["labels"]["case"] = f"case {case.name!r} ({case.source})"
    return fp


# --------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class Task:
    kind: str           # "curve" | "stable" | "confusion" | "stiffness_part" | "video" | "design_ramp" | "design_stable"
    key: str            # output file, relative to the output folder
    args: dict

    def done(self, out: Path, digest: str, *, force: bool = False) -> bool:
        """True if the task's file holds a finished result of these inputs (fingerprint ``digest``).

        An empty, truncated or incomplete file (no fingerprint, e.g. ``{}``)
        is noted and recomputed; a finished result of other inputs raises
        :class:`~cpr_sim.io.StaleResultError` (unless ``force``: recomputed).
        """
        path = out / self.key
        if not path.is_file():
            return False
        try:
            data = read_json(path, expect=dict)
        except ResultFileError as exc:
            log.warning("%s; recomputing it", exc)
            return False
        if "fingerprint" not in data:
            log.warning("%s: incomplete task result (no fingerprint); recomputing it", path)
            return False
        if data["fingerprint"] != digest:
            if force:
                return False
            raise StaleResultError(f"{out} holds results of other inputs ({self.key} has fingerprint "
                                   f"{data['fingerprint']}, this run {digest}); use another --out or --force")
        problem = integrity_problem(out, data)
        if problem:
            log.warning("%s: %s; recomputing it", path, problem)
            return False
        return True


# --------------------------------------------------------------------------- integrity of the task files
def _sha256(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _record_digest(record: dict) -> str:
    """The digest of a task record as its JSON reads back (the fingerprints' digest), without its ``integrity``."""
    import json

    from ..io import _digest, dumps

    return _digest(json.loads(dumps({k: v for k, v in record.items() if k != "integrity"}, indent=None)))


def _side_files(out: Path, record: dict) -> list[str]:
    """The files beside a task record that it names (a ramp's history and its CSV, a video and its stills)."""
    names = []
    history = record.get("history")
    if isinstance(history, str):
        names += [history, str(Path(history).with_suffix(".csv"))]
    if isinstance(record.get("video"), str):
        names.append(record["video"])
    names += [s for s in record.get("stills") or () if isinstance(s, str)]
    return [n for n in names if (out / n).is_file()]


def with_integrity(out: Path, record: dict) -> dict:
    """``record`` with ``integrity``: its own digest and the SHA-256 of the files it names, so that a task
    file edited by hand, or a history, video or still damaged or removed since, is recomputed, not reused."""
    files = {n: _sha256(out / n) for n in _side_files(out, record)}
    return {**record, "integrity": {"record": _record_digest(record), "files": files}}


def integrity_problem(out: Path, record: dict) -> str | None:
    """What is wrong with a task record written by :func:`with_integrity` (None: nothing, or no record of it)."""
    integ = record.get("integrity")
    if not isinstance(integ, dict):
        return None
    if integ.get("record") != _record_digest(record):
        return "changed since it was written (edited by hand?)"
    for name, sha in (integ.get("files") or {}).items():
        if not (out / name).is_file():
            return f"its file {name} is missing"
        if _sha256(out / name) != sha:
            return f"its file {name} changed since it was written"
    return None


def plan_tasks(case: ValidationCase, curves: ReferenceCurves) -> list[Task]:
    """All tasks of ``case`` given the traced reference curves."""
    tasks: list[Task] = []
    for curve, spec in (("T2a", case.t2a), ("TL", case.tl)):
        for k, s in enumerate(spec.sigmas_deg()):
            for eng in case.engines:
                tasks.append(Task("curve", f"cases/{curve}_{k:02d}_{eng}.json",
                                  {"curve": curve, "index": k, "sigma": s, "engine": eng}))
    k = 0
    for s in case.stable_sigma_deg:
        for d in case.stable_delta_deg:
            for eng in case.engines:
                tasks.append(Task("stable", f"stable/{k:02d}_{eng}.json",
                                  {"index": k, "sigma": s, "delta": d, "engine": eng}))
            k += 1
    k = 0
    for s in case.confusion_sigma_deg:
        tl = curves.delta_at(case.torsion_reading, Curve.TL, s)
        tlp = curves.delta_at(case.paper_reading, Curve.TL, s)
        if tl is None:
            continue
        m = case.confusion_margin_deg
        configs = [("1", tl - 15.0), ("4", min(tl + m, 179.5))]  # 179.5: the clamps meet at 180
        if tlp is not None and tlp + m < tl - m:
            configs.insert(1, ("4_paper", 0.5 * (tlp + tl)))
        for region, d in configs:
            for eng in case.engines:
                tasks.append(Task("confusion", f"confusion/{k:02d}_{eng}.json",
                                  {"index": k, "sigma": s, "delta": d, "region": region, "engine": eng}))
            k += 1
    tasks += design_part_tasks(case)
    tasks += stiffness_part_tasks(case)
    if case.video and "mujoco" in case.engines:
        for curve, stem, sigma in ((Curve.T2A, VIDEO_STEMS[Curve.T2A], video_sigma(case, curves, Curve.T2A)),
                                   (Curve.TL, VIDEO_STEMS[Curve.TL], video_sigma(case, curves, Curve.TL))):
            if sigma is not None:
                tasks.append(Task("video", f"videos/{stem}.json", {"curve": curve.value, "sigma": sigma}))
    return tasks


#: Wall time of one unit of each task (s per ramp state, per state and spacer, per task), the medians of the full
#: case on this 2-core machine with 2 workers at load ~2 (a run of 91ffca8; MuJoCo's design ramps halved since:
#: its stability test runs only the stages it needs). The tasks are handed to the workers longest first, so
#: that no long task starts last and leaves a core idle, and a design ramp is split into parts of at most
#: :data:`DESIGN_PART_TARGET_S` of this estimate (:func:`design_segments`). Only the ranking and the split
#: depend on them: no result does.
_COST_S = {"curve_state": {"mujoco": 0.4, "exudyn": 0.17},
           "design_state_per_nb": {"mujoco": 0.1, "exudyn": 0.008},
           # the design sweep's stable point per spacer: MuJoCo's n_b = 32 point took ~40 s inside the one-task
           # design point of that run; Exudyn's n_b = 64 one 4.1 s (a later run)
           "design_stable_per_nb": {"mujoco": 1.25, "exudyn": 0.06},
           "stable": {"mujoco": 3.4, "exudyn": 1.2}, "confusion": {"mujoco": 4.6, "exudyn": 1.6},
           "stiffness_per_nb": 0.8, "video": 12.0}
#: Estimated wall time (s) above which a design ramp is split into consecutive parts run as separate tasks:
#: about the longest other task's (a MuJoCo TL ramp, 27 s). Each part also pays for building the model and
#: reaching its start (~17 s at n_b = 32 with MuJoCo).
DESIGN_PART_TARGET_S = 30.0
#: At most this many parts: an opening ramp has at least 4 steps (:func:`~.design_sweep.opening_ramp`).
MAX_DESIGN_PARTS = 4


def _design_states(case: ValidationCase) -> float:
    return 25.0 * case.design.steps_per_deg     # 18 deg around the reference's TL, 29.5 where it has none


def design_segments(case: ValidationCase, engine: str, n_b: int) -> int:
    """Into how many consecutive parts the design ramp of ``engine`` at ``n_b`` is split (deterministic: from the
    case and the cost estimates, never from a timing, so that a rerun splits it the same way)."""
    cost = _design_states(case) * n_b * _COST_S["design_state_per_nb"].get(engine, 0.2)
    return min(MAX_DESIGN_PARTS, max(1, math.ceil(cost / DESIGN_PART_TARGET_S)))


def _design_stable_q(case: ValidationCase) -> tuple[float, float] | None:
    """The design sweep's stable point: the case's first stable point (None if it has none)."""
    if not (case.stable_sigma_deg and case.stable_delta_deg):
        return None
    return tuple(float(x) for x in sd_to_q(case.stable_sigma_deg[0], case.stable_delta_deg[0]))


def _design_key(n_b: int, engine: str) -> str:
    return f"design/nb{n_b:02d}_{engine}.json"


def design_part_tasks(case: ValidationCase) -> list[Task]:
    """The tasks of the design sweep: per n_b and engine its ramp parts and its stable point, in
    ``design/parts/``; :func:`merge_design_points` writes ``design/nb<n_b>_<engine>.json`` of them."""
    tasks = []
    for nb in case.design.nb:
        for eng in case.design.engines_at(case.engines, nb):
            k = design_segments(case, eng, nb)
            stem = f"design/parts/nb{nb:02d}_{eng}"
            for j in range(k):
                tasks.append(Task("design_ramp", f"{stem}_ramp{j + 1}of{k}.json",
                                  {"index": nb, "n_b": nb, "engine": eng, "segment": j, "segments": k}))
            if _design_stable_q(case) is not None:
                tasks.append(Task("design_stable", f"{stem}_stable.json", {"index": nb, "n_b": nb, "engine": eng}))
    return tasks


def merge_design_points(case: ValidationCase, out: Path, digest: str) -> int:
    """Write ``design/nb<n_b>_<engine>.json`` for every design point whose parts are all finished (from these
    inputs, ``digest``); a part that raised makes the point that failure. Returns how many were written."""
    from .design_sweep import RampSegment, StablePart, merge_parts

    parts: dict[tuple[int, str], list[Task]] = {}
    for t in design_part_tasks(case):
        parts.setdefault((t.args["n_b"], t.args["engine"]), []).append(t)
    written = 0
    for (nb, eng), ts in parts.items():
        if not all(t.done(out, digest) for t in ts):
            continue
        data = [read_json(out / t.key, expect=dict) for t in ts]
        failed = next((d for d in data if TaskFailure.is_failure(d)), None)
        if failed is not None:
            res = TaskFailure.from_json(failed)
        else:
            ramps = [RampSegment.from_json(d) for t, d in zip(ts, data) if t.kind == "design_ramp"]
            stable = next((StablePart.from_json(d) for t, d in zip(ts, data) if t.kind == "design_stable"), None)
            res = merge_parts(ramps, stable)
        write_json(out / _design_key(nb, eng), {**res.to_json(), "fingerprint": digest})
        written += 1
    return written


def estimated_cost_s(case: ValidationCase, task: Task) -> float:
    """A rough estimate of ``task``'s wall time (s), for ordering the tasks longest first."""
    a, eng = task.args, task.args.get("engine", "")
    if task.kind == "curve":
        spec = case.t2a if a["curve"] == "T2a" else case.tl
        states = (spec.start_offset_deg + spec.end_offset_deg) * spec.steps_per_deg
        return states * _COST_S["curve_state"].get(eng, 1.0)
    if task.kind == "design_ramp":
        return (_design_states(case) * a["n_b"] * _COST_S["design_state_per_nb"].get(eng, 0.2)) / a["segments"]
    if task.kind == "design_stable":
        return a["n_b"] * _COST_S["design_stable_per_nb"].get(eng, 1.0)
    if task.kind == "stiffness_part":
        return _COST_S["stiffness_per_nb"] * a["n_b"]
    if task.kind == "video":
        return _COST_S["video"]
    return _COST_S.get(task.kind, {}).get(eng, 5.0)


#: How the validation's videos are made: composite (views, map, trace), 1280 x 480 at 25 fps, an event in ~4 s of
#: video (a smaller video task: see the README's "Videos").
VIDEO_OPTIONS = VideoOptions(width=1280, height=480, fps=25, event_video_s=4.0, composite=True)
#: File stems of the two videos of a validation: a T2a snap and a TL buckling.
VIDEO_STEMS = {Curve.T2A: "snap_t2a", Curve.TL: "buckle_tl"}
#: The TL video ramp dwells this long at its end: MuJoCo's buckle grows for ~5 s after the 2 mm detection
#: (measured on the quick case's ramp at sigma = -90 deg) and is still moving 2 s later.
TL_VIDEO_DWELL_S = 10.0


def video_sigma(case: ValidationCase, curves: ReferenceCurves, curve: Curve) -> float | None:
    """sigma of the video ramp through ``curve``: the case's ``[video]`` choice, else for T2a the case's T2a
    sigma whose predicted fold is widest (largest delta: the biggest snap on the prototype, 194 mm at
    sigma = 30 deg against 46 mm at -60 deg) and for TL the symmetric opening (-90 deg); None when the
    case has no ramps of that curve."""
    given = case.video_t2a_sigma_deg if curve is Curve.T2A else case.video_tl_sigma_deg
    if given is not None:
        return given
    if curve is Curve.TL:
        return -90.0 if case.tl.count else None
    if not case.t2a.count:
        return None
    found = [(d, s) for s in case.t2a.sigmas_deg()
             if (d := curves.delta_at(case.torsion_reading, Curve.T2A, s)) is not None]
    return max(found)[1] if found else case.t2a.sigmas_deg()[0]


#: Events that mark each curve: the linearised criterion (a limit point, an out-of-plane bifurcation) and
#: the dynamic observation of the same instability (a snap, an out-of-plane departure).
_LINEARISED_KINDS = {Curve.T2A: ("limit_point",), Curve.TL: ("bifurcation",)}
_DYNAMIC_KINDS = {Curve.T2A: ("snap",), Curve.TL: ("out_of_plane",)}


def _first(curve: Curve, events: list[Event], kinds: tuple[str, ...]) -> Event | None:
    evs = [e for e in events if e.kind in kinds and (curve is Curve.T2A or e.out_of_plane)]
    return min(evs, key=lambda e: e.time_s) if evs else None


def _event_for(curve: Curve, events: list[Event]) -> Event | None:
    """The event that marks ``curve``: the first linearised one (limit point for T2a, out-of-plane bifurcation
    for TL), or, when the engine found none, the first dynamic observation (snap, out-of-plane departure)."""
    return _first(curve, events, _LINEARISED_KINDS[curve]) or _first(curve, events, _DYNAMIC_KINDS[curve])


def _dynamic_event_for(curve: Curve, events: list[Event]) -> Event | None:
    """The dynamic observation of ``curve`` (snap, out-of-plane departure), if the engine made one."""
    return _first(curve, events, _DYNAMIC_KINDS[curve])


def _ramp_for(case: ValidationCase, curve: str, sigma: float, delta_c: float, engine: str):
    from ..ramps import Ramp

    spec = case.t2a if curve == "T2a" else case.tl
    if curve == "T2a":
        d0, d1 = delta_c + spec.start_offset_deg, delta_c - spec.end_offset_deg
    else:
        d0, d1 = delta_c - spec.start_offset_deg, min(delta_c + spec.end_offset_deg, 179.5)
    steps = max(4, math.ceil(abs(d1 - d0) * spec.steps_per_deg))
    return Ramp.from_degrees(sd_to_q(sigma, d0), sd_to_q(sigma, d1), spec.rate_deg_per_s, steps=steps,
                             hold_s=1.0, dwell_s=2.0 if engine == "mujoco" else 0.0)


def _task_curve(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict) -> RampCase:
    curve, k, s, eng = Curve(a["curve"]), a["index"], a["sigma"], a["engine"]
    stem = f"{curve}_{k:02d}_{eng}"
    delta_c = curves.delta_at(case.torsion_reading, curve, s)
    if delta_c is None:
        return RampCase(curve, k, eng, s, Status.FAILED, f"the reference model predicts no {curve} at sigma = {s} deg")
    ramp = _ramp_for(case, curve, s, delta_c, eng)
    approach = approach_waypoints(s)
    robot = case.robot()
    t0 = time.perf_counter()
    hist = engine(eng).run_ramp(robot, ramp, approach=approach, checkpoint=out / "cases" / f"{stem}.npz")
    wall = time.perf_counter() - t0
    hist.save(out / "cases" / f"{stem}.npz")
    ev, dyn = _event_for(curve, hist.events), _dynamic_event_for(curve, hist.events)
    res = RampCase(curve, k, eng, s, Status.NO_EVENT, "", ramp=ramp.to_dict(),
                   predicted_q_deg=tuple(sd_to_q(s, delta_c)), wall_s=wall, history=f"cases/{stem}.npz",
                   engine_status=hist.status)
    if ev is None:
        return replace(res, status=Status.FAILED if hist.status == "failed" else Status.NO_EVENT,
                       message=hist.message or f"no {curve} event on this ramp ({hist.status})")
    if dyn is not None and dyn is not ev:   # the event is the linearised one: keep the observation beside it
        u = ramp.delta_rad / float(np.linalg.norm(ramp.delta_rad))
        res = replace(res, dynamic_event=RampEvent.from_event(dyn), dynamic_lag_deg=math.degrees(
            float(np.dot(np.asarray(dyn.q_exp_rad) - np.asarray(ev.q_critical_rad), u))))
    return _curve_errors(case, curves, replace(res, status=Status.EVENT, message=hist.message,
                                               event=RampEvent.from_event(ev)), robot, ramp, approach)


def _curve_errors(case: ValidationCase, curves: ReferenceCurves, res: RampCase, robot, ramp, approach) -> RampCase:
    """``res`` with q_t, p_t, e_q, e_p (against each reading's curve) and p_m, e_m (paper Eq. 25-27)."""
    from ..energy import build_model, solve_fgsp

    # e_q from the engine's critical angles (its interpolated eigenvalue crossing where it has one: the rows
    # lie a ramp step apart, and the last stable row alone would put every crossing half a step early)
    q_exp, p_exp = res.event.q_critical_deg, res.event.p_exp_m
    upd: dict[str, Any] = {}
    cp = closest_point(curves.points(case.torsion_reading, res.curve), q_exp)
    if cp is not None:
        q_t, p_t, dist = cp
        upd.update(q_t_deg=tuple(q_t), p_t_m=tuple(p_t), e_q_deg=dist, e_p_mm=e_p(p_exp, p_t))
    if res.dynamic_event is not None:
        cpd = closest_point(curves.points(case.torsion_reading, res.curve), res.dynamic_event.q_exp_deg)
        if cpd is not None:
            upd["e_q_dynamic_deg"] = cpd[2]
    cpp = closest_point(curves.points(case.paper_reading, res.curve), q_exp)
    if cpp is not None:
        upd["e_q_paper_deg"] = cpp[2]
    if "identified" in curves:
        cpi = closest_point(curves.points("identified", res.curve), q_exp)
        if cpi is not None:
            upd["e_q_identified_deg"] = cpi[2]
    # p_m: the reference FGSP at q_exp, reached along the same path as the engine
    model = build_model(robot, variant=case.variant)
    start = solve_fgsp(model, np.radians(ramp.to_dict()["start_deg"]), approach=approach)
    pm = solve_fgsp(model, np.radians(q_exp), initial=start) if start.success else start
    if pm.success:
        upd.update(p_m_m=tuple(float(x) for x in pm.ee_position), e_m_mm=e_m(p_exp, pm.ee_position))
    else:
        upd["p_m_message"] = f"reference FGSP at q_exp failed (q_exp beyond the reference fold?): {pm.message}"
    return replace(res, **upd)


def _identified_stiffness(out: Path) -> dict | None:
    """The chains' stiffness identified from the detailed Exudyn chain in this run (None if not identified)."""
    path = out / "reference" / "identified_stiffness.json"
    if not path.is_file():
        return None
    return dict(IdentifiedStiffness.from_json(read_json(path, expect=dict)).chains_nm2)


def _task_stable(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict) -> StablePoint:
    from ..energy import build_model
    from ..energy.robot import model_with_stiffness

    q = sd_to_q(a["sigma"], a["delta"])
    robot = case.robot()
    ref = reference_state(build_model(robot, variant=case.variant), q, a["sigma"])
    ident = _identified_stiffness(out)
    ee_ident = None
    if ident is not None:   # the equivalent beam's share of the difference (the error budget)
        ri = reference_state(model_with_stiffness(robot, case.variant, ident), q, a["sigma"])
        ee_ident = tuple(float(x) for x in ri.ee_position) if ri.success else None
    t0 = time.perf_counter()
    st = engine(a["engine"]).settle(robot, np.radians(q), approach=approach_waypoints(a["sigma"]))
    error = e_m(st.ee_position_m, ref.ee_position) if ref.success and st.converged else None
    return StablePoint(a["index"], a["engine"], tuple(q), a["sigma"], a["delta"], bool(st.converged), st.message,
                       tuple(st.ee_position_m), tuple(ref.ee_position) if ref.success else None, ref.message,
                       time.perf_counter() - t0, error, ee_ident)


def _task_design_ramp(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict):
    """Part ``a["segment"]`` of the opening ramp at ``a["n_b"]`` spacers (:mod:`.design_sweep`)."""
    from .design_sweep import ramp_segment

    return ramp_segment(case.robot(), case.robot_paper(), case.variant, a["engine"], a["n_b"], case.design,
                        a["segment"], a["segments"])


def _task_design_stable(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict):
    """The design sweep's stable point at ``a["n_b"]`` spacers (:mod:`.design_sweep`)."""
    from .design_sweep import stable_part

    return stable_part(case.robot(), case.variant, a["engine"], a["n_b"], _design_stable_q(case))


def _task_confusion(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict) -> PerturbedConfiguration:
    from ..energy import analyse, build_model

    q = sd_to_q(a["sigma"], a["delta"])
    robot, paper = case.robot(), case.robot_paper()
    labels = {}
    for name, r, variant in ((Variant.PLANAR, robot, "planar"), (Variant.SPATIAL, robot, "spatial"),
                             (Variant.SPATIAL_PAPER, paper, "spatial")):
        e = reference_state(build_model(r, variant=variant), q, a["sigma"])
        labels[name] = bool(analyse(e).stable) if e.success else None
    # approach along the opening at this sigma so the engine crosses TL slowly, as in the ramps
    approach = approach_waypoints(a["sigma"]) + [tuple(np.radians(sd_to_q(a["sigma"], max(APPROACH_DELTA_DEG,
                                                                                        a["delta"] - 20.0))))]
    t0 = time.perf_counter()
    v = engine(a["engine"]).stability(robot, np.radians(q), approach=approach,
                                      threshold_m=case.out_of_plane_threshold_m)
    dz = v.delta_pz_m
    return PerturbedConfiguration(a["index"], a["engine"], tuple(q), a["sigma"], a["delta"], a["region"], labels,
                                  v.stable, 1e3 * dz if math.isfinite(dz) else None,
                                  Status.OK if v.stable is not None else Status.FAILED, v.message,
                                  time.perf_counter() - t0, engine_stable_dynamic=v.observed_stable)


@dataclass(frozen=True)
class StiffnessPart:
    """The chains' stiffness identified in the detailed Exudyn model at one n_b (rows of
    :func:`~cpr_sim.exudyn.identify.identified_robot_stiffness_table`): one task of the stiffness study."""

    n_b: int
    rows: tuple[dict, ...]
    wall_s: float

    def to_json(self) -> dict[str, Any]:
        return {"n_b": self.n_b, "rows": list(self.rows), "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: dict) -> "StiffnessPart":
        return cls(int(d["n_b"]), tuple(d["rows"]), float(d["wall_s"]))


def _task_stiffness_part(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict) -> StiffnessPart:
    """Identify K of each chain in the detailed Exudyn model at ``a["n_b"]`` spacers."""
    from ..exudyn.identify import identified_robot_stiffness_table

    t0 = time.perf_counter()
    rows = identified_robot_stiffness_table(case.robot(), [a["n_b"]])
    return StiffnessPart(int(a["n_b"]), tuple(rows), time.perf_counter() - t0)


def stiffness_study(case: ValidationCase, rows_raw: list[dict], wall_s: float) -> StiffnessStudy:
    """The stiffness study of identified rows (every n_b): Eq. 15 beside each, and where the reference model puts
    TL on the symmetric opening with each torsion reading and with the identified stiffness (~1 s)."""
    from ..chains import chain_stiffness
    from ..energy.robot import model_with_stiffness

    t0 = time.perf_counter()
    robot = case.robot()
    rows = []
    for r in rows_raw:
        n_rods = robot.chains.inner_rods if r["chain"] == "inner" else robot.chains.outer_rods
        eq15 = {}
        for reading in ("literal", "consistent", "with_rod_torsion"):
            k = chain_stiffness(robot.rods.youngs_modulus_pa, robot.rods.diameter_m, n_rods, int(r["n_b"]),
                                robot.chains.rod_spacing_m, robot.geometry.flexible_length_m, reading,
                                robot.rods.poisson_ratio)
            eq15[reading] = tuple(k.as_tuple())
        rows.append(StiffnessRow(r["chain"], int(r["n_b"]), (r["K_x"], r["K_y"], r["K_z"]), eq15, r))
    # where the reference model puts TL on the symmetric opening (sigma = -90) with each stiffness
    nb0 = robot.chains.connecting_constraints
    tl = {}
    for reading in ("literal", "consistent", "with_rod_torsion"):
        rb = robot.replace({"chains.torsion_reading": reading})
        pts = trace_curves(rb, case.variant, [-90.0])["TL"]
        tl[reading] = pts[0].delta_deg if pts else None
    ident = {r.chain: r.identified for r in rows if r.n_b == nb0}
    if {"inner", "outer"} <= set(ident):
        pts = trace_curves(robot, case.variant, [-90.0],
                           model=model_with_stiffness(robot, case.variant, ident))["TL"]
        tl["identified"] = pts[0].delta_deg if pts else None
    notes = [f"TL on the symmetric opening (sigma = -90 deg, n_b = {nb0}): the reference model puts it at "
             + ", ".join(f"delta = {v:.2f} deg ({k})" for k, v in tl.items() if v is not None)
             + "; the engines' measured TL events at sigma = -90 are listed in the TL table."]
    return StiffnessStudy(tuple(rows), tl, tuple(notes), wall_s + time.perf_counter() - t0)


def stiffness_part_tasks(case: ValidationCase) -> list[Task]:
    """The stiffness study's tasks: one identification per n_b (the longest, n_b = 50, took 40 s of the
    study's 71 s in one task); :func:`merge_stiffness_study` writes ``stiffness.json`` of them."""
    return [Task("stiffness_part", f"stiffness_parts/nb{nb:02d}.json", {"index": nb, "n_b": nb})
            for nb in case.stiffness_nb]


def merge_stiffness_study(case: ValidationCase, out: Path, digest: str) -> bool:
    """Write ``stiffness.json`` of the finished per-n_b parts (from these inputs, ``digest``); a part that raised
    makes the study that failure. False while a part is missing (or the case has no stiffness study)."""
    tasks = stiffness_part_tasks(case)
    if not tasks or not all(t.done(out, digest) for t in tasks):
        return False
    data = [read_json(out / t.key, expect=dict) for t in tasks]
    failed = next((d for d in data if TaskFailure.is_failure(d)), None)
    if failed is not None:
        res = TaskFailure.from_json(failed)
    else:
        parts = [StiffnessPart.from_json(d) for d in data]
        res = stiffness_study(case, [r for p in parts for r in p.rows], sum(p.wall_s for p in parts))
    write_json(out / "stiffness.json", {**res.to_json(), "fingerprint": digest})
    return True


def video_curves(curves: ReferenceCurves, reading: str) -> dict[str, np.ndarray]:
    """The predicted curves of ``reading`` as (sigma, delta) arrays in degrees (a composite video's map)."""
    return {c.value: np.array([(p.sigma_deg, p.delta_deg) for p in curves.points(reading, c)], float).reshape(-1, 2)
            for c in Curve}


def _task_video(case: ValidationCase, out: Path, curves: ReferenceCurves, a: dict) -> VideoRender:
    """The composite MuJoCo video of one ramp through the predicted ``curve`` at ``sigma`` (its own ramp, like
    the curve tasks', a TL ramp dwelling longer so that the buckle grows in view)."""
    from ..mujoco import render_ramp

    curve, s = Curve(a.get("curve", "T2a")), a["sigma"]
    d = curves.delta_at(case.torsion_reading, curve, s)
    if d is None:
        raise ValueError(f"the reference model predicts no {curve} at sigma = {s} deg: no {curve} video")
    ramp = _ramp_for(case, curve.value, s, d, "mujoco")
    if curve is Curve.TL:
        ramp = replace(ramp, dwell_s=TL_VIDEO_DWELL_S)
    stem = VIDEO_STEMS[curve]
    t0 = time.perf_counter()
    res = render_ramp(case.robot(), ramp, out / "videos" / f"{stem}.mp4", approach=approach_waypoints(s),
                      options=VIDEO_OPTIONS, curves=video_curves(curves, case.torsion_reading), progress=False)
    q0, q1 = ramp.to_dict()["start_deg"], ramp.to_dict()["end_deg"]
    title = (f"MuJoCo ramp through the predicted {curve} at sigma = {s:g} deg: delta {0.5 * (q0[0] - q0[1]):.2f} -> "
             f"{0.5 * (q1[0] - q1[1]):.2f} deg at {ramp.to_dict()['rate_deg_per_s']:g} deg/s (predicted delta = {d:.2f} deg)")
    slow = tuple(f"{w.label}: t = {w.start_s:.2f} .. {w.end_s:.2f} s shown at {w.playback:g}x real time "
                 f"(elsewhere {VIDEO_OPTIONS.playback:g}x)" for w in res.windows)
    return VideoRender(f"videos/{stem}.mp4", tuple(str(st.path.relative_to(out)) for st in res.stills),
                       res.n_frames, tuple(res.history.events), tuple(st.caption for st in res.stills), curve,
                       title, slow, time.perf_counter() - t0)


_TASKS: dict[str, Callable] = {"curve": _task_curve, "stable": _task_stable, "confusion": _task_confusion,
                               "stiffness_part": _task_stiffness_part, "video": _task_video,
                               "design_ramp": _task_design_ramp, "design_stable": _task_design_stable}


def execute(case_source: str, out_dir: str, task: Task, digest: str) -> str:
    """Run one task in this process and write its JSON (also on failure, with the message). Returns the key.

    ``digest``: the run's fingerprint, recorded in the task file. The
    result is written atomically, so an interrupted task leaves no file.
    """
    out = Path(out_dir)
    case = load_case(case_source)
    curves = ReferenceCurves.from_json(read_json(out / "reference" / "curves.json", expect=dict))
    t0 = time.perf_counter()
    try:
        # one BLAS thread per task: tasks already run one per core, and OpenBLAS threading made the
        # small dense solves of the Exudyn eigenvalue path ~100x slower on this 2-core machine
        with one_blas_thread():
            res = _TASKS[task.kind](case, out, curves, task.args)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - an engine failing on one configuration is recorded, not dropped
        res = TaskFailure(task.args, f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=6),
                          time.perf_counter() - t0)
    write_json(out / task.key, with_integrity(out, {**res.to_json(), "fingerprint": digest}))
    return task.key


# --------------------------------------------------------------------------- the run
def _stored_curves(out: Path, digest: str, *, note: bool = False) -> ReferenceCurves | None:
    """The run's reference curves in ``out`` if they were made from these inputs (``digest``), else None
    (``note``: say why they are recomputed)."""
    path = out / "reference" / "curves.json"
    if not path.is_file():
        return None
    try:
        data = read_json(path, expect=dict)
    except ResultFileError as exc:
        if note:
            log.warning("%s; recomputing the reference curves", exc)
        return None
    if data.get("fingerprint") == digest:
        return ReferenceCurves.from_json(data)
    if note:
        log.warning("%s: reference curves of other inputs or incomplete; recomputing them", path)
    return None


def _curves(case: ValidationCase, out: Path, progress: bool, digest: str) -> ReferenceCurves:
    """The reference curves of the run: read back if made from these inputs (``digest``), else traced."""
    path = out / "reference" / "curves.json"
    stored = _stored_curves(out, digest, note=True)
    if stored is not None:
        return stored
    sig = set(np.round(np.arange(-90.0, 90.0 + 1e-9, case.curve_step_deg), 9).tolist())
    sig |= set(case.t2a.sigmas_deg()) | set(case.tl.sigmas_deg()) | set(case.confusion_sigma_deg)
    sig |= {x for x in (case.video_t2a_sigma_deg, case.video_tl_sigma_deg) if x is not None}
    sig = sorted(s for s in sig if -90.0 <= s <= 90.0)
    curves = {}
    for reading, robot in ((case.torsion_reading, case.robot()), (case.paper_reading, case.robot_paper())):
        if reading in curves:
            continue
        curves[reading] = trace_curves(robot, case.variant, sig, progress=progress)
    if "exudyn" in case.engines:
        # the same curves with each chain's stiffness identified from the detailed Exudyn chain (section 7)
        from ..exudyn.identify import identify_chain_stiffness
        from ..energy.robot import model_with_stiffness

        robot = case.robot()
        ident = {c: identify_chain_stiffness(robot, c).identified.as_tuple() for c in ("inner", "outer")}
        curves["identified"] = trace_curves(robot, case.variant, sig, progress=progress,
                                            model=model_with_stiffness(robot, case.variant, ident))
        write_json(out / "reference" / "identified_stiffness.json",
                   {**IdentifiedStiffness(ident).to_json(), "fingerprint": digest})
    ref = ReferenceCurves.from_traced(curves)
    # the fingerprint is the last key: the report takes the first key as the primary reading
    write_json(path, {**ref.to_json(), "fingerprint": digest})
    return ref


def unfinished_tasks(case: ValidationCase, out_dir: str | Path, digest: str | None = None) -> tuple[int, list[str]]:
    """(how many tasks ``case`` has, the files of those without a finished result of its inputs in ``out_dir``),
    as this code plans them (:func:`plan_tasks`).

    Without the run's reference curves (traced before any task) every task is unfinished: then the count is 0
    and the list names ``reference/curves.json``. A finished result of other inputs raises
    :class:`~cpr_sim.io.StaleResultError`. ``digest``: the case's :func:`validation_fingerprint` digest, if the
    caller has it."""
    out = Path(out_dir)
    digest = digest or validation_fingerprint(case)["digest"]
    curves = _stored_curves(out, digest)
    if curves is None:
        return 0, ["reference/curves.json"]
    tasks = plan_tasks(case, curves)
    return len(tasks), [t.key for t in tasks if not t.done(out, digest)]


def _prepare_folder(case: ValidationCase, out: Path, fp: dict, force: bool) -> None:
    """Refuse a folder of other inputs (or, with ``force``, remove its results); see :mod:`cpr_sim.io`."""
    man = out / "manifest.json"
    if not man.is_file():
        return
    try:
        stored = read_json(man, expect=dict).get("fingerprint")
    except ResultFileError as exc:
        log.warning("%s; the task files are checked one by one", exc)
        return
    try:
        check_fingerprint(stored, fp, out)
    except StaleResultError:
        if not force:
            raise
        for name in RESULT_PATHS:
            p = out / name
            if p.is_dir():
                shutil.rmtree(p)
            elif p.is_file():
                p.unlink()
        log.warning("%s: removed the results of other inputs (--force)", out)


def run_validation(case: ValidationCase | str, out_dir: str | Path, *, jobs: int | None = None,
                   scheduler=None, progress: bool = True, command: str | None = None, force: bool = False,
                   scheduler_timeout_s: float = 10.0) -> Summary:
    """Run (or resume) ``case`` into ``out_dir``; returns the summary (also written as summary.json).

    Results in ``out_dir`` are reused only if they were made from the same
    inputs (:func:`validation_fingerprint`); a folder of other inputs is
    refused with :class:`~cpr_sim.io.StaleResultError` unless ``force``
    (then its results are removed and recomputed). ``scheduler``: a Dask
    address (connected within ``scheduler_timeout_s``, before any work) or
    a ``dask.distributed.Client``. Interrupts (KeyboardInterrupt) stop the
    worker processes at once; finished tasks are kept.
    """
    from .metrics import summarize

    if isinstance(case, str):
        case = load_case(case)
    for eng in case.engines:  # fail before any work if an engine is missing
        import importlib.util

        if importlib.util.find_spec(eng) is None:
            raise RuntimeError(f"engine {eng!r} of case {case.name!r} is not installed (pip install {eng})")
    n_jobs = worker_count(jobs)
    out = Path(out_dir).absolute()      # absolute: Dask workers run in other working directories
    client = own_client = None
    if scheduler is not None:
        from dask.distributed import Client

        client = scheduler if isinstance(scheduler, Client) else None
        if client is None:
            client = own_client = connect_scheduler(scheduler, scheduler_timeout_s)
    try:
        fp = validation_fingerprint(case)
        out.mkdir(parents=True, exist_ok=True)
        remove_temporaries(out)          # left by worker processes killed mid-write (an interrupted run)
        _prepare_folder(case, out, fp, force)
        t0 = time.perf_counter()
        robot = case.robot()
        manifest = Manifest(command or " ".join(sys.argv), time.strftime("%Y-%m-%d %H:%M:%S %Z"), case.to_dict(),
                            tuple(case.engines), {"name": robot.name, "path": str(case.robot_path),
                                                  "parameters": [list(r) for r in robot.parameter_table()]},
                            versions(), {"variant": case.variant, "torsion_reading": case.torsion_reading,
                                         "paper_reading": case.paper_reading},
                            extra={"fingerprint": fp, "model_fingerprints": model_fingerprints(robot),
                                   "model_levels": model_levels(robot)})
        write_json(out / "manifest.json", manifest.to_json())
        digest = fp["digest"]
        curves = _curves(case, out, progress, digest)
        tasks = plan_tasks(case, curves)
        # longest first (each task writes its own file: the order changes no result)
        todo = sorted((t for t in tasks if not t.done(out, digest, force=force)),
                      key=lambda t: -estimated_cost_s(case, t))
        bar = progress_bar(len(tasks), f"validation ({case.name})", "task", enabled=progress,
                           initial=len(tasks) - len(todo))
        src = case.ref or case.source
        items = [(src, str(out), t, digest) for t in todo]
        if client is not None:
            executor = client.get_executor(pure=False)
        elif n_jobs > 1 and len(todo) > 1:
            executor = min(n_jobs, len(todo))
        else:
            executor = "serial"
        map_tasks(execute, items, executor, star=True, on_result=lambda i, r: bar.update(1))
        bar.close()
        merge_design_points(case, out, digest)
        merge_stiffness_study(case, out, digest)
    finally:
        if own_client is not None:
            own_client.close()
    summary = replace(summarize(out, case), wall_time_s_this_run=time.perf_counter() - t0)
    write_json(out / "summary.json", summary.to_json())
    return summary
