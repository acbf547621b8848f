"""Exudyn commands: ``export-exudyn`` and ``exudyn-settle``.

(``cpr-sim ramp --engine exudyn`` belongs to ``ramp_cmds`` and calls
:func:`cpr_sim.exudyn.run_ramp`.) Exudyn is imported only inside the handlers.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..exudyn.settings import ExudynSettings
from .common import (SettingSpec, add_robot_argument, add_settings_arguments, add_settle_arguments, robot_from_args,
                     motor_angles_rad, settings_from_args, waypoints_from_degrees)

_SETTINGS: list[SettingSpec] = [
    ("--elements-per-segment", "elements_per_segment", int, "N", "beam elements between consecutive spacers/clamps"),
    ("--imperfection", "imperfection_force_n", float, "F", "out-of-plane (z) force on the EE in N"),
]


def _add_settings_arguments(p: argparse.ArgumentParser) -> None:
    add_settings_arguments(p, ExudynSettings, _SETTINGS)


def _settings(args: argparse.Namespace):
    return settings_from_args(ExudynSettings, args, _SETTINGS)


def _export(args: argparse.Namespace) -> int:
    from ..exudyn.export import export_model
    from ..io import check_writable_dir

    check_writable_dir(args.out)
    toml_path, py_path = export_model(robot_from_args(args), args.out, stem=args.stem, settings=_settings(args))
    print(f"wrote {py_path} (standalone: needs only exudyn and numpy; --view opens the renderer) and "
          f"{toml_path} (parameters)")
    return 0


def _settle(args: argparse.Namespace) -> int:
    from ..exudyn import settle
    q = motor_angles_rad(args.q_deg, "Q1 Q2")
    st = settle(robot_from_args(args), q, approach=waypoints_from_degrees(args.via), settings=_settings(args))
    print(json.dumps(st.to_dict(), indent=2))
    return 0 if st.converged else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("export-exudyn", help="write the Exudyn model as a standalone script (+ parameters)",
                              description="Write <out>/<stem>.py, a script that needs only exudyn and numpy: it "
                                          "rebuilds the Exudyn model from the numbers written into it, solves "
                                          "statically at Q1 Q2 (deg) and with --view opens Exudyn's renderer; and "
                                          "<out>/<stem>.toml, the robot's parameters.")
    add_robot_argument(p)
    p.add_argument("--out", type=Path, default=Path("."), metavar="DIR",
                   help="output directory (default: the current directory)")
    p.add_argument("--stem", default="rfrfr_exudyn", help="file name stem (default rfrfr_exudyn)")
    _add_settings_arguments(p)
    p.set_defaults(func=_export)

    p = subparsers.add_parser("exudyn-settle", help="static equilibrium of the Exudyn model at given motor angles",
                              description="Reach Q1 Q2 (deg) statically from the assembly pose (-90,-90) along the default approach path "
                                          "(or --via) and print "
                                          "the EE pose, residual and stability (JSON).")
    add_robot_argument(p)
    add_settle_arguments(p)
    _add_settings_arguments(p)
    p.set_defaults(func=_settle)
