"""Exudyn commands: ``export-exudyn`` and ``exudyn-settle``.

(``cpr-sim ramp --engine exudyn`` belongs to ``ramp_cmds`` and calls
:func:`cpr_sim.exudyn.run_ramp`.) Exudyn is imported only inside the handlers.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from .common import add_robot_argument, robot_from_args

_DEFAULT_OUT = Path(__file__).resolve().parents[2] / "models" / "generated"


def _angles(text: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two motor angles in degrees as Q1,Q2 (e.g. -50,-130), got {text!r}")
    if not (math.isfinite(a) and math.isfinite(b)):
        raise argparse.ArgumentTypeError(f"motor angles must be finite, got {text!r}")
    return a, b


def _add_settings_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--elements-per-segment", type=int, default=None, metavar="N",
                   help="beam elements between consecutive spacers/clamps (default 2)")
    p.add_argument("--imperfection-n", type=float, default=None, metavar="F",
                   help="out-of-plane (z) force on the EE in N (default 1e-4)")


def _settings(args: argparse.Namespace):
    from ..exudyn import ExudynSettings
    kw = {}
    if args.elements_per_segment is not None:
        kw["elements_per_segment"] = args.elements_per_segment
    if args.imperfection_n is not None:
        kw["imperfection_force_n"] = args.imperfection_n
    return ExudynSettings(**kw)


def _export(args: argparse.Namespace) -> int:
    from ..exudyn.export import export_model
    toml_path, py_path = export_model(robot_from_args(args), args.out, stem=args.stem, settings=_settings(args))
    print(f"wrote {py_path} (loader) and {toml_path} (parameters)")
    return 0


def _settle(args: argparse.Namespace) -> int:
    from ..exudyn import settle
    q = tuple(math.radians(v) for v in args.q)
    approach = [tuple(math.radians(v) for v in w) for w in (args.via or [])]
    st = settle(robot_from_args(args), q, approach=approach, settings=_settings(args))
    print(json.dumps(st.to_dict(), indent=2))
    return 0 if st.converged else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("export-exudyn", help="write the Exudyn model as a parameter file plus loader script",
                              description="Write <out>/<stem>.toml (the robot parameters) and <out>/<stem>.py, a "
                                          "readable script that rebuilds the Exudyn model from it.")
    add_robot_argument(p)
    p.add_argument("--out", type=Path, default=_DEFAULT_OUT, metavar="DIR", help="output directory (models/generated)")
    p.add_argument("--stem", default="rfrfr_exudyn", help="file name stem (default rfrfr_exudyn)")
    _add_settings_arguments(p)
    p.set_defaults(func=_export)

    p = subparsers.add_parser("exudyn-settle", help="static equilibrium of the Exudyn model at given motor angles",
                              description="Reach Q1,Q2 (deg) statically from the assembly pose (-90,-90) and print "
                                          "the EE pose, residual and stability (JSON).")
    add_robot_argument(p)
    p.add_argument("q", type=_angles, metavar="Q1,Q2", help="motor angles in degrees")
    p.add_argument("--via", type=_angles, action="append", metavar="Q1,Q2",
                   help="intermediate waypoint (deg); repeatable")
    _add_settings_arguments(p)
    p.set_defaults(func=_settle)
