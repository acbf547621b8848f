"""Videos from a hand-made history (no OpenGL): framing, layout, slow motion and banner, stills, the composite.

The history (``synthetic.py``) jumps 120 mm at a known time with a snap event just before; what a viewer
must see follows from that by construction.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.paths import q_to_sd
from cpr_sim.ramps import History
from cpr_sim.video import (VIEWS, FrameLayout, HistoryClip, VideoOptions, VideoPlan, compose_frame, event_windows,
                           fit_framing, frame_times, iter_frames, render_history)
from cpr_sim.video.frames import BACKGROUND, BANNER_COLOURS
from cpr_sim.video.lines import CentrelineScene

from . import synthetic as syn

SMALL = VideoOptions(width=320, height=160, fps=10, playback=2.0, event_video_s=2.0)


def _lines(clip):
    return lambda framings, width: CentrelineScene(framings, clip.rod_names, width)


@pytest.fixture(scope="module")
def clip() -> HistoryClip:
    return HistoryClip(syn.synthetic_history())


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_framing_contains_every_point_of_the_clip(clip, view):
    """Every centre-line point of every row projects inside the image, and the robot fills it in one direction."""
    fr = fit_framing(VIEWS[view], clip.extent_points(), 200, 150)
    px = fr.project(clip.lines.reshape(-1, 3))
    assert np.all((px[:, 0] > 0) & (px[:, 0] < 200) & (px[:, 1] > 0) & (px[:, 1] < 150))
    span = px.max(axis=0) - px.min(axis=0)
    pad_px = 2 * 0.02 / fr.metres_per_pixel       # fit_framing's pad_m on both sides
    # tight: with the 6 % margin on each edge, the padded extent spans 88 % of the width or of the height
    assert max((span[0] + pad_px) / 200, (span[1] + pad_px) / 150) == pytest.approx(0.88, abs=1e-6)


def test_side_view_shows_the_out_of_plane_motion():
    """The side view puts z to the right: an EE lifted out of the plane moves right there, not in the front view."""
    clip = HistoryClip(syn.synthetic_history(out_of_plane=True))
    pts = clip.extent_points()
    front, side = (fit_framing(VIEWS[v], pts, 200, 150) for v in ("front", "side"))
    a, b = clip.ee_position_m[0], clip.ee_position_m[-1]
    lift_px = syn.LIFT_M / side.metres_per_pixel
    assert side.project(b)[0] - side.project(a)[0] == pytest.approx(lift_px, rel=1e-9)
    assert front.project(b)[1] == pytest.approx(front.project(a)[1], abs=1e-9)


def test_layout_sizes_and_the_side_by_side_frame():
    lay = FrameLayout.make(325, 243, 2, 0.0)
    assert (lay.width, lay.height) == (320, 240)             # multiples of 8 (H.264 macro blocks)
    vw, vh = lay.view_size
    assert 2 * vw == 320 and vh == 240 - lay.header_px - lay.footer_px
    assert lay.header_px == 2 * lay.row_px and lay.row_px == round(0.055 * 240)
    frame = compose_frame(lay, [np.zeros((vh, vw, 3), np.uint8)] * 2, "t = 1 s", ["front", "side"])
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    # the bands scale with the frame: twice the height, twice the rows
    big = FrameLayout.make(640, 480, 2)
    assert big.row_px == 2 * lay.row_px and big.font_px > lay.font_px
    comp = FrameLayout.make(1440, 540, 2, 0.4)
    assert comp.panel_px == 576 and 2 * comp.view_size[0] + comp.panel_px == 1440
    with pytest.raises(ValueError, match="at least 64 x 64"):
        FrameLayout.make(40, 40, 2)


def test_text_bands_do_not_cover_the_views():
    lay = FrameLayout.make(320, 240, 2)
    vw, vh = lay.view_size
    views = [np.full((vh, vw, 3), 200, np.uint8), np.full((vh, vw, 3), 100, np.uint8)]
    frame = compose_frame(lay, views, "t = 12.34 s   4x   q = (1.00, 2.00) deg", ["front", "side"],
                          banner="T2a snap at q = (1, 2) deg | slow motion 0.5x", banner_colour=(0, 0, 0))
    line = max(1, 240 // 270)
    body = frame[lay.header_px:lay.header_px + vh]
    assert np.all(body[:, :vw] == 200) and np.all(body[:, vw + line:] == 100)   # untouched but for the rule
    assert (frame[:lay.header_px] < 100).any()                                 # text in the header band


def test_slow_motion_window_around_the_event(clip):
    (w,) = event_windows(clip, playback=2.0, event_video_s=2.0, pre_s=1.0)
    ev = clip.events[0]
    assert w.label == "T2a snap" and w.start_s == pytest.approx(ev.time_s - 1.0)
    # the fastest EE motion is the jump's middle; the window ends once the EE has come to rest after it
    assert w.peak_s == pytest.approx(syn.SNAP_T_S, abs=syn.DT_S)
    assert syn.SNAP_T_S + 0.1 < w.end_s < syn.SNAP_T_S + 1.0
    assert w.playback < 2.0 and w.playback == pytest.approx((w.end_s - w.start_s) / 2.0, rel=0.05)
    times = frame_times(clip, (w,), fps=10, playback=2.0)
    t = np.array([f.time_s for f in times])
    inside = np.array([f.window == 0 for f in times])
    assert inside.any() and not inside.all()
    assert np.allclose(np.diff(t)[inside[:-1]], w.playback / 10)
    normal = np.diff(t)[:-1][~inside[:-2] & ~inside[1:-1]]      # (the last step lands on the clip's end)
    assert normal.size > 5 and np.allclose(normal, 0.2)
    assert t[-1] == clip.end_s and 0 < t[-1] - t[-2] <= 0.2
    assert np.any(np.isclose(t, w.start_s))                       # a frame lands on the window's start
    assert "slow motion" in w.banner(2.0) and f"{w.playback:g}x real time" in w.banner(2.0)
    assert "q = (" in w.banner(2.0)


def test_banner_only_on_the_frames_of_the_event_window(clip):
    opt = SMALL
    lay = opt.layout()
    fy = lay.height - lay.footer_px
    plan = VideoPlan.of(clip, opt)
    n_in = 0
    for info, frame in iter_frames(clip, _lines(clip), opt, plan=plan):
        foot = frame[fy:].reshape(-1, 3)
        filled = np.mean(np.all(foot == BANNER_COLOURS["T2a"], axis=1))
        if info.window is None:
            assert np.all(foot == BACKGROUND), info
            assert not plan.windows[0].contains(info.time_s)
        else:
            n_in += 1
            assert filled > 0.5 and plan.windows[info.window].contains(info.time_s)
            assert info.playback == plan.windows[0].playback
    assert n_in == sum(f.window is not None for f in plan.times) > 5


def test_stills_in_time_order_with_captions(clip, tmp_path):
    import imageio.v2 as imageio

    res = render_history(clip.history, tmp_path / "snap.mp4", SMALL)
    assert res.video_path.is_file() and res.n_frames == len(VideoPlan.of(clip, SMALL).times)
    reader = imageio.get_reader(res.video_path)
    try:
        assert reader.count_frames() == res.n_frames
    finally:
        reader.close()
    assert [s.tag for s in res.stills] == ["before", "peak", "after"]
    times = [s.time_s for s in res.stills]
    assert times == sorted(times) and len(set(times)) == 3
    assert [s.path.name for s in res.stills] == [f"snap_still{k}_{t}.png" for k, t in
                                                 enumerate(("before", "peak", "after"), 1)]
    (w,) = res.windows
    assert res.stills[1].time_s == pytest.approx(w.peak_s)
    for s in res.stills:
        assert s.path.is_file() and imageio.imread(s.path).shape == (160, 320, 3)
        assert "T2a snap" in s.caption and f"t = {s.time_s:.2f} s" in s.caption
        assert f"q = ({s.q_deg[0]:.2f}, {s.q_deg[1]:.2f}) deg" in s.caption
    # the stills differ where the EE jumped (the robot moved between them)
    a, c = (imageio.imread(s.path).astype(float) for s in (res.stills[0], res.stills[2]))
    assert np.mean(np.abs(a - c)) > 1.0
    assert "the EE moved" in res.stills[2].caption
    moved = float(res.stills[2].caption.split("the EE moved ")[1].split(" mm")[0])
    assert moved == pytest.approx(1e3 * np.linalg.norm(clip.sample(times[2]).ee_position_m
                                                       - clip.sample(times[0]).ee_position_m), abs=0.5)


def test_composite_marker_follows_the_history(clip):
    """The operating point drawn on the map is the history's (sigma, delta) at each frame's time, from the first
    row to the last (where it is drawn on the axes: tests/plots/test_ramp_panel.py)."""
    opt = VideoOptions(width=480, height=200, fps=5, playback=2.0, event_video_s=0, composite=True)
    curves = {"T2a": np.array([[-10.0, 45.0], [0.0, 46.0], [10.0, 47.0]]), "TL": np.zeros((0, 2))}
    q = np.degrees(clip.q_a_rad)
    seen = []
    for info, frame in iter_frames(clip, _lines(clip), opt, curves):
        qi = np.array([np.interp(info.time_s, clip.time_s, q[:, j]) for j in (0, 1)])
        assert info.marker_sd_deg == pytest.approx(q_to_sd(*qi), abs=1e-9)
        assert frame.shape == (200, 480, 3)
        seen.append(info.marker_sd_deg[1])
    assert seen[0] == pytest.approx(40.0) and seen[-1] == pytest.approx(52.0) and np.all(np.diff(seen) >= 0)


def test_clip_interpolates_but_not_across_gaps():
    h = syn.synthetic_history()
    keep = History(h.engine, h.ramp, metadata=h.metadata)
    t = h["time_s"]
    for i in np.nonzero((t < 1.0) | (t > 1.5))[0]:        # a 0.5 s hole: 50 times the row spacing
        keep.append(time_s=t[i], q_a_rad=h["q_a_rad"][i], ee_position_m=h["ee_position_m"][i],
                    rod_centrelines_m=h["rod_centrelines_m"][i])
    clip = HistoryClip(keep)
    s = clip.sample(0.505)
    assert 0.49 < s.weight < 0.51                        # between two rows 10 ms apart: interpolated
    assert s.ee_position_m == pytest.approx(0.5 * (clip.ee_position_m[s.index] + clip.ee_position_m[s.index + 1]))
    g = clip.sample(1.25)                                # inside the hole: the last row before it, held
    assert g.weight == 0.0 and clip.time_s[g.index] == pytest.approx(0.99)


def test_a_history_without_centre_lines_is_refused(tmp_path):
    h = History("exudyn", None)
    h.append(time_s=0.0, q_a_rad=(0.0, 0.0), ee_position_m=(0.3, -0.3, 0.0))
    with pytest.raises(ValueError, match="no rod centre-lines"):
        render_history(h, tmp_path / "x.mp4", SMALL)
    with pytest.raises(ValueError, match="unknown view"):
        VideoOptions(views=("top",))
    with pytest.raises(ValueError, match="playback must be"):
        VideoOptions(playback=0.0)
    assert math.isclose(VideoOptions().layout().width, 960) and VideoOptions(composite=True).layout().width == 1440
