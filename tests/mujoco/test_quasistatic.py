"""Quasi-static in-plane ramps of the MuJoCo model: T2a and TL as crossings of the linearised stability test.

Default tests take ~1 min on 2 cores; the validation-sized ramps (against the reference curves, and the
independence of the imperfection) are ``slow``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.mujoco import MujocoSettings, settle
from cpr_sim.mujoco.quasistatic import (STATIC_PHASE, InPlaneModel, in_plane_stability, run_quasistatic_ramp,
                                        with_linearised_crossings)
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints, sd_to_q
from cpr_sim.ramps import History, Ramp

ROBOT = load_robot()


def test_in_plane_model_has_exactly_the_in_plane_hinges():
    """Every rod node keeps its in-plane bending hinge only; the motors and the EE joint stay; the map into
    the full model puts every kept coordinate at its own joint and the rest at the assembly pose."""
    ipm = InPlaneModel(ROBOT)
    m, fm = ipm.model, ipm.full.model
    names = {m.joint(i).name for i in range(m.njnt)}
    full = {fm.joint(i).name for i in range(fm.njnt)}
    dropped = full - names
    assert names <= full and all(n.rsplit("/", 1)[1] in ("twist", "bend_y") for n in dropped)
    assert len(dropped) == 2 * sum(1 for n in full if n.endswith("/bend_z"))
    assert np.array_equal(ipm.full_data_qpos(), fm.qpos0)
    q = ipm.data.qpos.copy()
    q[:] = np.arange(m.nq) * 1e-3
    ipm.data.qpos[:] = q
    fq = ipm.full_data_qpos()
    for i in range(m.njnt):
        assert fq[fm.jnt_qposadr[fm.joint(m.joint(i).name).id]] == q[m.jnt_qposadr[i]]


def test_in_plane_state_is_the_full_model_settle():
    """At a stable configuration the in-plane model comes to rest where the full (imperfect) model does:
    measured 0.02 mm apart in the plane at (-80, -100) deg (the full model's welds and imperfection move it
    out of plane by 0.01 mm); bound 0.1 mm."""
    q = np.radians([-80.0, -100.0])
    full = settle(ROBOT, q)
    res, ee, msg = in_plane_stability(ROBOT, q)
    assert full.converged and res is not None and res.stable, msg
    assert np.linalg.norm(np.asarray(full.ee_position_m[:2]) - ee[:2]) < 1e-4
    assert abs(ee[2]) < 1e-12


def test_a_short_ramp_across_tl_brackets_the_out_of_plane_crossing():
    """sigma = -90 deg, delta 170 -> 175 deg in 5 steps: one out-of-plane bifurcation, bisected to the
    tolerance; the event row is the last positive one, the next row is negative, the rows are in ramp
    order, and the in-plane eigenvalue stays positive (no fold here)."""
    st = MujocoSettings()
    ramp = Ramp.from_degrees(sd_to_q(-90.0, 170.0), sd_to_q(-90.0, 175.0), 2.0, steps=5)
    h = run_quasistatic_ramp(ROBOT, ramp, approach=approach_waypoints(-90.0), settings=st, record_state=False)
    assert h.status == "completed", h.message
    assert [e.kind for e in h.events] == ["bifurcation"] and h.events[0].out_of_plane
    i = h.events[0].index
    lam = h["lowest_out_of_plane_eigenvalue"]
    assert lam[i] > 0 >= lam[i + 1] and np.all(lam[:i + 1] > 0) and np.all(lam[i + 1:] <= 0)
    assert np.all(np.diff(h["load_step"]) > 0)
    step_deg = np.degrees(np.max(np.abs(h["q_a_rad"][i + 1] - h["q_a_rad"][i])))
    assert step_deg <= st.crossing_tolerance_deg
    qc = np.asarray(h.events[0].q_crossing_rad)   # the linear zero crossing, inside the bisected bracket
    assert np.all(np.minimum(h["q_a_rad"][i], h["q_a_rad"][i + 1]) - 1e-12 <= qc)
    assert np.all(qc <= np.maximum(h["q_a_rad"][i], h["q_a_rad"][i + 1]) + 1e-12)
    assert np.all(h["lowest_in_plane_eigenvalue"] > 0)
    assert len(h) == 6 + int(math.ceil(math.log2(1.0 / st.crossing_tolerance_deg)))   # 6 steps + bisections


def _dynamic_history() -> History:
    """A stand-in for a dynamic MuJoCo history: approach, hold, ramp rows and a snap event."""
    ramp = Ramp.from_degrees((0.0, 0.0), (-10.0, 10.0), 1.0, steps=10)
    h = History("mujoco", ramp, phase_names=("approach", "hold", "ramp", "dwell"))
    for k, (t, ph, d) in enumerate([(0.0, 0, 0.0), (1.0, 1, 0.0), (2.0, 2, 3.0), (3.0, 2, 6.5), (4.0, 3, 10.0)]):
        h.append(time_s=t, q_a_rad=np.radians((-d, d)), ee_position_m=(0.1 * k, 0.0, 0.0), phase=float(ph),
                 kinetic_energy_j=1e-6)
    h.add_event("snap", 3, "kinetic energy took off")
    return h


def test_linearised_rows_and_events_join_the_dynamic_history():
    """Static rows follow the dynamic ones in their own phase, at the time the dynamic ramp commands their
    angles; events are re-indexed; the snap is labelled the dynamic observation with its lag past the
    limit point (6.5 deg against 6 deg on both motors: +0.5 sqrt 2 deg along the ramp)."""
    dyn = _dynamic_history()
    ramp = dyn.ramp
    st = History("mujoco", ramp, phase_names=(STATIC_PHASE,))
    for f in (0.0, 0.3, 0.6):
        st.append(time_s=ramp.hold_s + f * ramp.travel_s, q_a_rad=np.radians((-10 * f, 10 * f)),
                  ee_position_m=(f, 0.0, 0.0), load_step=f, lowest_in_plane_eigenvalue=1.0 - f, phase=0.0)
    st.add_event("limit_point", 2, "fold")
    st.status, st.message = "limit_point", "limit point"
    out = with_linearised_crossings(dyn, st)
    assert len(out) == 8 and out.phase_names[-1] == STATIC_PHASE
    assert np.all(out["phase"][5:] == 4) and np.isnan(out["lowest_in_plane_eigenvalue"][:5]).all()
    assert np.allclose(out["time_s"][5:], 1.0 + np.array([0.0, 0.3, 0.6]) * ramp.travel_s)
    snap, fold = out.events
    assert snap.kind == "snap" and snap.detail.startswith("dynamic observation: ")
    assert fold.kind == "limit_point" and fold.index == 7 and fold.q_exp_deg == pytest.approx((-6.0, 6.0))
    assert out.metadata["dynamic_lag_deg"]["snap"] == pytest.approx(0.5 * math.sqrt(2))
    assert "+0.707 deg past the linearised limit_point" in snap.detail


def _reference_event(ramp: Ramp, sigma: float, kind: str):
    """The reference model's event of ``kind`` on the same ramp (spatial, the rods' own torsion included: the
    reading the validation compares the engines with)."""
    from cpr_sim.validation.engines import ReferenceEngine

    robot = ROBOT.replace({"chains.torsion_reading": "with_rod_torsion"})
    h = ReferenceEngine().run_ramp(robot, ramp, approach=approach_waypoints(sigma))
    ev = h.event(kind)
    assert ev is not None, h.message
    return ev


@pytest.mark.slow
def test_tl_crossing_is_independent_of_the_imperfection():
    """The validation's TL ramp at sigma = -90 deg: the crossing lies on the in-plane path, where the
    out-of-plane imperfection does no work, so it is the same for 0, 1/2, 1 and 2 x the default force
    (to the last digit: the imperfection does not enter by construction; see
    test_imperfect_settled_states_have_the_in_plane_eigenvalue for the imperfect robot). Against the
    reference model's TL on the same ramp: 1.9 deg apart (measured; MuJoCo's 2 nodes per span leave the
    chains' out-of-plane stiffness low: 3 / 4 nodes move the crossing by +0.68 / +0.93 deg, see
    test_tl_crossing_converges_to_the_reference_tl); bound 2.5 deg."""
    ramp = Ramp.from_degrees((75.702, -255.702), (89.5, -269.5), 2.0, steps=14)
    base = MujocoSettings()
    qs = []
    for factor in (0.0, 0.5, 1.0, 2.0):
        st = base.replace(imperfection_force_n=factor * base.imperfection_force_n)
        h = run_quasistatic_ramp(ROBOT, ramp, approach=approach_waypoints(-90.0), settings=st, record_state=False)
        ev = [e for e in h.events if e.out_of_plane]
        assert len(ev) == 1, h.message
        qs.append(ev[0].q_exp_deg)
    assert all(q == qs[0] for q in qs)
    ref = _reference_event(ramp, -90.0, "bifurcation")
    assert ref.out_of_plane
    assert np.linalg.norm(np.subtract(qs[0], ref.q_exp_deg)) < 2.5


def _tl_crossing_delta(nodes_per_span: int, layout: str = "centred") -> float:
    """delta (deg) of MuJoCo's linearised TL crossing on the opening sigma = -90 deg, delta 171 -> 175 deg."""
    st = MujocoSettings(segments_per_span=nodes_per_span, node_layout=layout)
    ramp = Ramp.from_degrees(sd_to_q(-90.0, 171.0), sd_to_q(-90.0, 175.0), 2.0, steps=4)
    h = run_quasistatic_ramp(ROBOT, ramp, approach=approach_waypoints(-90.0), settings=st, record_state=False)
    ev = [e for e in h.events if e.out_of_plane]
    assert h.status == "completed" and len(ev) == 1, h.message
    q = [float(v) for v in ev[0].detail.rsplit("linear zero crossing at q = (", 1)[1].rstrip(") deg").split(",")]
    return 0.5 * (q[0] - q[1])


