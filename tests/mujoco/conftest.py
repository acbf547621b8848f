"""Headless rendering for the MuJoCo tests (must be set before MuJoCo creates a GL context)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
