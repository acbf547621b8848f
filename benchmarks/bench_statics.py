"""Benchmark the reference model's solvers (issue 3): medians of warm FGSP/IGSP and of the analysis.

    .venv/bin/python benchmarks/bench_statics.py [--repeats 200] [--out benchmarks/statics.md]

Warm start = the situation of a flood or a ramp: the previous solution at a
motor-angle (or EE) increment of 0.5 deg (or 2 mm). Also times a plain
scipy shooting solution of the same planar problem, warm-started the same
way, at the rtol whose EE error matches the energy model's at N_f = 4, and
quotes the ratio. Prints a Markdown table and writes it to --out.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from cpr_sim.energy import analyse, build_model, solve_fgsp, solve_igsp
from cpr_sim.energy.stability import measures
from cpr_sim.oracles.shooting import solve_fgsp_shooting
from cpr_sim.params import load_robot


def median_time(fn, repeats):
    fn()  # warm-up (numba compile, caches)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("statics.md"))
    args = ap.parse_args(argv)
    robot = load_robot()
    q0 = np.radians([-40.0, -140.0])
    dq = np.radians([0.5, -0.5])
    rows = []
    iters = {}
    for variant in ("planar", "spatial"):
        m = build_model(robot, variant=variant)
        base = solve_fgsp(m, q0)
        near = solve_fgsp(m, q0 + dq, initial=base)
        iters[variant] = near.iterations
        t_f = median_time(lambda: solve_fgsp(m, q0 + dq, initial=base), args.repeats)
        target = near.ee_position[:2] + np.array([0.002, 0.0])
        ig = solve_igsp(m, target, initial=near)
        t_i = median_time(lambda: solve_igsp(m, target, initial=near), args.repeats)
        t_a = median_time(lambda: analyse(near), args.repeats)
        t_m = median_time(lambda: measures(near), args.repeats)
        rows.append((variant, t_f, near.iterations, t_i, ig.iterations, t_a, t_m))

    # scipy shooting of the planar problem at matched accuracy
    mp = build_model(robot, variant="planar")
    mp10 = build_model(robot, variant="planar", modes=10)
    exact = solve_fgsp_shooting(mp, q0 + dq, rtol=1e-12, atol=1e-14)
    prev = solve_fgsp_shooting(mp, q0, rtol=1e-12, atol=1e-14)
    e4 = solve_fgsp(mp, q0 + dq, initial=solve_fgsp(mp, q0))
    err4 = float(np.linalg.norm(e4.ee_position[:2] - exact.ee_position))
    err10 = float(np.linalg.norm(solve_fgsp(mp10, q0 + dq).ee_position[:2] - exact.ee_position))
    chosen = None
    for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        s = solve_fgsp_shooting(mp, q0 + dq, guess=prev.clamp_wrenches, rtol=rtol, atol=rtol * 1e-2)
        err = float(np.linalg.norm(s.ee_position - exact.ee_position))
        if s.success and err <= err4:
            chosen = (rtol, err)
            break
    rtol, err_sh = chosen
    t_sh = median_time(lambda: solve_fgsp_shooting(mp, q0 + dq, guess=prev.clamp_wrenches, rtol=rtol,
                                                   atol=rtol * 1e-2), max(10, args.repeats // 20))
    t_pl = rows[0][1]

    cpu = platform.processor() or platform.machine()
    lines = [
        f"Measured {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores ({cpu}), Python {platform.python_version()}, "
        f"numpy {np.__version__}; median of {args.repeats} runs; N_f = 4, default robot, warm start from "
        "q_a = (-40, -140) deg with a (+0.5, -0.5) deg increment (IGSP: 2 mm).",
        "",
        "| model | warm FGSP | Newton its | warm IGSP | Newton its | analyse() (incl. J, C) | measures() (flood node) |",
        "|---|---|---|---|---|---|---|",
    ]
    for v, tf, nf, ti, ni, ta, tm in rows:
        lines.append(f"| {v} | {tf * 1e3:.3f} ms | {nf} | {ti * 1e3:.3f} ms | {ni} | {ta * 1e3:.3f} ms | "
                     f"{tm * 1e3:.3f} ms |")
    lines += [
        "",
        f"Plain scipy shooting (DOP853 inside `scipy.optimize.root`, warm-started from the previous clamp "
        f"wrenches) of the same planar problem at rtol = {rtol:g}, the loosest whose EE error "
        f"({err_sh * 1e6:.2f} um) is within the energy model's at N_f = 4 ({err4 * 1e6:.2f} um; N_f = 10: "
        f"{err10 * 1e9:.2f} nm): {t_sh * 1e3:.2f} ms, i.e. {t_sh / t_pl:.0f}x the warm planar FGSP.",
    ]
    text = "\n".join(lines)
    print(text)
    args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
