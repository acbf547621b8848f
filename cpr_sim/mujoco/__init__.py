"""MuJoCo backend: generated model of the RFRFR robot (every rod, spacer, clamp, joint), ramps, video.

Public API::

    build_model(robot, settings=None) -> MujocoRobot        # compiled model + handles
    build_spec(robot, settings=None) -> (MjSpec, ModelHandles)
    export_mjcf(robot, path=None, settings=None) -> Path     # default ./<robot>.xml
    run_ramp(robot, ramp, *, approach=None, settings=None, progress=True, checkpoint=None,
             record_state=True) -> History                  # qpos + rod centre-lines per row
    settle(robot, q_a_rad, *, approach=None, settings=None) -> SettledState
    render_ramp(robot, ramp, path, ...) -> RenderResult      # MP4 + PNG stills (MUJOCO_GL=egl)
    render_history(history_or_npz, path, ...) -> RenderResult  # MP4 of a saved run, no simulation
    MujocoSettings                                           # frozen settings
"""

import os

# MuJoCo picks its GL backend when it is first imported; off-screen EGL is the
# only one that works without a display. Set here, before any submodule
# imports mujoco, so every entry point (CLI, validation workers, tests) gets it.
os.environ.setdefault("MUJOCO_GL", "egl")

from .generator import CHAINS, ModelHandles, MujocoRobot, build_model, build_spec, export_mjcf
from .rod import RodSection, build_cantilever, node_layout
from .settings import MujocoSettings, SettingsError

__all__ = ["CHAINS", "ModelHandles", "MujocoRobot", "MujocoSettings", "SettingsError", "RodSection",
           "build_cantilever", "build_model", "build_spec", "export_mjcf", "node_layout"]

from .runner import MujocoRun, run_ramp, settle  # noqa: E402
from .render import RenderResult, history_frames, render_history, render_ramp  # noqa: E402

__all__ += ["MujocoRun", "run_ramp", "settle", "RenderResult", "render_ramp", "render_history", "history_frames"]

# Commands that reproduce the measured events (see the module docs of runner.py):
#   snap (T2a, in-plane fold, EE sideways, clamps spread apart):
#     MUJOCO_GL=egl cpr-sim render --from 44 -44 --to 56 -56 --rate 1 --via 0 0 --playback 2 -o snap_t2a.mp4
#   out-of-plane departure (TL, clamps far apart, EE pulled toward the axis):
#     cpr-sim ramp --engine mujoco --from 30 -210 --to 87 -267 --rate 2 --via -50 -130
