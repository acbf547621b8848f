"""The Exudyn robot model: what is built, the assembly pose, settling, ramps and bad input.

Independent truths used here: at the assembly pose every rod hangs straight,
so the EE sits at the link length below the axis, lowered only by the axial
stretch of the rods under the hanging weight (W / (n_rods E A) L, a few um);
the model is symmetric about z = 0, so without the imperfection the EE stays
at z = 0 and a symmetric motor pair keeps x = 0 (to Newton tolerance).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.exudyn import ExudynSettings, SettingsError, build_model, run_ramp, settle, stability_eigenvalues
from cpr_sim.exudyn.ramp import reach
from cpr_sim.params import load_robot
from cpr_sim.ramps import Ramp

ROBOT = load_robot()
COARSE = ExudynSettings(elements_per_segment=1)


def test_builder_handles_and_counts():
    m = build_model(ROBOT)
    ch = ROBOT.chains
    n_rods = ch.inner_rods + 2 * ch.outer_rods
    assert len(m.rod_nodes) == n_rods
    assert all(len(v) == ch.connecting_constraints for v in m.spacer_bodies.values())
    assert set(m.spacer_bodies) == {"inner", "outer_pos", "outer_neg"}
    assert set(m.motor_constraints) == {"motor1", "motor2"}
    # every rod node carries 6 coordinates; rods, spacers, 2 motors, EE and outer tip are rigid nodes
    ne = ExudynSettings().elements_per_segment
    n_nodes = n_rods * ((ch.connecting_constraints + 1) * ne + 1) + 3 * ch.connecting_constraints + 4
    assert m.n_ode2 == 6 * n_nodes
    assert np.allclose(m.motor_angles(), (-math.pi / 2, -math.pi / 2))
    # rod z offsets: inner centred on 0, outer chains at +-z_o
    z = {k: m.mbs.GetNodeOutput(v[0], __import__("exudyn").OutputVariableType.Position)[2] for k, v in m.rod_nodes.items()}
    assert sorted(round(v, 6) for k, v in z.items() if k.startswith("inner")) == [-0.015, -0.005, 0.005, 0.015]


def test_assembly_pose_hangs_straight():
    m = build_model(ROBOT, ExudynSettings(imperfection_force_n=0.0))
    _, ok, msg = reach(m, (-math.pi / 2, -math.pi / 2))
    assert ok, msg
    g = 9.81
    n_rods = ROBOT.chains.inner_rods + 2 * ROBOT.chains.outer_rods
    ea = ROBOT.rods.youngs_modulus_pa * ROBOT.rods.area_m2
    weight = (ROBOT.end_effector.mass_kg + 2 * ROBOT.spacers.mass_kg) * g  # EE + outer tip body
    stretch_max = (weight + 3 * ROBOT.chains.connecting_constraints * ROBOT.spacers.mass_kg * g
                   + n_rods * ROBOT.rods.linear_density_kg_per_m * ROBOT.geometry.flexible_length_m * g) \
        / (n_rods * ea) * ROBOT.geometry.flexible_length_m
    p = m.ee_position()
    assert abs(p[0]) < 1e-12 and abs(p[2]) < 1e-12
    drop = -p[1] - ROBOT.geometry.link_length_m
    assert 0 < drop < stretch_max  # only axial stretch, bounded by all weight on the rods
    st = stability_eigenvalues(m.mbs, out_of_plane_mask=m.out_of_plane_mask())
    assert st.stable and st.lowest_in_plane > 0 and st.lowest_out_of_plane > 0
    assert st.asymmetry < 1e-6  # the constrained tangent is symmetric at equilibrium


def test_settle_symmetric_pair_is_symmetric_and_stable():
    # The legs differ only in their spacers (inner chain: n_b spacers, outer: 2 n_b); with
    # near-massless spacers a symmetric motor pair must give x = 0.
    q = (math.radians(-60), math.radians(-120))
    light = ROBOT.replace({"spacers.mass_kg": 1e-9})
    s = settle(light, q, settings=COARSE.replace(imperfection_force_n=0.0))
    assert s.converged, s.message
    assert abs(s.ee_position_m[0]) < 1e-9 and abs(s.ee_position_m[2]) < 1e-12
    assert -0.564 < s.ee_position_m[1] < -0.4
    assert "stable" in s.message and "UNSTABLE" not in s.message
    assert s.residual < 1e-6


def test_settings_and_inputs_are_validated_with_names():
    with pytest.raises(SettingsError, match="elements_per_segment"):
        ExudynSettings(elements_per_segment=0)
    with pytest.raises(SettingsError, match="time_step_s"):
        ExudynSettings(time_step_s=-1.0)
    with pytest.raises(SettingsError, match="unknown"):
        ExudynSettings().replace(no_such_field=1)
    with pytest.raises(TypeError, match="RobotParams"):
        settle("robot.toml", (0.0, 0.0))
    with pytest.raises(ValueError, match="approach waypoints\\[0\\]"):
        settle(ROBOT, (0.0, 0.0), approach=[(float("nan"), 0.0)], settings=COARSE)


def test_unreachable_ramp_start_is_reported_and_history_kept(tmp_path):
    # one Newton iteration cannot converge a 30 deg step: the approach fails, without a fold
    ramp = Ramp.from_degrees((-30.0, -150.0), (-25.0, -155.0), steps=2)
    bad = COARSE.replace(newton_max_iterations=1, approach_step_deg=30.0, ramp_min_step_fraction=0.5)
    h = run_ramp(ROBOT, ramp, settings=bad,
                 progress=False, checkpoint=tmp_path / "h")
    assert h.status == "failed" and "could not reach" in h.message
    assert (tmp_path / "h.npz").exists()


def test_short_ramp_records_eigenvalues(tmp_path):
    ramp = Ramp.from_degrees((-85.0, -95.0), (-80.0, -100.0), steps=2)
    h = run_ramp(ROBOT, ramp, settings=COARSE, progress=False, checkpoint=tmp_path / "r")
    assert h.status == "completed", h.message
    assert len(h) == 3
    assert np.all(h["lowest_eigenvalue"] > 0)
    assert np.allclose(np.degrees(h["q_a_rad"][-1]), (-80.0, -100.0))
    assert np.allclose(h["load_step"], [0.0, 0.5, 1.0])


@pytest.mark.slow
def test_ramp_across_fold_ends_in_limit_point_and_snap(tmp_path):
    """A T2a ramp of the validation protocol (sigma = -60 deg, clamps closing from delta = 12 deg).

    The reference model (with_rod_torsion reading) puts the fold at delta = 4.18 deg, i.e.
    q = (-55.82, -64.18) deg; the static ramp must stop there (within 0.5 deg) and the dynamic
    run from the last stable state must jump: kinetic energy above 1 mJ and the EE displaced
    by more than 10 mm from the limit point.
    """
    approach = [(math.radians(-50), math.radians(-130)), (math.radians(-20), math.radians(-100))]
    ramp = Ramp.from_degrees((-48.0, -72.0), (-56.0, -64.0), steps=16)
    h = run_ramp(ROBOT, ramp, approach=approach, progress=False, checkpoint=tmp_path / "t2a")
    assert h.status == "limit_point", h.message
    lp = h.event("limit_point")
    assert lp.q_exp_deg[0] == pytest.approx(-55.82, abs=0.5)
    assert np.nanmax(h["kinetic_energy_j"]) > 1e-3
    jump = np.linalg.norm(h["ee_position_m"][-1] - np.asarray(lp.p_exp_m))
    assert jump > 0.01, jump

def test_static_ramp_runs_the_perfect_model_settle_the_imperfect_one():
    """A ramp's static rows stay in the plane z = 0 (the model is z-symmetric, so only the imperfection
    force can move the EE out of it) however large the imperfection; ``settle`` applies it (the EE leaves
    the plane by more than round-off). 0.05 N is 500x the default, chosen to make the settle's z obvious."""
    heavy = COARSE.replace(imperfection_force_n=0.05)
    ramp = Ramp.from_degrees((-85.0, -95.0), (-80.0, -100.0), steps=2)
    h = run_ramp(ROBOT, ramp, settings=heavy, progress=False, record_state=False)
    assert h.status == "completed", h.message
    assert np.max(np.abs(h["ee_position_m"][:, 2])) < 1e-10
    assert h.metadata["imperfection_force_n"] == {"static": 0.0, "dynamic": 0.05}
    s = settle(ROBOT, (math.radians(-80.0), math.radians(-100.0)), settings=heavy)
    assert s.converged and s.ee_position_m[2] > 1e-6, s


