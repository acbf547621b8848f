"""The corrected stability eigenvalue against cases with known answers, beside Exudyn's built-in one.

* Pendulum (rigid body on a revolute joint with a torsion spring k, mass m at
  distance l): omega^2 = (k +- m g l) / (m l^2 + I_zz) hanging (+) and
  inverted (-). The built-in routine misses the constraint-force stiffness
  and returns k / (m l^2 + I) for both -- asserted, so the test shows it.
* Free vibration of the inverted pendulum measured by SolveDynamic: the
  period matches the corrected omega (0.5 %: time step 1e-3 s over ~10
  periods, period from interpolated zero crossings).
* Euler column (clamped-free, dead compressive tip load): P_cr = pi^2 EI / (4 L^2)
  within 1 % (bisection on the sign of the lowest eigenvalue).
  The built-in routine gets the column and the narrow cantilever right too
  (their loads are dead loads on the beam, no loaded constraint enters the
  mode); the values are printed (-s) beside the corrected ones.
* Narrow cantilever, tip load at the centroid in the stiff plane:
  lateral-torsional buckling at P_cr = 4.0126 sqrt(EI_weak GJ) / L^2 within 2 %
  (stiffness ratio EI_strong / EI_weak = 1000, so pre-buckling deflection
  changes P_cr by < 0.1 %).
* The sparse path (bordered shift-invert, no null space formed, analytic
  tangent) against the dense one (finite differences): the Euler column and
  the lateral-torsional buckling load again with ``method="sparse"``, and the
  robot at one configuration, lowest 12 eigenvalues to 1e-6 relative
  (measured ~1e-8) with the same in-plane / out-of-plane shares; a ramp row's
  4 modes give the same lowest, in-plane and out-of-plane values.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.exudyn import build_cantilever, builtin_eigenvalues, constrained_tangent, stability_eigenvalues
from cpr_sim.exudyn.statics import solve_static

exu = pytest.importorskip("exudyn")
eii = pytest.importorskip("exudyn.itemInterface")

M, LEN, K, G, IZZ = 1.0, 0.5, 10.0, 9.81, 0.01


def _pendulum(inverted: bool):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    s = 1.0 if inverted else -1.0
    n = mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=[0.0, s * LEN, 0.0, 0.0, 0.0, 0.0]))
    b = mbs.AddObject(eii.ObjectRigidBody(nodeNumber=n, mass=M, inertia=[IZZ, IZZ, IZZ, 0, 0, 0]))
    gr = mbs.AddObject(eii.ObjectGround())
    mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=gr, localPosition=[0.0, 0.0, 0.0]))
    mb = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=b, localPosition=[0.0, -s * LEN, 0.0]))
    mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mg, mb], constrainedAxes=[1, 1, 1, 1, 1, 0]))
    mbs.AddObject(eii.ObjectConnectorTorsionalSpringDamper(markerNumbers=[mg, mb], stiffness=K))
    mc = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b))
    mbs.AddLoad(eii.LoadMassProportional(markerNumber=mc, loadVector=[0.0, -G, 0.0]))
    mbs.Assemble()
    solve_static(mbs)
    return sc, mbs, n


@pytest.mark.parametrize("inverted", [False, True])
def test_pendulum_corrected_vs_builtin(inverted):
    _, mbs, _ = _pendulum(inverted)
    exact = (K + (-1 if inverted else 1) * M * G * LEN) / (M * LEN**2 + IZZ)
    r = stability_eigenvalues(mbs)
    assert r.n_free == 1
    assert r.lowest == pytest.approx(exact, rel=1e-6)
    # the built-in routine: same value hanging and inverted (spring only) -- wrong by m g l
    b = builtin_eigenvalues(mbs)
    assert b[0] == pytest.approx(K / (M * LEN**2 + IZZ), rel=1e-6)
    assert abs(b[0] - exact) > 0.3 * exact


def test_pendulum_unstable_when_gravity_wins():
    global K
    k_saved, K = K, 2.0  # k < m g l: the inverted pendulum falls
    try:
        _, mbs, _ = _pendulum(True)
        r = stability_eigenvalues(mbs)
        assert r.lowest == pytest.approx((2.0 - M * G * LEN) / (M * LEN**2 + IZZ), rel=1e-6)
        assert not r.stable
        assert builtin_eigenvalues(mbs)[0] > 0  # built-in calls it stable
        # and its default (absolute values) could not show a negative eigenvalue anyway
        assert np.all(np.asarray(mbs.ComputeODE2Eigenvalues()[0]) >= 0)
    finally:
        K = k_saved


def test_colored_finite_differences_equal_full_ones():
    _, mbs, _ = _pendulum(True)
    a = constrained_tangent(mbs, colored=True).stiffness
    b = constrained_tangent(mbs, colored=False).stiffness
    assert np.array_equal(a, b)


def test_inverted_pendulum_free_vibration_frequency():
    _, mbs, n = _pendulum(True)
    w2 = stability_eigenvalues(mbs).lowest
    sd = mbs.systemData
    st = sd.GetSystemState(exu.ConfigurationType.Current)
    sd.SetSystemState(st, exu.ConfigurationType.Initial)
    v = np.zeros(6)
    # small initial angular velocity about the joint: rz rate and the matching COM velocity
    v[5], v[0] = 0.01, -0.01 * LEN
    sd.SetODE2Coordinates_t(v, exu.ConfigurationType.Initial)
    ss = exu.SimulationSettings()
    t_end, dt = 10.0, 1e-3
    ss.timeIntegration.endTime = t_end
    ss.timeIntegration.numberOfSteps = int(t_end / dt)
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    ss.solution.file.write = False
    rec = []
    mbs.SetPreStepUserFunction(lambda m, t: rec.append((t, m.systemData.GetODE2Coordinates()[5])) or True)
    mbs.SolveDynamic(ss)
    t, a = np.array(rec).T
    i = np.nonzero((a[:-1] < 0) & (a[1:] >= 0))[0]
    tz = t[i] - a[i] * (t[i + 1] - t[i]) / (a[i + 1] - a[i])
    period = float(np.mean(np.diff(tz)))
    w_meas = 2 * math.pi / period
    assert w_meas**2 == pytest.approx(w2, rel=1e-2)
    assert abs(w_meas**2 - builtin_eigenvalues(mbs)[0]) > 0.3 * w2


def _rod_section(ei_y, ei_z, gj, ea=1e7, ga=1e7):
    return np.diag([ea, ga, ga, gj, ei_y, ei_z])


def _critical_load(make, p_lo, p_hi, *, use_builtin=False, iters=14, method="auto"):
    """Bisect the dead tip load between vectors p_lo (stable) and p_hi (unstable) at which the
    lowest eigenvalue changes sign; returns the load vector (accuracy 2^-14 of the bracket)."""
    def unstable(c):
        rod = make()
        rod.set_tip_load(force_n=(1 - c) * np.asarray(p_lo) + c * np.asarray(p_hi))
        solve_static(rod.mbs, load_steps=5)
        w = builtin_eigenvalues(rod.mbs) if use_builtin else stability_eigenvalues(rod.mbs, method=method).omega2
        return w[0] <= 0
    assert not unstable(0.0) and unstable(1.0)
    a, b = 0.0, 1.0
    for _ in range(iters):
        c = 0.5 * (a + b)
        a, b = (a, c) if unstable(c) else (c, b)
    c = 0.5 * (a + b)
    return (1 - c) * np.asarray(p_lo) + c * np.asarray(p_hi)


EI, L_COL, N_EL = 0.02835, 0.56, 18


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_euler_column_critical_load(method):
    pcr = math.pi**2 * EI / (4 * L_COL**2)
    make = lambda: build_cantilever(L_COL, _rod_section(EI, EI, 0.77 * EI, ea=1e5, ga=4e4), n_elements=N_EL,
                                    mass_per_length=6e-3, inertia_per_length=np.diag([1e-9, 5e-10, 5e-10]))
    found = _critical_load(make, (-0.5 * pcr, 0.0, 0.0), (-1.5 * pcr, 0.0, 0.0), method=method)
    assert -found[0] == pytest.approx(pcr, rel=1e-2)
    if method == "sparse":
        return
    found_b = _critical_load(make, (-0.5 * pcr, 0.0, 0.0), (-1.5 * pcr, 0.0, 0.0),
                             use_builtin=True)
    print(f"Euler column: P_cr exact {pcr:.5g} N, corrected {-found[0]:.5g} N, built-in {-found_b[0]:.5g} N")


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_lateral_torsional_buckling_of_narrow_cantilever(method):
    ei_w, ratio, gj = 0.02, 1000.0, 0.015
    pcr = 4.0126 * math.sqrt(ei_w * gj) / L_COL**2
    make = lambda: build_cantilever(L_COL, _rod_section(ei_w, ratio * ei_w, gj, ea=1e6, ga=4e5), n_elements=N_EL,
                                    mass_per_length=6e-3, inertia_per_length=np.diag([2e-9, 1e-9, 1e-9]))
    found = _critical_load(make, (0.0, -0.5 * pcr, 0.0), (0.0, -1.5 * pcr, 0.0), method=method)
    assert -found[1] == pytest.approx(pcr, rel=2e-2)
    if method == "sparse":
        return
    found_b = _critical_load(make, (0.0, -0.5 * pcr, 0.0), (0.0, -1.5 * pcr, 0.0),
                             use_builtin=True)
    print(f"LTB: P_cr exact {pcr:.5g} N, corrected {-found[1]:.5g} N, built-in {-found_b[1]:.5g} N")


def test_sparse_path_equals_dense_path_on_the_robot():
    from cpr_sim.exudyn import build_model, sparse_tangent
    from cpr_sim.exudyn.ramp import RAMP_MODES, reach
    from cpr_sim.params import load_robot

    model = build_model(load_robot())
    _, ok, msg = reach(model, (math.radians(-60), math.radians(-120)))
    assert ok, msg
    mask = model.out_of_plane_mask()
    dense = stability_eigenvalues(model.mbs, out_of_plane_mask=mask, method="dense")
    fast = stability_eigenvalues(model.mbs, out_of_plane_mask=mask, method="sparse")
    assert dense.method == "dense" and fast.method == "sparse" and not fast.note
    assert fast.tangent_method == "analytic" and dense.tangent_method == "finite differences"
    assert fast.n_free == dense.n_free
    np.testing.assert_allclose(fast.omega2[:6], dense.omega2[:6], rtol=1e-6)
    np.testing.assert_allclose(fast.omega2, dense.omega2[:fast.omega2.size], rtol=1e-6)
    np.testing.assert_allclose(fast.out_of_plane_share, dense.out_of_plane_share[:fast.omega2.size], atol=1e-4)
    assert fast.lowest_in_plane == pytest.approx(dense.lowest_in_plane, rel=1e-6)
    assert fast.lowest_out_of_plane == pytest.approx(dense.lowest_out_of_plane, rel=1e-6)
    assert fast.asymmetry < 1e-6
    # the default (auto) is the sparse path at this size, and a warm start gives the same values
    again = stability_eigenvalues(model.mbs, out_of_plane_mask=mask)
    assert again.method == "sparse"
    np.testing.assert_allclose(again.omega2, fast.omega2, rtol=1e-6)
    # the sparse K_t holds exactly the dense entries (same residual evaluations)
    st = sparse_tangent(model.mbs)
    assert np.array_equal(st.stiffness.toarray(), constrained_tangent(model.mbs).stiffness)
    # a ramp row's 4 modes give the three recorded values of the 12 (the lowest of each kind is among them)
    few = stability_eigenvalues(model.mbs, out_of_plane_mask=mask, n_modes=RAMP_MODES)
    assert few.lowest == pytest.approx(fast.lowest, rel=1e-6)
    assert few.lowest_in_plane == pytest.approx(fast.lowest_in_plane, rel=1e-6)
    assert few.lowest_out_of_plane == pytest.approx(fast.lowest_out_of_plane, rel=1e-6)
