"""Rod kinematics: exact derivatives (vs central differences), integrator order, conventions.

Tolerances: central differences with ε = 1e-5 have truncation error ~ε²/6·|f'''|
≈ 1e-11 and round-off ~1e-16/ε ≈ 1e-11 for O(1) quantities, so the analytic
derivatives must match to 1e-8 (absolute, values are O(1)); a sign or
missing-term error shows up at 1e-2 .. 1e0.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cpr_sim.energy import Rod, basis, centerline, evaluate_kinematics, max_bending_curvature, rot_z

from .conftest import central_difference, hat

EPS = 1e-5
TOL = 1e-8


#: interior arc lengths (fractions of L) of the point-load positions checked with the tip; 1.0 is the tip
POINTS = (0.23, 0.5, 0.81, 1.0)


def _kin(case, v, order=2, points=()):
    rod, _, _, pc, rc = case
    return evaluate_kinematics(rod, v[:-1], v[-1], pc, rc, order=order,
                               points=tuple(f * rod.length_m for f in points))


def _dR(kin):
    return np.stack([hat(kin.tip_twist[:, k]) @ kin.tip_rotation for k in range(kin.tip_twist.shape[1])], -1)


def test_first_derivatives_match_central_differences(rod_case):
    rod, q, qa, pc, rc = rod_case
    v = np.r_[q, qa]
    kin = _kin(rod_case, v)
    assert kin.d_tip_position.shape == (3, rod.n_variables)
    np.testing.assert_allclose(kin.d_tip_position, central_difference(lambda x: _kin(rod_case, x, 0).tip_position, v, EPS), atol=TOL)
    np.testing.assert_allclose(_dR(kin), central_difference(lambda x: _kin(rod_case, x, 0).tip_rotation, v, EPS), atol=TOL)
    np.testing.assert_allclose(kin.d_position_integral,
                               central_difference(lambda x: _kin(rod_case, x, 0).position_integral, v, EPS), atol=TOL)


def test_point_position_derivatives_match_central_differences(rod_case):
    """p(s_k) at interior arc lengths: first and second derivatives against central differences."""
    rod, q, qa, pc, rc = rod_case
    v = np.r_[q, qa]
    kin = _kin(rod_case, v, 2, POINTS)
    assert kin.point_positions.shape == (len(POINTS), 3)
    np.testing.assert_allclose(kin.d_point_positions,
                               central_difference(lambda x: _kin(rod_case, x, 0, POINTS).point_positions, v, EPS),
                               atol=TOL)
    np.testing.assert_allclose(kin.dd_point_positions,
                               central_difference(lambda x: _kin(rod_case, x, 1, POINTS).d_point_positions, v, EPS),
                               atol=TOL)
    np.testing.assert_array_equal(kin.dd_point_positions, np.swapaxes(kin.dd_point_positions, -1, -2))
    # the point at s = L is the tip (the same partial sum; ∂² differs by the order of one rounding)
    np.testing.assert_array_equal(kin.point_positions[-1], kin.tip_position)
    np.testing.assert_allclose(kin.dd_point_positions[-1], kin.dd_tip_position, rtol=0, atol=1e-14)


def test_point_positions_lie_on_the_centerline():
    """p(s_k) from the kernel equals the centreline integrated independently (DOP853) at s_k.

    The kernel's grid ends a step at each s_k. These curvatures are large
    (|u| up to ~5/m on L = 0.8 m); measured errors 9.6e-6, 1.5e-6, 1.0e-7,
    6.4e-9 m at 12, 24, 48, 96 steps (fourth order), so 48 steps and 1e-6 L.
    """
    rng = np.random.default_rng(8)
    n, length = 4, 0.8
    q = rng.normal(size=3 * n) * 1.5
    pts = (0.1, 0.37, 0.5, 0.66)

    def rhs(s, y):
        R = y[:9].reshape(3, 3)
        phi = basis.mode_values(np.array([s]), length, n)[0]
        u = np.array([phi @ q[2 * n:], phi @ q[n:2 * n], phi @ q[:n]])
        return np.r_[(R @ hat(u)).ravel(), R[:, 0]]

    sol = solve_ivp(rhs, (0, length), np.r_[np.eye(3).ravel(), 0, 0, 0], method="DOP853", rtol=1e-13,
                    atol=1e-14, t_eval=pts)
    k = evaluate_kinematics(Rod(length, modes=n, planar=False, steps=48), q, order=0, points=pts[::-1])
    np.testing.assert_allclose(k.point_positions[::-1], sol.y[9:].T, atol=1e-6 * length)
    qp = q[:n]
    kp = evaluate_kinematics(Rod(length, modes=n, planar=True), qp, order=0, points=pts)
    th = lambda s: float(basis.mode_integrals(np.array([s]), length, n)[0] @ qp)
    ref = solve_ivp(lambda s, y: [np.cos(th(s)), np.sin(th(s))], (0, length), [0.0, 0.0], rtol=1e-13, atol=1e-14,
                    t_eval=pts)
    np.testing.assert_allclose(kp.point_positions[:, :2], ref.y.T, atol=1e-9 * length)


def test_points_are_validated():
    rod = Rod(1.0, modes=2, planar=False)
    for bad in (0.0, -0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match=r"arc length of a point load must"):
            evaluate_kinematics(rod, np.zeros(rod.n_elastic), points=(bad,))


def test_second_derivatives_match_central_differences_and_are_symmetric(rod_case):
    rod, q, qa, pc, rc = rod_case
    v = np.r_[q, qa]
    kin = _kin(rod_case, v)
    np.testing.assert_allclose(kin.dd_tip_position,
                               central_difference(lambda x: _kin(rod_case, x, 1).d_tip_position, v, EPS), atol=TOL)
    np.testing.assert_allclose(kin.dd_tip_rotation, central_difference(lambda x: _dR(_kin(rod_case, x, 1)), v, EPS), atol=TOL)
    np.testing.assert_allclose(kin.dd_position_integral,
                               central_difference(lambda x: _kin(rod_case, x, 1).d_position_integral, v, EPS), atol=TOL)
    for arr in (kin.dd_tip_position, kin.dd_position_integral):
        np.testing.assert_array_equal(arr, np.swapaxes(arr, -1, -2))
    np.testing.assert_array_equal(kin.dd_tip_rotation, np.swapaxes(kin.dd_tip_rotation, -1, -2))


def test_clamp_conventions():
    # straight rod: tip at p0 + L R0 e1, R_tip = R0, ∫p = L p0 + L²/2 R0 e1
    for planar in (True, False):
        rod = Rod(0.5, (1.0, 2.0, 3.0), modes=2, planar=planar)
        pc = np.array([0.01, 0.02, 0.0])
        k = evaluate_kinematics(rod, np.zeros(rod.n_elastic), 0.7, pc)
        rz = rot_z(0.7)
        np.testing.assert_allclose(k.tip_position, rz @ pc + 0.5 * rz[:, 0], atol=1e-14)
        np.testing.assert_allclose(k.tip_rotation, rz, atol=1e-14)
        np.testing.assert_allclose(k.position_integral, 0.5 * rz @ pc + 0.125 * rz[:, 0], atol=1e-14)
        np.testing.assert_allclose(k.tip_twist[:, -1], [0, 0, 1], atol=0)


def test_spatial_in_plane_block_reproduces_planar():
    # q in the K_x block bends about e3 = world z: the spatial rod stays planar
    rng = np.random.default_rng(3)
    n = 5
    qp = rng.normal(size=n)
    kp = evaluate_kinematics(Rod(1.0, modes=n, planar=True, steps=32), qp, 0.2)
    ks = evaluate_kinematics(Rod(1.0, modes=n, planar=False, steps=64), np.r_[qp, np.zeros(2 * n)], 0.2)
    np.testing.assert_allclose(ks.tip_position, kp.tip_position, atol=1e-7)
    np.testing.assert_allclose(ks.tip_rotation, kp.tip_rotation, atol=1e-7)
    assert abs(ks.tip_position[2]) < 1e-14
    # pure torsion block: a straight twisted rod, tip rotation Rx(∫u1)
    q = np.zeros(3 * n)
    q[2 * n] = 0.9  # mean twist rate 0.9 rad/m
    k = evaluate_kinematics(Rod(1.0, modes=n, planar=False), q)
    np.testing.assert_allclose(k.tip_position, [1, 0, 0], atol=1e-14)
    np.testing.assert_allclose(k.tip_rotation[1:, 1:], [[math.cos(0.9), -math.sin(0.9)],
                                                        [math.sin(0.9), math.cos(0.9)]], atol=1e-14)


def test_spatial_integrator_is_fourth_order():
    """Magnus sign check: against a DOP853 reference the error falls ~16x per halving."""
    rng = np.random.default_rng(1)
    n, length = 4, 1.0
    q = rng.normal(size=3 * n) * 1.5

    def rhs(s, y):
        R = y[:9].reshape(3, 3)
        phi = basis.mode_values(np.array([s]), length, n)[0]
        u = np.array([phi @ q[2 * n:], phi @ q[n:2 * n], phi @ q[:n]])
        return np.r_[(R @ hat(u)).ravel(), R[:, 0]]

    sol = solve_ivp(rhs, (0, length), np.r_[np.eye(3).ravel(), 0, 0, 0], method="DOP853", rtol=1e-13, atol=1e-14)
    errs = []
    for steps in (8, 16, 32):
        k = evaluate_kinematics(Rod(length, modes=n, planar=False, steps=steps), q, order=0)
        errs.append(max(np.abs(k.tip_position - sol.y[9:, -1]).max(),
                        np.abs(k.tip_rotation - sol.y[:9, -1].reshape(3, 3)).max()))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 3.7), (errs, rates)


def test_centerline_and_curvature():
    for planar in (True, False):
        rod = Rod(1.0, modes=3, planar=planar)
        q = np.zeros(rod.n_elastic)
        q[0] = 1.0  # constant in-plane curvature 1/m -> circular arc
        s, p, R = centerline(rod, q, num_points=41)
        np.testing.assert_allclose(p[:, 0], np.sin(s), atol=1e-9)
        np.testing.assert_allclose(p[:, 1], 1 - np.cos(s), atol=1e-9)
        k = evaluate_kinematics(rod, q, order=0)
        np.testing.assert_allclose(p[-1], k.tip_position, atol=1e-9)
        assert abs(max_bending_curvature(rod, q) - 1.0) < 1e-12
