"""Reference-model commands: ``solve`` (FGSP / IGSP with stability), ``demo``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .common import (HelpFormatter, add_figure_format_argument, add_robot_argument, add_via_argument,
                     motor_angles_rad, robot_from_args, waypoints_from_degrees)
from . import CliError

#: the one-line meaning of the printed singularity measures (cpr_sim.energy.stability)
INVERSE_CONDITION_MEANING = ("sigma_min/sigma_max, stiffness-scaled: ~1e-2..1e-1 away from singularities; "
                             "-> 0 at Type-1 (T1), Type-2/TL (T2), TL (U)")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "solve",
        help="solve the forward (--q-a) or inverse (--ee) geometrico-static problem and assess stability",
        description=(
            "Solve the reference model's FGSP (given motor angles) or IGSP (given EE position) on the "
            "default robot or --robot FILE, then print the configuration, its stability (eigenvalues of the "
            "reduced Hessian H_r), the singularity measures (inverse condition numbers of T1, T2 and U in "
            "stiffness-scaled coordinates: about 1e-2 to 1e-1 away from singularities, falling to 0 at Type-1 (T1), "
            "Type-2 and TL (T2) and TL (U); singular below the robot file's threshold) and the largest rod strain. "
            "The FGSP is cold-started by continuation from the hanging assembly pose (both motors at -90 deg) along "
            "the approach path MuJoCo and Exudyn take too (or --via), so that all three land on the same "
            "equilibrium branch; a target past a fold on that path is reported as such."
        ),
        formatter_class=HelpFormatter,
    )
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--q-a", nargs=2, type=float, metavar=("DEG1", "DEG2"),
                   help="motor angles in degrees (motor 1: inner chain, motor 2: outer chains)")
    g.add_argument("--ee", nargs=2, type=float, metavar=("X", "Y"), help="EE position in metres")
    add_via_argument(p, "--q-a (FGSP only)")
    add_robot_argument(p)
    p.add_argument("--model", choices=("planar", "spatial"), default="spatial", help="model variant")
    p.add_argument("--outer-legs", choices=("lumped", "separate"), default=None,
                   help="override the file's model.outer_legs")
    p.add_argument("--modes", type=int, default=None, metavar="N", help="assumed modes per strain component N_f")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.add_argument("--plot", type=Path, default=None, metavar="FILE",
                   help="draw the chains to this image (.png, .svg or .pdf)")
    add_figure_format_argument(p)
    p.set_defaults(func=_solve)

    d = sub.add_parser(
        "demo",
        help="solve and plot the default robot's rod and robot problems (quick check of the reference model)",
        description=("Single-rod cantilevers against the elastica and the robot along a symmetric opening of the "
                     "clamps (planar vs spatial stability: the TL instability only the spatial model sees). "
                     "Writes figures and summary.json to --out."),
        formatter_class=HelpFormatter,
    )
    add_robot_argument(d)
    d.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    add_figure_format_argument(d)
    d.set_defaults(func=_demo)


def solve_report(robot, *, q_a_deg=None, ee=None, model="spatial", outer_legs=None, modes=None,
                 via=None) -> dict:
    """Solve and assess one configuration; return the JSON-ready report (also used by tests).

    ``via``: FGSP approach waypoints (rad); None the default approach, ``[]`` the straight path.
    """
    import numpy as np

    from ..energy import analyse, build_model, solve_fgsp, solve_igsp

    if modes is not None and modes < 1:
        raise CliError(f"--modes must be >= 1, got {modes}")
    m = build_model(robot, variant=model, modes=modes, outer_legs=outer_legs)
    if q_a_deg is not None:
        eq = solve_fgsp(m, np.array(motor_angles_rad(q_a_deg, "--q-a")), approach=via)
    else:
        if via is not None:
            raise CliError("--via sets the FGSP's approach path (--q-a); the IGSP (--ee) follows the straight EE line")
        e = [float(v) for v in ee]
        if not all(math.isfinite(v) for v in e):
            raise CliError(f"--ee must be finite coordinates in metres, got {ee}")
        eq = solve_igsp(m, e)
    out = {
        "success": bool(eq.success),
        "status": eq.status.name,
        "message": eq.message,
        "problem": eq.problem,
        "model": m.variant,
        "modes": m.legs[0].rod.modes,
        "robot": str(robot.path),
        "iterations": int(eq.iterations),
        "residual_norm": float(eq.residual_norm),
    }
    if not eq.success:
        return out
    a = analyse(eq)
    out.update({
        "q_a_deg": [float(v) for v in eq.q_a_deg],
        "ee_position_m": [float(v) for v in eq.ee_position],
        "ee_angle_deg": math.degrees(eq.ee_angle),
        "stable": bool(a.stable),
        "hessian_eigenvalues": [float(v) for v in a.hessian_eigenvalues],
        "hessian_eigenvalue_units": "EI_ref / L (scaled variables)",
        "inverse_condition": {k: float(v) for k, v in a.inverse_conditions().items()},
        "singular": {"T1": a.type1_singular, "T2": a.type2_singular, "U": a.leg_singular,
                     "threshold": a.threshold},
        "inverse_condition_meaning": INVERSE_CONDITION_MEANING,
        "max_strain": float(a.max_strain),
        "strain_limit": float(a.strain_limit),
        "strain_ok": bool(a.strain_ok),
        "leg_strains": {k: float(v) for k, v in a.leg_strains.items()},
        "lowest_mode_out_of_plane_fraction": float(a.lowest_mode_out_of_plane),
    })
    out["_equilibrium"] = eq
    return out


def _solve(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    if args.plot is not None:
        from ..io import check_writable_file

        from ..plots import figure_paths

        check_writable_file(args.plot, "--plot")
        figure_paths(args.plot, args.figure_formats)     # a bad suffix: one line, before solving
    elif args.figure_formats:
        raise CliError("--figure-format applies to the --plot figure: give --plot FILE too")
    rep = solve_report(robot, q_a_deg=args.q_a, ee=args.ee, model=args.model, outer_legs=args.outer_legs,
                       modes=args.modes, via=waypoints_from_degrees(args.via))
    eq = rep.pop("_equilibrium", None)
    if args.plot is not None and eq is not None:
        from ..plots.chains import plot_equilibrium

        plot_equilibrium(eq, args.plot, formats=args.figure_formats)
    if args.json:
        print(json.dumps(rep, indent=2))
    elif rep["success"]:
        _print_text(rep)
    else:       # one line, on stderr only
        print(f"cpr-sim solve: error: {_headline(rep)}", file=sys.stderr)
    return 0 if rep["success"] else 1


def _headline(rep: dict) -> str:
    return (f"{rep['problem'].upper()} on {rep['model']} model (N_f = {rep['modes']}): {rep['message']} "
            f"[{rep['iterations']} Newton iterations, residual {rep['residual_norm']:.1e}]")


def _print_text(rep: dict) -> None:
    print(_headline(rep))
    q = rep["q_a_deg"]
    p = rep["ee_position_m"]
    print(f"  motor angles     q_a = ({q[0]:.4f}, {q[1]:.4f}) deg")
    print(f"  EE position      p   = ({p[0] * 1e3:.3f}, {p[1] * 1e3:.3f}, {p[2] * 1e3:.3f}) mm, "
          f"angle {rep['ee_angle_deg']:.3f} deg")
    ev = rep["hessian_eigenvalues"]
    oop = rep.get("lowest_mode_out_of_plane_fraction")
    mode = "" if rep["stable"] or oop is None else (" (the unstable mode is out of plane: beyond TL)" if oop > 0.5
                                                     else " (the unstable mode is in plane)")
    print(f"  stability        {'STABLE' if rep['stable'] else 'UNSTABLE'}{mode}")
    print(f"                   lowest eigenvalues of the reduced Hessian H_r: {', '.join(f'{v:.4g}' for v in ev[:3])}"
          " EI_ref/L (EI_ref: the largest leg bending stiffness, L: the rod length)")
    ic = rep["inverse_condition"]
    s = rep["singular"]
    flag = lambda k: " (singular)" if s[k] else ""  # noqa: E731
    print(f"  inverse cond.    T1 {ic['T1']:.3e}{flag('T1')}, T2 {ic['T2']:.3e}{flag('T2')}, "
          f"U {ic['U']:.3e}{flag('U')}  (threshold {s['threshold']:g})")
    print(f"                   ({INVERSE_CONDITION_MEANING})")
    print(f"  max strain       {rep['max_strain'] * 100:.4g} % (limit {rep['strain_limit'] * 100:.4g} %"
          f"{'' if rep['strain_ok'] else ', EXCEEDED'})")


def _demo(args: argparse.Namespace) -> int:
    from ..demo import run_demo

    from ..io import check_writable_dir

    robot = robot_from_args(args)
    summary = run_demo(robot, check_writable_dir(args.out), formats=args.figure_formats)
    print(json.dumps(summary, indent=2))
    return 0
