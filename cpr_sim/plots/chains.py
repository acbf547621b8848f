"""Draw the chains of a solved equilibrium: in the motion plane, and in 3-D for the spatial model."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..energy.statics import Equilibrium, leg_centerlines
from . import save_figure

__all__ = ["leg_centerlines", "plot_equilibrium", "draw_chains"]

_LEG_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")


def draw_chains(ax, eq: Equilibrium, *, label: bool = True, alpha: float = 1.0, three_d: bool = False) -> None:
    """Draw ``eq`` on a matplotlib axis (2-D xy, or 3-D with z)."""
    for k, (name, pts) in enumerate(leg_centerlines(eq).items()):
        col = _LEG_COLORS[k % len(_LEG_COLORS)]
        if three_d:
            ax.plot(pts[:, 0], pts[:, 2], pts[:, 1], color=col, alpha=alpha, label=name if label else None)
        else:
            ax.plot(pts[:, 0], pts[:, 1], color=col, lw=2, alpha=alpha, label=name if label else None)
    p = eq.ee_position
    if three_d:
        ax.scatter([p[0]], [p[2]], [p[1]], color="k", s=30)
    else:
        ax.plot([p[0]], [p[1]], "ko", ms=6)
        ax.plot([0], [0], "k+", ms=10)


def plot_equilibrium(eq: Equilibrium, path: str | Path | None = None, title: str | None = None, *,
                     formats: Sequence[str] = ()) -> Figure:
    """A figure of ``eq`` (plane view; plus a 3-D view for the spatial model), saved at ``path`` if given
    (format from the suffix: .png, .svg, .pdf; and in each of ``formats`` beside it)."""
    spatial = not eq.model.planar
    fig = Figure(figsize=(11 if spatial else 6, 5.5))
    ax = fig.add_subplot(1, 2 if spatial else 1, 1)
    draw_chains(ax, eq)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    q = eq.q_a_deg
    ax.set_title(title or f"{eq.model.variant} model, q_a = ({q[0]:.1f}, {q[1]:.1f}) deg")
    if spatial:
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        draw_chains(ax3, eq, three_d=True)
        ax3.set_xlabel("x [m]")
        ax3.set_ylabel("z [m]")
        ax3.set_zlabel("y [m]")
        pts = np.vstack(list(leg_centerlines(eq).values()))
        centre = 0.5 * (pts.max(axis=0) + pts.min(axis=0))
        half = 0.5 * float(np.max(pts.max(axis=0) - pts.min(axis=0))) + 1e-3
        ax3.set_xlim(centre[0] - half, centre[0] + half)
        ax3.set_ylim(centre[2] - half, centre[2] + half)
        ax3.set_zlim(centre[1] - half, centre[1] + half)
        ax3.set_box_aspect((1, 1, 1))
        ax3.set_title(f"3-D view (max |z| = {np.max(np.abs(pts[:, 2])) * 1e3:.2f} mm)")
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, dpi=120, formats=formats)
    return fig
