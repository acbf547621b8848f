"""Exudyn static ramps of the validation, new code against old: the same crossings and eigenvalues?

Run (``--old``: a checkout of the code to compare with, e.g. a ``git worktree``)::

    .venv/bin/python benchmarks/compare_exudyn_ramps.py --old ../old_checkout [--case quick]
        [--steps-per-deg 2] [--out benchmarks/exudyn_ramps.json]

The ramps are those the validation case runs for Exudyn (``cpr_sim.validation``: around the
reference model's T2a and TL at each of the case's sigmas, from its start offset to its end
offset, along the validation's approach, without the dynamic run after a limit point), with the
case's static step count per degree of delta unless ``--steps-per-deg`` is given. Each version
runs every ramp in its own process. Compared: the T2a limit point (last accepted static state),
the linear zero crossing of the lowest out-of-plane ω² (TL) and of the lowest in-plane ω², in
degrees of delta, and the lowest / in-plane / out-of-plane ω² of the rows both versions share
(same path fraction): largest relative and absolute difference, the latter also over the largest
|ω²| of the ramp (the relative one is large only where ω² crosses zero), and sign agreement. Also the wall time of each
ramp. One JSON record to stdout and ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def ramps_of(case_name: str, steps_per_deg: float | None) -> list[dict]:
    """The validation's Exudyn ramps of ``case_name`` (reference crossings traced here, new code)."""
    from cpr_sim.energy.curves import trace_curves
    from cpr_sim.validation.cases import load_case

    case = load_case(case_name)
    sig = sorted(set(case.t2a.sigmas_deg()) | set(case.tl.sigmas_deg()))
    curves = trace_curves(case.robot(), case.variant, sig)
    out = []
    for curve, spec in (("T2a", case.t2a), ("TL", case.tl)):
        at = {round(p.sigma_deg, 9): p.delta_deg for p in curves[curve]}
        for s in spec.sigmas_deg():
            dc = at.get(round(s, 9))
            if dc is None:
                continue
            if curve == "T2a":
                d0, d1 = dc + spec.start_offset_deg, dc - spec.end_offset_deg
            else:
                d0, d1 = dc - spec.start_offset_deg, min(dc + spec.end_offset_deg, 179.5)
            per_deg = spec.steps_per_deg if steps_per_deg is None else steps_per_deg
            out.append({"curve": curve, "sigma": s, "delta_from": d0, "delta_to": d1,
                        "steps": max(4, math.ceil(abs(d1 - d0) * per_deg)), "rate": spec.rate_deg_per_s})
    return out


def child(spec: dict, case_name: str) -> dict:
    """Run one ramp with the cpr_sim on sys.path."""
    import numpy as np

    from cpr_sim.exudyn import ExudynSettings, run_ramp
    from cpr_sim.paths import approach_waypoints, sd_to_q
    from cpr_sim.ramps import Ramp
    from cpr_sim.validation.cases import load_case

    case = load_case(case_name)
    ramp = Ramp.from_degrees(sd_to_q(spec["sigma"], spec["delta_from"]), sd_to_q(spec["sigma"], spec["delta_to"]),
                             spec["rate"], steps=spec["steps"], hold_s=1.0, dwell_s=0.0)
    t0 = time.perf_counter()
    h = run_ramp(case.robot(), ramp, approach=approach_waypoints(spec["sigma"]),
                 settings=ExudynSettings(dynamics_after_limit_point=False), progress=False, record_state=False)
    wall = time.perf_counter() - t0
    static = np.asarray(h["phase"]) == 0
    q = np.degrees(np.asarray(h["q_a_rad"]))[static]
    return {"status": h.status, "message": h.message, "wall_s": wall,
            "events": [{"kind": e.kind, "q_deg": list(e.q_exp_deg), "detail": e.detail} for e in h.events],
            "load_step": np.asarray(h["load_step"])[static].tolist(), "delta_deg": (0.5 * (q[:, 0] - q[:, 1])).tolist(),
            "lowest": np.asarray(h["lowest_eigenvalue"])[static].tolist(),
            "lowest_in_plane": np.asarray(h["lowest_in_plane_eigenvalue"])[static].tolist(),
            "lowest_out_of_plane": np.asarray(h["lowest_out_of_plane_eigenvalue"])[static].tolist()}


