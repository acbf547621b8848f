"""Shared fixtures for the single-rod tests: random but reproducible configurations."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cpr_sim.energy import Rod


@pytest.fixture(params=[True, False], ids=["planar", "spatial"])
def rod_case(request):
    """(rod, q_e, clamp_angle, clamp_position, clamp_rotation): non-trivial, O(1) rotations."""
    planar = request.param
    rng = np.random.default_rng(12 if planar else 34)
    rod = Rod(0.7, (2.0, 3.0, 1.5), modes=3, planar=planar, linear_density_kg_per_m=0.4)
    q = rng.normal(size=rod.n_elastic) * 0.8
    if planar:
        rc = Rotation.from_rotvec([0.0, 0.0, 0.4]).as_matrix()
    else:
        rc = Rotation.from_rotvec([0.2, -0.3, 0.4]).as_matrix()
    return rod, q, 0.3, np.array([0.1, -0.05, 0.02]), rc


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def central_difference(fun, v, eps):
    """Column-stacked central differences of ``fun`` (array-valued) at ``v``."""
    cols = []
    for i in range(v.size):
        vp, vm = v.copy(), v.copy()
        vp[i] += eps
        vm[i] -= eps
        cols.append((np.asarray(fun(vp)) - np.asarray(fun(vm))) / (2 * eps))
    return np.stack(cols, axis=-1)
