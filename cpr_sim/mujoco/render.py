"""Off-screen MuJoCo videos of ramps: framed orthographic views, slow motion and a banner at events, stills.

:func:`render_ramp` runs the ramp (:func:`~cpr_sim.mujoco.runner.run_ramp`,
every row's ``qpos`` recorded) and then renders it; :func:`render_history`
renders a saved MuJoCo history without simulating again (the model is rebuilt
from the robot and settings stored in it, :func:`history_model`). Both go
through :func:`cpr_sim.video.render_video` (framing, timeline, bands, stills,
the composite panel); this module only draws the views, with
:class:`MujocoScene`:

* every view is an orthographic camera framed to the robot's extent over the
  whole clip (:func:`cpr_sim.video.fit_framing` on the recorded rod
  centre-lines), by default the front (motion plane) and the side (the
  out-of-plane axis to the right, where TL shows);
* the rods are drawn at least ``rod_width_px`` wide (their cylinders are
  widened in a copy of the model used for drawing only: the simulation's
  masses come from the compiled model and are not touched);
* the backdrop plane is put behind the robot in each view; the scene is lit by the headlight only, so that
  every view is lit alike;
* coarse cylinder meshes and no multisampling (on Mesa's CPU renderer the defaults cost 7x and 3-4x the
  time of a view);
* states between two recorded rows (10 ms apart by default) are
  interpolated: every joint of the generated model is a hinge.

Needs an OpenGL context: ``MUJOCO_GL=egl`` headless (Mesa on CPU is enough).
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import mujoco
import numpy as np

from ..params import RobotParams, robot_from_dict
from ..ramps import History, Ramp
from ..video import HistoryClip, Sample, VideoOptions, VideoResult, iter_frames, render_video
from ..video.framing import Framing
from .generator import MujocoModel, build_model
from .runner import run_ramp
from .settings import MujocoSettings

__all__ = ["MujocoScene", "RenderResult", "render_ramp", "render_history", "history_frames", "history_model"]

#: The result of a render (the video's, see :class:`cpr_sim.video.VideoResult`).
RenderResult = VideoResult

_SLOT_CAMERA = "front"        # the world camera each view is drawn through (re-posed per view)
_BACKDROP = "backdrop"
_BACKDROP_RGB = (0.86, 0.87, 0.9)
_CAMERA_DISTANCE_M = 2.0      # in front of the framed points (orthographic: sets only the clipping depth)


def _camera_quat(fr: Framing) -> np.ndarray:
    """Orientation of a MuJoCo camera (looking along its -z, y up) with ``fr``'s view."""
    v = fr.view
    mat = np.column_stack([v.right, v.up, -np.asarray(v.forward)])
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, mat.ravel())
    return q


