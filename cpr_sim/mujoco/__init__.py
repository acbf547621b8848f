"""MuJoCo backend: generated model of the RFRFR robot (every rod, spacer, clamp, joint), ramps, video.

Public API::

    build_model(robot, settings=None) -> MujocoModel        # compiled model + handles
    build_spec(robot, settings=None) -> (MjSpec, ModelHandles)
    export_mjcf(robot, path=None, settings=None) -> Path     # default ./<robot>.xml
    run_ramp(robot, ramp, *, approach=None, settings=None, progress=True, checkpoint=None,
             record_state=True) -> History                  # qpos + rod centre-lines per row
    settle(robot, q_a_rad, *, approach=None, settings=None) -> SettledState
    robot_stability(mujoco_model, data, ...) -> StabilityResult   # linearised, constrained (stability.py)
    run_quasistatic_ramp(robot, ramp, *, approach=None, settings=None) -> History  # T2a/TL as crossings
    in_plane_stability(robot, q_a_rad, *, approach=None, settings=None) -> (StabilityResult, EE, message)
    render_ramp(robot, ramp, path, *, approach=None, settings=None, options=None, curves=None)
        -> RenderResult                                      # MP4 + PNG stills (MUJOCO_GL=egl; cpr_sim.video)
    render_history(history_or_npz, path, options=None, curves=None) -> RenderResult  # a saved run, no simulation
    MujocoScene(mujoco_model, framings, rod_width_px)        # the views' renderer (framed orthographic cameras)
    MujocoSettings                                           # frozen settings
"""

import os

# MuJoCo picks its GL backend when it is first imported; off-screen EGL is the
# only one that works without a display. Set here, before any submodule
# imports mujoco, so every entry point (CLI, validation workers, tests) gets it.
os.environ.setdefault("MUJOCO_GL", "egl")

# Public names and the submodule that defines each. They are imported on first
# access (PEP 562), so that ``cpr_sim.mujoco.settings`` (plain dataclasses) can
# be read, e.g. by the CLI, without importing MuJoCo itself.
_EXPORTS = {
    "CHAINS": "generator", "ModelHandles": "generator", "MujocoModel": "generator", "build_model": "generator",
    "build_spec": "generator", "export_mjcf": "generator",
    "RodSection": "rod", "build_cantilever": "rod", "node_layout": "rod",
    "MujocoSettings": "settings", "SettingsError": "settings",
    "MujocoRun": "runner", "run_ramp": "runner", "settle": "runner",
    "StabilityResult": "stability", "stability_eigenvalues": "stability", "robot_stability": "stability",
    "constrained_tangent": "stability",
    "InPlaneModel": "quasistatic", "run_quasistatic_ramp": "quasistatic", "in_plane_stability": "quasistatic",
    "RenderResult": "render", "render_ramp": "render", "render_history": "render", "history_frames": "render",
    "MujocoScene": "render", "history_model": "render",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


# Commands that reproduce the measured events (see the module docs of runner.py):
#   snap (T2a, in-plane fold, EE sideways, clamps spread apart):
#     MUJOCO_GL=egl cpr-sim render --from 44 -44 --to 56 -56 --rate 1 --via 0 0 --composite -o snap_t2a.mp4
#   out-of-plane departure (TL, clamps far apart, EE pulled toward the axis):
#     cpr-sim ramp --engine mujoco --from 30 -210 --to 87 -267 --rate 2 --via -50 -130
