"""Run a validation case: reference curves, engine ramps, stable points, confusion, stiffness, video.

Every unit of work is a *task* that writes one JSON file (atomically) into
the output folder; a task whose file exists is not run again, so an
interrupted run resumes where it stopped and loses nothing already
computed. Tasks run in local processes (all cores by default), in this
process (``jobs=1``) or on a Dask cluster (``scheduler="tcp://..."``). The
reference curves are computed first (the engine tasks need them).

Layout of the output folder: see :mod:`cpr_sim.validation.report`.
"""

from __future__ import annotations

import logging
import math
import shutil
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..io import (ResultFileError, StaleResultError, check_fingerprint, fingerprint, read_json, remove_temporaries,
                  versions, write_json)
from ..parallel import connect_scheduler, map_tasks, one_blas_thread, worker_count
from .cases import ValidationCase, load_case
from .protocol import APPROACH_DELTA_DEG, approach_waypoints, closest_point, reference_state, sd_to_q, trace_curves

__all__ = ["Task", "plan_tasks", "run_validation", "write_json", "read_json"]

log = logging.getLogger("cpr_sim")


# --------------------------------------------------------------------------- files
# one writer and reader for the whole package (cpr_sim.io); re-exported here for the report and the CLI
__all__ += ["versions", "validation_fingerprint", "RESULT_PATHS"]

#: What a validation run writes into its folder (``--force`` removes exactly these before recomputing).
RESULT_PATHS = ("cases", "stable", "confusion", "videos", "reference", "stiffness.json", "summary.json",
                "manifest.json", "report.html", "report.md")


def validation_fingerprint(case: ValidationCase) -> dict:
    """Fingerprint of what a validation folder's results depend on: the case and the robot's content."""
    d = case.to_dict()
    for k in ("source", "robot_path", "name"):
        d.pop(k, None)
    fp = fingerprint(robot=case.robot(), case={"name": case.name, **d})
    fp["labels"]["case"] = f"case {case.name!r} ({case.source})"
    return fp


# --------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class Task:
    kind: str           # "curve" | "stable" | "confusion" | "stiffness" | "video"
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
        return True


def _curve_delta(curves: dict, reading: str, curve: str, sigma: float) -> float | None:
    for c in curves[reading][curve]:
        if abs(c["sigma_deg"] - sigma) < 1e-9:
            return c["delta_deg"]
    return None


def plan_tasks(case: ValidationCase, curves: dict) -> list[Task]:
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
        tl = _curve_delta(curves, case.torsion_reading, "TL", s)
        tlp = _curve_delta(curves, case.paper_reading, "TL", s)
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
    if case.stiffness_nb:
        tasks.append(Task("stiffness", "stiffness.json", {"nb": list(case.stiffness_nb)}))
    if case.video and "mujoco" in case.engines and case.t2a.count:
        tasks.append(Task("video", "videos/snap_t2a.json", {"sigma": case.t2a.sigmas_deg()[0]}))
    return tasks


def _engine(name: str):
    import importlib

    return importlib.import_module(f"cpr_sim.{name}")


def _event_for(curve: str, engine: str, history) -> Any:
    kinds = ("snap", "limit_point") if curve == "T2a" else ("out_of_plane", "bifurcation")
    evs = [e for e in history.events if e.kind in kinds]
    if curve == "TL":
        evs = [e for e in evs if e.kind == "out_of_plane" or "out of plane" in e.detail.lower()]
    return min(evs, key=lambda e: e.time_s) if evs else None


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


