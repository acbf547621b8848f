"""The generated robot in motion: welds, settling against the elastica, events, failures.

Default tests take ~1 min on 2 cores; the long ramps are ``slow``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.mujoco import MujocoSettings, run_ramp, settle
from cpr_sim.params import load_robot
from cpr_sim.ramps import History, Ramp
from cpr_sim.oracles.elastica import cantilever_tip

ROBOT = load_robot()


def test_welds_hold_and_motors_follow_during_a_ramp(tmp_path):
    """Spreading the clamps from (0, 0) to (+-20) deg with the EE sideways: welds < 10 um, < 1e-3 rad."""
    ramp = Ramp.from_degrees((0, 0), (20, -20), 5.0, hold_s=0.5, dwell_s=0.5)
    h = run_ramp(ROBOT, ramp, approach=[(0.0, 0.0)], progress=False, checkpoint=tmp_path / "h")
    assert h.status == "completed", h.message
    ramp_rows = h["phase"] >= 2
    assert h["constraint_violation_m"][ramp_rows].max() < 10e-6
    assert h["constraint_violation_rad"][ramp_rows].max() < 1e-3
    # the position actuators follow the command with the lag kv * rate / kp of the PD law (0.1 deg at
    # 5 deg/s) plus the static error load / kp (~1e-4 rad); the runner records the measured angle
    st = MujocoSettings()
    lag = st.motor_kv_nms_per_rad * ramp.rate_rad_per_s / st.motor_kp_nm_per_rad
    assert np.abs(h["q_a_rad"] - h["q_cmd_rad"])[ramp_rows].max() < lag + 3e-4
    assert np.allclose(h["q_a_rad"][-1], np.radians([20, -20]), atol=math.radians(0.01))
    saved = History.load(tmp_path / "h")
    assert len(saved) == len(h) and saved.status == "completed"


def _chain_cantilever_ee(clamp_deg: float) -> np.ndarray:
    """EE position when both motors are at ``clamp_deg``: independent planar elastica.

    With q1 = q2 the inner chain and the (two) outer chains are parallel
    cantilevers of equal in-plane stiffness (4 rods x EI each) joined at
    the tip through the EE revolute joint, which transmits no moment: each
    carries half the EE weight as a dead tip force, plus its own weight as a
    distributed load. Spacers and the outer tip body are made massless in
    this test so that the load is exactly that. The 2 mm rigid tip part
    adds a tip moment r x F (fixed point on the tip angle).
    """
    g, rods = ROBOT.geometry, ROBOT.rods
    ei = 4 * rods.bending_stiffness_nm2
    weight = ROBOT.end_effector.mass_kg * 9.81 / 2
    w = 4 * rods.linear_density_kg_per_m * 9.81
    phi = math.radians(clamp_deg)
    c, s = math.cos(phi), math.sin(phi)
    # gravity (0, -1) in the clamp frame (x along the clamp)
    gx, gy = -s, -c
    theta = 0.0
    for _ in range(20):
        m_tip = g.rigid_tip_length_m * (math.cos(theta) * weight * gy - math.sin(theta) * weight * gx)
        x, y, theta = cantilever_tip(g.flexible_length_m, ei, tip_force_n=(weight * gx, weight * gy),
                                     tip_moment_nm=m_tip, distributed_force_n_per_m=(w * gx, w * gy))
    x += g.rigid_base_length_m + g.rigid_tip_length_m * math.cos(theta)
    y += g.rigid_tip_length_m * math.sin(theta)
    return np.array([c * x - s * y, s * x + c * y])


@pytest.mark.parametrize("clamp_deg", [0.0, -45.0])
def test_settled_parallel_chains_match_elastica(clamp_deg):
    robot = ROBOT.replace({"spacers.mass_kg": 1e-7})
    st = settle(robot, (math.radians(clamp_deg),) * 2, settings=MujocoSettings(outer_tip_mass_kg=1e-7))
    assert st.converged, st.message
    exact = _chain_cantilever_ee(clamp_deg)
    rest = np.array([math.cos(math.radians(clamp_deg)), math.sin(math.radians(clamp_deg))]) * ROBOT.geometry.link_length_m
    err = np.linalg.norm(np.asarray(st.ee_position_m[:2]) - exact) / np.linalg.norm(exact - rest)
    # observed 0.09 % (0 deg) and 0.19 % (-45 deg) of the deflection (0.34 / 0.38 mm): rod discretisation
    # (0.03 %) plus the bundle's weld residuals; 0.3 % leaves room for the settling tolerance
    assert err < 3e-3, f"clamps at {clamp_deg} deg: EE {st.ee_position_m[:2]} vs elastica {exact}, error {err:.2e}"


def test_snap_is_detected_on_the_outer_boundary():
    """Clamps spread apart with the EE sideways: a snap near +-52 deg (2 deg/s) with q_exp before it."""
    ramp = Ramp.from_degrees((46, -46), (58, -58), 2.0, hold_s=0.5, dwell_s=1.0)
    h = run_ramp(ROBOT, ramp, approach=[(0.0, 0.0)], progress=False)
    assert h.status == "completed", h.message
    ev = h.event("snap")
    assert ev is not None, "no snap detected"
    assert 48.0 < ev.q_exp_deg[0] < 56.0 and ev.q_exp_deg[1] == pytest.approx(-ev.q_exp_deg[0], abs=0.1)
    # the EE jumps: well away from p_exp one second later
    t = h["time_s"]
    k = int(np.searchsorted(t, ev.time_s + 1.5))
    assert np.linalg.norm(h["ee_position_m"][k] - ev.p_exp_m) > 0.03


@pytest.mark.slow
def test_slower_ramp_snaps_earlier():
    """Rate dependence: the detected angle moves toward the quasi-static fold as the rate drops."""
    angles = []
    for rate in (2.0, 0.5):
        h = run_ramp(ROBOT, Ramp.from_degrees((46, -46), (58, -58), rate, hold_s=0.5, dwell_s=1.0),
                     approach=[(0.0, 0.0)], progress=False)
        angles.append(h.event("snap").q_exp_deg[0])
    assert angles[1] < angles[0]


@pytest.mark.slow
def test_out_of_plane_departure_toward_the_axis():
    """Clamps far apart (+-120 -> +-177 deg) pulling the EE toward the axis: |dp_z| grows past 2 mm.

    Measured: |dp_z| grows as A / (q_c - q) (Southwell) with q_c ~ +-177 deg; the 2 mm threshold is
    crossed at +-175 deg (2 deg/s) / +-173.7 deg (1 deg/s) with the default 1e-3 N imperfection.
    """
    ramp = Ramp.from_degrees((30, -210), (87, -267), 2.0, hold_s=0.5, dwell_s=1.0)
    h = run_ramp(ROBOT, ramp, approach=[(math.radians(-50), math.radians(-130))], progress=False)
    ev = h.event("out_of_plane")
    assert ev is not None
    spread = ev.q_exp_deg[0] + 90.0
    assert 160.0 < spread < 177.0
    z0 = abs(h["delta_pz_m"][h["phase"] == 2][0])
    assert z0 < 0.2e-3  # it started in the plane (imperfection response ~0.07 mm)


def test_failed_run_stops_with_a_message_and_keeps_its_history(tmp_path):
    s = MujocoSettings(max_weld_violation_m=1e-9)  # impossible bound: the first loaded step "opens" a weld
    ramp = Ramp.from_degrees((-90, -90), (-80, -100), 5.0, hold_s=0.1, dwell_s=0.0)
    with pytest.warns(RuntimeWarning, match="weld"):
        h = run_ramp(ROBOT, ramp, settings=s, progress=False, checkpoint=tmp_path / "fail")
    assert h.status == "failed" and "weld opened" in h.message and "history recorded so far is kept" in h.message
    assert h.event("failure") is not None
    assert History.load(tmp_path / "fail").status == "failed"


def test_bad_approach_waypoint_is_rejected():
    with pytest.raises(ValueError, match="waypoints"):
        run_ramp(ROBOT, Ramp.from_degrees((0, 0), (1, 1)), approach=[(0.0, float("nan"))], progress=False)


def test_a_ramp_whose_approach_snaps_fails_instead_of_starting_on_another_branch():
    """The default path to (sigma, delta) = (0, 5) deg crosses the T2a fold (delta 11.4 deg): the ramp must not
    start from the branch MuJoCo snapped to (every other engine stops at the fold)."""
    ramp = Ramp.from_degrees([5.0, -5.0], [6.0, -6.0], 2.0, hold_s=0.5, dwell_s=0.1)
    with pytest.warns(RuntimeWarning, match="could not reach the ramp start"):
        h = run_ramp(ROBOT, ramp, progress=False, record_state=False)
    assert h.status == "failed" and "past a fold" in h.message
