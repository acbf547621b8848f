"""Energies: gradients and Hessians (w.r.t. v = [q_e, q_a]) vs central differences; validation.

Tolerance: energies are O(1); central differences (ε = 1e-5) are accurate to
~1e-10, so gradients/Hessians must match to 1e-7 relative to the largest entry.
"""

import numpy as np
import pytest

from cpr_sim.energy import (Rod, RodLoads, elastic_energy, evaluate_kinematics, gravity_energy, rod_energy,
                            tip_load_energy)
from cpr_sim.energy.rod import point_force_energy, point_moment_energy

from .conftest import central_difference

EPS = 1e-5


def _energy_fn(case, which):
    rod, _, _, pc, rc = case
    L = rod.length_m
    forces = ((0.3 * L, (0.5, 0.8, -0.6)), (0.71 * L, (-1.1, 0.2, 0.9)), (L, (0.2, -0.4, 0.3)))
    moments = ((0.4 * L, (0.0, 0.0, 0.7)), (L, (0.0, 0.0, -0.3))) if rod.planar else ()
    loads = RodLoads((0.7, -1.2, 0.4), (0.0, 0.0, 0.9), (0.3, -9.81, 0.5), forces, moments)

    def f(v):
        q, qa = v[:-1], v[-1]
        kin = evaluate_kinematics(rod, q, qa, pc, rc, points=loads.force_points)
        if which == "point_forces":
            return point_force_energy(rod, kin, loads.point_forces)
        if which == "point_moments":
            return point_moment_energy(rod, q, loads.point_moments, qa, rc)
        if which == "elastic":
            return elastic_energy(rod, q)
        if which == "gravity":
            return gravity_energy(rod, kin, loads.gravity_m_per_s2)
        if which == "tip":
            return tip_load_energy(rod, q, kin, loads.tip_force_n, loads.tip_moment_nm, qa, rc)
        return rod_energy(rod, loads, q, qa, pc, rc)
    return f


@pytest.mark.parametrize("which", ["elastic", "gravity", "tip", "point_forces", "point_moments", "total"])
def test_energy_derivatives(rod_case, which):
    rod, q, qa, _, _ = rod_case
    f = _energy_fn(rod_case, which)
    v = np.r_[q, qa]
    e = f(v)
    g_fd = central_difference(lambda x: f(x).value, v, EPS)
    h_fd = central_difference(lambda x: f(x).gradient, v, EPS)
    scale = max(1.0, np.abs(e.hessian).max())
    np.testing.assert_allclose(e.gradient, g_fd, atol=1e-7 * scale)
    np.testing.assert_allclose(e.hessian, h_fd, atol=1e-7 * scale)
    np.testing.assert_allclose(e.hessian, e.hessian.T, atol=1e-13 * scale)
    assert e.gradient.shape == (rod.n_variables,)


def test_elastic_energy_is_half_k_u_squared():
    # constant curvature κ in-plane: ½ K_x κ² L (the physical strain energy, with the ½)
    rod = Rod(0.8, (2.0, 5.0, 7.0), modes=3, planar=False)
    q = np.zeros(rod.n_elastic)
    q[0], q[3], q[6] = 0.5, 0.2, 0.1  # K_x in-plane, K_y out-of-plane, K_z torsion blocks
    e = elastic_energy(rod, q)
    assert abs(e.value - 0.5 * 0.8 * (2.0 * 0.25 + 5.0 * 0.04 + 7.0 * 0.01)) < 1e-14


def test_spatial_out_of_plane_moment_is_rejected():
    rod = Rod(1.0, modes=2, planar=False)
    q = np.zeros(rod.n_elastic)
    with pytest.raises(ValueError, match="not conservative"):
        rod_energy(rod, RodLoads(tip_moment_nm=(1.0, 0.0, 0.0)), q)


