"""The generated MJCF: compiles, has the documented structure and names, rejects bad robots."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from cpr_sim.chains import rod_z_offsets, spacer_arclengths
from cpr_sim.mujoco import MujocoSettings, build_model, build_spec, export_mjcf
from cpr_sim.params import ParameterError, load_robot

ROBOT = load_robot()
GOLDEN = Path(__file__).with_name("golden_small.xml")


def small_robot():
    """A tiny variant for the golden file: 1 spacer, 2 inner rods, 1 rod per outer chain."""
    return ROBOT.replace({"chains.connecting_constraints": 1, "chains.inner_rods": 2, "chains.outer_rods": 1})


@pytest.fixture(scope="module")
def mr():
    return build_model(ROBOT)


def test_default_robot_compiles_with_every_rod_and_spacer(mr):
    c = ROBOT.chains
    h = mr.handles
    assert h.chains["inner"] == tuple(f"inner/rod{k}" for k in range(c.inner_rods))
    assert len(h.chains["outer_pos"]) == len(h.chains["outer_neg"]) == c.outer_rods
    assert len(h.rods) == c.inner_rods + 2 * c.outer_rods == 8
    for chain in ("inner", "outer_pos", "outer_neg"):
        assert len(h.spacer_bodies[chain]) == c.connecting_constraints
    n_seg = MujocoSettings().segments_per_span * (c.connecting_constraints + 1)
    assert h.segments_per_rod == n_seg
    # 3 hinges per node + 2 motors + the EE joint
    assert mr.model.nv == 8 * n_seg * 3 + 3
    # welds: every non-carrier rod to every spacer of its chain, every rod tip except inner rod 0
    n_welds = (c.inner_rods - 1) * c.connecting_constraints + 2 * (c.outer_rods - 1) * c.connecting_constraints \
        + (c.inner_rods - 1) + 2 * c.outer_rods
    assert mr.model.neq == len(h.welds) == n_welds
    assert mr.model.nu == 2
    assert mr.model.opt.gravity.tolist() == list(ROBOT.model.gravity_m_per_s2)


def test_assembly_pose_geometry(mr):
    """At qpos0: motors at -90 deg, rods straight down at their z, spacers at s_k, EE at the link length."""
    m = mr.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert np.allclose(d.qpos[mr.motor_qpos], [-math.pi / 2, -math.pi / 2])
    g, c = ROBOT.geometry, ROBOT.chains
    assert np.allclose(d.site_xpos[mr.ee_site_id], [0.0, -g.link_length_m, 0.0], atol=1e-12)
    for chain, zc, n in (("inner", 0.0, c.inner_rods), ("outer_pos", c.outer_chain_offset_m, c.outer_rods),
                         ("outer_neg", -c.outer_chain_offset_m, c.outer_rods)):
        zs = rod_z_offsets(n, c.rod_spacing_m, zc)
        for k, rod in enumerate(mr.handles.chains[chain]):
            pos = d.xpos[m.body(mr.handles.rods[rod].pieces[0]).id]
            assert pos[0] == pytest.approx(0.0, abs=1e-12) and pos[2] == pytest.approx(zs[k], abs=1e-12)
        for s, sp in zip(spacer_arclengths(g.flexible_length_m, c.connecting_constraints),
                         mr.handles.spacer_bodies[chain]):
            assert np.allclose(d.xpos[m.body(sp).id], [0.0, -(g.rigid_base_length_m + s), zc], atol=1e-12)
    assert mr.weld_error(d) == (0.0, 0.0)


def test_masses_match_parameters(mr):
    m = mr.model
    r, c = ROBOT.rods, ROBOT.chains
    rod_mass = sum(m.body_mass[m.body(p).id] for rod in mr.handles.rods.values() for p in rod.pieces)
    clamped = sum(m.geom_size[m.geom(f"{n}/clamped").id][1] * 2 for n in mr.handles.rods)  # on the motors
    assert rod_mass == pytest.approx(r.linear_density_kg_per_m * (8 * ROBOT.geometry.flexible_length_m - clamped),
                                     rel=1e-9)
    assert m.body_mass[mr.ee_body_id] == pytest.approx(ROBOT.end_effector.mass_kg)
    sp = mr.handles.spacer_bodies["inner"][0]
    assert m.body_mass[m.body(sp).id] == pytest.approx(ROBOT.spacers.mass_kg)


def test_motor_drives_both_outer_chains(mr):
    """Turning motor 2 by 10 deg turns both outer clamps (and not the inner one)."""
    m = mr.model
    d = mujoco.MjData(m)
    d.qpos[mr.motor_qpos[1]] += math.radians(10)
    mujoco.mj_kinematics(m, d)
    def clamp_dir(rod):
        b = m.body(mr.handles.rods[rod].pieces[0]).id
        return math.degrees(math.atan2(d.xmat[b][3], d.xmat[b][0]))
    assert clamp_dir("outer_pos/rod0") == pytest.approx(-80.0)
    assert clamp_dir("outer_neg/rod1") == pytest.approx(-80.0)
    assert clamp_dir("inner/rod0") == pytest.approx(-90.0)


def test_export_roundtrip(tmp_path):
    path = export_mjcf(ROBOT, tmp_path / "robot.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    ref = build_model(ROBOT).model
    assert (m.nbody, m.nv, m.neq, m.nu) == (ref.nbody, ref.nv, ref.neq, ref.nu)
    assert np.allclose(m.jnt_stiffness, ref.jnt_stiffness)
    assert np.allclose(m.eq_data, ref.eq_data)
    assert np.allclose(m.body_mass, ref.body_mass) and np.allclose(m.body_inertia, ref.body_inertia)


def test_golden_file_guards_the_format():
    """The small robot's MJCF is byte-identical to the stored one (regenerate it deliberately if the
    generator changes: ``export_mjcf(small_robot(), GOLDEN)``)."""
    spec, _ = build_spec(small_robot())
    spec.compile()
    assert spec.to_xml() == GOLDEN.read_text()


@pytest.mark.parametrize("changes, key", [
    ({"chains.rod_spacing_m": 0.0015}, "rod_spacing_m"),        # h < d: rods overlap
    ({"chains.connecting_constraints": 0}, "connecting_constraints"),
    ({"spacers.length_along_rod_m": 0.08}, "length_along_rod_m"),  # longer than a span
    ({"geometry.motor_distance_m": 0.05}, "motor_distance_m"),
])
def test_bad_robot_is_rejected_naming_the_parameter(changes, key):
    with pytest.raises(ParameterError, match=key):
        build_model(ROBOT.replace(changes))


def test_too_fine_or_too_coarse_discretisation_is_rejected():
    with pytest.raises(ParameterError, match="segments_per_span"):
        build_model(ROBOT, MujocoSettings(segments_per_span=1))
    with pytest.raises(ParameterError, match="segments_per_span"):
        build_model(ROBOT.replace({"chains.connecting_constraints": 60}), MujocoSettings(segments_per_span=4))
