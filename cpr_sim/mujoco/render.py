"""Off-screen video of a ramp (MP4 via imageio-ffmpeg) with PNG stills around the snap.

Runs :func:`~cpr_sim.mujoco.runner.run_ramp`'s machinery, renders a frame
every ``1 / (fps * playback)`` simulated seconds from the model's ``front``
camera (or ``oblique``) with the time and motor angles overlaid, and, if a
snap (or out-of-plane departure) is detected, writes PNG stills of the frame
just before the event and one ``after_s`` later. Needs an OpenGL context:
``MUJOCO_GL=egl`` headless (Mesa on CPU is enough at 640x480, ~30 fps).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..params import RobotParams
from ..ramps import History, Ramp
from .runner import MujocoRun, drive, motion_legs, run_metadata, detect_events
from .settings import MujocoSettings

__all__ = ["RenderResult", "render_ramp"]


@dataclass(frozen=True)
class RenderResult:
    video_path: Path
    history: History
    n_frames: int
    stills: tuple[Path, ...] = field(default_factory=tuple)
    wall_time_s: float = float("nan")


def _overlay(frame: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    from PIL import Image, ImageDraw

    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    y = 6
    for line in lines:
        draw.rectangle([4, y - 2, 8 + 7 * len(line), y + 12], fill=(0, 0, 0))
        draw.text((6, y), line, fill=(255, 255, 255))
        y += 16
    return np.asarray(img)


def render_ramp(robot: RobotParams, ramp: Ramp, video_path: str | Path, *,
                approach: Sequence[Sequence[float]] | None = None, settings: MujocoSettings | None = None,
                width: int = 640, height: int = 480, fps: int = 30, playback: float = 4.0,
                camera: str = "front", from_ramp_start: bool = True, after_s: float = 1.0,
                progress: bool = True) -> RenderResult:
    """Simulate ``ramp`` and write an MP4 of it (``playback`` x real time) plus PNG stills at the event.

    ``from_ramp_start``: skip the approach and hold phases in the video (they
    are still simulated). Stills are written beside the video as
    ``<stem>_before.png`` / ``<stem>_after.png``.
    """
    import imageio.v2 as imageio

    if width <= 0 or height <= 0 or fps <= 0 or playback <= 0:
        raise ValueError("render_ramp: width, height, fps and playback must be > 0")
    settings = settings or MujocoSettings()
    video_path = Path(video_path).with_suffix(".mp4")
    video_path.parent.mkdir(parents=True, exist_ok=True)
    run = MujocoRun(robot, settings)
    if camera not in ("front", "oblique"):
        raise ValueError(f"render_ramp: camera must be 'front' or 'oblique', got {camera!r}")
    history = History("mujoco", ramp, plane_z_m=0.0, metadata=run_metadata(robot, run))
    legs = motion_legs(ramp, approach or [], ramp.start_rad, settings, ramp.hold_s)
    frame_dt = playback / fps
    t_wall = time.perf_counter()
    frames_t: list[float] = []
    n = 0
    with mujoco.Renderer(run.model, height=height, width=width) as renderer:
        opt = mujoco.MjvOption()
        writer = imageio.get_writer(video_path, fps=fps, codec="libx264", quality=7, macro_block_size=8)
        next_t = None
        try:
            for phase in drive(run, legs, history, progress=progress, checkpoint=None):
                if from_ramp_start and phase in ("approach", "hold"):
                    continue
                if next_t is None:
                    next_t = run.time_s
                if run.time_s + 1e-9 < next_t:
                    continue
                next_t += frame_dt
                renderer.update_scene(run.data, camera=camera, scene_option=opt)
                q = np.degrees(run.data.qpos[run.mr.motor_qpos])
                p = run.data.site_xpos[run.mr.ee_site_id]
                img = _overlay(renderer.render(), [
                    f"t = {run.time_s:7.2f} s  ({playback:g}x)",
                    f"q1 = {q[0]:7.2f} deg  q2 = {q[1]:7.2f} deg",
                    f"EE = ({p[0] * 1e3:6.1f}, {p[1] * 1e3:6.1f}, {p[2] * 1e3:5.2f}) mm"])
                writer.append_data(img)
                frames_t.append(run.time_s)
                n += 1
        finally:
            writer.close()
    detect_events(history, settings)
    stills: list[Path] = []
    ev = history.event("snap") or history.event("out_of_plane")
    if ev is not None and frames_t:
        ft = np.asarray(frames_t)
        reader = imageio.get_reader(video_path)
        try:
            for tag, t in (("before", ev.time_s), ("after", ev.time_s + after_s)):
                k = int(np.argmin(np.abs(ft - t)))
                path = video_path.with_name(f"{video_path.stem}_{tag}.png")
                imageio.imwrite(path, reader.get_data(k))
                stills.append(path)
        finally:
            reader.close()
    history.metadata["video"] = str(video_path)
    return RenderResult(video_path, history, n, tuple(stills), time.perf_counter() - t_wall)
