"""MuJoCo's linearised TL crossing on the symmetric opening against the rod discretisation (issue 11).

For each level (node layout, nodes per span, time step) a quasi-static in-plane ramp
(:func:`cpr_sim.mujoco.quasistatic.run_quasistatic_ramp`) at sigma = -90 deg over delta from LO to HI
(1 step per degree, the crossing bisected to the settings' 0.02 deg) gives delta at the linear zero crossing
of the lowest out-of-plane omega^2; beside it the reference model's TL (traced, ``trace_curves``) on the same
robot. One JSON line per level in OUT (resumable: finished levels are skipped), with the ramp's wall time,
the process's CPU time, the core count and the load average.

    .venv/bin/python scripts/mujoco_tl_convergence.py OUT.jsonl [--layouts centred gauss_legendre]
        [--nodes 2 3 4 5 6] [--dt 0.01] [--lo 171] [--hi 175] [--jobs 1]

The README's symmetric ramp (``cpr-sim ramp --engine mujoco --from -50 -130 --to 90 -270``) is this
opening: q = (-90 + delta, -90 - delta).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import time
from pathlib import Path


def tl_level(item: tuple[str, int, float, float, float]) -> dict:
    """One level: (layout, nodes per span, time step, delta from, delta to) -> its JSON row."""
    layout, nodes, dt, lo, hi = item
    from cpr_sim.mujoco import MujocoSettings
    from cpr_sim.mujoco.quasistatic import run_quasistatic_ramp
    from cpr_sim.params import load_robot
    from cpr_sim.paths import approach_waypoints, sd_to_q
    from cpr_sim.ramps import Ramp

    robot = load_robot()
    st = MujocoSettings(segments_per_span=nodes, node_layout=layout, timestep_s=dt,
                        record_interval_s=max(dt, MujocoSettings().record_interval_s))
    ramp = Ramp.from_degrees(sd_to_q(-90.0, lo), sd_to_q(-90.0, hi), 2.0, steps=max(1, int(round(hi - lo))))
    t0, c0 = time.perf_counter(), time.process_time()
    h = run_quasistatic_ramp(robot, ramp, approach=approach_waypoints(-90.0), settings=st, record_state=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ev = next((e for e in h.events if e.kind.value == "bifurcation" and e.out_of_plane), None)
    delta = None
    if ev is not None:
        m = re.search(r"linear zero crossing at q = \(([-\d.]+), ([-\d.]+)\)", ev.detail or "")
        q = (float(m.group(1)), float(m.group(2))) if m else ev.q_exp_deg
        delta = 0.5 * (q[0] - q[1])
    return {"layout": layout, "nodes_per_span": nodes, "timestep_s": dt, "tl_delta_deg": delta,
            "status": h.status, "evaluations": h.metadata.get("evaluations"), "wall_s": round(wall, 2),
            "cpu_s": round(cpu, 2), "cores": os.cpu_count(), "load_average": round(os.getloadavg()[0], 2),
            "message": h.message[:240]}


def reference_tl() -> dict:
    """The reference model's TL on the opening sigma = -90 deg (the default robot)."""
    from cpr_sim.energy.curves import trace_curves
    from cpr_sim.params import load_robot

    tl = trace_curves(load_robot(), "spatial", [-90.0])["TL"]
    return {"layout": "reference", "tl_delta_deg": tl[0].delta_deg if tl else None}


def main() -> None:
    from cpr_sim.parallel import map_tasks

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--layouts", nargs="+", default=["centred", "gauss_legendre"])
    ap.add_argument("--nodes", type=int, nargs="+", default=[2, 3, 4, 5, 6])
    ap.add_argument("--dt", type=float, nargs="+", default=[0.01])
    ap.add_argument("--lo", type=float, default=171.0)
    ap.add_argument("--hi", type=float, default=175.0)
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args()
    done = set()
    if a.out.is_file():
        for line in a.out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["layout"], r.get("nodes_per_span"), r.get("timestep_s")))

    def write(_i, row):
        with a.out.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(row, flush=True)

    if ("reference", None, None) not in done:
        write(0, reference_tl())
    items = [(lay, n, dt, a.lo, a.hi) for lay in a.layouts for dt in a.dt for n in a.nodes
             if (lay, n, dt) not in done and not (lay == "gauss_legendre" and n <= 2)]   # identical layouts for n <= 2
    if not all(math.isfinite(x) for x in (a.lo, a.hi)) or a.hi <= a.lo:
        raise SystemExit("mujoco_tl_convergence: need finite --lo < --hi")
    map_tasks(tl_level, items, a.jobs, on_result=write)


if __name__ == "__main__":
    main()
