"""Figures of JS/WS maps in the paper's style (Figs. 6, 7, 15), drawn from saved data only.

Colours (paper): stable blue, unstable yellow, Type-1 red, Type-2 black,
U singular (TL) green; strain limit magenta, no solution grey; thin dark
grey cell borders mark sheet seams (neighbours holding states of different
branches, where the map is multi-valued). The JS is
drawn in degrees, the WS in metres. Every function takes a
:class:`~cpr_sim.maps.pipeline.WorkspaceMap` (from
:func:`~cpr_sim.maps.pipeline.load_map`, no recomputation) and returns a
matplotlib Figure (made without pyplot).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["REGION_COLOURS", "CURVE_STYLES", "draw_map", "figure_planar_vs_spatial", "figure_nb_sweep",
           "figure_from_folders", "figure_t2a_window", "save_figure"]

from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from ..maps.pipeline import load_map
from ..maps.zoom import region2_nodes, region2_width_deg
from . import COLORS, save_figure  # noqa: F401 (save_figure: re-exported for the CLI)

# cells are drawn lighter than the package colours so that the curves stay visible on them
REGION_COLOURS = {0: (1.0, 1.0, 1.0, 0.0), 1: to_rgba(COLORS["stable"], 0.45), 2: to_rgba(COLORS["unstable"], 0.85),
                  3: to_rgba(COLORS["strain"], 0.5)}
CURVE_STYLES = {"T1a": dict(color=COLORS["T1"], label="T1a (Type 1)"),
                "T2a": dict(color=COLORS["T2"], label="T2a (Type 2)"),
                "T2b": dict(color="0.4", label="T2b (Type 2)"),
                "TL": dict(color=COLORS["TL"], label="TL (U singular)"),
                "strain": dict(color=COLORS["strain"], label="strain limit"),
                "no_solution": dict(color=COLORS["no_solution"], label="no solution")}



def _to_display(space: str, xy: np.ndarray) -> np.ndarray:
    return np.degrees(xy) if space == "js" else xy


def draw_map(ax, m, *, show: str | None = None, other_maps: Sequence = (), legend: bool = True, title: str = ""):
    """Draw map ``m`` on ``ax``: regions (as cells) in its own space and its boundary curves.

    ``show`` = "js" or "ws" draws in that space; if it differs from the
    map's own space, the map's curves are drawn through their images (the
    EE positions of JS boundary points, or the motor angles of WS ones) and
    no cells. ``other_maps`` add their curves (e.g. the JS-found T2a on a WS
    map).
    """
    from matplotlib.colors import ListedColormap

    g = m.grid
    show = show or g.space
    if show == g.space:
        reg = m.regions.T.astype(float)
        reg[reg == 0] = np.nan
        cmap = ListedColormap([REGION_COLOURS[k] for k in (1, 2, 3)])
        a0, a1 = _to_display(g.space, g.axis0), _to_display(g.space, g.axis1)
        ax.pcolormesh(_edges(a0), _edges(a1), reg, cmap=cmap, vmin=0.5, vmax=3.5, shading="flat",
                      rasterized=True)
        _draw_seams(ax, m)
    for mm in (m, *other_maps):
        for name, pts in mm.curves.items():
            if len(pts) == 0:
                continue
            own = mm.grid.space == show
            xy = pts[:, 0:2] if own else pts[:, 2:4]
            xy = _to_display(show, xy)
            st = CURVE_STYLES.get(name, dict(color="cyan", label=name))
            ax.plot(xy[:, 0], xy[:, 1], ".", ms=2.0, color=st["color"], label=st["label"])
    if show == "js":
        ax.set_xlabel("$q_{a1}$ [deg]")
        ax.set_ylabel("$q_{a2}$ [deg]")
    else:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.plot([0], [0], "k+", ms=8)
    ax.set_aspect("equal")
    if title:
        ax.set_title(title)
    if legend:
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))
        from matplotlib.patches import Patch

        uniq = {"stable": Patch(color=REGION_COLOURS[1]), "unstable": Patch(color=REGION_COLOURS[2]), **uniq}
        ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="upper right", markerscale=4, framealpha=0.8)
    return ax


def _draw_seams(ax, m) -> None:
    """Thin grey cell borders where two neighbouring nodes hold states of different branches (``seam`` bits,
    :func:`~cpr_sim.maps.flood.mark_seams`): a multi-valued region, not a crossing."""
    from matplotlib.collections import LineCollection

    seam = m.state.arrays.get("seam")
    if seam is None or not seam.any():
        return
    g = m.grid
    a0, a1 = _to_display(g.space, g.axis0), _to_display(g.space, g.axis1)
    e0, e1 = _edges(a0), _edges(a1)
    segs = []
    for i, j in zip(*np.nonzero(seam & 1)):            # neighbour (i + 1, j): the border x = e0[i + 1]
        segs.append([(e0[i + 1], e1[j]), (e0[i + 1], e1[j + 1])])
    for i, j in zip(*np.nonzero(seam & 4)):            # neighbour (i, j + 1): the border y = e1[j + 1]
        segs.append([(e0[i], e1[j + 1]), (e0[i + 1], e1[j + 1])])
    if segs:
        ax.add_collection(LineCollection(segs, colors="0.3", linewidths=0.7, label="sheet seam"))


def _edges(c: np.ndarray) -> np.ndarray:
    mid = 0.5 * (c[1:] + c[:-1])
    return np.r_[c[0] - (mid[0] - c[0]), mid, c[-1] + (c[-1] - mid[-1])]


def figure_planar_vs_spatial(maps: dict, *, title: str = "", overlay: bool = False, windows: dict | None = None):
    """Figs. 6 and 7 side by side: ``maps[(variant, space)]`` for variants planar/spatial, spaces ws/js.

    ``overlay``: also draw each panel's partner curves through their images
    (JS curves at their EE positions on the WS panel, WS curves at their
    motor angles on the JS panel). Off by default: the JS has curves that
    only joint commands reach (beyond T1a), and WS motor angles are only
    defined up to common 2π turns, so the overlay is busy.
    """
    variants = [v for v in ("planar", "spatial") if any(k[0] == v for k in maps)]
    fig = Figure(figsize=(12, 5.6 * len(variants)))
    axes = fig.subplots(len(variants), 2, squeeze=False)
    for r, v in enumerate(variants):
        for c, space in enumerate(("ws", "js")):
            ax = axes[r, c]
            m = maps.get((v, space))
            other = maps.get((v, "js" if space == "ws" else "ws"))
            if m is None and other is None:
                ax.set_visible(False)
                continue
            base = m if m is not None else other
            partners = [other] if (overlay and m is not None and other is not None) else []
            draw_map(ax, base, show=space, other_maps=partners, title=f"{v} model, {space.upper()}")
            w = (windows or {}).get(v)
            if space == "js" and m is not None and w is not None:
                _inset_window(ax, w)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def _inset_window(ax, window) -> None:
    """The magnified T2a window as an inset of a JS panel, its square marked on the panel."""
    ins = ax.inset_axes([0.56, 0.04, 0.4, 0.4])
    draw_map(ins, window, legend=False)
    lo, hi = _window_extent_deg(window)
    ins.set_xlim(lo[0], hi[0])
    ins.set_ylim(lo[1], hi[1])
    ins.set_xlabel("")
    ins.set_ylabel("")
    ins.tick_params(labelsize=6)
    _label_regions(ins, window, fontsize=9)
    ax.indicate_inset_zoom(ins, edgecolor="m")


def _window_extent_deg(window) -> tuple[np.ndarray, np.ndarray]:
    g = window.grid
    return np.degrees([g.axis0[0], g.axis1[0]]), np.degrees([g.axis0[-1], g.axis1[-1]])


def _label_regions(ax, window, *, fontsize: float) -> np.ndarray:
    """Write (1) and (2) at the median node of each region of a T2a window; returns the nodes (deg)."""
    g = window.grid
    Q = np.degrees(np.stack(np.meshgrid(g.axis0, g.axis1, indexing="ij"), axis=-1))
    for mask, label in zip(region2_nodes(window), ("(1)", "(2)")):
        if mask.any():
            c = np.median(Q[mask], axis=0)
            ax.text(c[0], c[1], label, fontsize=fontsize, ha="center", va="center", weight="bold")
    return Q


def figure_nb_sweep(rows: list[dict], maps: dict | None = None, *, show_nb: Sequence[int] | None = None):
    """Fig. 15: stable and unstable WS area against n_b, with the WS maps for a few n_b.

    ``rows``: dicts with ``n_b`` and ``areas`` (from each member's summary.json);
    ``maps``: n_b -> WorkspaceMap for the panels.
    """
    rows = sorted(rows, key=lambda r: r["n_b"])
    maps = maps or {}
    show_nb = [nb for nb in (show_nb or sorted(maps)[:4]) if nb in maps]
    ncol = max(1, len(show_nb))
    fig = Figure(figsize=(4.2 * max(ncol, 2), 8.5))
    gs = fig.add_gridspec(2, max(ncol, 2))
    ax = fig.add_subplot(gs[0, :])
    nb = [r["n_b"] for r in rows]
    st = [r["areas"]["stable"] for r in rows]
    un = [r["areas"]["unstable"] for r in rows]
    ax.plot(nb, st, "o-", color=COLORS["stable"], label="stable WS area")
    ax.plot(nb, un, "s-", color=COLORS["unstable"], label="unstable WS area")
    ax.set_xlabel("$n_b$ (connecting constraints)")
    ax.set_ylabel("area [m$^2$]")
    ax.grid(alpha=0.3)
    ax.legend()
    for k, n in enumerate(show_nb):
        a = fig.add_subplot(gs[1, k])
        draw_map(a, maps[n], legend=(k == 0), title=f"$n_b$ = {n}")
    fig.tight_layout()
    return fig


def figure_t2a_window(window, main=None):
    """The magnified T2a window (:mod:`cpr_sim.maps.zoom`) with regions (1) and (2) labelled; beside it the
    whole JS map ``main`` (if given) with the window marked."""
    from matplotlib.patches import Rectangle

    fig = Figure(figsize=(12 if main is not None else 6.5, 5.8))
    axes = fig.subplots(1, 2 if main is not None else 1, squeeze=False)
    lo, hi = _window_extent_deg(window)
    info = window.meta.get("t2a_window", {})
    variant = window.meta.get("model", {}).get("variant") or getattr(window.model, "variant", "")
    if main is not None:
        ax = axes[0, 0]
        draw_map(ax, main, title=f"{variant} model, JS")
        pad = 6.0   # the window is a few degrees wide: mark it with a larger square
        ax.add_patch(Rectangle(lo - pad, *(hi - lo + 2 * pad), fill=False, ec="m", lw=1.5))
        ax.annotate("magnified", xy=hi + pad, xytext=hi + pad + 25, color="m", fontsize=8,
                    arrowprops=dict(arrowstyle="->", color="m"))
    ax = axes[0, -1]
    draw_map(ax, window, legend=True,
             title=f"across T2a at sigma = {info.get('sigma_deg', float('nan')):.0f} deg: region (2) is "
                   f"{region2_width_deg(window):.2f} deg wide in delta")
    Q = _label_regions(ax, window, fontsize=14)
    miss = ~window.state.arrays["solved"]
    if miss.any():
        c = np.median(Q[miss], axis=0)
        ax.text(c[0], c[1], "no solution on this branch\n(snap beyond T2a)", fontsize=8, ha="center",
                va="center", color="0.3")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    fig.tight_layout()
    return fig


def figure_from_folders(folders: Sequence[Path]):
    """Redraw Figs. 6/7 from saved map folders (no recomputation): each folder's flood.json says its variant
    and space; a JS folder's ``t2a_window/`` (``--zoom-sigma``) is drawn as an inset."""
    maps, windows = {}, {}
    for f in folders:
        m = load_map(f)
        variant = m.meta["model"]["variant"]
        maps[(variant, m.grid.space)] = m
        w = Path(f) / "t2a_window"
        if m.grid.space == "js" and (w / "flood.npz").exists():     # written by --zoom-sigma
            windows[variant] = load_map(w)
    return figure_planar_vs_spatial(maps, windows=windows)
