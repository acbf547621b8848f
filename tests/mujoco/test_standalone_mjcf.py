"""The exported MJCF on its own: plain ``mujoco`` (no cpr_sim code) loads it, starts at rest, follows ``ctrl``."""

from __future__ import annotations

import json
import math

import mujoco
import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.mujoco import export_mjcf
from cpr_sim.params import load_robot

ROBOT = load_robot()
HANGING = np.array([0.0, -ROBOT.geometry.link_length_m, 0.0])


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    path = export_mjcf(ROBOT, tmp_path_factory.mktemp("mjcf") / "robot.xml")
    return mujoco.MjModel.from_xml_path(str(path))


def _reset(m: mujoco.MjModel) -> mujoco.MjData:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("assembly").id)
    mujoco.mj_forward(m, d)
    return d


def test_file_names_its_servos_and_keyframe(exported):
    m = exported
    names = [m.actuator(i).name for i in range(m.nu)]
    assert names == ["motor1/inner_chain_angle_rad", "motor2/outer_chains_angle_rad"]
    assert [m.joint(m.actuator_trnid[i, 0]).name for i in range(m.nu)] == ["motor1", "motor2"]
    assert m.actuator_ctrllimited.all() and np.allclose(m.actuator_ctrlrange, [[-2 * math.pi, 2 * math.pi]] * 2)
    assert m.nkey == 1
    # 6 significant digits in the file: -1.5708 for -pi/2, the hinge's ref is written the same way
    assert np.allclose(m.key_ctrl[0], [-math.pi / 2] * 2, atol=1e-5)
    assert np.array_equal(m.key_qpos[0], m.qpos0)


def test_keyframe_starts_at_rest(exported):
    """Reset to 'assembly', 5 s of plain mj_step: the EE stays within 1 mm of the hanging pose.

    (Without the keyframe the servos' default target 0 rad swung the EE to (0.40, -0.36) m.)"""
    m = exported
    d = _reset(m)
    ee = m.site("ee/site").id
    worst = 0.0
    for _ in range(int(round(5.0 / m.opt.timestep))):
        mujoco.mj_step(m, d)
        worst = max(worst, float(np.linalg.norm(d.site_xpos[ee] - HANGING)))
    assert worst < 1e-3, worst


def test_driving_ctrl_matches_mujoco_settle(exported, capsys):
    """Drive ctrl from the assembly pose to (-70, -110) deg at 10 deg/s and let it settle (plain mujoco):
    the EE is where `cpr-sim mujoco-settle -70 -110` puts it.

    Tolerance 10 um: the same model, but the file's 6-digit numbers, settle's 1 mN out-of-plane
    imperfection force (not in the file) and its stopping rule (kinetic energy < 1e-9 J) differ; measured
    1.6 um in plane (the rest test above: 7 um worst over the 5 s)."""
    m = exported
    d = _reset(m)
    q0, q1 = np.full(2, -math.pi / 2), np.radians([-70.0, -110.0])
    rate = math.radians(10.0)
    n_ramp = int(math.ceil(np.max(np.abs(q1 - q0)) / rate / m.opt.timestep))
    for k in range(1, n_ramp + 1):
        d.ctrl[:] = q0 + (q1 - q0) * k / n_ramp
        mujoco.mj_step(m, d)
    d.ctrl[:] = q1
    mujoco.mj_step(m, d, nstep=int(round(8.0 / m.opt.timestep)))
    assert np.max(np.abs(d.qvel)) < 1e-3   # at rest
    ee = d.site_xpos[m.site("ee/site").id].copy()

    assert main(["mujoco-settle", "-70", "-110"]) == 0
    settled = json.loads(capsys.readouterr().out)
    ref = np.asarray(settled["ee_position_m"])
    assert np.linalg.norm(ee[:2] - ref[:2]) < 1e-5, (ee, ref)