@pytest.mark.slow
def test_tl_crossing_converges_to_the_reference_tl():
    """MuJoCo's linearised TL on the symmetric opening converges at second order in the nodes per span to the
    reference model's TL. Measured (``scripts/mujoco_tl_convergence.py``): 172.364 / 173.045 / 173.296 deg at
    2 / 3 / 4 nodes (observed order 1.86 in h = 1/n), Richardson limit (3, 4 nodes, order 2) 173.619 deg; 5 and 6 nodes
    give 173.408 / 173.465 and the same limit to 0.03 deg. The reference (N_f = 8, converged to 1e-3 deg)
    has 173.656 deg. With the former Gauss-Legendre nodes the crossings were 172.364 / 172.630 / 173.026 deg:
    the step 3 -> 4 larger than 2 -> 3, no convergence order. Bounds: monotone, order 1.5-3.5, limit within 0.15 deg of
    the reference (the spread of MuJoCo's limit over the level pairs is 0.03 deg, the time step moves it by
    < 0.01 deg)."""
    from cpr_sim.energy.curves import trace_curves

    d2, d3, d4 = (_tl_crossing_delta(n) for n in (2, 3, 4))
    assert d2 < d3 < d4
    # equal steps in n are unequal in h = 1/n: solve (h2^p - h3^p) / (h3^p - h4^p) = (d3 - d2) / (d4 - d3)
    ratio = (d3 - d2) / (d4 - d3)
    lo, hi = 0.1, 8.0
    for _ in range(100):
        p = 0.5 * (lo + hi)
        if (2.0 ** -p - 3.0 ** -p) / (3.0 ** -p - 4.0 ** -p) < ratio:
            lo = p
        else:
            hi = p
    order = 0.5 * (lo + hi)
    assert 1.5 < order < 3.5, (order, d2, d3, d4)
    limit = d4 + (d4 - d3) * 4.0 ** -2 / (3.0 ** -2 - 4.0 ** -2)
    ref = trace_curves(ROBOT.replace({"model.modes_per_strain": 8}), "spatial", [-90.0])["TL"][0].delta_deg
    assert abs(limit - ref) < 0.15, (limit, ref, d2, d3, d4)


