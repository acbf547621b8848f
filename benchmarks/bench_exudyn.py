"""Benchmark of the Exudyn backend: ms per static ramp step and per stability-eigenvalue evaluation.

Run: ``.venv/bin/python benchmarks/bench_exudyn.py [--repeat N] [--dense]`` (default element
count: ``ExudynSettings().elements_per_segment`` per segment). A short ramp (1 deg steps from
(-60, -120) deg) is solved; after every step the stability eigenvalues are evaluated the way
``run_ramp`` does it (``method="auto"``: the sparse path at this size, warm-started from the
previous step's modes), split into the sparse tangent and the eigen-solve; ``--dense`` also
times the dense path (null-space QR + full ``eigh``) at each step, and the largest relative
difference of the lowest 6 eigenvalues between the two is printed. Prints one JSON record
with the model size, the library versions and the timings (median over repeats).

Timings are sensitive to BLAS threading on a shared machine: OpenBLAS threads on small
matrices can be 10-100x slower than one thread when other processes load the cores; run
with ``OPENBLAS_NUM_THREADS=1`` for stable numbers (the record says which setting ran).

Measured (2-core x86_64, exudyn 1.13.6, load average ~5 from other processes):
OPENBLAS_NUM_THREADS=1: step 45 ms, eigenvalue (sparse, warm) 90 ms [tangent 65 ms],
dense 620-900 ms; default threads: sparse 90-140 ms, dense 0.5-13 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--step-deg", type=float, default=1.0, help="motor increment of one ramp step (deg)")
    ap.add_argument("--dense", action="store_true", help="also time the dense eigenvalue path")
    args = ap.parse_args(argv)
    import exudyn
    import numpy
    import scipy
    from cpr_sim.exudyn import ExudynSettings, build_model, sparse_tangent, stability_eigenvalues
    from cpr_sim.exudyn.ramp import reach
    from cpr_sim.params import load_robot

    settings = ExudynSettings()
    model = build_model(load_robot(), settings)
    solver, ok, msg = reach(model, (math.radians(-60), math.radians(-120)))
    assert ok, msg
    q = [math.radians(-60), math.radians(-120)]
    step_ms, eig_ms, tan_ms, dense_ms, diffs = [], [], [], [], []
    mask = model.out_of_plane_mask()
    first = stability_eigenvalues(model.mbs, out_of_plane_mask=mask)  # cold start (structure, colouring)
    cold_ms = 1e3 * first.elapsed_s
    for _ in range(args.repeat):
        q = [q[0] + math.radians(args.step_deg), q[1] - math.radians(args.step_deg)]
        t = time.perf_counter()
        r = solver.solve(q)
        step_ms.append(1e3 * (time.perf_counter() - t))
        assert r.success, r.message
        t = time.perf_counter()
        fast = stability_eigenvalues(model.mbs, out_of_plane_mask=mask)
        eig_ms.append(1e3 * (time.perf_counter() - t))
        t = time.perf_counter()
        sparse_tangent(model.mbs)
        tan_ms.append(1e3 * (time.perf_counter() - t))
        if args.dense:
            t = time.perf_counter()
            dense = stability_eigenvalues(model.mbs, out_of_plane_mask=mask, method="dense")
            dense_ms.append(1e3 * (time.perf_counter() - t))
            diffs.append(float(numpy.max(numpy.abs(fast.omega2[:6] / dense.omega2[:6] - 1))))
    rec = {"model": model.describe(), "elements_per_segment": settings.elements_per_segment,
           "static_step_ms": statistics.median(step_ms), "eigenvalue_ms": statistics.median(eig_ms),
           "eigenvalue_method": fast.method, "eigenvalue_cold_ms": cold_ms,
           "sparse_tangent_ms": statistics.median(tan_ms), "modes": int(fast.omega2.size),
           "step_deg": args.step_deg, "repeat": args.repeat,
           "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "(unset)"),
           "exudyn": exudyn.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__,
           "python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count()}
    if args.dense:
        rec["eigenvalue_dense_ms"] = statistics.median(dense_ms)
        rec["max_rel_diff_lowest6_sparse_vs_dense"] = max(diffs)
    print(json.dumps(rec, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