@pytest.mark.slow
def test_tl_ramp_at_sigma_90_crosses_out_of_plane():
    """The validation's TL ramp at sigma = 90 deg (full case, the member that lost its static solution).

    The reference model (spatial, with_rod_torsion) puts TL at delta = 129.02 deg; Exudyn's chains are
    stiffer in torsion (4 elements per span over-stiffen the S-bending by ~6 %, and the identified chain
    stiffness exceeds the formula; README): measured between delta = 130.52 and 131.02 deg (linear zero
    130.73 deg). The ramp must complete with
    an out-of-plane eigenvalue crossing within 3 deg of the reference, and stay in the plane (|z| < 1 um:
    past the crossing the symmetric branch is unstable and amplifies round-off, measured up to 23 nm on the
    22 TL ramps of the full case; a buckled state would be millimetres out of it).
    """
    from cpr_sim.paths import approach_waypoints, sd_to_q

    dc = 129.02
    ramp = Ramp.from_degrees(sd_to_q(90.0, dc - 8.0), sd_to_q(90.0, dc + 10.0), 1.0, steps=36)
    h = run_ramp(ROBOT, ramp, approach=approach_waypoints(90.0),
                 settings=ExudynSettings(dynamics_after_limit_point=False), progress=False, record_state=False)
    assert h.status == "completed", h.message
    ev = [e for e in h.events if e.kind == "bifurcation" and e.out_of_plane]
    assert len(ev) == 1, h.events
    delta = 0.5 * (ev[0].q_critical_deg[0] - ev[0].q_critical_deg[1])
    assert delta == pytest.approx(dc, abs=3.0)
    # the crossing lies between the event's row and the next one, on the ramp's line
    q0, q1 = h["q_a_rad"][ev[0].index], h["q_a_rad"][ev[0].index + 1]
    f = np.dot(np.asarray(ev[0].q_crossing_rad) - q0, q1 - q0) / np.dot(q1 - q0, q1 - q0)
    assert 0.0 <= f <= 1.0
    assert np.allclose(q0 + f * (q1 - q0), ev[0].q_crossing_rad, atol=1e-12)
    assert np.max(np.abs(h["ee_position_m"][:, 2])) < 1e-6