def _task_curve(case: ValidationCase, out: Path, curves: dict, a: dict) -> dict:
    from ..energy import build_rfrfr, solve_fgsp

    curve, k, s, eng = a["curve"], a["index"], a["sigma"], a["engine"]
    stem = f"{curve}_{k:02d}_{eng}"
    delta_c = _curve_delta(curves, case.torsion_reading, curve, s)
    base = {"curve": curve, "index": k, "engine": eng, "sigma_deg": s, "event": None, "q_t_deg": None,
            "p_t_m": None, "p_m_m": None, "e_q_deg": None, "e_p_mm": None, "e_m_mm": None, "e_q_paper_deg": None,
            "history": None}
    if delta_c is None:
        return {**base, "status": "failed", "message": f"the reference model predicts no {curve} at sigma = {s} deg",
                "ramp": None, "predicted_q_deg": None, "wall_s": 0.0}
    ramp = _ramp_for(case, curve, s, delta_c, eng)
    approach = approach_waypoints(s)
    robot = case.robot()
    t0 = time.perf_counter()
    settings = None
    if eng == "exudyn":  # the validation needs the limit point, not the dynamic jump after it
        from ..exudyn import ExudynSettings

        settings = ExudynSettings(dynamics_after_limit_point=False)
    hist = _engine(eng).run_ramp(robot, ramp, approach=approach, settings=settings, progress=False,
                                 checkpoint=out / "cases" / f"{stem}.npz")
    wall = time.perf_counter() - t0
    hist.save(out / "cases" / f"{stem}.npz")
    ev = _event_for(curve, eng, hist)
    res = {**base, "ramp": ramp.to_dict(), "predicted_q_deg": list(sd_to_q(s, delta_c)), "wall_s": wall,
           "history": f"cases/{stem}.npz", "engine_status": hist.status}
    if ev is None:
        return {**res, "status": "failed" if hist.status == "failed" else "no_event",
                "message": hist.message or f"no {curve} event on this ramp ({hist.status})"}
    q_exp, p_exp = np.array(ev.q_exp_deg), np.array(ev.p_exp_m)
    res.update(status="event", message=hist.message, event={"kind": ev.kind, "q_exp_deg": list(q_exp),
                                                            "p_exp_m": list(p_exp), "detail": ev.detail})
    cp = closest_point(curves[case.torsion_reading][curve], q_exp)
    if cp is not None:
        q_t, p_t, dist = cp
        res.update(q_t_deg=list(q_t), p_t_m=list(p_t), e_q_deg=dist, e_p_mm=1e3 * float(np.linalg.norm(p_exp - p_t)))
    cpp = closest_point(curves[case.paper_reading][curve], q_exp)
    if cpp is not None:
        res["e_q_paper_deg"] = cpp[2]
    if "identified" in curves:
        cpi = closest_point(curves["identified"][curve], q_exp)
        if cpi is not None:
            res["e_q_identified_deg"] = cpi[2]
    # p_m: the reference FGSP at q_exp, reached along the same path as the engine
    model = build_rfrfr(robot, variant=case.variant)
    start = solve_fgsp(model, np.radians(ramp.to_dict()["start_deg"]), waypoints=approach)
    pm = solve_fgsp(model, np.radians(q_exp), initial=start) if start.success else start
    if pm.success:
        res["p_m_m"] = list(pm.ee_position)
        res["e_m_mm"] = 1e3 * float(np.linalg.norm(p_exp - pm.ee_position))
    else:
        res["p_m_message"] = f"reference FGSP at q_exp failed (q_exp beyond the reference fold?): {pm.message}"
    return res


def _task_stable(case: ValidationCase, out: Path, curves: dict, a: dict) -> dict:
    from ..energy import build_rfrfr

    q = sd_to_q(a["sigma"], a["delta"])
    robot = case.robot()
    ref = reference_state(build_rfrfr(robot, variant=case.variant), q, a["sigma"])
    t0 = time.perf_counter()
    st = _engine(a["engine"]).settle(robot, np.radians(q), approach=approach_waypoints(a["sigma"]))
    res = {"index": a["index"], "engine": a["engine"], "q_deg": list(q), "sigma_deg": a["sigma"],
           "delta_deg": a["delta"], "converged": bool(st.converged), "message": st.message,
           "ee_engine_m": list(st.ee_position_m), "ee_reference_m": list(ref.ee_position) if ref.success else None,
           "reference_message": ref.message, "wall_s": time.perf_counter() - t0, "error_mm": None}
    if ref.success and st.converged:
        res["error_mm"] = 1e3 * float(np.linalg.norm(np.array(st.ee_position_m) - ref.ee_position))
    return res


