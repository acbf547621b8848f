"""Plot a ramp :class:`~cpr_sim.ramps.History`: motor angles, EE path, out-of-plane motion, energy/eigenvalues."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..ramps import History
from . import save_figure

__all__ = ["plot_history"]

_EVENT_STYLE = {"snap": ("k", "snap"), "limit_point": ("k", "limit point"), "out_of_plane": ("g", "out of plane"),
                "bifurcation": ("g", "bifurcation"), "failure": ("r", "failure")}


def plot_history(h: History, path: str | Path | None = None, title: str | None = None, *,
                 formats: Sequence[str] = ()) -> Figure:
    """Four panels against time, events marked with vertical lines; saved at ``path`` if given
    (format from the suffix: .png, .svg, .pdf; and in each of ``formats`` beside it)."""
    t = h["time_s"]
    fig = Figure(figsize=(11, 7))
    axs = fig.subplots(2, 2)
    q = np.degrees(h["q_a_rad"]) if len(h) else np.zeros((0, 2))
    axs[0, 0].plot(t, q[:, 0], label="q_a1 (inner)")
    axs[0, 0].plot(t, q[:, 1], label="q_a2 (outer)")
    axs[0, 0].set_ylabel("motor angle [deg]")
    axs[0, 0].legend(fontsize=8)
    p = h["ee_position_m"] if len(h) else np.zeros((0, 3))
    axs[0, 1].plot(p[:, 0] * 1e3, p[:, 1] * 1e3, "-", lw=1)
    axs[0, 1].set_xlabel("EE x [mm]")
    axs[0, 1].set_ylabel("EE y [mm]")
    axs[0, 1].set_aspect("equal", adjustable="datalim")
    axs[1, 0].plot(t, h["delta_pz_m"] * 1e3 if len(h) else [], color="g")
    axs[1, 0].set_ylabel("out-of-plane Δp_z [mm]")
    ax = axs[1, 1]
    cols = [c for c in ("lowest_eigenvalue", "lowest_out_of_plane_eigenvalue", "lowest_in_plane_eigenvalue")
            if c in h.columns]
    ke = h["kinetic_energy_j"] if len(h) else np.zeros(0)
    if np.any(ke > 0):
        ax.semilogy(t, np.maximum(ke, 1e-16), color="k", label="kinetic energy [J]")
        ax.set_ylabel("kinetic energy [J]")
    elif cols:
        for c in cols:
            ax.plot(t, h[c], label=c.replace("_", " "))
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_ylabel("stability eigenvalue")
        ax.legend(fontsize=8)
    for a in axs.ravel():
        a.grid(alpha=0.3)
    for a in (axs[0, 0], axs[1, 0], axs[1, 1]):
        a.set_xlabel("time [s]")
        for ev in h.events:
            col, lab = _EVENT_STYLE.get(ev.kind, ("r", ev.kind))
            a.axvline(ev.time_s, color=col, ls="--", lw=1)
    for ev in h.events:
        axs[0, 1].plot(ev.p_exp_m[0] * 1e3, ev.p_exp_m[1] * 1e3, "o", color=_EVENT_STYLE.get(ev.kind, ("r",))[0])
    fig.suptitle(title or f"{h.engine} ramp: {h.status} — {h.message}"[:120], fontsize=10)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, dpi=110, formats=formats)
    return fig
