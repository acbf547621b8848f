"""``cpr-sim validate`` (the main job) and ``cpr-sim report`` (rebuild the report from cached results)."""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from pathlib import Path

from . import CliError
from .common import HelpFormatter, add_figure_format_argument

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="cross-model validation (the paper's Section 5 with MuJoCo and Exudyn): runs, caches, reports",
        description=(
            "Reproduce the paper's experimental section with the simulators standing in for the prototype: "
            "trace the reference model's T2a and TL curves, ramp each engine across them at configurations "
            "spread along the curves, compare settled stable points, perturb configurations the reference calls "
            "stable or unstable, check the design sweep (TL against the number of spacers n_b, paper Fig. 15) in "
            "each engine, split the reference-engine differences into an error budget, and write report.html / "
            "report.md / CSVs / summary.json / error_budget.json to --out, the verdict first. Every task's "
            "result is cached in --out as it finishes (keyed by the inputs and the code that made it): rerunning "
            "resumes and recomputes nothing finished."
        ),
        formatter_class=HelpFormatter,
    )
    p.add_argument("--case", default="quick", help="case name in validation/ (quick, full) or a path to a case .toml")
    p.add_argument("--out", type=Path, default=Path("out/validation"), help="output folder (also the cache)")
    p.add_argument("--jobs", type=int, default=None, help="local worker processes, >= 1 (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="run the tasks on this Dask cluster")
    p.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="S",
                   help="give up connecting to --scheduler after S seconds (checked before any work)")
    p.add_argument("--force", action="store_true",
                   help="if --out holds results of other inputs (robot, case, version), remove them and recompute "
                        "instead of refusing")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 1 if a goal of the validation is missed (the verdict lines say which)")
    _add_convergence_argument(p)
    add_figure_format_argument(p)
    p.set_defaults(func=_validate)
    b = sub.add_parser(
        "branches",
        help="same path, same branch: settle every engine on a grid of configurations and compare",
        description=(
            "Settle the reference model, MuJoCo and Exudyn at a grid of joint-space configurations (default 56: "
            "sigma -150..60 deg every 30, delta -70, -40, 5, 15, 40, 70, 100 deg), each reached along the default "
            "approach path, and check that all land on the same equilibrium (EE within --tol-mm) or all report "
            "that the target lies past a fold on that path. Writes branches.json, branches.csv and branches.png "
            "to --out; exit 1 if a configuration disagrees."
        ),
        formatter_class=HelpFormatter,
    )
    from .common import add_robot_argument

    add_robot_argument(b)
    b.add_argument("--out", type=Path, default=Path("out/branches"), help="output folder")
    b.add_argument("--engines", nargs="+", default=["reference", "mujoco", "exudyn"],
                   choices=["reference", "mujoco", "exudyn"], help="engines to compare")
    b.add_argument("--sigma", type=float, nargs="+", default=None, metavar="DEG", help="sigma values (deg)")
    b.add_argument("--delta", type=float, nargs="+", default=None, metavar="DEG", help="delta values (deg)")
    b.add_argument("--tol-mm", type=float, default=1.0, help="EE distance that still counts as the same equilibrium")
    b.add_argument("--jobs", type=int, default=None, help="local worker processes, >= 1 (default: all cores)")
    b.add_argument("--quiet", action="store_true", help="no progress")
    b.set_defaults(func=_branches)
    r = sub.add_parser("report", help="rebuild summary.json and the report of a validation folder from its cache",
                       description="Rebuild summary.json, report.html and report.md of a folder written by cpr-sim "
                                   "validate from its task files, without computing anything: refused, in one line, "
                                   "if a task file is truncated or the run is not finished (cpr-sim validate on the "
                                   "same folder finishes it).",
                       formatter_class=HelpFormatter)
    r.add_argument("out", type=Path, metavar="DIR", help="a folder written by cpr-sim validate")
    _add_convergence_argument(r)
    add_figure_format_argument(r)
    r.set_defaults(func=_report)


def _add_convergence_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--convergence", type=Path, nargs="+", default=None, metavar="DIR",
                   help="cpr-sim convergence folders (or their convergence.json) for the error budget's "
                        "discretisation and model-form parts, the first that has a quantity used for it (default: "
                        "the packaged studies of the default robot, used where their fingerprints match)")


def _check_convergence(paths: list[Path] | None) -> None:
    """A bad --convergence fails in one line before any work."""
    from ..validation.budget import load_convergence

    for path in paths or ():
        try:
            load_convergence(path)
        except (OSError, ValueError) as exc:
            raise CliError(str(exc)) from None


