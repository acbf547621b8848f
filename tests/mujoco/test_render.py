"""A test-sized video of a snap: MP4 written, frames change across the event, stills before/after."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.mujoco import render_ramp
from cpr_sim.params import load_robot
from cpr_sim.ramps import Ramp


def _gl_available() -> bool:
    try:
        import mujoco

        m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
        with mujoco.Renderer(m, 32, 32) as r:
            r.update_scene(mujoco.MjData(m))
            r.render()
        return True
    except Exception:  # noqa: BLE001 - any GL failure means: no off-screen rendering here
        return False


@pytest.mark.skipif(not _gl_available(), reason="no off-screen OpenGL (set MUJOCO_GL=egl with Mesa/EGL)")
def test_snap_video(tmp_path):
    import imageio.v2 as imageio

    # starts 8 deg before the fold: the running kinetic-energy level must form before the snap
    ramp = Ramp.from_degrees((44, -44), (55, -55), 2.0, hold_s=0.5, dwell_s=1.0)
    res = render_ramp(load_robot(), ramp, tmp_path / "snap.mp4", approach=[(0.0, 0.0)], width=320, height=240,
                      fps=20, playback=2.0, progress=False)
    assert res.video_path.is_file() and res.video_path.stat().st_size > 10_000
    ev = res.history.event("snap")
    assert ev is not None
    # video length: (ramp + dwell) / playback seconds at 20 fps
    expected = (ramp.travel_s + ramp.dwell_s) / 2.0 * 20
    assert abs(res.n_frames - expected) <= 3
    reader = imageio.get_reader(res.video_path)
    assert reader.count_frames() == res.n_frames
    reader.close()
    before, after = (imageio.imread(p) for p in res.stills)
    assert before.shape == (240, 320, 3)
    # the robot moved between the stills (snap), and the overlay text is there (white pixels top-left)
    assert np.mean(np.abs(before.astype(float) - after.astype(float))) > 1.0
    assert (before[:40, :200] > 240).any()
