"""Timing of the single-rod kernels (medians over many repeats, after numba warm-up).

Run from the repository root:  python benchmarks/bench_rod.py [--modes 4]
Times: evaluate_kinematics(order=2) (tip pose, ∫p ds, exact first and second
derivatives), the full rod energy with gradient and Hessian, and one
solve_rod of an α = 5 cantilever from straight, planar and spatial.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from cpr_sim.energy import Rod, RodLoads, evaluate_kinematics, rod_energy, solve_rod
from cpr_sim.energy.rod import planar_tables, spatial_tables
from cpr_sim.energy.kernels.planar import planar_kernel
from cpr_sim.energy.kernels.spatial import spatial_kernel


def median_time(fn, repeats):
    fn()  # warm-up (numba compile / cache load)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--modes", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=2000)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    print(f"N_f = {args.modes}; medians of {args.repeats} runs")
    for planar in (True, False):
        rod = Rod(0.56, (1.0, 50.0, 0.3), args.modes, planar)
        q = 0.5 * rng.normal(size=rod.n_elastic)
        name = "planar " if planar else "spatial"
        t_k = median_time(lambda: evaluate_kinematics(rod, q, 0.3), args.repeats)
        if planar:
            *tabs, _ = planar_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes)
            p0 = np.zeros(3)
            snap = np.zeros(0, dtype=np.int64)
            t_raw = median_time(lambda: planar_kernel(q, 0.3, p0, *tabs, rod.length_m, 2, snap), args.repeats)
        else:
            phi, frac, hs, s0, _ = spatial_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes)
            R0, p0 = np.eye(3), np.zeros(3)
            snap = np.zeros(0, dtype=np.int64)
            t_raw = median_time(lambda: spatial_kernel(q, phi, frac, hs, s0, R0, p0, rod.length_m, 2, snap),
                                args.repeats)
        loads = RodLoads((0.0, -5.0, 0.0), (0, 0, 0), (0, -9.81, 0))
        t_e = median_time(lambda: rod_energy(rod, loads, q, 0.3), args.repeats)
        res = solve_rod(rod, RodLoads((0.0, -5.0 / 0.56**2, 0.0)))
        t_s = median_time(lambda: solve_rod(rod, RodLoads((0.0, -5.0 / 0.56**2, 0.0))), max(args.repeats // 10, 20))
        print(f"{name} (n = {rod.n_variables:2d}, steps = {rod.steps:2d}): kernel {t_raw * 1e6:7.1f} µs | "
              f"evaluate_kinematics {t_k * 1e6:7.1f} µs | rod_energy {t_e * 1e6:7.1f} µs | "
              f"solve_rod α=5 ({res.iterations} Newton it.) {t_s * 1e3:6.2f} ms")


if __name__ == "__main__":
    main()
