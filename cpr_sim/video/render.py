"""Write the video of a clip: views framed to the robot, slow motion and a banner at events, stills, a panel.

:func:`render_video` is the one loop every video goes through (the MuJoCo
renderer of :mod:`cpr_sim.mujoco.render` and the centre-line drawing of
:mod:`cpr_sim.video.lines` only draw the views):

1. each view (:data:`~cpr_sim.video.framing.VIEWS`) is framed to every point
   the robot occupies over the clip (:func:`~cpr_sim.video.framing.fit_framing`);
2. the frame times (:func:`~cpr_sim.video.timeline.frame_times`) slow down
   around each event (:func:`~cpr_sim.video.timeline.event_windows`);
3. each frame is the views side by side under an information band (time,
   rate, motor angles, EE) and over a banner band that names the event
   inside its window (:mod:`cpr_sim.video.frames`); with ``composite`` the
   joint-space map and the stability trace (:class:`~cpr_sim.plots.ramp_panel.RampPanel`)
   stand to their right;
4. the frames go to an H.264 MP4 (imageio-ffmpeg); the stills (before each
   event, at the EE's fastest motion, after it) to PNGs beside it.

:func:`render_history` draws any engine's saved history from its rod
centre-lines (:class:`~cpr_sim.video.lines.CentrelineScene`);
:func:`cpr_sim.mujoco.render_history` renders a MuJoCo history with MuJoCo.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from ..paths import q_to_sd
from ..ramps import History
from .clip import HistoryClip, Sample
from .frames import BANNER_COLOURS, FrameLayout, compose_frame
from .framing import VIEWS, Framing, fit_framing
from .timeline import EventWindow, FrameTime, event_label, event_windows, frame_times

__all__ = ["VideoOptions", "VideoResult", "FrameInfo", "Still", "Scene", "render_video", "iter_frames",
           "render_history", "VideoPlan", "rod_width_px", "stability_trace", "predicted_curves"]


@dataclass(frozen=True)
class VideoOptions:
    """How a video is made.

    ``width`` x ``height``: the whole frame (None: 960 x 540, 1440 x 540 with the composite panel),
    rounded down to a multiple of 8. ``playback``: video speed over real time outside the events;
    ``event_video_s``: the video seconds each event window should take (slow motion; 0: none);
    ``pre_event_s``: how long before an event its window (and its first still) starts; ``views``:
    names in :data:`~cpr_sim.video.framing.VIEWS`; ``rod_width_px``: the rods' width in the views
    (None: :func:`rod_width_px`); ``from_ramp_start``: leave a MuJoCo run's approach and hold out;
    ``stills``: write the PNG stills; ``composite``: add the map + trace panel, ``panel_fraction``
    of the width.
    """

    width: int | None = None
    height: int = 540
    fps: int = 30
    playback: float = 4.0
    event_video_s: float = 6.0
    pre_event_s: float = 1.0
    views: tuple[str, ...] = ("front", "side")
    rod_width_px: float | None = None
    from_ramp_start: bool = True
    stills: bool = True
    composite: bool = False
    panel_fraction: float = 0.4

    def __post_init__(self) -> None:
        object.__setattr__(self, "views", tuple(self.views))
        bad = [v for v in self.views if v not in VIEWS]
        if bad or not self.views:
            raise ValueError(f"unknown view(s) {', '.join(map(repr, bad)) or '(none given)'}; choose from "
                             f"{', '.join(VIEWS)}")
        if (self.width is not None and self.width <= 0) or self.height <= 0 or self.fps <= 0:
            raise ValueError("width, height and fps must be > 0")
        for name in ("playback", "event_video_s", "pre_event_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name == "playback" and v == 0):
                raise ValueError(f"{name} must be a finite number {'> 0' if name == 'playback' else '>= 0'}, "
                                 f"got {v!r}")
        if self.rod_width_px is not None and not self.rod_width_px > 0:
            raise ValueError(f"rod_width_px must be > 0, got {self.rod_width_px!r}")

    def layout(self) -> FrameLayout:
        w = self.width if self.width is not None else (1440 if self.composite else 960)
        return FrameLayout.make(w, self.height, len(self.views), self.panel_fraction if self.composite else 0.0)


@dataclass(frozen=True)
class FrameInfo:
    """One written frame: the clip time, the history row at or before it, its event window (index or None),
    its rate (video speed / real time) and, in a composite, the operating point as drawn (σ, δ in degrees)."""

    time_s: float
    row: int
    window: int | None
    playback: float
    marker_sd_deg: tuple[float, float] | None = None


@dataclass(frozen=True)
class Still:
    """A PNG still of the video: file, what it shows (``before``, ``peak``, ``after``), when, and its caption."""

    path: Path
    tag: str
    time_s: float
    q_deg: tuple[float, float]
    caption: str


@dataclass(frozen=True)
class VideoResult:
    """A written video: its file, the history it shows, the frames (one :class:`FrameInfo` each), the stills (in
    time order), the event windows, each view's framing and the wall time (MuJoCo: simulating included)."""

    video_path: Path
    history: History
    n_frames: int
    stills: tuple[Still, ...] = ()
    windows: tuple[EventWindow, ...] = ()
    frames: tuple[FrameInfo, ...] = field(default=(), repr=False)
    framings: tuple[Framing, ...] = field(default=(), repr=False)
    wall_time_s: float = float("nan")


