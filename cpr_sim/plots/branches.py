"""The branch study's figure: every configuration in (σ, δ), marked by the engines' joint verdict."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from . import COLORS, save_figure

__all__ = ["plot_branch_study"]

_STYLE = {
    "same equilibrium": dict(marker="o", color=COLORS["agree"], label="same equilibrium (all engines)"),
    "same branch, beyond tolerance": dict(marker="D", color=COLORS["unstable"],
                                          label="same branch, farther apart than the tolerance"),
    "all past a fold": dict(marker="x", color=COLORS["T2"], label="past a fold on the path (all engines)"),
    "disagree": dict(marker="s", color=COLORS["disagree"], label="engines disagree"),
}


def plot_branch_study(study, path: str | Path | None = None) -> Figure:
    """(a) the verdict per configuration in (σ, δ); (b) the largest EE spread between engines (mm).

    Returns the Figure; with ``path`` it is also saved there (format from the suffix).
    """
    fig = Figure(figsize=(11.0, 4.4), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    for verdict, st in _STYLE.items():
        pts = [p for p in study.points if p.verdict == verdict]
        ax.scatter([p.sigma_deg for p in pts], [p.delta_deg for p in pts], s=46, marker=st["marker"],
                   facecolors="none" if st["marker"] in "osD" else st["color"], edgecolors=st["color"]
                   if st["marker"] in "osD" else None, color=st["color"],
                   label=f"{st['label']}: {len(pts)}")
    ax.set_xlabel("σ = (q₁ + q₂)/2 (deg)")
    ax.set_ylabel("δ = (q₁ − q₂)/2 (deg)")
    ax.set_title("(a) where every engine lands, default approach path", fontsize=10, loc="left")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False, ncol=1)
    ax.grid(alpha=0.3)
    same = [p for p in study.points if np.isfinite(p.spread_m)]
    sc = bx.scatter([p.sigma_deg for p in same], [p.delta_deg for p in same],
                    c=[p.spread_m * 1e3 for p in same], cmap="viridis", s=60, vmin=0.0,
                    vmax=max(study.tol_m * 1e3, max((p.spread_m * 1e3 for p in same), default=1.0)))
    fig.colorbar(sc, ax=bx, label="largest EE distance between engines (mm)")
    bx.set_xlabel("σ (deg)")
    bx.set_ylabel("δ (deg)")
    bx.set_title(f"(b) spread where all reached the target (tolerance {study.tol_m * 1e3:g} mm)", fontsize=10,
                 loc="left")
    bx.grid(alpha=0.3)
    fig.suptitle(f"Same path, same branch: {', '.join(study.engines)}", fontsize=11)
    if path is not None:
        save_figure(fig, path)
    return fig
