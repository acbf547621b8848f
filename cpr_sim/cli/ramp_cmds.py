"""``cpr-sim ramp``: one motor ramp in the reference model, MuJoCo or Exudyn, with the same output."""

from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path

from . import CliError
from .common import (HelpFormatter, add_figure_format_argument, add_robot_argument, add_via_argument, motor_angles_rad,
                     robot_from_args, waypoints_from_degrees)

__all__ = ["register", "ENGINES"]

ENGINES = ("reference", "mujoco", "exudyn")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ramp",
        help="run a motor ramp (quasi-static) in the reference model, MuJoCo or Exudyn and detect events",
        description=(
            "Drive the motors along a straight joint-space path --from -> --to and record the history "
            "(motor angles, EE pose, out-of-plane displacement, kinetic energy or stability eigenvalues). "
            "Events: snap / limit point (in-plane fold, T2a), out-of-plane departure / bifurcation (TL), with "
            "q_exp and p_exp at the last state before each. Every engine assembles the robot at the hanging "
            "pose (-90, -90) deg and reaches --from along the same path (the default approach, or --via). Writes history.npz/.csv, "
            "events.json and history.png to --out."
        ),
        formatter_class=HelpFormatter,
    )
    p.add_argument("--engine", choices=ENGINES, default="reference",
                   help="the model that runs the ramp: the reference (quasi-static), MuJoCo or Exudyn")
    p.add_argument("--from", dest="from_deg", nargs=2, type=float, required=True, metavar=("DEG1", "DEG2"),
                   help="motor angles (deg) where the ramp starts (reached from the hanging pose first, see --via)")
    p.add_argument("--to", dest="to_deg", nargs=2, type=float, required=True, metavar=("DEG1", "DEG2"),
                   help="motor angles (deg) where it ends, along the straight joint-space line")
    p.add_argument("--rate", type=float, default=2.0, metavar="DEG_PER_S",
                   help="speed of the faster motor (dynamic engines)")
    p.add_argument("--steps", type=int, default=100, help="static increments (reference, Exudyn)")
    add_via_argument(p, "--from")
    p.add_argument("--model", choices=("planar", "spatial"), default="spatial", help="reference model variant")
    add_robot_argument(p)
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="output folder (default out/ramp_<engine>)")
    add_figure_format_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the events as JSON")
    p.set_defaults(func=_ramp)


def _engine_module(name: str):
    if name == "reference":
        from ..energy import ramp as mod

        return mod
    if importlib.util.find_spec(name) is None:
        raise CliError(f"engine {name!r} is not installed (pip install {name}); "
                       f"available: {', '.join(e for e in ENGINES if e == 'reference' or importlib.util.find_spec(e))}")
    return importlib.import_module(f"cpr_sim.{name}")


def run_engine_ramp(robot, ramp, engine: str, *, approach=None, model: str = "spatial", progress=True,
                    checkpoint=None):
    """Run ``ramp`` in ``engine`` (one of :data:`ENGINES`); returns the :class:`~cpr_sim.ramps.History`."""
    mod = _engine_module(engine)
    if engine == "reference":
        return mod.run_ramp(robot, ramp, approach=approach, settings=mod.ReferenceRampSettings(variant=model),
                            progress=progress, checkpoint=checkpoint)
    return mod.run_ramp(robot, ramp, approach=approach, progress=progress, checkpoint=checkpoint)


def _ramp(args: argparse.Namespace) -> int:
    from ..io import check_writable_dir, write_json
    from ..ramps import Ramp

    robot = robot_from_args(args)
    if args.steps < 1:
        raise CliError(f"--steps must be an integer >= 1 (static increments of the ramp), got {args.steps}")
    motor_angles_rad(args.from_deg, "--from")
    motor_angles_rad(args.to_deg, "--to")
    ramp = Ramp.from_degrees(args.from_deg, args.to_deg, args.rate, steps=args.steps)
    approach = waypoints_from_degrees(args.via)
    _engine_module(args.engine)  # fail before any work if the engine is missing
    out = check_writable_dir(args.out or Path("out") / f"ramp_{args.engine}")
    h = run_engine_ramp(robot, ramp, args.engine, approach=approach, model=args.model, progress=not args.quiet,
                        checkpoint=out / "history.npz")
    h.save(out / "history.npz")
    from ..io import fingerprint
    from ..plots import FIGURE_FORMATS, figure_paths
    from ..plots.history import plot_history

    for old in figure_paths(out / "history.png", FIGURE_FORMATS):   # an earlier ramp's, in any format
        old.unlink(missing_ok=True)
    plot_history(h, out / "history.png", formats=args.figure_formats)
    events = [e.to_dict() for e in h.events]
    write_json(out / "events.json", {"engine": h.engine, "status": h.status, "message": h.message,
                                     "robot": str(robot.path), "robot_name": robot.name,
                                     "robot_digest": fingerprint(robot=robot, code=False)["parts"]["robot"],
                                     "ramp": ramp.to_dict(), "events": events})
    if args.json:
        print(json.dumps({"engine": h.engine, "status": h.status, "message": h.message, "events": events}, indent=2))
    else:
        print(f"{h.engine}: {h.status} — {h.message} ({len(h)} samples)")
        for ev in h.events:
            print(f"  {ev.kind:13s} q_exp = ({ev.q_exp_deg[0]:9.4f}, {ev.q_exp_deg[1]:9.4f}) deg   p_exp = "
                  f"({ev.p_exp_m[0] * 1e3:8.2f}, {ev.p_exp_m[1] * 1e3:8.2f}, {ev.p_exp_m[2] * 1e3:6.2f}) mm  {ev.detail}")
            if ev.q_crossing_rad is not None:
                print(f"  {'':13s} crossing = ({ev.q_critical_deg[0]:9.4f}, {ev.q_critical_deg[1]:9.4f}) deg "
                      "(the stability eigenvalue's linear zero crossing between the last stable and the next state)")
        if not h.events:
            print("  no event on this ramp")
        extra = "".join(f", history.{f}" for f in args.figure_formats if f != "png")
        print(f"wrote {out}/history.npz, history.csv, events.json, history.png{extra}")
    return 1 if h.status == "failed" else 0