class Scene(Protocol):
    """Draws the robot of a clip sample in each of its framings (a context manager: it may hold a GL context)."""

    def render(self, clip: HistoryClip, s: Sample) -> list[np.ndarray]:
        ...


SceneFactory = Callable[[Sequence[Framing], float], AbstractContextManager]


def rod_width_px(view_height_px: int) -> float:
    """Default width of the rods in a view: 1/90 of its height, at least 3 px (legible at any size)."""
    return max(3.0, view_height_px / 90.0)


def stability_trace(clip: HistoryClip) -> tuple[np.ndarray, str]:
    """(values, axis label) of the panel's trace: the lowest stability eigenvalue where the history has one
    (units from ``metadata["eigenvalue_units"]``), else the out-of-plane EE displacement Δz in mm."""
    h = clip.history
    if "lowest_eigenvalue" in h.columns:
        lam = clip.column("lowest_eigenvalue")
        if np.isfinite(lam).sum() >= 2:
            units = str(h.metadata.get("eigenvalue_units", "")).split(" (")[0]
            return lam, f"lowest eigenvalue [{units}]" if units else "lowest eigenvalue"
    return 1e3 * (clip.ee_position_m[:, 2] - h.plane_z_m), "Δz of the EE [mm]"


def predicted_curves(robot, *, variant: str = "spatial", step_deg: float = 10.0,
                     extra_sigmas_deg: Sequence[float] = (), progress: bool = False) -> dict[str, np.ndarray]:
    """The reference model's predicted T2a and TL curves of ``robot`` as (σ, δ) arrays in degrees, traced every
    ``step_deg`` over σ in [-90, 90] deg (and at ``extra_sigmas_deg``)."""
    from ..energy.curves import trace_curves

    if not step_deg > 0:
        raise ValueError(f"the curve step must be > 0 deg, got {step_deg!r}")
    sig = set(np.round(np.arange(-90.0, 90.0 + 1e-9, step_deg), 9).tolist())
    sig |= {float(s) for s in extra_sigmas_deg if -90.0 <= s <= 90.0}
    pts = trace_curves(robot, variant, sorted(sig), progress=progress)
    return {name: np.array([(p.sigma_deg, p.delta_deg) for p in pts[name]], float).reshape(-1, 2)
            for name in ("T2a", "TL")}


def _panel(clip: HistoryClip, layout: FrameLayout, curves: Mapping[str, np.ndarray]):
    from ..plots.ramp_panel import RampPanel

    qd = np.degrees(clip.q_a_rad)
    sd = np.column_stack(q_to_sd(qd[:, 0], qd[:, 1]))
    travel = np.nanmax(qd, axis=0) - np.nanmin(qd, axis=0)
    k = 0 if travel[0] >= 0.99 * travel[1] else 1      # the motor that moves most (q_a1 on a tie)
    y, y_label = stability_trace(clip)
    events = []
    for e in clip.events:
        qe = e.q_exp_deg
        events.append((event_label(e), *q_to_sd(qe[0], qe[1]), qe[k]))
    w, h = layout.panel_size
    title = f"{clip.engine}: joint space, predicted curves"
    return RampPanel(sd, qd[:, k], f"q_a{k + 1} [deg]", y, y_label, curves, events, w, h, title=title), k, y


