"""A quick demonstration of the reference model on the default robot (``cpr-sim demo``).

1. One fibreglass chain as a cantilever under increasing tip loads
   (α = PL²/EI = 1, 2, 5, 10), planar and spatial, drawn beside the
   elastica (the independent shooting solution, :mod:`cpr_sim.oracles.elastica`)
   with the tip positions of both in the summary.
2. The robot along a symmetric opening of the clamps, q = (−90 + d, −90 − d)°:
   planar and spatial models agree on the shape, but only the spatial model
   loses stability (the out-of-plane TL mode) near the motor axis.

Writes ``cantilevers.png``, ``opening_path.png``, ``shapes.png`` (and the
same figures as SVG or PDF on request) and ``summary.json`` into the output
folder.
"""

from __future__ import annotations

import json
import math
import platform
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from tqdm import tqdm

from .chains import inner_chain_stiffness
from .params import RobotParams
from .energy import Rod, RodLoads, analyse, build_model, centerline, solve_fgsp, solve_rod
from .oracles.elastica import cantilever
from .plots import COLORS, figure_paths, save_figure
from .plots.chains import draw_chains
from .plots.layout import legend_below, legend_entries

__all__ = ["run_demo", "demo_figures"]


_ALPHAS = (1.0, 2.0, 5.0, 10.0)


def _cantilevers(robot: RobotParams) -> tuple[list[dict], dict]:
    """The inner chain as a cantilever under tip loads α = PL²/EI (planar and spatial rods) and the elastica:
    (summary rows, {α: (model centreline / L (M, 2), elastica centreline / L (M, 2))} of the planar rod)."""
    L = robot.geometry.flexible_length_m
    k = inner_chain_stiffness(robot)
    rows, curves = [], {}
    for variant in ("planar", "spatial"):
        rod = Rod(L, k.as_tuple(), modes=8, planar=variant == "planar")
        q0 = None
        for alpha in _ALPHAS:
            P = alpha * k.in_plane_nm2 / L**2
            eq = solve_rod(rod, RodLoads(tip_force_n=(0.0, -P, 0.0)), q0=q0)
            q0 = eq.q_e
            ela = cantilever(L, k.in_plane_nm2, tip_force_n=(0.0, -P))
            tip = np.array([ela.x[-1], ela.y[-1]])
            rows.append({
                "model": variant, "alpha": alpha, "tip_x_over_L": float(eq.tip_position[0] / L),
                "tip_deflection_over_L": float(-eq.tip_position[1] / L), "iterations": int(eq.iterations),
                "stable": bool(eq.stable), "elastica_tip_x_over_L": float(tip[0] / L),
                "elastica_tip_deflection_over_L": float(-tip[1] / L),
                "tip_error_over_L": float(np.linalg.norm(np.asarray(eq.tip_position[:2]) - tip) / L)})
            if variant == "planar":
                _, p, _ = centerline(rod, eq.q_e)
                curves[alpha] = (p[:, :2] / L, np.column_stack([ela.x, ela.y]) / L)
    return rows, curves


def _cantilever_figure(curves: dict, rows: list[dict]) -> Figure:
    """The model's centrelines (solid) with the elastica's (dashed, black) for each α; one legend below."""
    fig = Figure(figsize=(6.4, 6.2), layout="constrained")
    ax = fig.subplots()
    err = max(r["tip_error_over_L"] for r in rows if r["model"] == "planar")
    for k, (alpha, (model, ela)) in enumerate(curves.items()):
        ax.plot(model[:, 0], model[:, 1], lw=2.2, color=f"C{k}", label=f"model, α = {alpha:g}")
        ax.plot(ela[:, 0], ela[:, 1], "--", lw=1.0, color="k", label="elastica (shooting solution)")
        ax.plot(ela[-1, 0], ela[-1, 1], "o", ms=4, mfc="none", mec="k")
    ax.set_aspect("equal", adjustable="datalim")     # "box" would let the constrained layout cut the title
    ax.set_xlabel("x / L")
    ax.set_ylabel("y / L")
    ax.set_title(f"inner chain as a cantilever under a tip load α = PL²/EI: the planar rod\n(8 modes, solid) "
                 f"against the elastica (dashed), largest tip gap {err:.1e} L", fontsize=10)
    ax.grid(alpha=0.3)
    entries = legend_entries([ax])
    entries["elastica (shooting solution)"] = entries.pop("elastica (shooting solution)")   # last
    legend_below(fig, entries)
    return fig


