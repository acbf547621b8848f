"""The Engine protocol: the three adapters implement it; the reference engine answers like the reference model."""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.params import load_robot
from cpr_sim.validation.engines import Engine, ExudynEngine, MujocoEngine, ReferenceEngine, engine
from cpr_sim.paths import approach_waypoints, sd_to_q


def test_every_engine_implements_the_protocol():
    for name in ("reference", "mujoco", "exudyn"):
        e = engine(name)
        assert isinstance(e, Engine) and e.name == name
    assert isinstance(ExudynEngine(), Engine) and isinstance(MujocoEngine(), Engine)
    # the validation needs Exudyn's limit point, not the dynamic jump after it
    assert engine("exudyn").settings.dynamics_after_limit_point is False
    with pytest.raises(ValueError, match="unknown engine 'drake'; choose one of reference, mujoco, exudyn"):
        engine("drake")


def test_reference_engine_settles_and_sees_tl():
    """On the symmetric opening (sigma = -90 deg) the literal Eq. 15 puts TL at delta = 129.6 deg (README):
    stable and in plane at delta = 110, unstable at delta = 150 (the in-plane equilibrium still exists)."""
    robot = load_robot().replace({"chains.torsion_reading": "literal"})
    ref = ReferenceEngine()
    approach = approach_waypoints(-90.0)
    st = ref.settle(robot, np.radians(sd_to_q(-90.0, 110.0)), approach=approach)
    assert st.converged and st.engine == "reference" and abs(st.ee_position_m[2]) < 1e-9
    v = ref.stability(robot, np.radians(sd_to_q(-90.0, 110.0)), approach=approach)
    assert v.stable is True and v.delta_pz_m < 1e-9
    v = ref.stability(robot, np.radians(sd_to_q(-90.0, 150.0)), approach=approach)
    assert v.stable is False and "False" in v.message
