"""The linearised constrained stability test of MuJoCo states against closed forms and MuJoCo's own dynamics.

Closed forms: a pendulum held by a connect equality (its whole stiffness is the constraint-force term
the naive tangent misses), an Euler column (cantilever rod under a compressive dead tip load: the lowest
eigenvalue vanishes at P_cr = pi^2 EI / (4 L^2)) and the cantilever's first bending frequency. On the
robot: the in-plane model's lowest omega^2 against the period of its free vibration, and the full model's
in-plane eigenvalue against the in-plane model's.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest
import scipy.linalg as sla

from cpr_sim.mujoco import MujocoSettings
from cpr_sim.mujoco.quasistatic import InPlaneModel, in_plane_stability
from cpr_sim.mujoco.rod import RodSection, add_rod
from cpr_sim.mujoco.stability import constrained_tangent, robot_stability, stability_eigenvalues
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints, sd_to_q

ROBOT = load_robot()
G = 9.81


def _pendulum(mass: float, inertia: float, arm: float, inverted: bool) -> mujoco.MjModel:
    """A body on slide x, slide y and hinge z, its point ``arm`` above (hanging) or below (inverted) the centre
    of mass connected to the world origin by a connect equality; gravity -y."""
    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, -G, 0.0]
    spec.option.timestep = 1e-3
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    s = 1.0 if inverted else -1.0
    body = spec.worldbody.add_body(name="bob", pos=[0.0, s * arm, 0.0])
    body.explicitinertial = True
    body.mass, body.inertia, body.ipos = mass, [inertia] * 3, [0.0, 0.0, 0.0]
    for name, jt, axis in (("x", mujoco.mjtJoint.mjJNT_SLIDE, [1, 0, 0]), ("y", mujoco.mjtJoint.mjJNT_SLIDE, [0, 1, 0]),
                           ("rz", mujoco.mjtJoint.mjJNT_HINGE, [0, 0, 1])):
        body.add_joint(name=name, type=jt, axis=axis, damping=0.5)
    data = np.zeros(12)
    data[:3] = [0.0, -s * arm, 0.0]
    spec.add_equality(type=mujoco.mjtEq.mjEQ_CONNECT, objtype=mujoco.mjtObj.mjOBJ_BODY, name1="bob", name2="world",
                      data=list(data))
    return spec.compile()


@pytest.mark.parametrize("inverted", [False, True])
def test_pendulum_gets_its_stiffness_from_the_constraint_force(inverted):
    """omega^2 = +-m g l / (I + m l^2) (hanging / inverted) at the settled state; without the constraint-force
    term the tangent is zero (gravity is linear in the slide coordinates and exerts no moment about the
    centre of mass). Measured error 3e-13 (the settled soft constraint carries the weight exactly, and central
    differences of this constraint are exact up to round-off); bound 1e-9."""
    mass, inertia, arm = 0.3, 2e-3, 0.25
    m = _pendulum(mass, inertia, arm, inverted)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=20000)    # 20 s with damping: the soft connect comes to rest under the weight
    before = d.qpos.copy(), d.qvel.copy()
    exact = (-1.0 if inverted else 1.0) * mass * G * arm / (inertia + mass * arm**2)
    res = stability_eigenvalues(m, d)
    assert res.n_free == 1 and res.n_redundant == 1          # the connect's z row has no dof to act on
    assert res.lowest == pytest.approx(exact, rel=1e-9)
    assert res.stable is (not inverted)
    naive = stability_eigenvalues(m, d, constraint_stiffness=False)
    assert abs(naive.lowest) < 1e-6 * abs(exact)
    assert np.array_equal(d.qpos, before[0]) and np.array_equal(d.qvel, before[1])  # caller's state untouched


def _column(n_spans: int, nodes_per_span: int) -> tuple[mujoco.MjModel, mujoco.MjData, RodSection]:
    """One robot rod clamped at the origin along +x, weightless, with a massless tip body at s = L."""
    r = ROBOT.rods
    section = RodSection(r.radius_m, r.bending_stiffness_nm2, r.torsional_stiffness_nm2, r.density_kg_per_m3)
    length = ROBOT.geometry.flexible_length_m
    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, 0.0, 0.0]
    base = spec.worldbody.add_body(name="clamp")
    rh = add_rod(base, name="rod", origin_m=np.zeros(3), length_m=length, n_spans=n_spans,
                 nodes_per_span=nodes_per_span, section=section, damping_time_s=0.0, twist_armature_kg_m2=0.0)
    tip = spec.body(rh.tip_body).add_body(name="tip", pos=[length - rh.node_s_m[-1], 0.0, 0.0])
    tip.explicitinertial = True
    tip.mass, tip.inertia, tip.ipos = 1e-9, [1e-15] * 3, [0.0, 0.0, 0.0]
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d, section


def _critical_load(n_spans: int, nodes_per_span: int) -> float:
    """The smallest compressive tip load at which K_r(P) = K_0 - P G is singular (K linear in a dead load)."""
    m, d, _ = _column(n_spans, nodes_per_span)
    k0 = constrained_tangent(m, d).stiffness
    d.xfrc_applied[m.body("tip").id, 0] = -1.0
    g = k0 - constrained_tangent(m, d).stiffness
    mu = sla.eigvals(k0, g)
    mu = mu.real[np.isfinite(mu) & (np.abs(mu.imag) < 1e-9 * np.abs(mu.real)) & (mu.real > 0)]
    return float(np.min(mu))


def test_euler_column_buckles_at_the_classical_load_with_second_order_convergence():
    """P_cr of the discrete column -> pi^2 EI / (4 L^2): error 6.8e-4 at 9 spans x 2 nodes (the robot's rod),
    1.7e-4 at 18 x 2 (measured); the bound is 1e-3 and the error must fall by 4 +- 0.4 when the nodes
    double (second order, as the midpoint-type quadrature of rod.py)."""
    ei, length = ROBOT.rods.bending_stiffness_nm2, ROBOT.geometry.flexible_length_m
    exact = math.pi**2 * ei / (4 * length**2)
    e1 = _critical_load(9, 2) / exact - 1
    e2 = _critical_load(18, 2) / exact - 1
    assert abs(e1) < 1e-3
    assert e1 / e2 == pytest.approx(4.0, abs=0.4)


def test_euler_column_lowest_eigenvalue_changes_sign_at_the_critical_load():
    """Straight column, dead tip load 0.5 % below / above the classical P_cr (the discretisation error is
    0.07 %): the lowest omega^2 is positive / negative, and the mode is the bending one (both planes)."""
    ei, length = ROBOT.rods.bending_stiffness_nm2, ROBOT.geometry.flexible_length_m
    p_cr = math.pi**2 * ei / (4 * length**2)
    for factor, stable in ((0.995, True), (1.005, False)):
        m, d, _ = _column(9, 2)
        d.xfrc_applied[m.body("tip").id, 0] = -factor * p_cr
        res = stability_eigenvalues(m, d)
        assert res.stable is stable
        assert res.omega2[0] == pytest.approx(res.omega2[1], rel=1e-4)   # y and z bending: the same


def test_cantilever_first_bending_frequency():
    """omega_1 = 1.8751^2 sqrt(EI / (rho A L^4)) of the Euler-Bernoulli cantilever: measured error -5e-6 at
    9 x 2 nodes (the rigid pieces' rotary inertia; the bending quadrature is exact here to that level);
    bound 1e-4."""
    m, d, section = _column(9, 2)
    rho_a = section.density_kg_per_m3 * math.pi * section.radius_m**2
    length = ROBOT.geometry.flexible_length_m
    w1 = 1.875104068711961**2 * math.sqrt(section.bending_stiffness_nm2 / (rho_a * length**4))
    res = stability_eigenvalues(m, d, n_modes=2)
    assert res.omega2[0] == pytest.approx(w1**2, rel=1e-4)


@pytest.fixture(scope="module")
def settled_in_plane() -> InPlaneModel:
    """The in-plane model at rest at (sigma, delta) = (-60, 40) deg (a stable point of the validation)."""
    from cpr_sim.mujoco.quasistatic import reach_in_plane

    ipm = InPlaneModel(ROBOT, MujocoSettings())
    ok, msg = reach_in_plane(ipm, np.radians(sd_to_q(-60.0, 40.0)), approach_waypoints(-60.0))
    assert ok, msg
    return ipm


def test_lowest_eigenvalue_is_the_free_vibration_of_the_simulated_model(settled_in_plane):
    """The in-plane model's lowest omega^2 against the period of its own undamped free vibration in that mode
    (1 ms steps, 1 mm EE amplitude, rod damping off): measured 0.1 % apart at (-60, 40) deg (MuJoCo's welds
    are soft springs); bound 1 %."""
    ipm = settled_in_plane
    m0, d0 = ipm.model, ipm.data
    res = stability_eigenvalues(m0, d0, fixed_dofs=ipm.motor_dof)
    m = copy.deepcopy(m0)
    keep = m.dof_damping[ipm.motor_dof].copy()
    m.dof_damping[:] = 0.0
    m.dof_damping[ipm.motor_dof] = keep
    m.opt.timestep = 1e-3
    d = copy.copy(d0)
    phi = res.modes[:, 0]
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jac, None, ipm.ee_site)
    direction = jac[:2] @ phi / np.linalg.norm(jac[:2] @ phi)
    d.qvel[:] = 1e-3 / np.linalg.norm(jac[:2] @ phi) * phi * math.sqrt(res.lowest)
    x0 = d.site_xpos[ipm.ee_site][:2].copy()
    period = 2 * math.pi / math.sqrt(res.lowest)
    xs, ts = [], []
    for _ in range(int(3.3 * period / m.opt.timestep)):
        mujoco.mj_step(m, d)
        xs.append((d.site_xpos[ipm.ee_site][:2] - x0) @ direction)
        ts.append(d.time)
    xs, ts = np.array(xs) - np.mean(xs), np.array(ts)
    k = np.nonzero(np.diff(np.sign(xs)) != 0)[0]
    zeros = ts[k] - xs[k] * (ts[k + 1] - ts[k]) / (xs[k + 1] - xs[k])
    # whole periods (every other zero crossing): the half periods alternate when the oscillation's centre
    # is not exactly the sample mean
    measured = float(np.mean(zeros[2:] - zeros[:-2]))
    assert len(zeros) >= 5
    assert (2 * math.pi / measured) ** 2 == pytest.approx(res.lowest, rel=1e-2)


def test_full_model_agrees_with_the_in_plane_model_in_plane(settled_in_plane):
    """At the same in-plane state, the lowest in-plane omega^2 of the full model (all 435 dofs, out-of-plane
    modes classified by their kinetic energy) equals the in-plane model's lowest (147 dofs): measured
    relative difference < 1e-4 (the redundant welds' force split differs); bound 1e-3. The first
    out-of-plane mode has share ~1, the in-plane one ~0."""
    ipm = settled_in_plane
    planar = stability_eigenvalues(ipm.model, ipm.data, fixed_dofs=ipm.motor_dof)
    full = robot_stability(ipm.full, ipm.full_data())
    assert full.lowest_in_plane == pytest.approx(planar.lowest, rel=1e-3)
    assert np.all(planar.out_of_plane_share < 1e-9)
    shares = full.out_of_plane_share[:4]
    assert np.all((shares < 1e-3) | (shares > 0.99))   # a spacer turning about its carrier rod moves in-plane a little
    assert full.asymmetry < 1e-6 and full.singular_gap[1] > 1e3 * full.singular_gap[0]


def test_in_plane_stability_reports_a_stable_point(settled_in_plane):
    res, ee, msg = in_plane_stability(ROBOT, np.radians(sd_to_q(-60.0, 40.0)), approach=approach_waypoints(-60.0))
    assert res is not None and res.stable, msg
    assert np.allclose(ee, settled_in_plane.ee_position(), atol=1e-6)


def test_bad_arguments_are_refused():
    m, d, _ = _column(2, 2)
    with pytest.raises(ValueError, match="fd_step"):
        constrained_tangent(m, d, fd_step=0.0)
    with pytest.raises(ValueError, match="rank_tol"):
        constrained_tangent(m, d, rank_tol=2.0)


def test_staged_residual_is_bit_identical_to_the_full_forward_stages(settled_in_plane):
    """The finite-difference residual runs only the stages qfrc_smooth and the constraint Jacobian depend on
    (no mass matrix, collision or constraint projection); at displaced states of the robot it gives exactly
    the numbers of mj_fwdPosition ... mj_fwdAcceleration (so the same tangent, to the last bit). With a
    body force applied (xfrc_applied, mapped to dofs only inside mj_fwdAcceleration) it takes the full path."""
    from cpr_sim.mujoco.stability import _Residual

    ipm = settled_in_plane
    fd = ipm.full_data()
    fast, full = _Residual(ipm.full.model, fd), _Residual(ipm.full.model, fd)
    full._stages = False
    lam = fd.efc_force.copy()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = fast.displaced(rng.standard_normal(ipm.full.model.nv), 1e-4)
        assert np.array_equal(fast.smooth(q), full.smooth(q))
        assert np.array_equal(fast.jac_t(lam), full.jac_t(lam))
    fd.xfrc_applied[ipm.full.model.nbody - 1, 2] = 1e-3
    assert not _Residual(ipm.full.model, fd)._stages
