"""Cost of the linearised stability test of the MuJoCo model against settling it.

    .venv/bin/python benchmarks/bench_mujoco_stability.py [--segments-per-span N ...] [--repeat K]

At (sigma, delta) = (-60, 40) deg (a stable point of the validation) and per
discretisation: one evaluation of :func:`cpr_sim.mujoco.robot_stability`
(full model, constraint-force stiffness included), one full-model step and
one in-plane-model step (``MujocoSettings.timestep_s``), one second of
simulated settling of each, and the whole settle of the full model from the
assembly pose (:func:`cpr_sim.mujoco.settle`). Wall and process CPU times
(CPU is what the machine delivers when other jobs share its cores).
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco
import numpy as np

from cpr_sim.mujoco import MujocoSettings, settle
from cpr_sim.mujoco.quasistatic import InPlaneModel, reach_in_plane
from cpr_sim.mujoco.stability import robot_stability
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints, sd_to_q


def _timed(fn, repeat: int) -> tuple[float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat, (time.process_time() - c0) / repeat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--segments-per-span", type=int, nargs="+", default=[2, 3, 4])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    robot = load_robot()
    q, via = np.radians(sd_to_q(-60.0, 40.0)), approach_waypoints(-60.0)
    print(f"mujoco {mujoco.__version__}, python {platform.python_version()}, "
          f"{platform.processor() or platform.machine()}")
    print(f"{'nodes/span':>10} {'nv':>5} {'dim Z':>5} {'eval s (cpu)':>13} {'step ms full / in-plane':>24} "
          f"{'1 s settle full / in-plane':>27} {'settle() s':>10}")
    for n in args.segments_per_span:
        st = MujocoSettings(segments_per_span=n)
        ipm = InPlaneModel(robot, st)
        ok, msg = reach_in_plane(ipm, q, via)
        if not ok:
            raise SystemExit(msg)
        fd = ipm.full_data()
        res = robot_stability(ipm.full, fd)
        ev = _timed(lambda: robot_stability(ipm.full, fd), args.repeat)
        fm, pm = ipm.full.model, ipm.model
        fdd, pdd = mujoco.MjData(fm), ipm.data
        fdd.qpos[:], fdd.ctrl[:] = fd.qpos, fd.ctrl
        full_step = _timed(lambda: mujoco.mj_step(fm, fdd), 50)
        planar_step = _timed(lambda: mujoco.mj_step(pm, pdd), 200)
        steps_per_s = 1.0 / st.timestep_s
        t0 = time.perf_counter()
        s = settle(robot, q, approach=via, settings=st)
        whole = time.perf_counter() - t0
        print(f"{n:>10} {fm.nv:>5} {res.n_free:>5} {ev[0]:7.3f} ({ev[1]:.3f}) "
              f"{full_step[0] * 1e3:11.2f} / {planar_step[0] * 1e3:.2f} "
              f"{full_step[0] * steps_per_s:14.2f} / {planar_step[0] * steps_per_s:.3f} s "
              f"{whole:10.1f}   (settle converged: {s.converged})")


if __name__ == "__main__":
    main()
