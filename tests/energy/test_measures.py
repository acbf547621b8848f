"""The compiled per-node measures equal the reference linearisation :func:`analyse`.

``measures`` (one numba call, used by every flood node and boundary
bisection) must give the same eigenvalues, oriented determinant signs,
out-of-plane share and strain as ``analyse``, and the singularity measures
(inverse condition numbers in stiffness-scaled coordinates) to the accuracy
of σ² from the eigenvalues of MᵀM (kernels/stability docstring: measured
absolute error < 1.2e-9, relative < 1e-6 above 1e-5; hence 1e-6 r + 1e-7).
"""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.energy import analyse, build_model, solve_fgsp
from cpr_sim.energy.stability import measures
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints

ROBOT = load_robot()
# stable opening, wide opening past TL (spatial: unstable), tilted, near the T2a fold (sigma = -150, delta 8.6)
CONFIGS_DEG = [(-60.0, -120.0), (40.0, -220.0), (-10.0, -30.0), (-141.4, -158.6)]


@pytest.mark.parametrize("variant", ["planar", "spatial"])
@pytest.mark.parametrize("q_deg", CONFIGS_DEG)
def test_measures_equal_analyse(variant, q_deg):
    model = build_model(ROBOT, variant=variant)
    waypoints = [np.radians([-90 + 40.0, -90 - 40.0]), np.radians([-150 + 40.0, -150 - 40.0])] \
        if q_deg == CONFIGS_DEG[-1] else None
    if q_deg == (-10.0, -30.0):  # the validation's approach (the straight path from the hanging pose stalls there)
        waypoints = approach_waypoints(0.5 * (q_deg[0] + q_deg[1]))
    eq = solve_fgsp(model, np.radians(q_deg), approach=waypoints)
    assert eq.success, eq.message
    ref = analyse(eq, maps=False)
    fast = measures(eq)
    ev = ref.hessian_eigenvalues
    # eigenvalues: same matrix H_r built in another order; 1e-12 relative to the largest
    assert np.allclose(fast.hessian_eigenvalues, ev, rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(ev))))
    assert fast.stable == ref.stable and fast.negative_eigenvalues == int(np.sum(ev < 0))
    for name in ("inverse_condition_T1", "inverse_condition_T2", "inverse_condition_U"):
        r, f = getattr(ref, name), getattr(fast, name)
        assert abs(f - r) <= 1e-6 * r + 1e-7, (name, r, f)
    sZL = np.linalg.slogdet(np.hstack([ref.Z, ref.Lambda]))[0]
    assert fast.sign_T1 == int(np.linalg.slogdet(ref.T1)[0] * sZL)
    assert fast.sign_T2 == int(np.linalg.slogdet(ref.T2)[0] * sZL)
    assert abs(fast.lowest_mode_out_of_plane - ref.lowest_mode_out_of_plane) < 1e-9
    assert fast.max_strain == ref.max_strain
    if variant == "planar":
        assert fast.lowest_mode_out_of_plane == 0.0
