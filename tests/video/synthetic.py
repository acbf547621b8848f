"""A hand-made history (TEST DATA, not physics) whose motion and event are known by construction.

Two rods, each a straight line from the motor axis to the EE (one 10 mm in front of the plane, one behind it),
sampled every ``DT_S`` for ``DURATION_S``. The motors ramp linearly from ``Q0_DEG`` to ``Q1_DEG``; the EE sits
at 0.4 m from the axis, 0.3 m below it, creeps +x with the ramp and jumps ``JUMP_M`` in +x within ~0.2 s around
``SNAP_T_S`` (a tanh), where a ``snap`` event is recorded ``PRE_ROWS`` rows before the jump's middle; with
``out_of_plane`` the EE also rises ``LIFT_M`` out of the plane after the jump.
"""

from __future__ import annotations

import math

import numpy as np

from cpr_sim.ramps import History, Ramp

DT_S = 0.01
DURATION_S = 4.0
SNAP_T_S = 2.0
JUMP_M = 0.12
LIFT_M = 0.08
Q0_DEG, Q1_DEG = (40.0, -40.0), (52.0, -52.0)
PRE_ROWS = 10


def synthetic_history(*, out_of_plane: bool = False, engine: str = "synthetic") -> History:
    ramp = Ramp.from_degrees(Q0_DEG, Q1_DEG, 12.0 / DURATION_S, hold_s=0.0, dwell_s=0.0)
    h = History(engine, ramp, metadata={"rods": ["inner/rod0", "outer_pos/rod0"]})
    t = np.arange(0.0, DURATION_S + 1e-9, DT_S)
    for ti in t:
        f = ti / DURATION_S
        q = np.radians(np.asarray(Q0_DEG) + f * (np.asarray(Q1_DEG) - np.asarray(Q0_DEG)))
        jump = 0.5 * (1.0 + math.tanh((ti - SNAP_T_S) / 0.05))
        z = LIFT_M * jump if out_of_plane else 0.0
        ee = np.array([0.4 + 0.02 * f + JUMP_M * jump, -0.3, z])
        lines = np.stack([np.linspace([0.0, 0.0, dz], ee + [0.0, 0.0, dz], 12) for dz in (0.01, -0.01)])
        h.append(time_s=float(ti), q_a_rad=q, ee_position_m=ee, rod_centrelines_m=lines, kinetic_energy_j=0.0)
    k = int(round(SNAP_T_S / DT_S)) - PRE_ROWS
    h.add_event("out_of_plane" if out_of_plane else "snap", k, "TEST DATA")
    h.status = "completed"
    return h