def _print_summary(summary: dict) -> None:
    from ..validation.metrics import Verdict

    for curve in ("T2a", "TL"):
        for eng, t in summary["tables"].get(curve, {}).items():
            s = t["e_q_deg"]
            p = t["e_q_paper_deg"]
            txt = "no events" if s["n"] == 0 else (f"e_q mean {s['mean']:.2f} deg (max {s['max']:.2f}), "
                                                  f"e_p mean {t['e_p_mm']['mean']:.2f} mm")
            if p["n"]:
                txt += f"; vs paper reading e_q mean {p['mean']:.2f} deg"
            print(f"  {curve:4s} {eng:7s} {t['events']}/{t['cases']} events: {txt}")
    for eng, s in summary["stable_points"].items():
        if s["n"]:
            print(f"  stable points {eng:7s} EE error mean {s['mean_mm']:.2f} mm, max {s['max_mm']:.2f} mm (n = {s['n']})")
    for eng, c in summary["confusion"].items():
        parts = [f"{v} {100 * d['agreement']:.0f} %" for v, d in c.items()]
        print(f"  confusion {eng:7s} agreement: {', '.join(parts)}")
    for eng, d in summary.get("design_sweep", {}).items():
        diff = d["tl_difference_deg"]
        txt = "" if not diff["n"] else f"; TL engine - reference {diff['mean']:+.2f} deg mean (n = {diff['n']})"
        print(f"  design sweep {eng:7s} {d['agree']}/{d['decided']} n_b agree on TL with the reference{txt}")
    for f in summary.get("failures", []):
        print(f"  FAILED {f['file']}: {f['message'][:160]}")
    verdict = [Verdict.from_json(v) for v in summary.get("verdict", [])]
    if verdict:
        met = sum(v.met is True for v in verdict)
        missed = sum(v.met is False for v in verdict)
        print(f"verdict: {met} of {len(verdict)} goals met, {missed} missed")
        for v in verdict:
            print("  " + v.line())


def _write_report(out: Path, command: str | None, figure_formats=(), convergence: list[Path] | None = None) -> list[Path]:
    import importlib.util

    if importlib.util.find_spec("cpr_sim.validation.report") is None:
        return []
    from ..validation.report import write_report

    return list(write_report(out, command=command, figure_formats=figure_formats,
                             convergence=convergence).values())


def _this_command() -> str | None:
    """This process's ``cpr-sim`` command line (None when cpr_sim was not started as the command, e.g. in tests)."""
    if not sys.argv or not sys.argv[0].endswith(("cpr-sim", "__main__.py")):
        return None
    start = "cpr-sim" if sys.argv[0].endswith("cpr-sim") else "python -m cpr_sim"
    return " ".join([start, *(shlex.quote(a) for a in sys.argv[1:])])


def _validate(args: argparse.Namespace) -> int:
    from ..validation.cases import load_case
    from ..validation.runner import run_validation

    from ..io import check_writable_dir

    from ..parallel import worker_count

    case = load_case(args.case)  # unknown case / bad robot file: one-line error before any work
    _check_convergence(args.convergence)
    if args.scheduler is None:
        worker_count(args.jobs, "--jobs")     # a bad --jobs: refused before the folder is made
    check_writable_dir(args.out)
    command = _this_command()
    try:
        summary = run_validation(case, args.out, jobs=args.jobs, scheduler=args.scheduler, progress=not args.quiet,
                                 command=command, force=args.force, scheduler_timeout_s=args.scheduler_timeout)
    except RuntimeError as exc:
        raise CliError(str(exc)) from None
    written = _write_report(args.out, command, args.figure_formats, args.convergence)
    print(f"validation case {case.name!r} -> {args.out}")
    js = summary.to_json()
    _print_summary(js)
    for p in written:
        print(f"wrote {p}")
    missed = [v for v in js["verdict"] if v["verdict"] == "missed"]
    if args.strict and missed:
        print(f"validation: {len(missed)} goal(s) missed (--strict)", file=sys.stderr)
        return 1
    return 0