def _info(s: Sample, playback: float) -> str:
    q = np.degrees(s.q_a_rad)
    p = 1e3 * s.ee_position_m
    return (f"t = {s.time_s:7.2f} s   {playback:g}x real time   q = ({q[0]:.2f}, {q[1]:.2f}) deg   "
            f"EE = ({p[0]:.0f}, {p[1]:.0f}, {p[2]:.1f}) mm")


@dataclass(frozen=True)
class VideoPlan:
    """What a video of a clip shows: the frame layout, each view's framing, the event windows, the frame times."""

    layout: FrameLayout
    framings: tuple[Framing, ...]
    windows: tuple[EventWindow, ...]
    times: tuple[FrameTime, ...]

    @classmethod
    def of(cls, clip: HistoryClip, options: VideoOptions) -> "VideoPlan":
        layout = options.layout()
        vw, vh = layout.view_size
        pts = clip.extent_points()
        framings = tuple(fit_framing(VIEWS[v], pts, vw, vh) for v in options.views)
        windows = event_windows(clip, playback=options.playback, event_video_s=options.event_video_s,
                                pre_s=options.pre_event_s)
        return cls(layout, framings, windows, frame_times(clip, windows, fps=options.fps, playback=options.playback))

    def still_times(self) -> list[tuple[str, int, float]]:
        """(tag, window, time) of every still, in time order: each window's start, fastest motion and end (a
        time already taken by the previous still is not repeated)."""
        out: list[tuple[str, int, float]] = []
        for k, w in enumerate(self.windows):
            # the fastest motion gets its own still only between the window's ends (a static engine's may be at one)
            peak = [("peak", w.peak_s)] if w.start_s + 1e-9 < w.peak_s < w.end_s - 1e-9 else []
            for tag, t in [("before", w.start_s), *peak, ("after", w.end_s)]:
                if not out or t > out[-1][2] + 1e-9:
                    out.append((tag, k, t))
        return out


def iter_frames(clip: HistoryClip, make_scene: SceneFactory, options: VideoOptions | None = None,
                curves: Mapping[str, np.ndarray] | None = None, *, plan: VideoPlan | None = None,
                times: Sequence[FrameTime] | None = None) -> Iterator[tuple[FrameInfo, np.ndarray]]:
    """Yield (info, RGB frame) of ``clip`` at ``times`` (default: the plan's frame times).

    ``make_scene(framings, rod_width_px)``: a context manager giving the :class:`Scene` that draws the views.
    ``curves``: the predicted curves of the composite panel ((σ, δ) arrays by name; with ``options.composite``).
    """
    opt = options or VideoOptions()
    plan = plan or VideoPlan.of(clip, opt)
    layout, windows = plan.layout, plan.windows
    panel = k_motor = trace = None
    if opt.composite:
        panel, k_motor, trace = _panel(clip, layout, curves or {})
    labels = [VIEWS[v].label for v in opt.views]
    width = opt.rod_width_px or rod_width_px(layout.view_size[1])
    with make_scene(plan.framings, width) as scene:
        for ft in (plan.times if times is None else times):
            s = clip.sample(ft.time_s)
            rate = windows[ft.window].playback if ft.window is not None else opt.playback
            views = scene.render(clip, s)
            img_panel = marker = None
            if panel is not None:
                qd = np.degrees(s.q_a_rad)
                sd = q_to_sd(qd[0], qd[1])
                yv = float(trace[s.index] if s.weight == 0 or s.index + 1 >= len(trace)
                           else (1 - s.weight) * trace[s.index] + s.weight * trace[s.index + 1])
                img_panel = panel.frame(sd, float(qd[k_motor]), yv, s.index)
                marker = panel.marker_position()
            win = windows[ft.window] if ft.window is not None else None
            frame = compose_frame(layout, views, _info(s, rate), labels,
                                  banner=win.banner(opt.playback) if win else None,
                                  banner_colour=BANNER_COLOURS[win.curve] if win else (0, 0, 0), panel=img_panel)
            yield FrameInfo(s.time_s, int(clip.rows[s.index]), ft.window, rate, marker), frame


