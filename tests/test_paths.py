"""The default approach path every engine takes, and the shared branch-jump guard."""

import math

import numpy as np
import pytest

from cpr_sim.continuation import JumpGuard
from cpr_sim.params import load_robot
from cpr_sim.paths import (ASSEMBLY_Q_RAD, approach_waypoints, default_approach, describe_approach, motor_path,
                           q_to_sd, resolve_approach, sd_to_q)


def _deg(pts):
    return [tuple(round(math.degrees(v), 9) for v in p) for p in pts]


def test_default_approach_goes_through_delta_40_of_the_targets_sign():
    assert _deg(default_approach(np.radians([40.0, -40.0]))) == [(-50.0, -130.0), (40.0, -40.0)]
    # negative delta: the mirrored path, never closing the clamps through delta = 0
    assert _deg(default_approach(np.radians([-40.0, 40.0]))) == [(-130.0, -50.0), (-40.0, 40.0)]
    # on the symmetric opening sigma = -90 the second waypoint is the first
    assert _deg(default_approach(np.radians([0.0, -180.0]))) == [(-50.0, -130.0)]
    assert default_approach(np.radians([40.0, -40.0])) == approach_waypoints(0.0)
    # the stretched line delta = 0 (the assembly pose too) is reached along itself
    assert default_approach(np.radians([-45.0, -45.0])) == [] and default_approach(ASSEMBLY_Q_RAD) == []


def test_resolve_approach_none_straight_and_explicit():
    q = (0.3, -0.9)
    assert resolve_approach(q, None) == default_approach(q)
    assert resolve_approach(q, ()) == []
    assert resolve_approach(q, [(0.1, -0.2)]) == [(0.1, -0.2)]
    assert motor_path(q, ()) == [ASSEMBLY_Q_RAD, q]
    assert motor_path(q, None)[1:-1] == default_approach(q)
    with pytest.raises(ValueError, match="approach waypoints\\[0\\] must be two finite"):
        resolve_approach(q, [(math.nan, 0.0)])
    assert "straight" in describe_approach([]) and "via (-50, -130)" in describe_approach(approach_waypoints(-90))


def test_sigma_delta_round_trip():
    assert q_to_sd(*sd_to_q(-37.0, 12.5)) == pytest.approx((-37.0, 12.5))


def test_jump_guard_accepts_a_fold_approach_and_rejects_a_jump():
    g = JumpGuard(link_m=0.56)
    # a fold approached by halving steps: dp/dq grows like 1/sqrt(distance) -> accepted all the way
    dist, h = math.radians(8.0), math.radians(2.0)
    while h > 1e-7:
        h = min(h, 0.5 * dist)
        ratio = 0.5 / math.sqrt(max(dist, 1e-12) / math.radians(8.0))
        assert g.accept(ratio * h * 0.56, h), (dist, h)
        dist -= h
        h *= 0.5
    # a jump: centimetres for a tiny increment
    assert not g.accept(0.05, 1e-4)
    assert not g.ratios[-1] > 1e3   # the rejected ratio is not recorded
    # tiny displacements are never jumps
    assert JumpGuard(0.56, ratios=[0.1, 0.1, 0.1]).accept(5e-4, 1e-6)


def test_packaged_paper_robot_differs_from_the_default_only_in_the_torsion_reading_and_n_f():
    a, b = load_robot(), load_robot("rfrfr_paper_eq15")
    assert a.chains.torsion_reading == "with_rod_torsion" and b.chains.torsion_reading == "literal"
    assert (a.model.modes_per_strain, b.model.modes_per_strain) == (6, 4)
    da, db = a.as_dict(), b.replace({"chains.torsion_reading": "with_rod_torsion", "model.modes_per_strain": 6}).as_dict()
    assert set(da) == set(db)
    for section in da:
        if section != "robot":
            assert da[section] == db[section], section
