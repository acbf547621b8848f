"""A test-sized MuJoCo video of a snap: framed views that hold every body, slow motion and a banner around the
snap only, three stills in time order with captions, thick rods, the composite beside the views."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cpr_sim.mujoco import MujocoScene, history_model, render_ramp
from cpr_sim.params import load_robot
from cpr_sim.ramps import Ramp
from cpr_sim.video import HistoryClip, VideoOptions, VideoPlan, iter_frames
from cpr_sim.video.frames import BACKGROUND, BANNER_COLOURS

OPTIONS = VideoOptions(width=320, height=240, fps=10, playback=2.0, event_video_s=2.0)


def _gl_available() -> bool:
    try:
        m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
        with mujoco.Renderer(m, 32, 32) as r:
            r.update_scene(mujoco.MjData(m))
            r.render()
        return True
    except Exception:  # noqa: BLE001 - any GL failure means: no off-screen rendering here
        return False


pytestmark = pytest.mark.skipif(not _gl_available(), reason="no off-screen OpenGL (set MUJOCO_GL=egl with Mesa/EGL)")


@pytest.fixture(scope="module")
def snap(tmp_path_factory):
    """The README's snap path, shortened: starts 8 deg before the fold (the running kinetic-energy level must
    form before the snap), 2 deg/s."""
    ramp = Ramp.from_degrees((44, -44), (55, -55), 2.0, hold_s=0.5, dwell_s=1.0)
    return render_ramp(load_robot(), ramp, tmp_path_factory.mktemp("video") / "snap.mp4", approach=[(0.0, 0.0)],
                       options=OPTIONS, progress=False)


def test_snap_video_and_its_stills(snap):
    import imageio.v2 as imageio

    res = snap
    assert res.video_path.is_file() and res.video_path.stat().st_size > 10_000
    ev = res.history.event("snap")
    assert ev is not None
    clip = HistoryClip(res.history)
    plan = VideoPlan.of(clip, OPTIONS)
    assert res.n_frames == len(plan.times) == len(res.frames)
    reader = imageio.get_reader(res.video_path)
    try:
        assert reader.count_frames() == res.n_frames
    finally:
        reader.close()
    (w,) = res.windows
    assert w.label == "T2a snap" and w.start_s <= ev.time_s < w.end_s and w.playback < OPTIONS.playback
    # the snap is big: the EE travels > 50 mm between the first and the last still
    assert [s.tag for s in res.stills] == ["before", "peak", "after"]
    assert [s.time_s for s in res.stills] == sorted(s.time_s for s in res.stills)
    pts = [clip.sample(s.time_s).ee_position_m for s in res.stills]
    assert np.linalg.norm(pts[2] - pts[0]) > 0.05
    for s in res.stills:
        img = imageio.imread(s.path)
        assert img.shape == (240, 320, 3)
        assert "T2a snap" in s.caption and f"t = {s.time_s:.2f} s" in s.caption and "deg" in s.caption


def test_banner_only_around_the_snap(snap):
    """Frames of the event window carry the banner (black band at the bottom), the others a blank band."""
    h = snap.history
    lay = OPTIONS.layout()
    fy = lay.height - lay.footer_px
    n_in = n_out = 0
    for info, frame in iter_frames(HistoryClip(h), _scene(history_model(h)), OPTIONS):
        foot = frame[fy:].reshape(-1, 3)
        if info.window is None:
            n_out += 1
            assert np.all(foot == BACKGROUND)
        else:
            n_in += 1
            assert np.mean(np.all(foot == BANNER_COLOURS["T2a"], axis=1)) > 0.5
    assert n_in > 5 and n_out > 5


def _scene(mr):
    return lambda framings, width: MujocoScene(mr, framings, width)


def test_camera_framing_holds_every_body_over_the_ramp(snap):
    """Every body of the model, at every 10th shown row, projects inside both views through MuJoCo's own camera;
    the rendered robot stays off the views' borders, and the rods are drawn at least 3 px wide."""
    h = snap.history
    mr = history_model(h)
    clip = HistoryClip(h)
    plan = VideoPlan.of(clip, OPTIONS)
    vw, vh = plan.layout.view_size
    with MujocoScene(mr, plan.framings, 3.0) as scene:
        for i in range(0, len(clip), 10):
            q = clip.states[i]
            scene.data.qpos[:] = q
            mujoco.mj_kinematics(scene.model, scene.data)
            bodies = scene.data.xpos.copy()                 # every body (the world's origin too) at this row
            for k in range(len(plan.framings)):
                px = scene.camera_projection(k, q, bodies)
                assert np.all((px[:, 0] >= 0) & (px[:, 0] <= vw) & (px[:, 1] >= 0) & (px[:, 1] <= vh)), (i, k)
        m = scene.model
        rods = [m.geom(f"{p}/geom").id for rh in mr.handles.rods.values() for p in rh.pieces]
        mpp = max(f.metres_per_pixel for f in plan.framings)
        assert np.all(2 * m.geom_size[rods, 0] / mpp >= 3.0 - 1e-9)
        assert np.all(mr.model.geom_size[rods, 0] == load_robot().rods.radius_m)    # the simulated model untouched
        s = clip.sample(clip.end_s)
        for img in scene.render(clip, s):
            back = img[2, 2].astype(int)            # the backdrop colour, in a corner
            ink = np.any(np.abs(img.astype(int) - back) > 30, axis=2)
            assert ink.mean() > 0.01
            assert not (ink[0].any() or ink[-1].any() or ink[:, 0].any() or ink[:, -1].any())


def test_composite_frame_size_and_marker(snap):
    h = snap.history
    opt = VideoOptions(width=480, height=200, fps=4, playback=4.0, event_video_s=0, composite=True, stills=False)
    curves = {"T2a": np.array([[0.0, 11.4], [10.0, 12.3]]), "TL": np.zeros((0, 2))}
    clip = HistoryClip(h)
    q = np.degrees(clip.q_a_rad)
    lay = opt.layout()
    for n, (info, frame) in enumerate(iter_frames(clip, _scene(history_model(h)), opt, curves)):
        assert frame.shape == (200, 480, 3)
        assert lay.view_size == ((480 - lay.panel_px) // 2, 200 - lay.header_px - lay.footer_px)
        qi = [np.interp(info.time_s, clip.time_s, q[:, j]) for j in (0, 1)]
        assert info.marker_sd_deg == pytest.approx((0.5 * (qi[0] + qi[1]), 0.5 * (qi[0] - qi[1])), abs=1e-9)
        if n > 3:
            break