def _engine_stability(engine: str, robot, q_deg, approach, threshold_m: float) -> tuple[bool | None, float, str]:
    """Perturbed (imperfect) engine at rest at q: does it stay at the in-plane equilibrium?"""
    q = np.radians(q_deg)
    if engine == "mujoco":
        st = _engine("mujoco").settle(robot, q, approach=approach)
        dz = abs(st.ee_position_m[2])
        stable = bool(st.converged and dz < threshold_m)
        return stable, dz, st.message
    from ..exudyn import build_robot
    from ..exudyn.ramp import reach
    from ..exudyn.stability import stability_eigenvalues

    model = build_robot(robot)
    _, ok, msg = reach(model, q, approach)
    if not ok:
        return None, math.nan, f"no static equilibrium reached: {msg}"
    dz = abs(float(model.ee_position()[2]))
    ev = stability_eigenvalues(model.mbs, out_of_plane_mask=model.out_of_plane_mask())
    return bool(ev.stable and dz < threshold_m), dz, f"lowest omega^2 {ev.lowest:.4g}, |dp_z| {dz * 1e3:.3f} mm"


def _task_confusion(case: ValidationCase, out: Path, curves: dict, a: dict) -> dict:
    from ..energy import analyse, build_rfrfr

    q = sd_to_q(a["sigma"], a["delta"])
    robot, paper = case.robot(), case.robot_paper()
    labels = {}
    for name, r, variant in (("planar", robot, "planar"), ("spatial", robot, "spatial"),
                             ("spatial_paper", paper, "spatial")):
        e = reference_state(build_rfrfr(r, variant=variant), q, a["sigma"])
        labels[name] = bool(analyse(e).stable) if e.success else None
    # approach along the opening at this sigma so the engine crosses TL slowly, as in the ramps
    approach = approach_waypoints(a["sigma"]) + [tuple(np.radians(sd_to_q(a["sigma"], max(APPROACH_DELTA_DEG,
                                                                                        a["delta"] - 20.0))))]
    t0 = time.perf_counter()
    stable, dz, msg = _engine_stability(a["engine"], robot, q, approach, case.out_of_plane_threshold_m)
    return {"index": a["index"], "engine": a["engine"], "q_deg": list(q), "sigma_deg": a["sigma"],
            "delta_deg": a["delta"], "region": a["region"], "reference_stable": labels, "engine_stable": stable,
            "delta_pz_mm": 1e3 * dz if math.isfinite(dz) else None, "status": "ok" if stable is not None else "failed",
            "message": msg, "wall_s": time.perf_counter() - t0}


