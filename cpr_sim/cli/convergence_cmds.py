"""``cpr-sim convergence``: the convergence study of every model (:mod:`cpr_sim.validation.convergence`)."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from .common import HelpFormatter

__all__ = ["register"]

#: the study's quantities (kept here so that --help needs no import of the models)
QUANTITIES = ("stable", "T2a", "TL", "T2a_linearised", "TL_linearised")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "convergence",
        help="convergence of every model: N_f, MuJoCo nodes/time step/ramp rate, Exudyn elements; limits and errors",
        description=(
            "Refine each model's discretisation one parameter at a time (reference N_f 2..10; MuJoCo nodes per "
            "span 2..6, time step 0.01..0.00125 s, ramp rate 4..0.25 deg/s; Exudyn elements per span 2..8) and "
            "measure a stable point's EE position (q = (40, -40) deg), the T2a fold at sigma = -30 deg and TL on "
            "the symmetric opening (sigma = -90 deg). Writes convergence.json, convergence_levels.csv, "
            "convergence_summary.csv, convergence.md (tables: values, extrapolated limits with error estimates, "
            "the defaults' errors, times) and convergence_values.png / convergence_errors.png to --out. Every "
            "level is cached in --out/tasks as it finishes: rerunning resumes (the cache is keyed by the robot, "
            "the task and the code: a level measured by other code is measured again). The validation's error "
            "budget reads convergence.json (cpr-sim report DIR --convergence OUT)."),
        formatter_class=HelpFormatter)
    p.add_argument("--out", type=Path, default=Path("out/convergence"), help="output folder (also the cache)")
    p.add_argument("--quick", action="store_true",
                   help="reference N_f 2..10 on all quantities, MuJoCo nodes 2-3 and Exudyn elements 2-4 on the "
                        "stable point only (minutes instead of most of an hour)")
    p.add_argument("--case", default="full",
                   help="validation case whose ramps (offsets, rates, static steps) and torsion reading are used")
    p.add_argument("--robot", default=None, metavar="FILE",
                   help="robot parameter file (TOML) or packaged robot, used as given (default: the case's robot "
                        "with the case's torsion reading, with_rod_torsion in the packaged cases)")
    p.add_argument("--models", nargs="+", default=None, metavar="MODEL", choices=("reference", "mujoco", "exudyn"),
                   help="measure only these models' studies (default: all)")
    p.add_argument("--quantities", nargs="+", default=None, metavar="Q", choices=QUANTITIES,
                   help=f"measure only these quantities ({', '.join(QUANTITIES)}; the *_linearised ones are "
                        "MuJoCo's quasi-static ramps with the linearised test) (default: all)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes, >= 1 (default: all cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_convergence)


def _convergence(args: argparse.Namespace) -> int:
    from ..io import check_writable_dir
    from ..params import load_robot
    from ..parallel import worker_count
    from ..validation.convergence import ConvergenceConfig, run_convergence
    from ..validation.cases import load_case

    check_writable_dir(args.out)
    worker_count(args.jobs)                        # a bad --jobs fails before any work
    base = ConvergenceConfig.quick() if args.quick else ConvergenceConfig()
    config = ConvergenceConfig(case=args.case, plans=base.plans)
    if args.models or args.quantities:
        config = config.restricted(args.models, args.quantities)    # ValueError: one line, nothing run
    load_case(config.case)                         # an unknown case fails before any work
    robot = load_robot(args.robot) if args.robot else None
    command = ("cpr-sim " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[0].endswith("cpr-sim")
               else f"cpr-sim convergence --out {args.out}{' --quick' if args.quick else ''}"
               + (f" --models {' '.join(args.models)}" if args.models else "")
               + (f" --quantities {' '.join(args.quantities)}" if args.quantities else ""))
    res = run_convergence(args.out, config=config, robot=robot, jobs=args.jobs, progress=not args.quiet,
                          command=command)
    for s in res.studies:
        lim = ", ".join(f"{s.extrapolations[c].limit:.4f}" for c in s.components)
        err = "n/a" if s.default_error is None else f"{s.default_error:.4g}"
        print(f"  {s.model:9s} {s.quantity:14s} {s.parameter:20s} limit {lim} ± {s.limit_error:.2g}; "
              f"default {s.default_level:g}: error {err}")
    print(f"wrote {args.out}/convergence.md, convergence.json, convergence_*.csv, convergence_*.png")
    return 0
