"""The analytic tangent of cpr_sim.exudyn.tangent against central differences of Exudyn's own residual.

The finite-difference tangent (``sparse_tangent`` / ``constrained_tangent``: central differences of
``ComputeNewtonResidual`` at fixed λ, step 1e-6) is the independent truth. Its error is truncation
(h² |r'''|) plus round-off (eps |r| / h): on the default robot the two agree to 7e-11 of the largest
entry (1.5e7 N/m), so 1e-8 of it is asserted there; on the small systems below the entries are O(1-100)
and the bound is 1e-6 of the largest entry.

Systems: the robot (beams, rigid bodies, clamps and the EE revolute as generic joints, coordinate
constraints, mass-proportional loads, a force vector) at a loaded state; a pendulum whose revolute
joint is fixed to the ground (a marker without coordinates) with a torsional spring (a connector's
Jacobian) under gravity, hanging and inverted; a cantilever with a tip torque, whose generalised load
depends on the node rotation (a load Jacobian). A system with a joint type the analytic tangent does
not cover falls back to finite differences with the reason given.

The closed forms that replace ComputeItem calls on Rxyz nodes equal the ComputeItem path to 1e-12 (measured
0 to 4e-17 of the largest entry) at a reached state and at a perturbed, out-of-plane one, on the default
robot and on a variant; a closed form that disagrees with ComputeItem when the plan is built (here: one
right in the plane only, and a beam mass off by 1e-9) leaves its items to ComputeItem.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.exudyn import (SparseTangent, analytic_tangent, build_cantilever, build_model, constrained_tangent,
                            sparse_tangent, stability_eigenvalues)
from cpr_sim.exudyn.ramp import reach
from cpr_sim.exudyn.statics import solve_static
from cpr_sim.exudyn.tangent import (analytic_stiffness, constraint_force_stiffness, constraint_jacobian,
                                    loads_are_constant, sparse_mass, tangent_plan)
from cpr_sim.params import load_robot

exu = pytest.importorskip("exudyn")
eii = pytest.importorskip("exudyn.itemInterface")


@pytest.fixture(scope="module")
def robot_model():
    model = build_model(load_robot())
    _, ok, msg = reach(model, (math.radians(-60), math.radians(-120)))
    assert ok, msg
    return model


def test_robot_tangent_equals_central_differences(robot_model):
    mbs = robot_model.mbs
    assert tangent_plan(mbs).supported
    a = analytic_tangent(mbs)
    f = sparse_tangent(mbs)
    k_fd = f.stiffness.toarray()
    scale = np.abs(k_fd).max()
    assert np.abs(a.stiffness.toarray() - k_fd).max() <= 1e-8 * scale
    # C_q and M: the closed forms against the finite-difference path's Exudyn item functions (bit for bit on the
    # machines we checked; the closed forms are accepted at 1e-12, and so is this)
    c_a, c_f = a.constraint_jacobian.toarray(), f.constraint_jacobian.toarray()
    assert np.abs(c_a - c_f).max() <= 1e-12 * np.abs(c_f).max()
    np.testing.assert_allclose(a.mass.toarray(), f.mass.toarray(), rtol=0, atol=1e-15 * np.abs(f.mass).max())
    assert a.residual_norm == pytest.approx(f.residual_norm, rel=1e-6, abs=1e-12)
    assert loads_are_constant(mbs)


def test_robot_eigenvalues_analytic_equal_finite_differences(robot_model):
    mbs = robot_model.mbs
    mask = robot_model.out_of_plane_mask()
    a = stability_eigenvalues(mbs, out_of_plane_mask=mask)
    f = stability_eigenvalues(mbs, out_of_plane_mask=mask, tangent_method="fd")
    assert a.tangent_method == "analytic" and f.tangent_method == "finite differences"
    # the eigen-solver converges to 1e-6 in its residual; the values agree to ~1e-9 (measured)
    np.testing.assert_allclose(a.omega2, f.omega2, rtol=1e-6)
    assert a.lowest_in_plane == pytest.approx(f.lowest_in_plane, rel=1e-6)
    assert a.lowest_out_of_plane == pytest.approx(f.lowest_out_of_plane, rel=1e-6)
    # that agreement tests the constraint-force stiffness too: without it the values move by 3e-4..1.5e-3
    tg = analytic_tangent(mbs)
    elastic = SparseTangent(tg.stiffness + constraint_force_stiffness(mbs), tg.constraint_jacobian, tg.mass,
                            tg.residual_norm)
    e = stability_eigenvalues(mbs, out_of_plane_mask=mask, tangent=elastic)
    assert np.all(np.abs(e.omega2[:4] / a.omega2[:4] - 1) > 1e-4)


def _pendulum(inverted: bool, joint: str = "generic"):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    s, length = (1.0 if inverted else -1.0), 0.5
    n = mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=[0.0, s * length, 0.0, 0.0, 0.0, 0.0]))
    b = mbs.AddObject(eii.ObjectRigidBody(nodeNumber=n, mass=1.0, inertia=[0.01, 0.01, 0.01, 0, 0, 0]))
    gr = mbs.AddObject(eii.ObjectGround())
    mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=gr, localPosition=[0.0, 0.0, 0.0]))
    mb = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=b, localPosition=[0.0, -s * length, 0.0]))
    if joint == "generic":
        mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mg, mb], constrainedAxes=[1, 1, 1, 1, 1, 0]))
    else:
        mbs.AddObject(eii.ObjectJointRevoluteZ(markerNumbers=[mg, mb]))
    mbs.AddObject(eii.ObjectConnectorTorsionalSpringDamper(markerNumbers=[mg, mb], stiffness=10.0))
    mc = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b))
    mbs.AddLoad(eii.LoadMassProportional(markerNumber=mc, loadVector=[0.0, -9.81, 0.0]))
    mbs.Assemble()
    solve_static(mbs)
    return sc, mbs


@pytest.mark.parametrize("inverted", [False, True])
def test_pendulum_tangent_equals_central_differences(inverted):
    _, mbs = _pendulum(inverted)
    a = analytic_tangent(mbs).stiffness.toarray()
    f = constrained_tangent(mbs).stiffness
    assert np.abs(a - f).max() <= 1e-6 * np.abs(f).max()
    # Exudyn's Newton Jacobian (its ODE2 block is -dr/dq without the constraint forces) plus the
    # constraint-force stiffness is the full -K_t
    ss = exu.SimulationSettings()
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    ss.staticSolver.useLoadFactor = False
    ss.solution.file.write = False
    state = mbs.systemData.GetSystemState()
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, ss)
    mbs.systemData.SetSystemState(state)
    solver.ComputeNewtonJacobian(mbs, ss)
    n = mbs.systemData.ODE2Size()
    jac = np.array(solver.GetSystemJacobian())[:n, :n]
    solver.FinalizeSolver(mbs, ss)
    mbs.systemData.SetSystemState(state)
    kl = constraint_force_stiffness(mbs).toarray()
    assert np.abs(kl).max() > 1.0     # m g l = 4.9 N m: the term the built-in Jacobian misses
    assert np.abs(jac + kl + a).max() <= 1e-6 * np.abs(f).max()


def test_cantilever_with_tip_torque_has_a_load_jacobian():
    rod = build_cantilever(0.5, np.diag([1e6, 4e5, 4e5, 2.0, 3.0, 3.0]), n_elements=8, mass_per_length=0.01,
                           inertia_per_length=np.diag([2e-9, 1e-9, 1e-9]))
    rod.set_tip_load(force_n=(0.0, -2.0, 0.5), torque_nm=(0.3, 0.2, -0.4))
    solve_static(rod.mbs, load_steps=4)
    a = analytic_tangent(rod.mbs).stiffness.toarray()
    f = constrained_tangent(rod.mbs).stiffness
    assert np.abs(a - f).max() <= 1e-6 * np.abs(f).max()
    assert not loads_are_constant(rod.mbs)      # a torque load on a rotating node (whatever its value)


def test_unsupported_joint_falls_back_to_finite_differences():
    _, mbs = _pendulum(True, joint="revoluteZ")
    plan = tangent_plan(mbs)
    assert not plan.supported and "JointRevoluteZ" in plan.reason
    with pytest.raises(ValueError, match="analytic_tangent: .*JointRevoluteZ"):
        analytic_tangent(mbs)
    r = stability_eigenvalues(mbs)
    assert r.tangent_method == "finite differences"
    assert r.lowest == pytest.approx((10.0 - 9.81 * 0.5) / (0.25 + 0.01), rel=1e-6)


def test_plan_is_rebuilt_when_the_system_grows():
    _, mbs = _pendulum(False)
    p1 = tangent_plan(mbs)
    assert tangent_plan(mbs) is p1
    n = mbs.AddNode(eii.NodePoint(referenceCoordinates=[1.0, 0.0, 0.0]))
    mbs.AddObject(eii.ObjectMassPoint(nodeNumber=n, mass=1.0))
    mbs.Assemble()
    p2 = tangent_plan(mbs)
    assert p2 is not p1 and p2.n == p1.n + 3


# --- closed forms (cpr_sim.exudyn.tangent, "Closed forms") against the ComputeItem path -------------------

_PUBLIC = (analytic_stiffness, constraint_force_stiffness, sparse_mass, constraint_jacobian)


def _both_paths(mbs, plan):
    """Each public function's matrix with the closed forms and with ComputeItem throughout."""
    out = {}
    try:
        for use in (True, False):
            plan.closed_forms = use
            out[use] = [f(mbs, plan).toarray() for f in _PUBLIC]
    finally:
        plan.closed_forms = True
    return out[True], out[False]


