"""One rod of the generator's discretisation against independent truth.

Truth: the planar elastica of ``cpr_sim/oracles/elastica.py`` (shooting,
~1e-11 L) for tip loads PL^2/EI = 1, 2, 5; T L / G J for a tip torque; the
circular arc of radius EI/M for a pure tip moment; the Kirchhoff rod of
``cpr_sim/oracles/kirchhoff.py`` for the out-of-plane compliance of a rod
bent in its plane (the stiffness through which the chains resist TL).

Error measure: distance between the MuJoCo tip and the true tip divided by
the true tip displacement |delta| (so 0.5 % means 0.5 % of how far the tip
moved). The issue asks for < 0.5 % at the default discretisation; we measure
~0.03 % (2 Gauss nodes per span, 9 spans = the robot's rods with n_b = 8),
so the 0.5 % bound has a 15x margin for the dynamic settling tolerance
(velocities < 1e-9 rad/s, i.e. static to ~1e-8 L).
"""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np
import pytest

from cpr_sim.mujoco import MujocoSettings, RodSection, build_cantilever, node_layout
from cpr_sim.params import load_robot
from cpr_sim.oracles.elastica import cantilever_tip
from cpr_sim.oracles.kirchhoff import solve_cantilever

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


def _cell_boundaries(w: np.ndarray) -> np.ndarray:
    """Interior boundaries between the cells (lumped lengths) of consecutive nodes."""
    return np.cumsum(w)[:-1]


@pytest.mark.parametrize("n", range(2, 9))
def test_centred_layout_is_exact_for_the_s_shape_and_centres_every_piece(n):
    """Per span: weights sum to the span and integrate s and s^2 exactly (the S-shape between spacers,
    linear moment, gets the beam's 12 EI / l^3); every rigid piece -- inside a span and across a spacer --
    is centred on the boundary between its two nodes' cells, i.e. its direction is the tangent at its
    midpoint. Both to round-off (1e-12 of the span)."""
    spans, span = 9, L / 9
    s, w = node_layout(L, spans, n)
    for k in range(spans):
        x, wk = s[k * n:(k + 1) * n] - k * span, w[k * n:(k + 1) * n]
        for p in range(3):
            assert wk @ x**p == pytest.approx(span ** (p + 1) / (p + 1), rel=1e-12), (k, p)
    np.testing.assert_allclose(0.5 * (s[:-1] + s[1:]), _cell_boundaries(w), rtol=0, atol=1e-12 * span)
    if n == 2:   # the two-point rule is Gauss-Legendre's
        np.testing.assert_allclose(np.c_[node_layout(L, spans, n, "gauss_legendre")], np.c_[s, w], atol=1e-15)


@pytest.mark.parametrize("n", [3, 4, 6])
def test_gauss_legendre_layout_puts_pieces_off_centre(n):
    """The former layout (Gauss points of each span, kept as ``node_layout = "gauss_legendre"``) is also exact
    for the S-shape, but from three nodes on its pieces are off their cell boundaries by up to 3 % of the span
    (measured 0.028 / 0.025 / 0.018 span for 3 / 4 / 6 nodes): the first-order position defect the centred
    layout removes. Bound: more than 1 % of the span."""
    span = L / 9
    s, w = node_layout(L, 9, n, "gauss_legendre")
    off = np.max(np.abs(0.5 * (s[:-1] + s[1:]) - _cell_boundaries(w))) / span
    assert off > 0.01, off


def test_unknown_node_layout_is_refused():
    with pytest.raises(ValueError, match="layout must be one of"):
        node_layout(L, 9, 2, "chebyshev")


