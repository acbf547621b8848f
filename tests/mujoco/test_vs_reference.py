"""Settled MuJoCo states against the reference model's FGSP (same parameter file).

The reference represents each chain by an equivalent beam (4 Legendre modes
per strain component, the spacers as point masses and the outer tip body on
the EE, as MuJoCo carries them); the MuJoCo model has every rod and spacer.
In-plane both have K_x = n_rods E I, so the poses must agree closely; the
measured differences were 0.07-3.6 mm with the spacer mass smeared and no
outer tip body, and are 0.06-0.34 mm at seven stable points with the masses
matched (README, "One physical robot in all three models"). The 6 mm bound is
~1 % of the link length: it checks that the two models describe the same
robot, not which one is more accurate (the MuJoCo bundle is within 0.4 mm of
the exact elastica in ``test_ramps.py``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.mujoco import settle
from cpr_sim.params import load_robot

energy = pytest.importorskip("cpr_sim.energy")

ROBOT = load_robot()

# (motor angles deg, approach waypoints deg): stable configurations reached from the assembly pose
CONFIGS = [((-50.0, -130.0), []), ((0.0, 0.0), []), ((30.0, -30.0), [(0.0, 0.0)]),
           ((30.0, -210.0), [(-50.0, -130.0)])]


@pytest.fixture(scope="module")
def reference():
    return energy.build_model(ROBOT, variant="spatial")


@pytest.mark.parametrize("q_deg, via_deg", CONFIGS)
def test_settled_pose_agrees_with_fgsp(reference, q_deg, via_deg):
    q = np.radians(q_deg)
    via = [np.radians(w) for w in via_deg]
    eq = energy.solve_fgsp(reference, q, approach=via)
    assert eq.success, eq.message
    st = settle(ROBOT, q, approach=via)
    assert st.converged, st.message
    diff = np.linalg.norm(np.asarray(st.ee_position_m[:2]) - np.asarray(eq.ee_position)[:2])
    assert diff < 6e-3, f"q = {q_deg}: MuJoCo {st.ee_position_m} vs FGSP {eq.ee_position}: {diff * 1e3:.2f} mm"