class MujocoScene:
    """MuJoCo renderer of a clip's states in each framing (a context manager: it holds the GL context).

    The views are drawn side by side into one off-screen buffer (a viewport each) and read back at once: the
    read-back, not the drawing, is what costs on Mesa's CPU renderer.
    """

    def __init__(self, mr: MujocoModel, framings: Sequence[Framing], rod_width_px: float) -> None:
        self.framings = tuple(framings)
        m = self.model = copy.deepcopy(mr.model)        # drawing-only edits below
        self.data = mujoco.MjData(m)
        self.interpolate_state = bool(np.all(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE))
        self._w, self._h = self.framings[0].width_px, self.framings[0].height_px
        total_w = self._w * len(self.framings)
        m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), total_w)
        m.vis.global_.offheight = max(int(m.vis.global_.offheight), self._h)
        # coarse cylinder meshes and no multisampling: on Mesa's CPU renderer the default meshes (28 slices, 16
        # stacks) made a view 7x slower and 4x MSAA 3-4x (benchmarks/NOTES.md); rods a few pixels wide look the same
        m.vis.quality.offsamples = 0
        m.vis.quality.numslices, m.vis.quality.numstacks, m.vis.quality.numquads = 12, 2, 1
        # lit by the headlight only (it moves with the camera): every view is lit alike, the backdrop too
        m.light_active[:] = 0
        m.vis.headlight.ambient[:] = 0.35
        m.vis.headlight.diffuse[:] = 0.65
        m.vis.headlight.specular[:] = 0.1
        # rods at least rod_width_px wide in every view (cylinder radius; inertias stay as compiled)
        r_min = 0.5 * rod_width_px * max(f.metres_per_pixel for f in self.framings)
        ids = [m.geom(f"{p}/geom").id for rh in mr.handles.rods.values() for p in rh.pieces]
        ids += [m.geom(f"{name}/clamped").id for name in mr.handles.rods]
        m.geom_size[ids, 0] = np.maximum(m.geom_size[ids, 0], r_min)
        slot = m.camera(_SLOT_CAMERA).id
        m.cam_projection[slot] = mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC
        m.cam_ipd[slot] = 0.0
        self._slot = slot
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = slot
        self._backdrop = m.geom(_BACKDROP).id
        self._poses = [(np.asarray(f.centre_m) - np.asarray(f.view.forward) * (_CAMERA_DISTANCE_M + f.depth_far_m),
                        _camera_quat(f)) for f in self.framings]
        self._opt, self._pert = mujoco.MjvOption(), mujoco.MjvPerturb()
        self._scene = mujoco.MjvScene(m, maxgeom=max(1000, 4 * m.ngeom))
        self._gl = mujoco.GLContext(total_w, self._h)
        self._gl.make_current()
        self._ctx = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._ctx)
        self._rgb = np.empty((self._h, total_w, 3), np.uint8)

    def __enter__(self) -> "MujocoScene":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._ctx is not None:
            self._gl.make_current()
            self._ctx.free()
            self._gl.free()
            self._ctx = None

    def _place_backdrop(self, fr: Framing) -> None:
        scn = self._scene
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid == self._backdrop:
                v = fr.view
                g.pos[:] = np.asarray(fr.centre_m) + np.asarray(v.forward) * (fr.depth_far_m + 0.05)
                g.mat[:] = np.column_stack([v.right, v.up, -np.asarray(v.forward)])
                g.size[:2] = [fr.width_m, fr.height_m]
                g.rgba[:3] = _BACKDROP_RGB
                return

    def _set_camera(self, k: int) -> None:
        m, d = self.model, self.data
        fr = self.framings[k]
        pos, quat = self._poses[k]
        m.cam_pos[self._slot] = pos
        m.cam_quat[self._slot] = quat
        m.cam_fovy[self._slot] = fr.height_m       # orthographic: the image height in metres
        mujoco.mj_camlight(m, d)
        mujoco.mjv_updateScene(m, d, self._opt, self._pert, self._cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)

    def camera_projection(self, k: int, qpos: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (x right, y down) of world ``points`` (N, 3) in view ``k`` with the model at ``qpos``,
        computed from the camera MuJoCo renders with (the scene's GL camera: position, axes, orthographic
        frustum), not from the framing: a check that the view shows what the framing promised."""
        d = self.data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        self._set_camera(k)
        cams = self._scene.camera
        pos = 0.5 * (np.asarray(cams[0].pos) + np.asarray(cams[1].pos))
        fwd, up = np.asarray(cams[0].forward), np.asarray(cams[0].up)
        top, bottom, centre = cams[0].frustum_top, cams[0].frustum_bottom, cams[0].frustum_center
        if not cams[0].orthographic:
            raise RuntimeError("camera_projection: the view's camera is not orthographic")
        fr = self.framings[k]
        height = top - bottom
        width = height * fr.width_px / fr.height_px
        rel = np.asarray(points, float) - pos
        u, v = rel @ np.cross(fwd, up) - centre, rel @ up - 0.5 * (top + bottom)
        return np.column_stack([(0.5 + u / width) * fr.width_px, (0.5 - v / height) * fr.height_px])

    def render(self, clip: HistoryClip, s: Sample) -> list[np.ndarray]:
        """One image per framing of the model at ``s`` (the clip's engine states, interpolated)."""
        if self._ctx is None:
            raise RuntimeError("MujocoScene.render after close()")
        m, d = self.model, self.data
        d.qpos[:] = clip.state_at(s, interpolate=self.interpolate_state)
        d.time = s.time_s
        mujoco.mj_kinematics(m, d)
        self._gl.make_current()
        for k, fr in enumerate(self.framings):
            self._set_camera(k)
            self._place_backdrop(fr)
            mujoco.mjr_render(mujoco.MjrRect(k * self._w, 0, self._w, self._h), self._scene, self._ctx)
        mujoco.mjr_readPixels(self._rgb, None, mujoco.MjrRect(0, 0, self._rgb.shape[1], self._h), self._ctx)
        img = np.flipud(self._rgb)                  # OpenGL's rows run bottom-up
        return [np.ascontiguousarray(img[:, k * self._w:(k + 1) * self._w]) for k in range(len(self.framings))]


def _factory(mr: MujocoModel):
    def make(framings: Sequence[Framing], width: float) -> MujocoScene:
        return MujocoScene(mr, framings, width)

    return make


def history_model(history: History) -> MujocoModel:
    """The compiled model a saved MuJoCo history was recorded with (robot and settings from its metadata)."""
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


def _clip(history: History, options: VideoOptions) -> HistoryClip:
    clip = HistoryClip(history, from_ramp_start=options.from_ramp_start)
    if clip.lines is None:
        raise ValueError("the MuJoCo history has no rod centre-lines (rod_centrelines_m) to frame the views on; "
                         "re-record it with this version of cpr_sim")
    return clip


def history_frames(history: History, options: VideoOptions | None = None, *, model: MujocoModel | None = None,
                   curves: Mapping[str, np.ndarray] | None = None) -> Iterator[tuple]:
    """Yield (:class:`~cpr_sim.video.FrameInfo`, RGB frame) of a saved MuJoCo history, without simulating."""
    opt = options or VideoOptions()
    mr = model or history_model(history)
    yield from iter_frames(_clip(history, opt), _factory(mr), opt, curves)


def render_history(history: History | str | Path, video_path: str | Path, options: VideoOptions | None = None,
                   curves: Mapping[str, np.ndarray] | None = None) -> VideoResult:
    """Write an MP4 (and stills) of a saved MuJoCo history (``History`` or its ``.npz``) without re-simulating.

    ``curves``: the composite panel's predicted curves (:func:`cpr_sim.video.predicted_curves`), with
    ``options.composite``.
    """
    h = history if isinstance(history, History) else History.load(history)
    opt = options or VideoOptions()
    mr = history_model(h)
    return render_video(_clip(h, opt), _factory(mr), video_path, opt, curves)


def render_ramp(robot: RobotParams, ramp: Ramp, video_path: str | Path, *,
                approach: Sequence[Sequence[float]] | None = None, settings: MujocoSettings | None = None,
                options: VideoOptions | None = None, curves: Mapping[str, np.ndarray] | None = None,
                progress: bool = True) -> VideoResult:
    """Simulate ``ramp`` (:func:`~cpr_sim.mujoco.run_ramp`) and write its MP4 and stills.

    ``approach``: waypoints (rad) to ``ramp.start``; None takes :func:`cpr_sim.paths.default_approach`,
    ``()`` the straight path. The result's ``history`` is the simulated run (with its events);
    ``wall_time_s`` covers simulating and rendering.
    """
    import time

    opt = options or VideoOptions()
    settings = settings or MujocoSettings()
    t0 = time.perf_counter()
    history = run_ramp(robot, ramp, approach=approach, settings=settings, progress=progress, record_state=True)
    res = render_video(_clip(history, opt), _factory(build_model(robot, settings)), video_path, opt, curves)
    history.metadata["video"] = str(res.video_path)
    return VideoResult(res.video_path, history, res.n_frames, res.stills, res.windows, res.frames, res.framings,
                       time.perf_counter() - t0)