def _assert_paths_agree(mbs, plan, rtol=1e-12):
    closed, items = _both_paths(mbs, plan)
    for f, a, b in zip(_PUBLIC, closed, items):
        assert a.shape == b.shape, f.__name__
        assert np.abs(a - b).max() <= rtol * np.abs(b).max(), f.__name__
    m = items[2]
    d = np.sqrt(np.abs(np.outer(np.diag(m), np.diag(m))))
    assert np.all(np.abs(closed[2] - m) <= rtol * d)      # the small rotational inertias too


def _assert_all_closed(plan):
    assert plan.joints and all(jg.closed is not None and jg.closed.blocks and jg.closed.jacobian
                                for jg in plan.joints)
    assert sorted(g.kind for g in plan.mass_groups) == ["beam", "rigid"]
    assert len(plan.constraint_item_index) == 12       # the coordinate constraints only


def _out_of_plane(mbs, amplitude=0.05, seed=7):
    """The current ODE2 coordinates and the same with every coordinate perturbed (out-of-plane angles too)."""
    sd = mbs.systemData
    q0 = np.array(sd.GetODE2Coordinates())
    return q0, q0 + amplitude * np.random.default_rng(seed).standard_normal(q0.size)


@pytest.mark.parametrize("state", ["reached", "out of plane"])
def test_robot_closed_forms_equal_compute_item(robot_model, state):
    mbs = robot_model.mbs
    plan = tangent_plan(mbs)
    _assert_all_closed(plan)
    q0, qp = _out_of_plane(mbs)
    try:
        if state == "out of plane":
            mbs.systemData.SetODE2Coordinates(qp)
        _assert_paths_agree(mbs, plan)
    finally:
        mbs.systemData.SetODE2Coordinates(q0)


