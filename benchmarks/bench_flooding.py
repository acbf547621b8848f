"""Flood throughput: nodes per second for JS and WS floods, planar and spatial, on 1 and 2 processes.

Each case floods an n × n window of the default grid's step (200 nodes over
the default range: 2.41° in the JS, 6 mm in the WS) placed inside the
workspace, so every node is a regular warm-started solve + analysis. The
number reported is attempted nodes / wall time of the flood (boundary
location is timed separately in ``--full``).

    .venv/bin/python benchmarks/bench_flooding.py            # the 8 window cases
    .venv/bin/python benchmarks/bench_flooding.py --full     # + the 200 x 200 spatial JS map, 3 runs (flood target <= 30 s)

Writes ``benchmarks/flooding.json`` (and prints a table).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from cpr_sim.energy import build_model
from cpr_sim.maps.flood import FloodSettings, Grid, default_grid, flood
from cpr_sim.maps.files import library_versions
from cpr_sim.params import load_robot


def window(space: str, n: int) -> tuple[Grid, np.ndarray]:
    full = default_grid(space, 200)
    h = full.step
    if space == "js":
        c = np.radians([-70.0, -150.0])     # inside the JS, away from T1 and TL
    else:
        c = np.array([0.0, -0.42])          # stable ring of the spatial WS
    lo = c - 0.5 * (n - 1) * h
    return Grid.uniform(space, lo, lo + (n - 1) * h, n), c


def run_case(model, space, n, workers):
    g, seed = window(space, n)
    t = time.perf_counter()
    st = flood(model, g, seed=seed, settings=FloodSettings(progress=False), workers=workers)
    dt = time.perf_counter() - t
    return {"space": space, "variant": model.variant, "workers": workers, "grid": list(g.shape),
            "attempted": st.n_attempted, "solved": st.n_solved, "seconds": dt, "nodes_per_s": st.n_attempted / dt}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=40, help="window nodes per axis (default 40)")
    p.add_argument("--full", action="store_true", help="also the full 200 x 200 spatial JS map")
    p.add_argument("--repeats", type=int, default=3,
                   help="runs of the full map (default 3; the median run is reported, all flood times listed)")
    p.add_argument("--out", type=Path, default=Path(__file__).with_name("flooding.json"))
    args = p.parse_args(argv)
    robot = load_robot()
    models = {v: build_model(robot, variant=v) for v in ("planar", "spatial")}
    # warm up numba caches in this process
    for m in models.values():
        run_case(m, "ws", 3, 1)
    rows = []
    for v, m in models.items():
        for space in ("js", "ws"):
            for w in (1, 2):
                r = run_case(m, space, args.n, w)
                rows.append(r)
                print(f"{v:8s} {space.upper()}  {w} proc  {r['attempted']:6d} nodes  {r['seconds']:7.2f} s  "
                      f"{r['nodes_per_s']:7.1f} nodes/s", flush=True)
    full = None
    if args.full:
        from cpr_sim.maps.pipeline import compute_map

        g = default_grid("js", 200)
        runs = []
        for _ in range(max(1, args.repeats)):
            t = time.perf_counter()
            mp = compute_map(models["spatial"], g, workers=2, settings=FloodSettings(progress=False))
            runs.append((mp.meta["timings"]["flood"], time.perf_counter() - t, mp))
        runs.sort(key=lambda r: r[0])
        _, total, mp = runs[len(runs) // 2]
        tm = mp.meta["timings"]
        sm = mp.state.meta
        full = {"grid": [200, 200], "workers": 2, "flood_s": tm["flood"], "seam_check_s": tm.get("seam_check"),
                "flood_and_seams_s": tm["flood"] + tm.get("seam_check", 0.0),
                "flood_s_all_runs": [r[0] for r in runs],
                "levels": sm.get("levels"),
                "boundaries_s": tm.get("boundaries"), "crossings": tm.get("crossings"), "seams": tm.get("seams"),
                "total_s": total, "attempted": mp.state.n_attempted, "solved": mp.state.n_solved,
                "curves": {k: len(v) for k, v in mp.curves.items()}}
        print(f"200 x 200 spatial JS, median of {len(runs)} runs: flood {tm['flood']:.1f} s "
              f"(all: {', '.join(f'{r[0]:.1f}' for r in runs)} s; {mp.state.n_attempted} nodes, {sm.get('levels')} "
              f"levels), seam check {tm.get('seam_check', 0):.1f} s, boundaries "
              f"{tm.get('boundaries', 0):.1f} s ({tm.get('crossings')} crossings), total {total:.1f} s")
    import os

    # other jobs on a shared machine slow every case: the load average is recorded with the numbers
    args.out.write_text(json.dumps({"cases": rows, "full_200_spatial_js": full, "versions": library_versions(),
                                    "load_average_at_end": os.getloadavg(), "command": " ".join(sys.argv)},
                                   indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