def _run(code: Path, spec: dict, case_name: str) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(code)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", json.dumps(spec), "--case",
                          case_name], env=env, cwd=str(code), capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"compare_exudyn_ramps: the child for {code} failed:\n{out.stderr.strip()[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _crossing(delta: list[float], values: list[float]) -> float | None:
    """Delta (deg) of the first sign change of ``values`` (linear interpolation between the two rows)."""
    for i in range(len(values) - 1):
        a, b = values[i], values[i + 1]
        if math.isfinite(a) and math.isfinite(b) and a > 0 >= b:
            return delta[i] + a / (a - b) * (delta[i + 1] - delta[i])
    return None


def _limit(run: dict) -> float | None:
    ev = [e for e in run["events"] if e["kind"] == "limit_point"]
    return 0.5 * (ev[0]["q_deg"][0] - ev[0]["q_deg"][1]) if ev else None


def _diff(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else abs(a - b)


def compare(old: dict, new: dict) -> dict:
    res = {"status": [old["status"], new["status"]], "wall_s": [old["wall_s"], new["wall_s"]],
           "rows": [len(old["load_step"]), len(new["load_step"])]}
    for name, f in (("limit_point_delta_deg", _limit),
                    ("tl_crossing_delta_deg", lambda r: _crossing(r["delta_deg"], r["lowest_out_of_plane"])),
                    ("in_plane_crossing_delta_deg", lambda r: _crossing(r["delta_deg"], r["lowest_in_plane"]))):
        a, b = f(old), f(new)
        res[name] = {"old": a, "new": b, "abs_diff": _diff(a, b)}
    common = sorted(set(round(x, 12) for x in old["load_step"]) & set(round(x, 12) for x in new["load_step"]))
    idx_o = {round(x, 12): i for i, x in enumerate(old["load_step"])}
    idx_n = {round(x, 12): i for i, x in enumerate(new["load_step"])}
    for key in ("lowest", "lowest_in_plane", "lowest_out_of_plane"):
        rel, dif, same = 0.0, 0.0, True
        scale = max((abs(v) for v in old[key] if math.isfinite(v)), default=1.0)
        for f in common:
            x, y = old[key][idx_o[f]], new[key][idx_n[f]]
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            rel = max(rel, abs(y - x) / abs(x))
            dif = max(dif, abs(y - x))
            same &= (x > 0) == (y > 0)
        res[key] = {"max_rel_diff": rel, "max_abs_diff": dif, "max_diff_over_ramp_max": dif / scale,
                    "same_sign": same, "common_rows": len(common)}
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old", type=Path, required=False)
    ap.add_argument("--case", default="quick")
    ap.add_argument("--steps-per-deg", type=float, default=None)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(json.loads(args.child), args.case)))
        return 0
    if args.old is None:
        ap.error("--old is required")
    load_before = os.getloadavg()
    specs = ramps_of(args.case, args.steps_per_deg)
    results = []
    for spec in specs:
        old = _run(args.old.resolve(), spec, args.case)
        new = _run(REPO, spec, args.case)
        results.append({"ramp": spec, **compare(old, new)})
    worst = {k: max((r[k]["abs_diff"] or 0.0) for r in results)
             for k in ("limit_point_delta_deg", "tl_crossing_delta_deg", "in_plane_crossing_delta_deg")}
    for k in ("lowest", "lowest_in_plane", "lowest_out_of_plane"):
        worst[k] = {m: max(r[k][m] for r in results) for m in ("max_rel_diff", "max_abs_diff",
                                                                 "max_diff_over_ramp_max")}
    worst["same_sign"] = all(r[k]["same_sign"] for r in results for k in ("lowest", "lowest_in_plane",
                                                                          "lowest_out_of_plane"))
    wall = [sum(r["wall_s"][i] for r in results) for i in (0, 1)]
    record = {"command": " ".join([Path(sys.executable).name, *sys.argv]), "cpus": os.cpu_count(),
              "load_average_before": load_before, "load_average_after": os.getloadavg(), "case": args.case,
              "steps_per_deg": args.steps_per_deg, "worst": worst, "wall_s_old_new": wall,
              "wall_new_over_old": wall[1] / wall[0], "ramps": results}
    text = json.dumps(record, indent=2)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
