"""How much two cores of this machine give for the package's own CPU-bound work (issue 16's scaling ceiling).

    .venv/bin/python benchmarks/bench_cores.py [--seconds 20] [--rounds 3]

Each round times the same fixed batch of warm spatial FGSP solves (the work of a flood node: a solve one
grid step from its neighbour plus ``measures()``) in one process alone, then in two processes at the
same time, each process with one BLAS thread. The ratio 2 x t_alone / t_together is the speed-up two
processes can reach on this machine when nothing is shared between them: the ceiling for the floods'
and the validation's 2-process speed-ups. Prints the medians and the machine's core count and load
average; nothing is written.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import statistics
import time


def _batch(n: int) -> float:
    """Seconds for ``n`` warm spatial FGSP solves + measures (after a warm-up)."""
    import numpy as np

    from cpr_sim.energy import build_model, solve_fgsp
    from cpr_sim.energy.stability import measures
    from cpr_sim.parallel import one_blas_thread
    from cpr_sim.params import load_robot

    with one_blas_thread():
        m = build_model(load_robot(), variant="spatial")
        q0 = np.radians([-40.0, -140.0])
        dq = np.radians([0.5, -0.5])
        base = solve_fgsp(m, q0)
        for _ in range(20):
            measures(solve_fgsp(m, q0 + dq, initial=base))
        t = time.perf_counter()
        for _ in range(n):
            measures(solve_fgsp(m, q0 + dq, initial=base))
        return time.perf_counter() - t


def alone_and_together(n: int, ctx=None) -> tuple[float, list[float]]:
    """Seconds of a batch of ``n`` solves in one process alone, then in each of two processes at once."""
    ctx = ctx or mp.get_context("spawn")
    with ctx.Pool(1) as p:
        alone = p.apply(_batch, (n,))
    with ctx.Pool(2) as p:
        return alone, p.map(_batch, [n, n])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="target length of one batch")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    ctx = mp.get_context("spawn")
    with ctx.Pool(1) as p:
        probe = p.apply(_batch, (200,))
    n = max(200, int(200 * args.seconds / probe))
    alone, together = [], []
    for r in range(args.rounds):
        a, ts = alone_and_together(n, ctx)
        alone.append(a)
        together.append(max(ts))
        print(f"round {r + 1}: alone {alone[-1]:.2f} s, two at once {ts[0]:.2f} / {ts[1]:.2f} s "
              f"(load average {os.getloadavg()[0]:.2f})", flush=True)
    a, t = statistics.median(alone), statistics.median(together)
    print(f"{os.cpu_count()} cores; {n} solves per batch; median alone {a:.2f} s, two at once {t:.2f} s: "
          f"each process {t / a:.3f}x slower beside the other; two processes give {2 * a / t:.2f}x one "
          f"(load average {' '.join(f'{v:.2f}' for v in os.getloadavg())})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
