#!/usr/bin/env python
"""Exudyn model of RFRFR prototype (Design 3), exported by `cpr-sim export-exudyn`.

Parameters: rfrfr_exudyn.toml (beside this file; copy of rfrfr_prototype.toml).
Numerical settings (cpr_sim.exudyn.ExudynSettings): ExudynSettings(elements_per_segment=2, newton_abs_tol=1e-08, newton_rel_tol=1e-09, newton_max_iterations=30, ramp_min_step_fraction=0.015625, approach_step_deg=5.0, fd_step=1e-06, out_of_plane_fraction=0.5, imperfection_force_n=0.0001, rayleigh_beta_s=0.002, time_step_s=0.001, dynamic_duration_s=1.5, sample_interval_s=0.005, spectral_radius=0.8, motor_increment_dynamic_deg=0.5)

Model: 8 rods x 18 ObjectBeamGeometricallyExact elements on NodeRigidBodyRxyz nodes,
24 spacer rigid bodies (GenericJoint to each rod), 2 motor bodies driven by
CoordinateConstraints (motor 2 drives both outer chains), EE body + outer-tip body
joined by a revolute GenericJoint; 1080 ODE2 coordinates, 498 algebraic equations.

Run `python rfrfr_exudyn.py` to rebuild the model, solve the assembly pose (both motors
at -90 deg) and print the EE position; `python rfrfr_exudyn.py Q1_DEG Q2_DEG` solves there.
"""

import math
import sys
from pathlib import Path

from cpr_sim.exudyn import ExudynSettings, build_model
from cpr_sim.exudyn.ramp import reach
from cpr_sim.params import load_robot

SETTINGS = {'elements_per_segment': 2, 'newton_abs_tol': 1e-08, 'newton_rel_tol': 1e-09, 'newton_max_iterations': 30, 'ramp_min_step_fraction': 0.015625, 'approach_step_deg': 5.0, 'fd_step': 1e-06, 'out_of_plane_fraction': 0.5, 'imperfection_force_n': 0.0001, 'rayleigh_beta_s': 0.002, 'time_step_s': 0.001, 'dynamic_duration_s': 1.5, 'sample_interval_s': 0.005, 'spectral_radius': 0.8, 'motor_increment_dynamic_deg': 0.5}


def build():
    """The ExudynModel (handles: motor_constraints, ee_body, spacer_bodies, rod_nodes, ...)."""
    robot = load_robot(Path(__file__).with_name('rfrfr_exudyn.toml'))
    return build_model(robot, ExudynSettings(**SETTINGS))


if __name__ == "__main__":
    model = build()
    q = [math.radians(float(v)) for v in sys.argv[1:3]] if len(sys.argv) >= 3 else [-math.pi / 2, -math.pi / 2]
    _, ok, msg = reach(model, q)
    print(model.describe())
    print("q_a = (%.2f, %.2f) deg: %s; EE position [m] = %s" % (math.degrees(q[0]), math.degrees(q[1]), msg,
                                                                model.ee_position()))