def test_beam_mass_large_relative_rotation_takes_compute_item(robot_model):
    mbs = robot_model.mbs
    plan = tangent_plan(mbs)
    beams = next(g for g in plan.mass_groups if g.kind == "beam")
    q0 = np.array(mbs.systemData.GetODE2Coordinates())
    q = q0.copy()
    q[beams.coords[0, 1, 5]] += 2.0       # one node rotated by 2 rad against its element neighbour
    try:
        mbs.systemData.SetODE2Coordinates(q)
        from cpr_sim.exudyn import tangent as tg
        assert tg._beam_mass_blocks(beams, q) is None
        _assert_paths_agree(mbs, plan)
    finally:
        mbs.systemData.SetODE2Coordinates(q0)


def test_closed_forms_on_another_robot():
    robot = load_robot().replace({"chains.connecting_constraints": 8, "chains.inner_rods": 2})
    model = build_model(robot)
    _, ok, msg = reach(model, (math.radians(-50), math.radians(-130)))
    assert ok, msg
    mbs = model.mbs
    plan = tangent_plan(mbs)
    assert all(jg.closed is not None and jg.closed.blocks and jg.closed.jacobian for jg in plan.joints)
    assert sorted(g.kind for g in plan.mass_groups) == ["beam", "rigid"]
    _assert_paths_agree(mbs, plan)
    q0, qp = _out_of_plane(mbs, seed=11)
    mbs.systemData.SetODE2Coordinates(qp)
    _assert_paths_agree(mbs, plan)