def _static_tangent(model: mujoco.MjModel, force: np.ndarray) -> tuple[mujoco.MjData, np.ndarray]:
    """Static equilibrium of a cantilever under the dead tip force ``force`` (Newton from the straight rod in
    4 load increments, central-difference tangent) and its tangent stiffness -d(residual)/dq there."""
    d = mujoco.MjData(model)
    body = model.site_bodyid[0]

    def residual(q, scale):
        d.qpos[:] = q
        mujoco.mj_forward(model, d)
        fr = np.zeros(model.nv)
        mujoco.mj_applyFT(model, d, scale * force, np.zeros(3), d.site_xpos[0], body, fr)
        return d.qfrc_passive + fr

    def tangent(q, scale, h=1e-7):
        k = np.zeros((model.nv, model.nv))
        for j in range(model.nv):
            dq = np.zeros(model.nv)
            dq[j] = h
            k[:, j] = -(residual(q + dq, scale) - residual(q - dq, scale)) / (2 * h)
        return k

    q = np.zeros(model.nq)
    for scale in np.linspace(0.25, 1.0, 4):
        for _ in range(20):
            step = np.linalg.solve(tangent(q, scale), residual(q, scale))
            q = q + step
            if np.max(np.abs(step)) < 1e-11:     # rad; the FD tangent's noise floor is ~1e-13
                break
    k = tangent(q, 1.0)
    d.qpos[:] = q
    mujoco.mj_forward(model, d)
    return d, k


@functools.lru_cache(maxsize=None)
def _kirchhoff_compliance(alpha: float) -> float:
    """dz/dF_z of the tip of the Kirchhoff cantilever under the in-plane dead tip load alpha EI / L^2 (-y).
    The mirror symmetry z -> -z makes z odd in F_z, so z(F_z) / F_z at F_z = 1e-4 P is the derivative to
    O(F_z^2) ~ 1e-8."""
    p = alpha * EI / L**2
    fz = 1e-4 * p
    sol = solve_cantilever(L, (GJ, EI, EI), tip_force_n=(0.0, -p, fz), increments=2)
    assert sol.success, sol.message
    return float(sol.tip_position[2] / fz)


def out_of_plane_compliance_error(alpha: float, nodes_per_span: int, layout: str) -> tuple[float, float]:
    """(relative error of the tip's out-of-plane compliance dz/dF_z, relative in-plane tip error) of a cantilever
    bent in its plane by the dead tip load P = alpha EI / L^2 (-y); truth: Kirchhoff shooting and the elastica.
    MuJoCo's compliance is that of its static tangent at the equilibrium (J_z K^-1 J_z^T)."""
    p = alpha * EI / L**2
    model = build_cantilever(SECTION, L, n_spans=DEFAULT_SPANS, nodes_per_span=nodes_per_span, layout=layout)
    d, k = _static_tangent(model, np.array([0.0, -p, 0.0]))
    jp = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, d, jp, None, 0)
    c = float(jp[2] @ np.linalg.solve(k, jp[2]))
    x, y, _ = cantilever_tip(L, EI, tip_force_n=(0.0, -p))
    e_in = math.hypot(d.site_xpos[0][0] - x, d.site_xpos[0][1] - y) / math.hypot(L - x, y)
    return c / _kirchhoff_compliance(alpha) - 1.0, e_in


def test_bent_rod_out_of_plane_compliance_converges_at_second_order():
    """A cantilever bent by P L^2 / EI = 10 (tip at (0.45 L, -0.81 L) from the clamp, curvature up to
    8 / m at the clamp; the chains' curvature near TL is 11-13 / m) under a small out-of-plane tip force: the
    out-of-plane compliance -- twist and bending coupled by the in-plane curvature -- and the in-plane tip
    converge at second order with the centred layout. Measured, 2 -> 4 nodes per span: compliance error
    -5.61e-3 -> -1.37e-3 (observed order 2.04), in-plane 3.80e-4 -> 9.1e-5 (2.05); the Gauss-Legendre layout
    (identical at 2 nodes) gives -1.71e-3 and 1.18e-4 at 4 nodes (orders 1.71 / 1.68). Bound: order 1.9-2.3,
    and 4 nodes within 1.5e-3 of the Kirchhoff rod."""
    (c2, i2), (c4, i4) = (out_of_plane_compliance_error(10.0, n, "centred") for n in (2, 4))
    for e2, e4 in ((c2, c4), (i2, i4)):
        order = math.log(abs(e2 / e4)) / math.log(2.0)
        assert 1.9 < order < 2.3, (order, e2, e4)
    assert abs(c4) < 1.5e-3, c4
