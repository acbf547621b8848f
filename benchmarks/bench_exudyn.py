"""Benchmark of the Exudyn backend: ms per static ramp step and per stability-eigenvalue evaluation.

Run: ``.venv/bin/python benchmarks/bench_exudyn.py [--repeat N]`` (default element count:
``ExudynSettings().elements_per_segment`` per segment). Prints one JSON record with the
model size, the library versions and the timings (median over repeats).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--step-deg", type=float, default=1.0, help="motor increment of one ramp step (deg)")
    args = ap.parse_args(argv)
    import exudyn
    import numpy
    from cpr_sim.exudyn import ExudynSettings, build_robot, stability_eigenvalues
    from cpr_sim.exudyn.ramp import reach
    from cpr_sim.params import load_robot

    settings = ExudynSettings()
    model = build_robot(load_robot(), settings)
    solver, ok, msg = reach(model, (math.radians(-60), math.radians(-120)))
    assert ok, msg
    q = [math.radians(-60), math.radians(-120)]
    step_ms, eig_ms = [], []
    mask = model.out_of_plane_mask()
    for _ in range(args.repeat):
        q = [q[0] + math.radians(args.step_deg), q[1] - math.radians(args.step_deg)]
        t = time.perf_counter()
        r = solver.solve(q)
        step_ms.append(1e3 * (time.perf_counter() - t))
        assert r.success, r.message
        t = time.perf_counter()
        stability_eigenvalues(model.mbs, out_of_plane_mask=mask)
        eig_ms.append(1e3 * (time.perf_counter() - t))
    print(json.dumps({"model": model.describe(), "elements_per_segment": settings.elements_per_segment,
                      "static_step_ms": statistics.median(step_ms), "eigenvalue_ms": statistics.median(eig_ms),
                      "step_deg": args.step_deg, "repeat": args.repeat, "exudyn": exudyn.__version__,
                      "numpy": numpy.__version__, "python": platform.python_version(),
                      "machine": platform.machine()}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
