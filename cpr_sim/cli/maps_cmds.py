"""``cpr-sim workspace`` and ``cpr-sim sweep``: JS/WS maps and the n_b sweep (paper Figs. 6, 7, 15).

Thin wrappers over :func:`cpr_sim.maps.pipeline.compute_map` and
:func:`cpr_sim.maps.sweep.run_sweep`; heavy imports happen inside the
handlers. Both resume from what an earlier run saved in ``--out``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .common import add_figure_format_argument, add_robot_argument

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "workspace", help="flood the joint space (FGSP) or the workspace (IGSP) and draw the map",
        description=(
            "Breadth-first flood of a grid over the motor angles (--space js, FGSP) or the EE position "
            "(--space ws, IGSP), boundary curves (T1a, T2a, T2b, TL, strain, no solution) located between "
            "grid neighbours, saved as npz + JSON with summary.json and a PNG. Default JS grid: q_a1, q_a2 in "
            "[-330, 150] deg (+-240 deg about the hanging pose); default WS grid: |x|, |y| <= 0.6 m. "
            "Re-running on the same --out resumes."))
    p.add_argument("--space", choices=("js", "ws"), default=None, help="joint space or Cartesian workspace (required "
                   "unless --redraw)")
    p.add_argument("--model", choices=("planar", "spatial"), default="spatial", help="model variant (default spatial)")
    p.add_argument("--grid", type=int, default=101, metavar="N", help="N x N nodes (default 101)")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"), default=None,
                   help="JS: motor angle range in deg (default -330 150); WS: half-size in m as 'HI' (LO ignored)")
    p.add_argument("--seed", type=float, nargs=2, metavar=("A", "B"), default=None,
                   help="seed node: JS motor angles in deg (default -70 -110), WS EE position in m (default 0 -0.45)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="flood and locate the boundaries on this Dask cluster instead (e.g. tcp://10.0.0.5:8786; "
                        "the map is the same)")
    p.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="S",
                   help="give up connecting to --scheduler after S seconds, before any work (default 10)")
    p.add_argument("--modes", type=int, default=None, help="assumed modes per strain component (default: robot file)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output folder (with --redraw: the figure file to write, .png, .svg or .pdf)")
    p.add_argument("--redraw", type=Path, nargs="+", metavar="MAP_DIR", default=None,
                   help="no computation: draw the saved maps in these folders side by side (planar/spatial x WS/JS, "
                        "paper Figs. 6-7) into --out; one map per model and space, finished ones only (an "
                        "interrupted map is refused: rerun its command to finish it)")
    p.add_argument("--zoom-sigma", type=float, default=None, metavar="DEG",
                   help="JS only: also flood a magnified window (5 deg, 51 x 51 nodes) across the T2a fold at this "
                        "sigma = (q_a1 + q_a2)/2, e.g. -150, where the small stable region (2) between T1a and T2a "
                        "is resolved; saved in DIR/t2a_window/ and drawn in DIR/js_<model>_region2.png")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
    add_figure_format_argument(p)
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--force", action="store_true", help="if --out holds a map of other inputs (robot, grid, model, "
                   "modes, seed), replace it instead of refusing")
    add_robot_argument(p)
    p.set_defaults(func=_workspace)

    s = subparsers.add_parser(
        "sweep", help="WS maps for several n_b (connecting constraints): stable/unstable area (paper Fig. 15)",
        description=("One WS flood of the spatial model per n_b, in parallel processes (default) or on a Dask "
                     "cluster (--scheduler tcp://host:port). Members already in --out are reused; writes "
                     "sweep.json and sweep.png."))
    s.add_argument("--nb", type=int, nargs="+", default=[8, 16, 24, 32, 50, 64], metavar="N_B",
                   help="the numbers of connecting constraints (spacers) to map, one WS flood each "
                        "(default 8 16 24 32 50 64)")
    s.add_argument("--grid", type=int, default=41, metavar="N", help="WS grid N x N (default 41)")
    s.add_argument("--model", choices=("planar", "spatial"), default="spatial",
                   help="reference model variant (default spatial: the TL buckling the sweep is about)")
    s.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786")
    s.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="S",
                   help="give up connecting to --scheduler after S seconds, before any work (default 10)")
    s.add_argument("--modes", type=int, default=None, help="assumed modes per strain component (default: robot file)")
    s.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output folder: a member folder per n_b, sweep.json and sweep.png")
    s.add_argument("--no-plot", action="store_true", help="skip sweep.png")
    add_figure_format_argument(s)
    s.add_argument("--quiet", action="store_true", help="no progress bars")
    s.add_argument("--force", action="store_true", help="recompute members of other inputs instead of refusing")
    add_robot_argument(s)
    s.set_defaults(func=_sweep)


# options that only matter when computing (with their defaults): given with --redraw they are an error
_WORKSPACE_COMPUTE_DEFAULTS = {"space": None, "model": "spatial", "grid": 101, "range": None, "seed": None,
                               "workers": None, "modes": None, "zoom_sigma": None, "force": False,
                               "robot": None, "scheduler": None}


def _workspace(args: argparse.Namespace) -> int:
    import numpy as np

    from ..paths import MOTOR_RANGE_DEG
    from ..energy import build_model
    from ..maps.flood import FloodError, FloodSettings, Grid, default_grid
    from ..maps.pipeline import compute_map
    from .common import robot_from_args

    from ..io import check_writable_dir, check_writable_file

    if args.redraw:
        from ..plots import figure_paths
        from ..plots.maps import figure_from_folders, save_figure

        given = [f"--{k.replace('_', '-')}" for k, default in _WORKSPACE_COMPUTE_DEFAULTS.items()
                 if getattr(args, k) != default]
        if given:
            raise FloodError(f"--redraw only draws saved maps; {', '.join(given)} would be ignored: leave "
                             f"{'it' if len(given) == 1 else 'them'} out (or run without --redraw to compute)")
        figure_paths(args.out, args.figure_formats)      # a bad suffix: one line, before reading anything
        for d in args.redraw:
            if not (Path(d) / "flood.npz").exists():
                raise FloodError(f"{d}: no saved map (flood.npz) there; run `cpr-sim workspace --out {d}` first")
        check_writable_file(args.out)
        path = save_figure(figure_from_folders(args.redraw), args.out, formats=args.figure_formats)
        _print_figures(path, args.figure_formats)
        return 0
    if args.space is None:
        raise FloodError("--space js|ws is required (or --redraw MAP_DIR...)")
    if args.zoom_sigma is not None and args.space != "js":
        raise FloodError("--zoom-sigma magnifies the T2a fold of the JS map: use it with --space js")
    if args.zoom_sigma is not None and not (math.isfinite(args.zoom_sigma) and abs(args.zoom_sigma) <= MOTOR_RANGE_DEG):
        raise FloodError(f"--zoom-sigma must be a finite sigma = (q_a1 + q_a2)/2 within ±{MOTOR_RANGE_DEG:g} deg, e.g. -150, "
                         f"got {args.zoom_sigma:g}")
    if args.grid < 2:
        raise FloodError(f"--grid must be at least 2 (nodes per axis), got {args.grid}")
    if args.workers is not None and args.workers < 1:
        raise FloodError(f"--workers must be >= 1, got {args.workers}")
    robot = robot_from_args(args)
    model = build_model(robot, variant=args.model, modes=args.modes)
    check_writable_dir(args.out)         # before any flooding
    if args.range is not None:
        lo, hi = args.range
        if args.space == "js" and not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise FloodError(f"--range LO HI must be finite motor angles in degrees with LO < HI, got {lo:g} {hi:g}")
        if args.space == "js" and max(abs(lo), abs(hi)) > MOTOR_RANGE_DEG:
            raise FloodError(f"--range LO HI must lie within ±{MOTOR_RANGE_DEG:g} deg (one turn of the motors), got {lo:g} {hi:g}")
        if args.space == "ws" and not (math.isfinite(hi) and hi > 0):
            raise FloodError(f"--range: the WS half-size HI must be a finite length > 0 in metres, got {hi:g}")
    if args.seed is not None and not all(math.isfinite(v) for v in args.seed):
        what = "motor angles in deg" if args.space == "js" else "an EE position in m"
        raise FloodError(f"--seed must be two finite numbers ({what}), got {args.seed[0]:g} {args.seed[1]:g}")
    if args.space == "js":
        lo, hi = args.range if args.range else (-330.0, 150.0)
        grid = Grid.uniform("js", np.radians([lo, lo]), np.radians([hi, hi]), args.grid) if args.range \
            else default_grid("js", args.grid)
        seed = None if args.seed is None else np.radians(args.seed)
        if args.zoom_sigma is not None:     # the window is drawn on the map: its sigma must be on it
            s_lo, s_hi = (math.degrees(0.5 * (grid.axis0[k] + grid.axis1[k])) for k in (0, -1))
            if not s_lo <= args.zoom_sigma <= s_hi:
                raise FloodError(f"--zoom-sigma {args.zoom_sigma:g} deg lies outside the map's sigma = (q_a1 + q_a2)/2 "
                                 f"range {s_lo:g} .. {s_hi:g} deg; pick a sigma inside it or widen --range")
    else:
        grid = default_grid("ws", args.grid, half_size_m=args.range[1]) if args.range else default_grid("ws", args.grid)
        seed = None if args.seed is None else np.asarray(args.seed, float)
    window = None
    if args.zoom_sigma is not None:     # traced first: a sigma without a T2a fold is refused before any flooding
        from ..maps.zoom import t2a_window

        window = t2a_window(model, args.zoom_sigma)
    m = compute_map(model, grid, seed=seed, out_dir=args.out, workers=args.workers,
                    settings=FloodSettings(progress=not args.quiet), force=args.force, scheduler=args.scheduler,
                    scheduler_timeout_s=args.scheduler_timeout)
    if m.meta.get("replaced_other_inputs"):      # --force replaced a map of other inputs: its figures go too
        _remove_map_figures(args.out)
    areas = m.areas()
    unit = "m^2" if args.space == "ws" else "deg^2"
    scale = 1.0 if args.space == "ws" else (180 / math.pi) ** 2
    print(f"{args.space.upper()} map ({args.model}), grid {args.grid}x{args.grid}: "
          + ", ".join(f"{k} {v * scale:.4g} {unit}" for k, v in areas.items()))
    print("curves: " + (", ".join(f"{k} ({len(v)} points)" for k, v in m.curves.items()) or "none"))
    if not args.no_plot:
        from matplotlib.figure import Figure

        from ..plots.maps import draw_map, label_paper_regions, save_figure

        fig = Figure(figsize=(6.5, 6.8), layout="constrained")
        ax = fig.subplots()
        draw_map(ax, m, title=f"{args.model} model, {args.space.upper()}")
        label_paper_regions(ax, m)
        path = save_figure(fig, args.out / f"{args.space}_{args.model}.png", formats=args.figure_formats)
        _print_figures(path, args.figure_formats)
    print(f"data: {args.out}/flood.npz, curves.npz, summary.json")
    if args.zoom_sigma is not None:
        from ..maps.zoom import compute_t2a_window, region2_width_deg

        w = compute_t2a_window(model, args.zoom_sigma, out_dir=args.out / "t2a_window", workers=args.workers,
                               settings=FloodSettings(progress=not args.quiet), force=args.force, window=window)
        info = w.meta["t2a_window"]
        print(f"T2a window at sigma = {info['sigma_deg']:.1f} deg: fold at delta = {info['delta_deg']:.3f} deg, "
              f"region (2) {region2_width_deg(w):.3f} deg wide in delta; data: {args.out}/t2a_window/")
        if not args.no_plot:
            from ..plots.maps import figure_t2a_window, save_figure

            path = save_figure(figure_t2a_window(w, m), args.out / f"js_{args.model}_region2.png",
                               formats=args.figure_formats)
            _print_figures(path, args.figure_formats)
    return 0


def _remove_map_figures(out: Path) -> None:
    """Remove the figures and the T2a window ``cpr-sim workspace`` wrote into ``out`` for an earlier map."""
    import shutil

    from ..plots import FIGURE_FORMATS, figure_paths

    for space in ("js", "ws"):
        for model in ("planar", "spatial"):
            for stem in (f"{space}_{model}", f"{space}_{model}_region2"):
                for old in figure_paths(out / f"{stem}.png", FIGURE_FORMATS):
                    old.unlink(missing_ok=True)
    if (out / "t2a_window").is_dir():
        shutil.rmtree(out / "t2a_window")


def _print_figures(path: Path, formats) -> None:
    from ..plots import figure_paths

    print("figure: " + ", ".join(str(p) for p in figure_paths(path, formats)))


def _sweep(args: argparse.Namespace) -> int:
    from ..maps.sweep import member_dir, run_sweep

    if args.workers is not None and args.workers < 1:
        from ..maps.flood import FloodError

        raise FloodError(f"--workers must be >= 1, got {args.workers}")
    from ..io import check_writable_dir

    check_writable_dir(args.out)
    rows = run_sweep(args.nb, args.out, robot_file=args.robot, variant=args.model, grid_n=args.grid,
                     workers=args.workers, scheduler=args.scheduler, progress=not args.quiet, modes=args.modes,
                     force=args.force, scheduler_timeout_s=args.scheduler_timeout)
    print("n_b  stable [m^2]  unstable [m^2]")
    for r in rows:
        print(f"{r['n_b']:4d}  {r['areas']['stable']:12.4f}  {r['areas']['unstable']:14.4f}")
    if not args.no_plot:
        from ..maps.pipeline import load_map
        from ..plots.maps import figure_nb_sweep, save_figure

        nbs = [r["n_b"] for r in rows]
        pick = sorted({nbs[0], nbs[len(nbs) // 3], nbs[(2 * len(nbs)) // 3], nbs[-1]})
        maps = {n: load_map(member_dir(args.out, n)) for n in pick}
        path = save_figure(figure_nb_sweep(rows, maps, show_nb=pick), args.out / "sweep.png",
                           formats=args.figure_formats)
        _print_figures(path, args.figure_formats)
    print(f"data: {args.out}/sweep.json and nb_*/")
    return 0
