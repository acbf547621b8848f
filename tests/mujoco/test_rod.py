"""One rod of the generator's discretisation against independent truth.

Truth: the planar elastica of ``tests/reference/elastica.py`` (shooting,
~1e-11 L) for tip loads PL^2/EI = 1, 2, 5; T L / G J for a tip torque; the
circular arc of radius EI/M for a pure tip moment.

Error measure: distance between the MuJoCo tip and the true tip divided by
the true tip displacement |delta| (so 0.5 % means 0.5 % of how far the tip
moved). The issue asks for < 0.5 % at the default discretisation; we measure
~0.03 % (2 Gauss nodes per span, 9 spans = the robot's rods with n_b = 8),
so the 0.5 % bound has a 15x margin for the dynamic settling tolerance
(velocities < 1e-9 rad/s, i.e. static to ~1e-8 L).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from cpr_sim.mujoco import MujocoSettings, RodSection, build_cantilever, node_layout
from cpr_sim.params import load_robot
from cpr_sim.oracles.elastica import cantilever_tip

ROBOT = load_robot()
RODS = ROBOT.rods
L = ROBOT.geometry.flexible_length_m
EI = RODS.bending_stiffness_nm2
GJ = RODS.torsional_stiffness_nm2
SECTION = RodSection(RODS.radius_m, EI, GJ, RODS.density_kg_per_m3)
DEFAULT_SPANS = ROBOT.chains.connecting_constraints + 1
DEFAULT_NODES = MujocoSettings().segments_per_span


def _settle_tip(model: mujoco.MjModel, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0), ramp_s=1.0,
                max_s=60.0) -> mujoco.MjData:
    """Load the tip (ramped over ``ramp_s``) and step until every joint velocity < 1e-9 rad/s."""
    d = mujoco.MjData(model)
    body = model.site_bodyid[0]
    f, t = np.asarray(force, float), np.asarray(torque, float)
    while d.time < max_s:
        a = min(1.0, d.time / ramp_s)
        d.qfrc_applied[:] = 0.0
        mujoco.mj_applyFT(model, d, a * f, a * t, d.site_xpos[0], body, d.qfrc_applied)
        mujoco.mj_step(model, d)
        if d.time > ramp_s + 0.5 and np.abs(d.qvel).max() < 1e-9:
            return d
    raise AssertionError(f"cantilever did not come to rest in {max_s} s")


def tip_error(alpha: float, n_spans: int, nodes_per_span: int) -> float:
    """Relative tip-position error for a vertical tip load P = alpha EI / L^2."""
    p = alpha * EI / L**2
    model = build_cantilever(SECTION, L, n_spans=n_spans, nodes_per_span=nodes_per_span)
    d = _settle_tip(model, force=(0.0, -p, 0.0))
    x, y, _ = cantilever_tip(L, EI, tip_force_n=(0.0, -p))
    got = d.site_xpos[0]
    return math.hypot(got[0] - x, got[1] - y) / math.hypot(L - x, y)


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0])
def test_tip_load_matches_elastica_at_default_discretisation(alpha):
    err = tip_error(alpha, DEFAULT_SPANS, DEFAULT_NODES)
    assert err < 5e-3, f"alpha = {alpha}: tip error {err:.2e} of the deflection (bound 0.5 %)"


def test_error_decreases_with_segment_count_at_second_order():
    """Refining the nodes per span must shrink the error roughly as 1/n^2 (observed order 1.7-2.3)."""
    errs = [tip_error(5.0, DEFAULT_SPANS, n) for n in (1, 2, 4)]
    assert errs[0] > errs[1] > errs[2]
    order = math.log(errs[0] / errs[2]) / math.log(4.0)
    assert 1.5 < order < 3.0, f"observed convergence order {order:.2f}, errors {errs}"


def test_gauss_nodes_beat_midpoint_at_equal_count():
    """Two Gauss nodes per span vs the midpoint rule with the same number of segments (18 per rod)."""
    gauss = tip_error(2.0, DEFAULT_SPANS, 2)
    midpoint = tip_error(2.0, 2 * DEFAULT_SPANS, 1)
    assert gauss < 0.5 * midpoint, (gauss, midpoint)


def test_tip_torque_gives_TL_over_GJ():
    """Twist angle = T L / G J exactly (each twist hinge lumps its Gauss weight of length)."""
    t = 0.5 * GJ / L  # 0.5 rad of twist
    model = build_cantilever(SECTION, L, n_spans=DEFAULT_SPANS, nodes_per_span=DEFAULT_NODES)
    d = _settle_tip(model, torque=(t, 0.0, 0.0))
    rot = d.site_xmat[0].reshape(3, 3)
    twist = math.atan2(rot[2, 1], rot[1, 1])
    assert twist == pytest.approx(t * L / GJ, rel=1e-6)
    # and the axis stays put: a torque about the axis does not bend the rod
    assert np.linalg.norm(d.site_xpos[0] - [L, 0, 0]) < 1e-9


def test_pure_moment_bends_into_circular_arc():
    """Tip moment M: the rod is an arc of radius EI/M (tip angle M L / EI)."""
    m_z = 1.0 * EI / L  # tip angle 1 rad
    model = build_cantilever(SECTION, L, n_spans=DEFAULT_SPANS, nodes_per_span=DEFAULT_NODES)
    d = _settle_tip(model, torque=(0.0, 0.0, m_z))
    radius = EI / m_z
    phi = L / radius
    exact = np.array([radius * math.sin(phi), radius * (1 - math.cos(phi))])
    err = np.linalg.norm(d.site_xpos[0][:2] - exact) / np.linalg.norm(exact - [L, 0])
    assert err < 5e-3, f"arc tip error {err:.2e}"
    rot = d.site_xmat[0].reshape(3, 3)
    # hinge rotations sum exactly; 1e-5 is the dynamic settling tolerance (observed 3e-7)
    assert math.atan2(rot[1, 0], rot[0, 0]) == pytest.approx(phi, rel=1e-5)


def test_node_layout_weights_sum_to_length_and_span_ends_are_symmetric():
    s, w = node_layout(L, 9, 2)
    assert w.sum() == pytest.approx(L, rel=1e-14)
    span = L / 9
    # Nodes of consecutive spans are symmetric about the span boundary (where spacers sit).
    assert (s[2] - span) == pytest.approx(span - s[1], rel=1e-12)