def _still_caption(tag: str, w: EventWindow, s: Sample, first_ee: np.ndarray) -> str:
    q = np.degrees(s.q_a_rad)
    at = f"t = {s.time_s:.2f} s, q = ({q[0]:.2f}, {q[1]:.2f}) deg"
    if tag == "before":
        return f"before the {w.label}: {at}"
    if tag == "peak":
        return f"{w.label}, the EE at its fastest ({1e3 * w.peak_speed_m_per_s:.0f} mm/s): {at}"
    moved = 1e3 * float(np.linalg.norm(s.ee_position_m - first_ee))
    return f"after the {w.label}: {at}; the EE moved {moved:.0f} mm since the first still"


def render_video(clip: HistoryClip, make_scene: SceneFactory, video_path: str | Path,
                 options: VideoOptions | None = None, curves: Mapping[str, np.ndarray] | None = None) -> VideoResult:
    """Write the MP4 of ``clip`` (module docstring) and its stills ``<stem>_still<k>_<tag>.png`` beside it.

    The stills are drawn in the same pass as the video (one scene, one panel), after its last frame.
    """
    import imageio.v2 as imageio

    opt = options or VideoOptions()
    plan = VideoPlan.of(clip, opt)
    video_path = Path(video_path).with_suffix(".mp4")
    video_path.parent.mkdir(parents=True, exist_ok=True)
    for old in video_path.parent.glob(f"{video_path.stem}_still*.png"):
        old.unlink()
    specs = plan.still_times() if opt.stills else []
    times = list(plan.times) + [FrameTime(t, k) for _, k, t in specs]
    n_video = len(plan.times)
    t_wall = time.perf_counter()
    infos: list[FrameInfo] = []
    stills: list[Still] = []
    first_ee = clip.sample(specs[0][2]).ee_position_m if specs else None
    writer = imageio.get_writer(video_path, fps=opt.fps, codec="libx264", quality=7, macro_block_size=8,
                                ffmpeg_log_level="error")
    try:
        for j, (info, frame) in enumerate(iter_frames(clip, make_scene, opt, curves, plan=plan, times=times)):
            if j < n_video:
                writer.append_data(frame)
                infos.append(info)
                continue
            tag, k, t = specs[j - n_video]
            path = video_path.with_name(f"{video_path.stem}_still{j - n_video + 1}_{tag}.png")
            imageio.imwrite(path, frame)
            s = clip.sample(t)
            q = np.degrees(s.q_a_rad)
            stills.append(Still(path, tag, s.time_s, (float(q[0]), float(q[1])),
                                _still_caption(tag, plan.windows[k], s, first_ee)))
    finally:
        writer.close()
    return VideoResult(video_path, clip.history, len(infos), tuple(stills), plan.windows, tuple(infos),
                       plan.framings, time.perf_counter() - t_wall)


def _line_scene(clip: HistoryClip) -> SceneFactory:
    from .lines import CentrelineScene

    def make(framings: Sequence[Framing], width: float) -> CentrelineScene:
        return CentrelineScene(framings, clip.rod_names, width)

    return make


def render_history(history: History | str | Path, video_path: str | Path, options: VideoOptions | None = None,
                   curves: Mapping[str, np.ndarray] | None = None) -> VideoResult:
    """The video of any engine's saved history (``History`` or its ``.npz``) drawn from its rod centre-lines.

    ``curves``: the composite panel's predicted curves (see :func:`predicted_curves`), with
    ``options.composite``.
    """
    h = history if isinstance(history, History) else History.load(history)
    opt = options or VideoOptions()
    clip = HistoryClip(h, from_ramp_start=opt.from_ramp_start)
    if clip.lines is None:
        raise ValueError(f"the {h.engine} history has no rod centre-lines (rod_centrelines_m) to draw; record "
                         "one with `cpr-sim ramp --engine ENGINE --out DIR` (this version records them)")
    return render_video(clip, _line_scene(clip), video_path, opt, curves)
