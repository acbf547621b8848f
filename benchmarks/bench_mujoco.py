"""Realtime factor of the detailed MuJoCo model (simulated s / wall s) during a ramp.

    .venv/bin/python benchmarks/bench_mujoco.py [--segments-per-span N ...] [--timestep S]

Runs a 10 s ramp (both motors 2 deg/s apart, from (0, 0) deg after the
approach) per discretisation and prints nv, welds, wall time and the
realtime factor of the whole run (approach + hold + ramp), stepping and
recording included. ``RTF`` uses wall time; ``RTF(cpu)`` the process CPU
time, which is what the machine delivers when other jobs share its cores
(the run is single-threaded).
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco

from cpr_sim.mujoco import MujocoSettings, run_ramp
from cpr_sim.params import load_robot
from cpr_sim.ramps import Ramp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--segments-per-span", type=int, nargs="+", default=[2, 3, 4])
    ap.add_argument("--timestep", type=float, default=MujocoSettings().timestep_s)
    args = ap.parse_args()
    robot = load_robot()
    ramp = Ramp.from_degrees((0, 0), (20, -20), 2.0, hold_s=0.5, dwell_s=0.0)
    print(f"mujoco {mujoco.__version__}, python {platform.python_version()}, {platform.processor() or platform.machine()}")
    print(f"{'nodes/span':>10} {'nodes/rod':>9} {'nv':>5} {'welds':>5} {'sim s':>7} {'wall s':>7} {'RTF':>6} "
          f"{'RTF(cpu)':>8}")
    for n in args.segments_per_span:
        s = MujocoSettings(segments_per_span=n, timestep_s=args.timestep, record_interval_s=max(0.01, args.timestep))
        t0, c0 = time.perf_counter(), time.process_time()
        h = run_ramp(robot, ramp, approach=[(0.0, 0.0)], settings=s, progress=False)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        sim = float(h["time_s"][-1])
        print(f"{n:>10} {h.metadata['segments_per_rod']:>9} {h.metadata['nv']:>5} {h.metadata['n_welds']:>5} "
              f"{sim:7.1f} {wall:7.2f} {sim / wall:6.2f} {sim / cpu:8.2f}   max weld {h['constraint_violation_m'].max() * 1e6:.2f} um")


if __name__ == "__main__":
    main()