def _task_stiffness(case: ValidationCase, out: Path, curves: dict, a: dict) -> dict:
    """Identify K of each chain in the detailed Exudyn model for several n_b; TL with each stiffness."""
    from ..chains import chain_stiffness
    from ..exudyn.identify import identified_robot_stiffness_table
    from .protocol import model_with_stiffness

    robot = case.robot()
    rows_raw = identified_robot_stiffness_table(robot, a["nb"])
    rows = []
    for r in rows_raw:
        n_rods = robot.chains.inner_rods if r["chain"] == "inner" else robot.chains.outer_rods
        eq15 = {}
        for reading in ("literal", "consistent", "with_rod_torsion"):
            k = chain_stiffness(robot.rods.youngs_modulus_pa, robot.rods.diameter_m, n_rods, int(r["n_b"]),
                                robot.chains.rod_spacing_m, robot.geometry.flexible_length_m, reading,
                                robot.rods.poisson_ratio)
            eq15[reading] = list(k.as_tuple())
        rows.append({"chain": r["chain"], "n_b": int(r["n_b"]), "identified": [r["K_x"], r["K_y"], r["K_z"]],
                     "eq15": eq15, "raw": r})
    # where the reference model puts TL on the symmetric opening (sigma = -90) with each stiffness
    nb0 = robot.chains.connecting_constraints
    tl = {}
    for reading in ("literal", "consistent", "with_rod_torsion"):
        rb = robot.replace({"chains.torsion_reading": reading})
        pts = trace_curves(rb, case.variant, [-90.0])["TL"]
        tl[reading] = pts[0].delta_deg if pts else None
    ident = {r["chain"]: tuple(r["identified"]) for r in rows if r["n_b"] == nb0}
    if {"inner", "outer"} <= set(ident):
        pts = trace_curves(robot, case.variant, [-90.0],
                           model=model_with_stiffness(robot, case.variant, ident))["TL"]
        tl["identified"] = pts[0].delta_deg if pts else None
    eng = [read_json(p) for p in sorted((out / "cases").glob("TL_*.json"))] if (out / "cases").is_dir() else []
    notes = [f"TL on the symmetric opening (sigma = -90 deg, n_b = {nb0}): the reference model puts it at "
             + ", ".join(f"delta = {v:.2f} deg ({k})" for k, v in tl.items() if v is not None)
             + "; the engines' measured TL events at sigma = -90 are listed in the TL table."]
    return {"rows": rows, "tl_delta_deg": tl, "notes": notes}


def _task_video(case: ValidationCase, out: Path, curves: dict, a: dict) -> dict:
    from ..mujoco import render_ramp

    s = a["sigma"]
    d = _curve_delta(curves, case.torsion_reading, "T2a", s)
    ramp = _ramp_for(case, "T2a", s, d, "mujoco")
    res = render_ramp(case.robot(), ramp, out / "videos" / "snap_t2a.mp4", approach=approach_waypoints(s),
                      progress=False)
    return {"video": "videos/snap_t2a.mp4", "stills": [str(Path(p).relative_to(out)) for p in res.stills],
            "frames": res.n_frames, "events": [e.to_dict() for e in res.history.events]}


_TASKS: dict[str, Callable] = {"curve": _task_curve, "stable": _task_stable, "confusion": _task_confusion,
                               "stiffness": _task_stiffness, "video": _task_video}


def execute(case_source: str, out_dir: str, task: Task, digest: str) -> str:
    """Run one task in this process and write its JSON (also on failure, with the message). Returns the key.

    ``digest``: the run's fingerprint, recorded in the task file. The
    result is written atomically, so an interrupted task leaves no file.
    """
    out = Path(out_dir)
    case = load_case(case_source)
    curves = read_json(out / "reference" / "curves.json", expect=dict)
    t0 = time.perf_counter()
    try:
        # one BLAS thread per task: tasks already run one per core, and OpenBLAS threading made the
        # small dense solves of the Exudyn eigenvalue path ~100x slower on this 2-core machine
        with one_blas_thread():
            res = _TASKS[task.kind](case, out, curves, task.args)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: BLE001 - an engine failing on one configuration is recorded, not dropped
        res = {**task.args, "status": "failed", "message": f"{type(exc).__name__}: {exc}",
               "traceback": traceback.format_exc(limit=6), "wall_s": time.perf_counter() - t0}
    write_json(out / task.key, {**res, "fingerprint": digest})
    return task.key



