"""Export the Exudyn model as a parameter file plus a small, readable loader script.

``export_model(robot, out_dir)`` writes

* ``<stem>.toml``: a copy of the robot parameter file (all values and their
  sources, the single source of truth), and
* ``<stem>.py``: a script that loads it, rebuilds the Exudyn model with the
  recorded :class:`ExudynSettings`, solves the assembly pose and prints what was
  built -- or, imported, offers ``build()`` returning the :class:`ExudynModel`.

The script imports ``cpr_sim.exudyn`` (the builder is the one tested code
path; a second, hand-unrolled copy of it would be untested).
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

from ..params import RobotParams
from .settings import ExudynSettings

__all__ = ["export_model"]

_TEMPLATE = '''#!/usr/bin/env python
"""Exudyn model of {name!s}, exported by `cpr-sim export-exudyn`.

Parameters: {toml_name} (beside this file; copy of {source}).
Numerical settings (cpr_sim.exudyn.ExudynSettings): {settings_repr}

Model: {n_rods} rods x {n_el} ObjectBeamGeometricallyExact elements on NodeRigidBodyRxyz nodes,
{n_spacers} spacer rigid bodies (GenericJoint to each rod), 2 motor bodies driven by
CoordinateConstraints (motor 2 drives both outer chains), EE body + outer-tip body
joined by a revolute GenericJoint; {n_ode2} ODE2 coordinates, {n_ae} algebraic equations.

Run `python {script_name}` to rebuild the model, solve the assembly pose (both motors
at -90 deg) and print the EE position; `python {script_name} Q1_DEG Q2_DEG` solves there.
"""

import math
import sys
from pathlib import Path

from cpr_sim.exudyn import ExudynSettings, build_robot
from cpr_sim.exudyn.ramp import reach
from cpr_sim.params import load_robot

SETTINGS = {settings_dict!r}


def build():
    """The ExudynModel (handles: motor_constraints, ee_body, spacer_bodies, rod_nodes, ...)."""
    robot = load_robot(Path(__file__).with_name({toml_name!r}))
    return build_robot(robot, ExudynSettings(**SETTINGS))


if __name__ == "__main__":
    model = build()
    q = [math.radians(float(v)) for v in sys.argv[1:3]] if len(sys.argv) >= 3 else [-math.pi / 2, -math.pi / 2]
    _, ok, msg = reach(model, q)
    print(model.describe())
    print("q_a = (%.2f, %.2f) deg: %s; EE position [m] = %s" % (math.degrees(q[0]), math.degrees(q[1]), msg,
                                                                model.ee_position()))
'''


def export_model(robot: RobotParams, out_dir: str | Path, *, stem: str = "rfrfr_exudyn",
                 settings: ExudynSettings | None = None) -> tuple[Path, Path]:
    """Write ``<out_dir>/<stem>.toml`` and ``<out_dir>/<stem>.py``; returns both paths."""
    from .builder import build_robot

    settings = settings or ExudynSettings()
    if not stem or "/" in stem or not stem.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"export_model: stem must be a plain file name (letters, digits, _ or -), got {stem!r}")
    src = Path(robot.path)
    if not src.is_file():
        raise FileNotFoundError(f"export_model: the robot's parameter file {robot.path!r} does not exist; "
                                "load the robot with load_robot(path) so that it can be copied")
    model = build_robot(robot, settings)      # a robot that cannot be built fails before anything is written
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    toml_path, py_path = out / f"{stem}.toml", out / f"{stem}.py"
    if src.resolve() != toml_path.resolve():
        shutil.copyfile(src, toml_path)
    d = model.describe()
    sdict = dataclasses.asdict(settings)
    py_path.write_text(_TEMPLATE.format(
        name=robot.name, toml_name=toml_path.name, source=src.name, settings_repr=settings,
        n_rods=d["rods"], n_el=d["elements_per_rod"], n_spacers=d["spacers"], n_ode2=d["ode2_coordinates"],
        n_ae=d["algebraic_equations"], script_name=py_path.name, settings_dict=sdict))
    return toml_path, py_path