def _report(args: argparse.Namespace) -> int:
    from ..validation.metrics import summarize
    from ..validation.runner import read_json, write_json

    if not (args.out / "manifest.json").is_file():
        raise CliError(f"{args.out} is not a validation folder (no manifest.json); run cpr-sim validate first")
    from ..validation.cases import load_case

    from ..validation.report.results import check_result_files

    manifest = read_json(args.out / "manifest.json", expect=dict)
    _check_convergence(args.convergence)
    check_result_files(args.out)      # a truncated or incomplete task file: refuse, name it (validate recomputes it)
    try:    # the case file the run was made from, for the notes that need its settings
        ref = manifest["case"].get("ref") or manifest["case"].get("source")
        case = load_case(ref) if ref else None
    except ValueError as exc:
        print(f"cpr-sim report: note: {exc}; the summary is rebuilt from the results alone", file=sys.stderr)
        case = None
    from ..validation.runner import unfinished_tasks, validation_fingerprint

    digest = None if case is None else validation_fingerprint(case)["digest"]
    same_run = case is not None and (manifest.get("fingerprint") or {}).get("digest") == digest
    if case is not None and not same_run:
        print("cpr-sim report: note: the run was made by another cpr_sim version or from other inputs; whether "
              "every one of its tasks finished is not checked", file=sys.stderr)
    if same_run:    # an interrupted run: its missing results would shrink the goals, not fail them
        n_tasks, missing = unfinished_tasks(case, args.out, digest)
        if missing:
            what = (f"{len(missing)} of its {n_tasks} tasks have no result (e.g. {missing[0]})" if n_tasks
                    else "its reference curves were not traced")
            raise CliError(f"{args.out}: the validation run is not finished: {what}; finish it with cpr-sim "
                           f"validate --case {ref} --out {args.out} (it keeps the results it has)")
    summary = summarize(args.out, case).to_json()
    old = args.out / "summary.json"
    if old.is_file():
        summary["wall_time_s_this_run"] = read_json(old).get("wall_time_s_this_run")
    write_json(old, summary)
    _print_summary(summary)
    for p in _write_report(args.out, _this_command(), args.figure_formats, args.convergence):
        print(f"wrote {p}")
    return 0


def _branches(args: argparse.Namespace) -> int:
    import numpy as np

    from ..paths import MOTOR_RANGE_DEG
    from ..io import check_writable_dir
    from ..parallel import worker_count
    from ..plots.branches import plot_branch_study
    from ..progress import progress_bar
    from ..validation.branches import default_grid, run_branch_study, write_study
    from .common import robot_from_args

    robot = robot_from_args(args)
    if args.tol_mm <= 0:
        raise CliError(f"--tol-mm must be > 0, got {args.tol_mm:g}")
    grid = default_grid()
    if args.sigma or args.delta:
        sig = args.sigma or sorted({s for s, _ in grid})
        dl = args.delta or sorted({d for _, d in grid})
        grid = [(float(s), float(d)) for s in sig for d in dl]
        for flag, vals in (("--sigma", args.sigma or []), ("--delta", args.delta or [])):
            if not all(math.isfinite(v) and abs(v) <= MOTOR_RANGE_DEG for v in vals):
                raise CliError(f"{flag} takes finite angles in degrees within ±{MOTOR_RANGE_DEG:g}, got {' '.join(map(str, vals))}")
    out = check_writable_dir(args.out)
    jobs = worker_count(args.jobs)
    bar = progress_bar(len(grid) * len(args.engines), "branches", "settle", enabled=not args.quiet)
    study = run_branch_study(robot, grid, engines=args.engines, tol_m=args.tol_mm * 1e-3,
                             executor=jobs, on_result=lambda i, r: bar.update(1))
    bar.close()
    paths = write_study(study, out)
    plot_branch_study(study, out / "branches.png")
    paths.append(out / "branches.png")
    for p in study.points:
        if p.verdict in ("disagree", "same branch, beyond tolerance"):
            print(f"  {p.verdict} at (sigma, delta) = ({p.sigma_deg:g}, {p.delta_deg:g}) deg:")
            for x in p.landings:
                print(f"    {x.engine:9s} {x.outcome.value:9s} EE ({x.ee_position_m[0] * 1e3:.1f}, "
                      f"{x.ee_position_m[1] * 1e3:.1f}) mm: {x.message[:160]}")
    print(study.summary())
    for pair, d in study.pair_spreads_m().items():
        print(f"  {pair}: mean {np.mean(d) * 1e3:.2f} mm, max {np.max(d) * 1e3:.2f} mm over {len(d)} configurations")
    print("wrote " + ", ".join(str(p) for p in paths))
    c = study.counts()
    return 0 if c["disagree"] == 0 and c["same branch, beyond tolerance"] == 0 else 1
