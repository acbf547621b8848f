"""TL on the symmetric opening (sigma = -90 deg) against n_b: the reference model, Exudyn and MuJoCo.

The design sweep's claim (more spacers remove TL, paper Fig. 15) checked by the detailed models: for each
n_b the reference's TL (traced, ``trace_curves``) and each engine's TL crossing along a static / quasi-static
ramp over delta from (TL_ref - 8) to (TL_ref + 10) deg (or 150 -> 185 deg where the reference predicts none),
1 step per degree. One JSON line per (n_b, engine) in OUT (resumable: finished lines are skipped).

    .venv/bin/python scripts/nb_sweep_engines.py OUT.jsonl [--nb 4 8 16 32 50 64] [--engines reference exudyn]
"""

from __future__ import annotations

import argparse
import json
import math
import re
import time
from pathlib import Path


def tl_row(item: tuple[int, str]) -> dict:
    nb, engine = item
    from cpr_sim.energy.curves import trace_curves
    from cpr_sim.params import load_robot
    from cpr_sim.paths import approach_waypoints, sd_to_q
    from cpr_sim.ramps import Ramp

    robot = load_robot().replace({"chains.connecting_constraints": nb})
    t0 = time.perf_counter()
    tl = trace_curves(robot, "spatial", [-90.0])["TL"]
    ref = tl[0].delta_deg if tl else None
    if engine == "reference":
        return {"n_b": nb, "engine": engine, "tl_delta_deg": ref, "wall_s": time.perf_counter() - t0}
    lo, hi = (ref - 8.0, min(ref + 10.0, 185.0)) if ref is not None else (150.0, 185.0)
    ramp = Ramp.from_degrees(sd_to_q(-90.0, lo), sd_to_q(-90.0, hi), 2.0, steps=int(round(hi - lo)))
    t0 = time.perf_counter()
    if engine == "exudyn":
        from cpr_sim.exudyn import run_ramp

        h = run_ramp(robot, ramp, approach=approach_waypoints(-90.0), progress=False, record_state=False)
    else:
        from cpr_sim.mujoco.quasistatic import run_quasistatic_ramp

        h = run_quasistatic_ramp(robot, ramp, approach=approach_waypoints(-90.0), record_state=False)
    ev = next((e for e in h.events if e.kind == "bifurcation"), None)
    delta = None
    if ev is not None:
        m = re.search(r"linear zero crossing at q = \(([-\d.]+), ([-\d.]+)\)", ev.detail or "")
        q = (float(m.group(1)), float(m.group(2))) if m else ev.q_exp_deg
        delta = 0.5 * (q[0] - q[1])
    return {"n_b": nb, "engine": engine, "tl_delta_deg": delta, "reference_tl_delta_deg": ref,
            "status": h.status, "message": h.message[:200], "wall_s": time.perf_counter() - t0}


def main() -> None:
    from cpr_sim.parallel import map_tasks

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--nb", type=int, nargs="+", default=[4, 8, 16, 32, 50, 64])
    ap.add_argument("--engines", nargs="+", default=["reference", "exudyn"])
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    done = set()
    if a.out.is_file():
        for line in a.out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["n_b"], r["engine"]))
    items = [(nb, e) for nb in a.nb for e in a.engines if (nb, e) not in done]

    def write(_i, row):
        with a.out.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(row, flush=True)

    map_tasks(tl_row, items, a.jobs, on_result=write)


if __name__ == "__main__":
    main()
