"""Where a flood on a local 2-worker Dask cluster spends its time (untimed profile, not a ratio benchmark).

    .venv/bin/python benchmarks/profile_dask_flood.py [--grid 200] [--workers 2]

Runs the 200 x 200 spatial JS flood on a ``LocalCluster`` of one-thread worker processes (scheduler and client
in this process, as ``bench_flooding.py``'s ``dask2`` case) and prints its wall time, this process's CPU time
(the scheduler's and the client's work, which shares the cores with the workers), the flood's own profile
(``flood_profile``: build / merge time, the summed chunk times) and, over the levels sent to the workers,
their wall time against the summed node solve times (what the level barriers and round trips add). Compare
the node times with a local pool's (``bench_flooding.py``, ``flood_profile``). Nothing is written.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grid", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    import cpr_sim.maps.flood as F
    from cpr_sim.energy import build_model
    from cpr_sim.params import load_robot

    model = build_model(load_robot(), variant="spatial")
    load0 = os.getloadavg()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            Client(cl) as client:
        client.wait_for_workers(args.workers)
        pool = F.flood_pool(args.workers, client=client)
        levels = []
        t, c = time.perf_counter(), time.process_time()
        state = F.flood(model, F.default_grid("js", args.grid), settings=F.FloodSettings(progress=False), pool=pool,
                        on_level=lambda i: levels.append((i["wall_s"], float(i["node_seconds"].sum()),
                                                          len(i["chunks"]))))
        wall, cpu = time.perf_counter() - t, time.process_time() - c
    a = np.array(levels)
    par = a[:, 2] > 0
    prof = state.meta["flood_profile"]
    print(f"{os.cpu_count()} cores, load average {load0[0]:.2f} -> {os.getloadavg()[0]:.2f}")
    print(f"Dask flood ({args.workers} workers): {wall:.2f} s wall, this process {cpu:.2f} s CPU")
    print(f"  build {prof['build_s']:.2f} s, merge {prof['merge_s']:.2f} s, {prof['levels_in_process']} levels solved "
          f"here, {prof['chunks']} chunks, summed chunk times {prof['parallel_busy_s']:.2f} s")
    print(f"  {int(par.sum())} levels on the workers: wall {a[par, 0].sum():.2f} s, node solves {a[par, 1].sum():.2f} s "
          f"(ideal wall {a[par, 1].sum() / args.workers:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