@pytest.mark.slow
def test_t2a_fold_against_the_reference_fold():
    """The validation's T2a ramp at sigma = -60 deg: the fold of the in-plane path (the state jumps to another
    branch) against the reference model's limit point on the same ramp: measured 0.12 deg apart; bound
    0.3 deg (the goal of issue 11). The lowest in-plane omega^2 falls below 35 % of its start value at
    the last good state (the fold signature)."""
    ramp = Ramp.from_degrees((-47.8008, -72.1992), (-59.8008, -60.1992), 1.0, steps=12)
    h = run_quasistatic_ramp(ROBOT, ramp, approach=approach_waypoints(-60.0), record_state=False)
    assert h.status == "limit_point", h.message
    fold = h.event("limit_point")
    lam = h["lowest_in_plane_eigenvalue"]
    assert lam[fold.index] < 0.35 * lam[0]
    ref = _reference_event(ramp, -60.0, "limit_point")
    assert np.linalg.norm(np.subtract(fold.q_exp_deg, ref.q_exp_deg)) < 0.3


@pytest.mark.slow
def test_imperfect_settled_states_have_the_in_plane_eigenvalue():
    """The full model settled with its imperfection (0 and 2 x the default EE force) at (77.67, -257.67) deg,
    before it leaves the plane: its lowest out-of-plane omega^2 equals the in-plane path's (measured
    8.561, 8.559 vs 8.563 rad^2/s^2); bound 1e-3 relative. The in-plane path is the imperfection -> 0 limit
    of the imperfect robot's states."""
    from cpr_sim.mujoco.runner import MujocoRun, drive, motion_legs
    from cpr_sim.mujoco.stability import robot_stability

    q = np.radians([77.673, -257.673])
    res, _, msg = in_plane_stability(ROBOT, q, approach=approach_waypoints(-90.0))
    assert res is not None, msg
    for force in (0.0, 2e-3):
        st = MujocoSettings(imperfection_force_n=force)
        run = MujocoRun(ROBOT, st)
        for _ in drive(run, motion_legs(None, approach_waypoints(-90.0), q, st, 1.0), History("mujoco"),
                       progress=False, checkpoint=None):
            pass
        imperfect = robot_stability(run.mr, run.data)
        assert imperfect.lowest_out_of_plane == pytest.approx(res.lowest_out_of_plane, rel=1e-3)