@pytest.mark.parametrize("kwargs, field", [
    (dict(length_m=-1.0), "length_m"),
    (dict(length_m=1.0, stiffness_nm2=(1.0, 0.0, 1.0)), "K_y"),
    (dict(length_m=1.0, stiffness_nm2=(1.0, float("nan"), 1.0)), "K_y"),
    (dict(length_m=1.0, stiffness_nm2=(1.0, 1.0)), "stiffness_nm2"),
    (dict(length_m=1.0, modes=0), "modes"),
    (dict(length_m=1.0, modes=2.5), "modes"),
    (dict(length_m=1.0, steps=0), "steps"),
    (dict(length_m=1.0, linear_density_kg_per_m=-1.0), "linear_density"),
])
def test_rod_rejects_bad_parameters(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Rod(**kwargs)


def test_point_forces_equal_tip_force_at_the_tip():
    """A point force at s = L is the tip force: same energy, gradient and Hessian to round-off."""
    for planar in (True, False):
        rod = Rod(0.6, (1.0, 2.0, 0.7), modes=3, planar=planar)
        q = np.random.default_rng(1).normal(size=rod.n_elastic) * 0.5
        f = (0.3, -0.8, 0.4)
        a = rod_energy(rod, RodLoads(tip_force_n=f), q, 0.2)
        b = rod_energy(rod, RodLoads(point_forces=((0.6, f),)), q, 0.2)
        assert abs(a.value - b.value) < 1e-15
        np.testing.assert_allclose(b.gradient, a.gradient, rtol=0, atol=1e-14)
        np.testing.assert_allclose(b.hessian, a.hessian, rtol=0, atol=1e-14)


def test_planar_point_moment_is_the_angle_potential():
    """Planar: −M θ(s) exactly; moments at the tip agree with tip_moment_nm."""
    rod = Rod(0.6, (1.0, 2.0, 0.7), modes=3, planar=True)
    q = np.array([0.4, -0.2, 0.1])
    a = rod_energy(rod, RodLoads(tip_moment_nm=(0.0, 0.0, 0.5)), q, 0.3)
    b = rod_energy(rod, RodLoads(point_moments=((0.6, (0.0, 0.0, 0.5)),)), q, 0.3)
    assert abs(a.value - b.value) < 1e-14
    np.testing.assert_allclose(b.gradient, a.gradient, atol=1e-14)


def test_spatial_point_moments_are_refused_with_the_reason():
    rod = Rod(1.0, modes=2, planar=False)
    q = np.zeros(rod.n_elastic)
    with pytest.raises(ValueError, match="no potential for finite rotations"):
        rod_energy(rod, RodLoads(point_moments=((0.5, (0.0, 0.0, 1.0)),)), q)


@pytest.mark.parametrize("kwargs, match", [
    (dict(point_forces=((0.5, (1.0, 2.0)),)), r"point_forces\[0\] vector"),
    (dict(point_forces=((-0.1, (1.0, 2.0, 0.0)),)), r"point_forces\[0\]: arc length"),
    (dict(point_forces=(0.5,)), r"point_forces\[0\] must be a pair"),
    (dict(point_moments=((float("inf"), (0.0, 0.0, 1.0)),)), r"point_moments\[0\]: arc length"),
])
def test_point_loads_are_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RodLoads(**kwargs)


def test_point_force_beyond_the_rod_is_refused():
    rod = Rod(1.0, modes=2)
    with pytest.raises(ValueError, match=r"\(0, L = 1 m\]"):
        rod_energy(rod, RodLoads(point_forces=((1.2, (0.0, 1.0, 0.0)),)), np.zeros(2))


def test_loads_and_q_are_validated():
    with pytest.raises(ValueError, match="tip_force_n"):
        RodLoads(tip_force_n=(1.0, 2.0))
    with pytest.raises(ValueError, match="q_e must have 4"):
        evaluate_kinematics(Rod(1.0, modes=4), np.zeros(3))
    with pytest.raises(ValueError, match="rotation about z"):
        evaluate_kinematics(Rod(1.0, modes=2), np.zeros(2), clamp_rotation=np.diag([1.0, -1.0, -1.0]))