# --------------------------------------------------------------------------- the run
def _curves(case: ValidationCase, out: Path, progress: bool, digest: str) -> dict:
    path = out / "reference" / "curves.json"
    if path.is_file():
        try:
            data = read_json(path, expect=dict)
        except ResultFileError as exc:
            log.warning("%s; recomputing the reference curves", exc)
        else:
            if data.get("fingerprint") == digest:
                return data
            log.warning("%s: reference curves of other inputs or incomplete; recomputing them", path)
    sig = set(np.round(np.arange(-90.0, 90.0 + 1e-9, case.curve_step_deg), 9).tolist())
    sig |= set(case.t2a.sigmas_deg()) | set(case.tl.sigmas_deg()) | set(case.confusion_sigma_deg)
    sig = sorted(s for s in sig if -90.0 <= s <= 90.0)
    curves = {}
    for reading, robot in ((case.torsion_reading, case.robot()), (case.paper_reading, case.robot_paper())):
        if reading in curves:
            continue
        tr = trace_curves(robot, case.variant, sig, progress=progress)
        curves[reading] = {k: [p.to_dict() for p in v] for k, v in tr.items()}
    if "exudyn" in case.engines:
        # the same curves with each chain's stiffness identified from the detailed Exudyn chain (section 7)
        from ..exudyn.identify import identify_chain_stiffness
        from .protocol import model_with_stiffness

        robot = case.robot()
        ident = {c: identify_chain_stiffness(robot, c).identified.as_tuple() for c in ("inner", "outer")}
        tr = trace_curves(robot, case.variant, sig, progress=progress,
                          model=model_with_stiffness(robot, case.variant, ident))
        curves["identified"] = {k: [p.to_dict() for p in v] for k, v in tr.items()}
        write_json(out / "reference" / "identified_stiffness.json",
                   {"chains_nm2": {k: list(v) for k, v in ident.items()},
                    "note": "(K_x, K_y, K_z) of one chain of the detailed Exudyn model (cpr_sim.exudyn.identify), "
                            "used for the 'identified' curves", "fingerprint": digest})
    curves["fingerprint"] = digest       # last key: the report takes the first key as the primary reading
    write_json(path, curves)
    return curves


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
                   scheduler_timeout_s: float = 10.0) -> dict:
    """Run (or resume) ``case`` into ``out_dir``; returns the summary (also written as summary.json).

    Results in ``out_dir`` are reused only if they were made from the same
    inputs (:func:`validation_fingerprint`); a folder of other inputs is
    refused with :class:`~cpr_sim.io.StaleResultError` unless ``force``
    (then its results are removed and recomputed). ``scheduler``: a Dask
    address (connected within ``scheduler_timeout_s``, before any work) or
    a ``dask.distributed.Client``. Interrupts (KeyboardInterrupt) stop the
    worker processes at once; finished tasks are kept.
    """
    from tqdm import tqdm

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
        manifest = {"command": command or " ".join(sys.argv), "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
                    "case": case.to_dict(), "engines": list(case.engines),
                    "robot": {"name": robot.name, "path": str(case.robot_path),
                              "parameters": [list(r) for r in robot.parameter_table()]},
                    "versions": versions(),
                    "reference": {"variant": case.variant, "torsion_reading": case.torsion_reading,
                                  "paper_reading": case.paper_reading},
                    "fingerprint": fp}
        write_json(out / "manifest.json", manifest)
        digest = fp["digest"]
        curves = _curves(case, out, progress, digest)
        tasks = plan_tasks(case, curves)
        todo = [t for t in tasks if not t.done(out, digest, force=force)]
        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=f"validation ({case.name})",
                   unit="task", disable=not progress)
        src = str(Path(case.source).absolute())
        items = [(src, str(out), t, digest) for t in todo]
        if client is not None:
            executor = client.get_executor(pure=False)
        elif n_jobs > 1 and len(todo) > 1:
            executor = min(n_jobs, len(todo))
        else:
            executor = "serial"
        map_tasks(execute, items, executor, star=True, on_result=lambda i, r: bar.update(1))
        bar.close()
    finally:
        if own_client is not None:
            own_client.close()
    summary = summarize(out, case)
    summary["wall_time_s_this_run"] = time.perf_counter() - t0
    write_json(out / "summary.json", summary)
    return summary
