"""The Rxyz closed forms of cpr_sim.exudyn.rxyz against independent references (no Exudyn needed).

A against scipy's Rotation (intrinsic XYZ = Rx Ry Rz), to round-off. G (global) and Ḡ (body) against the
angular velocity of central differences of A(θ + t θ̇) (ω̃ = Ȧ Aᵀ, ω̄̃ = Aᵀ Ȧ), and the derivatives of Gᵀv and
Ḡᵀv against central differences of those products, step 1e-6: truncation h² ~ 1e-12 plus round-off
eps / h ~ 1e-10, so 1e-8 asserted. The beam mass at equal node rotations against the consistent mass of a
linear element (∫ N_a N_b dx: L/3 and L/6, exact for the 2-point Gauss rule); rotated rigidly (both nodes
at one A and one ω) its kinetic energy is ½ ωᵀ A (L J) Aᵀ ω; a rigid body's is ½ m v² + m v·(ω × A c) +
½ ωᵀ A J Aᵀ ω. The ComputeItem agreement of all of these on the robot is tests/exudyn/test_tangent.py.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from cpr_sim.exudyn import rxyz as rx

RNG = np.random.default_rng(3)
THETA = RNG.uniform(-1.2, 1.2, (6, 3))
H = 1e-6


def _unskew(m: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])


def test_rotation_matrix_is_intrinsic_xyz():
    _, a, _, _ = rx.rxyz(THETA)
    assert np.allclose(a, Rotation.from_euler("XYZ", THETA).as_matrix(), rtol=0, atol=1e-15)


def test_g_and_g_bar_give_the_angular_velocity():
    rate = RNG.standard_normal(3)
    for th in THETA:
        _, a, g, gl = rx.rxyz(th[None])
        _, ap, _, _ = rx.rxyz((th + H * rate)[None])
        _, am, _, _ = rx.rxyz((th - H * rate)[None])
        adot = (ap[0] - am[0]) / (2 * H)
        assert np.allclose(_unskew(adot @ a[0].T), g[0] @ rate, atol=1e-8)
        assert np.allclose(_unskew(a[0].T @ adot), gl[0] @ rate, atol=1e-8)


def test_derivatives_of_g_transpose_times_v():
    v = RNG.standard_normal((THETA.shape[0], 3))
    trig, _, _, _ = rx.rxyz(THETA)
    d, dl = rx.d_gt_v(trig, v), rx.d_glt_v(trig, v)
    for j in range(3):
        e = np.zeros(3)
        e[j] = H
        _, _, gp, glp = rx.rxyz(THETA + e)
        _, _, gm, glm = rx.rxyz(THETA - e)
        fd = np.einsum("kji,kj->ki", gp - gm, v) / (2 * H)
        fdl = np.einsum("kji,kj->ki", glp - glm, v) / (2 * H)
        assert np.allclose(d[:, :, j], fd, atol=1e-8)
        assert np.allclose(dl[:, :, j], fdl, atol=1e-8)


def test_beam_mass_of_a_straight_element_is_the_consistent_mass():
    length, rho_a = 0.05, 0.0314
    j = np.diag([2.0, 1.0, 1.0]) * 1e-9
    angles = np.zeros((1, 2, 3))
    m = rx.beam_mass_blocks(angles, np.array([rho_a * length]), (0.5 * length * j)[None])[0]
    i3 = np.eye(3)
    assert np.allclose(m[:3, :3], rho_a * length / 3 * i3, rtol=1e-14, atol=0)
    assert np.allclose(m[:3, 6:9], rho_a * length / 6 * i3, rtol=1e-14, atol=0)
    assert np.allclose(m[3:6, 3:6], length / 3 * j, rtol=1e-14, atol=1e-30)
    assert np.allclose(m[3:6, 9:12], length / 6 * j, rtol=1e-14, atol=1e-30)
    assert np.array_equal(m, m.T)


def test_beam_mass_rotated_rigidly_keeps_its_kinetic_energy():
    """Both nodes at the same rotation A and rates with the same ω: the element's rotational kinetic energy is
    ½ ωᵀ (A (L J) Aᵀ) ω whatever A (the section inertia turns with the element)."""
    length = 0.05
    j = np.diag([2.0, 1.0, 1.0]) * 1e-9
    for th in THETA:
        _, a, g, _ = rx.rxyz(th[None])
        omega = RNG.standard_normal(3)
        rate = np.linalg.solve(g[0], omega)
        m = rx.beam_mass_blocks(np.stack([th, th])[None], np.array([1.0]), (0.5 * length * j)[None])[0]
        qdot = np.concatenate([np.zeros(3), rate, np.zeros(3), rate])
        e = 0.5 * qdot @ m @ qdot
        assert np.isclose(e, 0.5 * omega @ (a[0] @ (length * j) @ a[0].T) @ omega, rtol=1e-12)


def test_rigid_body_mass_gives_the_kinetic_energy_of_its_centre_and_rotation():
    mass, com = 0.004, np.array([0.01, -0.02, 0.005])
    j = np.array([[3.0, 0.2, 0.1], [0.2, 2.0, -0.3], [0.1, -0.3, 4.0]]) * 1e-7
    for th in THETA:
        _, a, g, _ = rx.rxyz(th[None])
        m = rx.rigid_mass_blocks(th[None], np.array([mass]), j[None], com[None])[0]
        v, omega = RNG.standard_normal(3), RNG.standard_normal(3)
        qdot = np.concatenate([v, np.linalg.solve(g[0], omega)])
        # J about the node (the reference point), c its centre of mass: ½ m v² + m v·(ω × A c) + ½ ωᵀ A J Aᵀ ω
        e_ref = 0.5 * mass * v @ v + mass * v @ np.cross(omega, a[0] @ com) + 0.5 * omega @ (a[0] @ j @ a[0].T) @ omega
        assert np.isclose(0.5 * qdot @ m @ qdot, e_ref, rtol=1e-12)
