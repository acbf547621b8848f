"""Where a 2-process flood's time goes (issue 16 point 2), against a 1-process flood in the same round.

Each round floods the spatial JS map of ``--grid`` nodes per axis on this process, then on a started
``flood_pool(2)`` (the pool is started once, before the rounds, so its start-up is not timed), and prints
one JSON line: both walls and their ratio; this process's CPU time in the pooled flood (all its threads,
and its own thread alone); the workers' CPU time (from ``/proc/<pid>/stat``) and its cost per node against
the 1-process flood's CPU per node; the share of the pooled flood's time its processes spent solving.

A workers' CPU per node equal to the 1-process one means the two processes solved a node as fast as one
alone in that round; then the ratio shows what the flood's own structure gives.

    .venv/bin/python benchmarks/flood_split.py [--grid 200] [--rounds 3]

Linux only (``/proc``); nothing is written.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grid", type=int, default=200, help="nodes per axis of the JS map (default 200)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3)")
    args = ap.parse_args()

    import numpy as np

    from cpr_sim.energy import build_model, solve_fgsp
    from cpr_sim.maps.flood import FloodSettings, default_grid, flood, flood_pool
    from cpr_sim.params import load_robot

    model = build_model(load_robot(), variant="spatial")
    solve_fgsp(model, np.radians([-40.0, -140.0]))          # the kernels loaded, as compute_map's seed check does
    grid = default_grid("js", args.grid)
    settings = FloodSettings(progress=False)
    pool = flood_pool(2)
    while not pool.ready():
        time.sleep(0.05)
    print(json.dumps({"cores": os.cpu_count(), "load": os.getloadavg()}), flush=True)
    try:
        for r in range(args.rounds):
            c0, t0 = time.process_time(), time.perf_counter()
            one = flood(model, grid, settings=settings)
            wall1, cpu1 = time.perf_counter() - t0, time.process_time() - c0
            n = int(one.arrays["solved"].sum())
            pids = pool.pids()
            w0 = [cpu_seconds(p) for p in pids]
            c0, t0, m0 = time.process_time(), time.perf_counter(), time.thread_time()
            two = flood(model, grid, settings=settings, pool=pool)
            wall2 = time.perf_counter() - t0
            parent, main_thread = time.process_time() - c0, time.thread_time() - m0
            workers = [cpu_seconds(p) - a for p, a in zip(pids, w0)]
            prof = two.meta["flood_profile"]
            print(json.dumps({
                "round": r + 1, "nodes": n, "wall_1proc_s": round(wall1, 2), "wall_2proc_s": round(wall2, 2),
                "ratio": round(wall1 / wall2, 3), "cpu_per_node_1proc_ms": round(1e3 * cpu1 / n, 3),
                "workers_cpu_per_node_ms": round(1e3 * sum(workers) / n, 3),
                "workers_over_1proc": round(sum(workers) / cpu1, 3), "this_process_cpu_s": round(parent, 2),
                "its_own_thread_s": round(main_thread, 2), "workers_cpu_s": [round(x, 2) for x in workers],
                "solving_share": round(prof["busy_s"] / (2 * wall2), 4), "load": os.getloadavg()[0]}), flush=True)
    finally:
        pool.close()


if __name__ == "__main__":
    main()