def _opening_path(robot: RobotParams) -> tuple[np.ndarray, dict, list[dict], dict]:
    """Both variants along the symmetric opening q_a = (-90 + d, -90 - d) deg: (d, lowest eigenvalues per
    variant, summary rows, spatial shapes at d = 30/90/150 deg)."""
    models = {v: build_model(robot, variant=v) for v in ("planar", "spatial")}
    eqs = {v: None for v in models}
    ds = np.arange(0.0, 186.0, 2.5)   # past TL (174 deg with the rods' torsion, 130 deg with Eq. 15 literal)
    lam = {v: [] for v in models}
    shapes, rows = {}, []
    for d in tqdm(ds, desc="opening path", unit="pose"):
        q = np.radians([-90.0 + d, -90.0 - d])
        row = {"d_deg": float(d)}
        for v, m in models.items():
            eq = solve_fgsp(m, q, initial=eqs[v])
            if not eq.success:
                row[v] = {"success": False, "message": eq.message}
                lam[v].append(math.nan)
                continue
            eqs[v] = eq
            a = analyse(eq)
            lam[v].append(a.lowest_eigenvalue)
            row[v] = {"success": True, "stable": a.stable, "lowest_eigenvalue": a.lowest_eigenvalue,
                      "ee_position_m": [float(x) for x in eq.ee_position],
                      "inverse_condition": a.inverse_conditions(), "max_strain": a.max_strain}
            if v == "spatial" and d in (30.0, 90.0, 150.0):
                shapes[d] = eq
        rows.append(row)
    return ds, lam, rows, shapes


def _opening_figure(ds: np.ndarray, lam: dict) -> Figure:
    fig = Figure(figsize=(7, 5.2), layout="constrained")
    ax = fig.subplots()
    for v, style in (("planar", "-"), ("spatial", "--")):
        ax.plot(ds, lam[v], style, color="k", label=f"{v} model")
    sp = np.array(lam["spatial"])
    ax.fill_between(ds, 0, 1, where=sp > 0, color=COLORS["stable"], alpha=0.15,
                    transform=ax.get_xaxis_transform(), label="spatial: stable")
    ax.fill_between(ds, 0, 1, where=sp <= 0, color=COLORS["unstable"], alpha=0.35,
                    transform=ax.get_xaxis_transform(), label="spatial: unstable (beyond TL)")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("opening d [deg]   (q_a = (-90 + d, -90 - d) deg)")
    ax.set_ylabel("lowest eigenvalue of H_r [EI_ref/L]")
    ax.set_title("stability along a symmetric opening of the clamps")
    legend_below(fig, legend_entries([ax]), ncol=2)
    return fig


def _shapes_figure(shapes: dict) -> Figure:
    fig = Figure(figsize=(6, 7), layout="constrained")
    ax = fig.subplots()
    for d, eq in shapes.items():
        draw_chains(ax, eq, label=d == min(shapes))
        ax.annotate(f"d = {d:g}°", eq.ee_position[:2], textcoords="offset points", xytext=(7, -3), va="top",
                    fontsize=9)
    ax.plot([], [], "ko", ms=6, label="end-effector")
    ax.plot([], [], "k+", ms=10, label="motor axis")
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.set_title("chain shapes along the opening (spatial model)")
    legend_below(fig, legend_entries([ax]), ncol=3)
    return fig


def demo_figures(robot: RobotParams) -> tuple[dict, dict[str, Figure]]:
    """Solve the demo's rod and robot problems: (summary, figures ``cantilevers``, ``opening_path``, ``shapes``).
    Nothing is written; :func:`run_demo` saves both."""
    rows, curves = _cantilevers(robot)
    summary: dict = {"robot": str(robot.path), "python": platform.python_version(), "cantilevers": rows, "path": []}
    ds, lam, summary["path"], shapes = _opening_path(robot)
    sp = np.array(lam["spatial"])
    summary["spatial_stability_lost_at_d_deg"] = next((float(ds[i]) for i in range(1, len(ds))
                                                       if sp[i - 1] > 0 >= sp[i]), None)
    summary["planar_stable_everywhere"] = bool(np.all(np.array(lam["planar"])[np.isfinite(lam["planar"])] > 0))
    figures = {"cantilevers": _cantilever_figure(curves, rows), "opening_path": _opening_figure(ds, lam),
               "shapes": _shapes_figure(shapes)}
    return summary, figures


def run_demo(robot: RobotParams, out: str | Path, *, formats: Sequence[str] = ()) -> dict:
    """Solve and plot the default robot's rod and robot problems into ``out``; return a short summary.

    Figures are PNG, and also written in each of ``formats`` ("svg", "pdf").
    """
    out = Path(out)
    figure_paths(out / "x.png", formats)       # an unknown format fails here, before any work
    out.mkdir(parents=True, exist_ok=True)
    summary, figures = demo_figures(robot)
    written = []
    for name, fig in figures.items():
        save_figure(fig, out / f"{name}.png", dpi=120, formats=formats)
        written += figure_paths(out / f"{name}.png", formats)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return {"out": str(out), "spatial_stability_lost_at_d_deg": summary["spatial_stability_lost_at_d_deg"],
            "planar_stable_everywhere": summary["planar_stable_everywhere"],
            "largest_cantilever_tip_error_over_L": max(r["tip_error_over_L"] for r in summary["cantilevers"]),
            "figures": sorted(p.name for p in written)}
