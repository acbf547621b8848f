"""Off-screen video of a ramp (MP4 via imageio-ffmpeg) with PNG stills around the snap.

:func:`render_ramp` runs :func:`~cpr_sim.mujoco.runner.run_ramp`'s machinery, renders a frame
every ``1 / (fps * playback)`` simulated seconds from the model's ``front``
camera (or ``oblique``) with the time and motor angles overlaid, and, if a
snap (or out-of-plane departure) is detected, writes PNG stills of the frame
just before the event and one ``after_s`` later. Needs an OpenGL context:
``MUJOCO_GL=egl`` headless (Mesa on CPU is enough at 640x480, ~30 fps).

:func:`render_history` renders a saved MuJoCo history (``engine_state``
recorded, the default of ``run_ramp``) without simulating again: the model is
rebuilt from the robot and settings stored in the history, and each frame
shows the last recorded ``qpos`` at or before its time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..params import RobotParams, robot_from_dict
from ..paths import resolve_approach
from ..ramps import History, Ramp
from .generator import MujocoModel, build_model
from .runner import PHASES, MujocoRun, drive, motion_legs, run_metadata, detect_events
from .settings import MujocoSettings

__all__ = ["RenderResult", "render_ramp", "render_history", "history_frames", "history_model"]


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


def _frame(renderer: mujoco.Renderer, mr: MujocoModel, data: mujoco.MjData, camera: str, opt: mujoco.MjvOption,
           playback: float) -> np.ndarray:
    """One video frame of ``data`` with the time, motor angles and EE position overlaid."""
    renderer.update_scene(data, camera=camera, scene_option=opt)
    q = np.degrees(data.qpos[mr.motor_qpos])
    p = data.site_xpos[mr.ee_site_id]
    return _overlay(renderer.render(), [
        f"t = {data.time:7.2f} s  ({playback:g}x)",
        f"q1 = {q[0]:7.2f} deg  q2 = {q[1]:7.2f} deg",
        f"EE = ({p[0] * 1e3:6.1f}, {p[1] * 1e3:6.1f}, {p[2] * 1e3:5.2f}) mm"])


def render_ramp(robot: RobotParams, ramp: Ramp, video_path: str | Path, *,
                approach: Sequence[Sequence[float]] | None = None, settings: MujocoSettings | None = None,
                width: int = 640, height: int = 480, fps: int = 30, playback: float = 4.0,
                camera: str = "front", from_ramp_start: bool = True, after_s: float = 1.0,
                progress: bool = True) -> RenderResult:
    """Simulate ``ramp`` and write an MP4 of it (``playback`` x real time) plus PNG stills at the event.

    ``approach``: waypoints (rad) to ``ramp.start``; None takes :func:`cpr_sim.paths.default_approach`,
    ``()`` the straight path. ``from_ramp_start``: skip the approach and hold phases in the video (they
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
    legs = motion_legs(ramp, resolve_approach(ramp.start_rad, approach), ramp.start_rad, settings, ramp.hold_s)
    frame_dt = playback / fps
    t_wall = time.perf_counter()
    frames_t: list[float] = []
    n = 0
    with mujoco.Renderer(run.model, height=height, width=width) as renderer:
        opt = mujoco.MjvOption()
        writer = imageio.get_writer(video_path, fps=fps, codec="libx264", quality=7, macro_block_size=8)
        next_t = None
        try:
            for phase in drive(run, legs, history, progress=progress, checkpoint=None, record_state=True):
                if from_ramp_start and phase in ("approach", "hold"):
                    continue
                if next_t is None:
                    next_t = run.time_s
                if run.time_s + 1e-9 < next_t:
                    continue
                next_t += frame_dt
                writer.append_data(_frame(renderer, run.mr, run.data, camera, opt, playback))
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


def history_model(history: History) -> MujocoModel:
    """The compiled model a saved MuJoCo history was recorded with (robot and settings from its metadata)."""
    from .settings import MujocoSettings

    md = history.metadata
    if history.engine != "mujoco" or "engine_state" not in history.columns:
        raise ValueError(f"history of engine {history.engine!r} has no MuJoCo states (engine_state); record one "
                         "with `cpr-sim ramp --engine mujoco --out FILE` or run_ramp(..., record_state=True)")
    if "robot_sources" not in md or "settings" not in md:
        raise ValueError("history metadata lacks the robot's sources or the MuJoCo settings; re-record it with "
                         "this version of cpr_sim")
    robot = robot_from_dict({**md["robot"], "sources": md["robot_sources"]},
                            label=md.get("robot_origin", "history"))
    mr = build_model(robot, MujocoSettings(**{k: tuple(v) if isinstance(v, list) else v
                                              for k, v in md["settings"].items()}))
    nq = history["engine_state"].shape[1]
    if mr.model.nq != nq:
        raise ValueError(f"the rebuilt model has nq = {mr.model.nq}, the history's states {nq}: recorded with a "
                         "different model generator")
    return mr


def _frame_rows(history: History, fps: int, playback: float, from_ramp_start: bool) -> list[int]:
    """Row index shown in each frame: the last row at or before each frame time."""
    t = history["time_s"]
    start = 0
    if from_ramp_start and "phase" in history.columns:
        ramp_rows = np.nonzero(history["phase"] >= PHASES["ramp"])[0]
        start = int(ramp_rows[0]) if ramp_rows.size else 0
    frame_dt = playback / fps
    times = np.arange(t[start], t[-1] + 1e-9, frame_dt)
    return [int(np.searchsorted(t, ft + 1e-9, side="right") - 1) for ft in times]


def history_frames(history: History, *, width: int = 640, height: int = 480, fps: int = 30, playback: float = 4.0,
                   camera: str = "front", from_ramp_start: bool = True,
                   model: MujocoModel | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """Yield (row index, RGB frame) of a saved MuJoCo history, frame by frame, without simulating."""
    if width <= 0 or height <= 0 or fps <= 0 or playback <= 0:
        raise ValueError("history_frames: width, height, fps and playback must be > 0")
    if camera not in ("front", "oblique"):
        raise ValueError(f"history_frames: camera must be 'front' or 'oblique', got {camera!r}")
    mr = model or history_model(history)
    data = mujoco.MjData(mr.model)
    states, times = history["engine_state"], history["time_s"]
    with mujoco.Renderer(mr.model, height=height, width=width) as renderer:
        opt = mujoco.MjvOption()
        for i in _frame_rows(history, fps, playback, from_ramp_start):
            data.qpos[:] = states[i]
            data.time = float(times[i])
            mujoco.mj_forward(mr.model, data)
            yield i, _frame(renderer, mr, data, camera, opt, playback)


def render_history(history: History | str | Path, video_path: str | Path, *, width: int = 640, height: int = 480,
                   fps: int = 30, playback: float = 4.0, camera: str = "front",
                   from_ramp_start: bool = True) -> RenderResult:
    """Write an MP4 of a saved MuJoCo history (``History`` or its ``.npz``) without re-simulating it."""
    import imageio.v2 as imageio

    h = history if isinstance(history, History) else History.load(history)
    video_path = Path(video_path).with_suffix(".mp4")
    video_path.parent.mkdir(parents=True, exist_ok=True)
    t_wall = time.perf_counter()
    n = 0
    writer = imageio.get_writer(video_path, fps=fps, codec="libx264", quality=7, macro_block_size=8)
    try:
        for _, img in history_frames(h, width=width, height=height, fps=fps, playback=playback, camera=camera,
                                     from_ramp_start=from_ramp_start):
            writer.append_data(img)
            n += 1
    finally:
        writer.close()
    return RenderResult(video_path, h, n, (), time.perf_counter() - t_wall)
