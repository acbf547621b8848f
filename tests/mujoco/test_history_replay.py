"""A saved MuJoCo history is replayable: states and centre-lines per row, named phases and degrees in the CSV,
and `cpr-sim render --history FILE` renders it without simulating."""

from __future__ import annotations

import csv
import math

import mujoco
import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.mujoco import MujocoScene, history_frames, history_model, run_ramp
from cpr_sim.video import HistoryClip, VideoOptions, VideoPlan, rod_width_px
from cpr_sim.params import load_robot
from cpr_sim.ramps import History, Ramp

from .test_render import _gl_available

ROBOT = load_robot()


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A short ramp near the assembly pose (1 s approach, 0.3 s hold, 1 s ramp, 0.3 s dwell), saved."""
    ramp = Ramp.from_degrees((-85, -95), (-80, -100), 5.0, hold_s=0.3, dwell_s=0.3)
    h = run_ramp(ROBOT, ramp, progress=False)
    path = h.save(tmp_path_factory.mktemp("hist") / "run.npz")
    return h, path


def test_rows_carry_engine_state_and_centrelines(saved):
    h, path = saved
    g = History.load(path)
    assert g.phase_names == ("approach", "hold", "ramp", "dwell")
    q = g["engine_state"]
    mr = history_model(g)
    assert q.shape == (len(g), mr.model.nq)
    lines = g["rod_centrelines_m"]
    n_rods = len(g.metadata["rods"])
    assert n_rods == 8 and lines.shape == (len(g), n_rods, mr.handles.segments_per_rod + 1, 3)
    # the stored state reproduces the recorded EE and rod tips (forward kinematics of the same model)
    d = mujoco.MjData(mr.model)
    for i in (0, len(g) // 2, len(g) - 1):
        d.qpos[:] = q[i]
        mujoco.mj_forward(mr.model, d)
        assert np.allclose(d.site_xpos[mr.ee_site_id], g["ee_position_m"][i], atol=1e-12)
    # every inner rod ends on the EE clamp, rigid_tip_length_m from the joint axis (weld violation < 0.1 mm)
    tip = lines[-1, 0, -1]
    assert abs(np.linalg.norm(tip[:2] - g["ee_position_m"][-1][:2]) - ROBOT.geometry.rigid_tip_length_m) < 1e-4


def test_csv_has_degrees_beside_radians_and_named_phases(saved):
    h, path = saved
    with open(path.with_suffix(".csv")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(h)
    head = list(rows[0])
    assert head.index("q_a_deg[0]") == head.index("q_a_rad[1]") + 1
    for r in (rows[0], rows[-1]):
        assert math.isclose(float(r["q_a_deg[1]"]), math.degrees(float(r["q_a_rad[1]"])), rel_tol=1e-9)
        assert math.isclose(float(r["q_cmd_deg[0]"]), math.degrees(float(r["q_cmd_rad[0]"])), rel_tol=1e-9)
    assert [rows[0]["phase"], rows[-1]["phase"]] == ["approach", "dwell"]
    assert {r["phase"] for r in rows} == {"approach", "hold", "ramp", "dwell"}
    assert not any(k.startswith(("engine_state", "rod_centrelines")) for k in head)   # npz only


@pytest.mark.skipif(not _gl_available(), reason="no off-screen OpenGL (set MUJOCO_GL=egl with Mesa/EGL)")
def test_render_history_replays_without_simulating(saved, tmp_path, capsys, monkeypatch):
    import imageio.v2 as imageio

    h, path = saved
    fps, playback = 10, 2.0
    opt = VideoOptions(width=160, height=120, fps=fps, playback=playback)
    g = History.load(path)
    # frames from the ramp start to the last row (the plan: playback / fps apart, slower in event windows)
    plan = VideoPlan.of(HistoryClip(g), opt)
    t = g["time_s"]
    t0 = t[np.nonzero(g["phase"] >= 2)[0][0]]
    assert plan.times[0].time_s == t0 and plan.times[-1].time_s == t[-1]
    expected = len(plan.times)

    def no_stepping(*a, **k):
        raise AssertionError("render --history must not simulate")

    monkeypatch.setattr(mujoco, "mj_step", no_stepping)
    out = tmp_path / "replay.mp4"
    assert main(["render", "--history", str(path), "-o", str(out), "--width", "160", "--height", "120",
                 "--fps", str(fps), "--playback", str(playback)]) == 0
    assert f"({expected} frames" in capsys.readouterr().out
    reader = imageio.get_reader(out)
    try:
        assert reader.count_frames() == expected
    finally:
        reader.close()

    # the first frame holds a direct render of the first ramp row's qpos in each view
    info, first = next(history_frames(g, opt))
    assert g["phase"][info.row] == 2 and info.time_s == t0
    clip = HistoryClip(g)
    with MujocoScene(history_model(g), plan.framings, rod_width_px(plan.layout.view_size[1])) as scene:
        views = scene.render(clip, clip.sample(t0))
    for k, img in enumerate(views):
        x, y = plan.layout.view_origin(k)
        vw, vh = plan.layout.view_size
        assert np.array_equal(first[y:y + vh, x + (k > 0):x + vw], img[:, (k > 0):])   # (a 1 px rule at k > 0)


def test_render_history_rejects_a_file_without_states(tmp_path):
    ramp = Ramp.from_degrees((-90, -90), (-89, -91), 5.0, hold_s=0.1, dwell_s=0.1)
    h = run_ramp(ROBOT, ramp, progress=False, record_state=False)
    path = h.save(tmp_path / "bare.npz")
    assert main(["render", "--history", str(path), "-o", str(tmp_path / "x.mp4")]) == 2
    assert main(["render", "--history", str(tmp_path / "missing.npz")]) == 2
