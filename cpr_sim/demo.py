"""A quick demonstration of the reference model on the default robot (``cpr-sim demo``).

1. One fibreglass chain as a cantilever under increasing tip loads
   (α = PL²/EI = 1, 2, 5, 10), planar and spatial, with the Newton residuals.
2. The robot along a symmetric opening of the clamps, q = (−90 + d, −90 − d)°:
   planar and spatial models agree on the shape, but only the spatial model
   loses stability (the out-of-plane TL mode) near the motor axis.

Writes ``cantilevers.png``, ``opening_path.png``, ``shapes.png`` and
``summary.json`` into the output folder.
"""

from __future__ import annotations

import json
import math
import platform
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from tqdm import tqdm

from .chains import inner_chain_stiffness
from .params import RobotParams
from .energy import Rod, RodLoads, analyse, build_model, centerline, solve_fgsp, solve_rod
from .plots import COLORS, save_figure
from .plots.chains import draw_chains

__all__ = ["run_demo"]


def _cantilevers(robot: RobotParams, out: Path) -> list[dict]:
    """The inner chain as a cantilever under tip loads α = PL²/EI (planar and spatial rods); cantilevers.png."""
    L = robot.geometry.flexible_length_m
    k = inner_chain_stiffness(robot)
    rows = []
    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    for variant in ("planar", "spatial"):
        rod = Rod(L, k.as_tuple(), modes=8, planar=variant == "planar")
        q0 = None
        for alpha in (1.0, 2.0, 5.0, 10.0):
            P = alpha * k.in_plane_nm2 / L**2
            eq = solve_rod(rod, RodLoads(tip_force_n=(0.0, -P, 0.0)), q0=q0)
            q0 = eq.q_e
            rows.append({
                "model": variant, "alpha": alpha, "tip_x_over_L": float(eq.tip_position[0] / L),
                "tip_deflection_over_L": float(-eq.tip_position[1] / L), "iterations": int(eq.iterations),
                "stable": bool(eq.stable)})
            if variant == "planar":
                _, p, _ = centerline(rod, eq.q_e)
                ax.plot(p[:, 0] / L, p[:, 1] / L, label=f"α = {alpha:g}")
    ax.set_aspect("equal")
    ax.set_xlabel("x / L")
    ax.set_ylabel("y / L")
    ax.set_title("inner chain as a cantilever, tip load α = PL²/EI")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out / "cantilevers.png", dpi=120)
    return rows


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


def _opening_figure(ds: np.ndarray, lam: dict, out: Path) -> None:
    fig = Figure(figsize=(7, 4.5))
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
    ax.set_ylabel("lowest eigenvalue of H_r [EI/L]")
    ax.set_title("stability along a symmetric opening of the clamps")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out / "opening_path.png", dpi=120)


def _shapes_figure(shapes: dict, out: Path) -> None:
    fig = Figure(figsize=(6, 6))
    ax = fig.subplots()
    for d, eq in shapes.items():
        draw_chains(ax, eq, label=d == 30.0)
        ax.annotate(f"d = {d:g}°", eq.ee_position[:2], textcoords="offset points", xytext=(6, 6))
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title("chain shapes along the opening (spatial model)")
    fig.tight_layout()
    save_figure(fig, out / "shapes.png", dpi=120)


def run_demo(robot: RobotParams, out: str | Path) -> dict:
    """Solve and plot the default robot's rod and robot problems into ``out``; return a short summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {"robot": str(robot.path), "python": platform.python_version(),
                     "cantilevers": _cantilevers(robot, out), "path": []}
    ds, lam, summary["path"], shapes = _opening_path(robot)
    _opening_figure(ds, lam, out)
    sp = np.array(lam["spatial"])
    crossing = next((float(ds[i]) for i in range(1, len(ds)) if sp[i - 1] > 0 >= sp[i]), None)
    summary["spatial_stability_lost_at_d_deg"] = crossing
    summary["planar_stable_everywhere"] = bool(np.all(np.array(lam["planar"])[np.isfinite(lam["planar"])] > 0))
    _shapes_figure(shapes, out)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return {"out": str(out), "spatial_stability_lost_at_d_deg": crossing,
            "planar_stable_everywhere": summary["planar_stable_everywhere"],
            "figures": sorted(p.name for p in out.glob("*.png"))}