def test_wrong_closed_forms_fall_back_to_compute_item(monkeypatch):
    from cpr_sim.exudyn import rxyz as rx
    from cpr_sim.exudyn import tangent as tg

    right_gtv_q, right_beam = rx.d_gt_v, tg._beam_mass_blocks

    def gtv_q_in_plane_only(trig, v):
        # drops the term s₁s₀v₁ of ∂(Gᵀv)/∂θ: right in the plane (θ₀ = θ₁ = 0), wrong out of it
        d = right_gtv_q(trig, v)
        d[:, 2, 1] -= trig[3] * trig[1] * v[:, 1]
        return d

    def beam_mass_off(mg, q):
        m = right_beam(mg, q)
        m[:, 3:6, 3:6] *= 1.0 + 1e-9
        return m

    monkeypatch.setattr(rx, "d_gt_v", gtv_q_in_plane_only)
    monkeypatch.setattr(tg, "_beam_mass_blocks", beam_mass_off)
    model = build_model(load_robot())           # the assembly pose: every node in the plane
    mbs = model.mbs
    plan = tangent_plan(mbs)
    assert plan.supported
    # the joint blocks need the Jacobian derivative: ComputeItem; C_q does not use it: closed form
    assert all(jg.closed is not None and not jg.closed.blocks and jg.closed.jacobian for jg in plan.joints)
    assert sorted(g.kind for g in plan.mass_groups) == ["items", "rigid"]
    assert len(next(g for g in plan.mass_groups if g.kind == "items").index) == 288
    # in the plane the wrong derivative agrees with ComputeItem: only the out-of-plane check rejects it
    cf, markers = plan.joints[0].closed, [m for _, m in plan.joints[0].markers]
    trig, a, _, gl = tg._marker_state(cf.m1, np.array(mbs.systemData.GetODE2Coordinates()))
    v = np.tile([0.0, 0.0, 0.0, 0.8, 1.1, -0.6], (len(markers), 1))
    ref = [mbs.ComputeItem(m, exu.ComputeItemType.JacobianTTimesVectorDerivative, vector=v[0].tolist())
           for m in markers]
    assert tg._agree(rx.jtv_derivative(trig, a, gl, cf.m1.offset, v), ref)
    _, ok, msg = reach(model, (math.radians(-60), math.radians(-120)))
    assert ok, msg
    monkeypatch.setattr(rx, "d_gt_v", right_gtv_q)
    monkeypatch.setattr(tg, "_beam_mass_blocks", right_beam)
    assert tangent_plan(mbs) is plan
    closed, items = _both_paths(mbs, plan)
    for f, a, b in zip(_PUBLIC, closed, items):
        if f is constraint_jacobian:   # closed form: bit for bit on the machines we checked, accepted at 1e-12
            assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
        elif f is not sparse_mass:     # the joint blocks are ComputeItem's on both paths
            assert np.array_equal(a, b), f.__name__
    assert np.abs(closed[2] - items[2]).max() <= 1e-15 * np.abs(items[2]).max()
