"""How well can two processes share the levels of the 200 x 200 spatial JS flood? A simulation from measured node times.

A one-process flood records every node's solve time (``flood(on_level=...)``); the levels are then replayed
for ``--processes`` workers that take chunks as they become free, with ``--overhead`` seconds per chunk
(0.33 ms measured for a local process pool, 6-8 ms for a local Dask cluster: ``benchmarks/NOTES.md``).
Printed: the busy fraction of the workers in the levels they solve and the whole flood's speed-up, for the
chunking rules compared when the flood's was chosen. Free of machine load: only the node times are measured
(on one process), the schedule is exact arithmetic.

    python benchmarks/sim_flood_schedule.py [--grid 200] [--processes 2] [--save times.npz | --load times.npz]
    python benchmarks/sim_flood_schedule.py --pool     # what a chunk and a pool start cost (the overheads above)

``--pool`` measures, instead: the round-trip cost of a chunk (a 20 kB array there and back, 14 per round as in
a level, 50 rounds) for local worker processes and for a local Dask cluster of two one-thread workers, and
how long a flood pool takes to be ready: forked from its fork server, and (for comparison) spawned workers
that each import and load the kernels.
"""

from __future__ import annotations

import argparse
import heapq
import os
import sys
import time
from pathlib import Path

import numpy as np

SMALL = 16      # levels with fewer targets are solved in the parent (cpr_sim.maps.flood)


def record(grid_n: int) -> list[np.ndarray]:
    from cpr_sim.energy import build_model
    from cpr_sim.maps.flood import FloodSettings, default_grid, flood
    from cpr_sim.params import load_robot

    model = build_model(load_robot(), variant="spatial")
    levels: list[np.ndarray] = []
    flood(model, default_grid("js", grid_n), settings=FloodSettings(progress=False),
          on_level=lambda info: levels.append(info["node_seconds"].copy()))
    return levels


def guided(order: np.ndarray, n_procs: int, div: int = 2, smallest: int = 2) -> list[np.ndarray]:
    out, pos = [], 0
    while pos < order.size:
        size = max(smallest, -(-(order.size - pos) // (div * n_procs)))
        out.append(order[pos:pos + size])
        pos += size
    return out


def makespan(times: np.ndarray, chunks: list[np.ndarray], n_procs: int, overhead: float) -> float:
    free = [0.0] * n_procs
    for ch in chunks:                      # each chunk to the worker that is free first
        t = heapq.heappop(free)
        heapq.heappush(free, t + overhead + float(times[ch].sum()))
    return max(free)


RULES = {
    "guided, shuffled (the flood's rule)": lambda t, n, lv: guided(np.random.default_rng(lv).permutation(t.size), n),
    "guided, slowest first (an oracle)": lambda t, n, lv: guided(np.argsort(-t, kind="stable"), n),
    "one interleaved chunk per process": lambda t, n, lv: [np.arange(k, t.size, n) for k in range(n)],
    "one shuffled chunk per process": lambda t, n, lv: np.array_split(np.random.default_rng(lv).permutation(t.size),
                                                                      n),
    "two shuffled chunks per process": lambda t, n, lv: np.array_split(
        np.random.default_rng(lv).permutation(t.size), 2 * n),
}


def _double(a):
    return a * 2


def measure_pool(n_procs: int) -> None:
    from cpr_sim.maps.flood import flood_pool, warm_worker
    from cpr_sim.parallel import WorkerPool

    arr = np.random.default_rng(0).random(20000 // 8)
    with WorkerPool(n_procs) as pool:
        pool.map(_double, [(arr,)] * 4, star=True)
        t = time.perf_counter()
        for _ in range(50):
            pool.map(_double, [(arr,)] * 14, star=True)
        print(f"local processes: {1e3 * (time.perf_counter() - t) / (50 * 14):.2f} ms per chunk")
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=n_procs, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            Client(c) as client:
        client.wait_for_workers(n_procs)
        pool = WorkerPool(client=client)
        pool.map(_double, [(arr,)] * 4, star=True)
        t = time.perf_counter()
        for _ in range(20):
            pool.map(_double, [(arr,)] * 14, star=True)
        per14 = (time.perf_counter() - t) / (20 * 14)
        t = time.perf_counter()
        for _ in range(20):
            pool.map(_double, [(arr,)] * n_procs, star=True)
        print(f"local Dask cluster: {1e3 * per14:.2f} ms per chunk at 14 per round, "
              f"{1e3 * (time.perf_counter() - t) / 20:.1f} ms per round of {n_procs}")
    for name, make in (("fork server (the flood's pool)", lambda: flood_pool(n_procs)),
                       ("spawned, each warming itself", lambda: WorkerPool(n_procs, warm=warm_worker))):
        t = time.perf_counter()
        pool = make()
        while not pool.ready():
            time.sleep(0.01)
        print(f"pool of {n_procs}, {name}: ready after {time.perf_counter() - t:.2f} s")
        pool.close()
    print(f"load average {os.getloadavg()[0]:.2f}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grid", type=int, default=200)
    p.add_argument("--processes", type=int, default=2)
    p.add_argument("--overhead", type=float, nargs="+", default=[0.33e-3, 7e-3], help="seconds per chunk")
    p.add_argument("--save", type=Path, default=None, help="keep the recorded node times in this .npz")
    p.add_argument("--load", type=Path, default=None, help="replay node times saved with --save")
    p.add_argument("--pool", action="store_true", help="measure the chunk and start-up costs instead")
    args = p.parse_args(argv)
    if args.pool:
        measure_pool(args.processes)
        return 0
    if args.load is not None:
        d = np.load(args.load)
        levels = [d[k] for k in sorted(d.files, key=lambda k: int(k))]
    else:
        load0, t0 = os.getloadavg(), time.perf_counter()
        levels = record(args.grid)
        print(f"recorded {sum(map(len, levels))} node times in {time.perf_counter() - t0:.1f} s "
              f"(load average {load0[0]:.2f} -> {os.getloadavg()[0]:.2f})")
        if args.save is not None:
            np.savez(args.save, **{str(k): v for k, v in enumerate(levels)})
    n = args.processes
    total = sum(float(t.sum()) for t in levels)
    serial = sum(float(t.sum()) for t in levels if t.size < SMALL)
    print(f"{len(levels)} levels, {total:.2f} s of node solves ({serial:.2f} s in levels under {SMALL} nodes, "
          f"solved by the parent)")
    for ov in args.overhead:
        for name, rule in RULES.items():
            par = sum(makespan(t, rule(t, n, lv + 1), n, ov) for lv, t in enumerate(levels) if t.size >= SMALL)
            busy = (total - serial) / (n * par)
            print(f"  {ov * 1e3:5.2f} ms per chunk, {name:38s}: workers {100 * busy:5.1f} % busy, "
                  f"speed-up {total / (serial + par):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
