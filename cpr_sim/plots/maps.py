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

__all__ = ["REGION_COLOURS", "CURVE_STYLES", "draw_map", "map_legend_entries", "paper_regions", "label_regions",
           "label_paper_regions", "figure_planar_vs_spatial", "figure_nb_sweep", "figure_from_folders",
           "figure_t2a_window", "save_figure"]

from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from ..maps.flood import FloodError, StopReason
from ..maps.pipeline import load_map
from ..maps.zoom import region2_nodes, region2_width_deg
from . import COLORS, save_figure  # noqa: F401 (save_figure: re-exported for the CLI)
from .layout import fits_label, interior_point, legend_below, legend_entries, nodes_near, panel_letter, panel_title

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
    map). ``legend``: a legend below the axes (outside them, never on the
    map); figures with several maps use :func:`map_legend_entries` for one
    legend below all panels instead.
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
        entries = map_legend_entries([ax], strain=bool(np.any(m.regions == 3)))
        ax.legend(entries.values(), entries.keys(), fontsize=7, markerscale=4, loc="upper center",
                  bbox_to_anchor=(0.5, -0.12), ncol=3, frameon=False)
    return ax


def map_legend_entries(axes: Sequence, *, strain: bool = False) -> dict:
    """Legend entries of map axes: the region patches (stable, unstable, strain limit if ``strain``) first,
    then every labelled curve, once each."""
    from matplotlib.patches import Patch

    first = {"stable": Patch(color=REGION_COLOURS[1]), "unstable": Patch(color=REGION_COLOURS[2])}
    if strain:
        first["strain limit exceeded"] = Patch(color=REGION_COLOURS[3])
    entries = legend_entries(axes, first)
    order = [*first, "sheet seam", *(st["label"] for st in CURVE_STYLES.values())]
    return dict(sorted(entries.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else len(order)))


def paper_regions(m) -> dict[str, np.ndarray]:
    """The paper's regions of a map (Sec. 4, Figs. 6 and 7) as node masks ``"(1)"``, ``"(3)"``, ``"(4)"``.

    (1) the stable nodes; (3) the unstable WS nodes encircled by T2b
    (in-plane unstable; not visible in the JS, whose limit T2b is); (4) the
    other unstable nodes whose lowest mode is out of plane (the spatial
    model's instability beyond TL). Region (2), between T1a and T2a, is
    narrower than a map cell: see :func:`~cpr_sim.maps.zoom.region2_nodes`
    on a magnified window.
    """
    from matplotlib.path import Path as PolyPath

    a = m.state.arrays
    solved = a["solved"] & (a["reason"] != StopReason.STRAIN_LIMIT)
    stable = solved & a["stable"]
    unstable = solved & ~a["stable"]
    three = np.zeros_like(unstable)
    t2b = m.curves.get("T2b")
    if m.grid.space == "ws" and t2b is not None and len(t2b) >= 3:
        c = t2b[:, :2].mean(axis=0)
        loop = t2b[np.argsort(np.arctan2(t2b[:, 1] - c[1], t2b[:, 0] - c[0])), :2]
        X = np.stack(np.meshgrid(m.grid.axis0, m.grid.axis1, indexing="ij"), axis=-1)
        three = unstable & PolyPath(loop).contains_points(X.reshape(-1, 2)).reshape(unstable.shape)
    four = unstable & ~three & (a["lowest_mode_out_of_plane"] > 0.5)
    return {"(1)": stable, "(3)": three, "(4)": four}


def label_regions(ax, masks: dict[str, np.ndarray], x: np.ndarray, y: np.ndarray, *, fontsize: float = 11,
                  max_per_region: int = 3, min_share: float = 0.3, avoid: np.ndarray | None = None) -> list:
    """Write each region's name at the most interior node of its largest connected parts (those with at least
    ``min_share`` of the largest part's nodes, at most ``max_per_region``); ``x``, ``y``: the nodes' display
    coordinates; ``avoid``: a node mask to keep clear of (the curves drawn on the map, :func:`nodes_near`).
    A part too thin for its label gets the label beside it, with an arrow. Returns the texts."""
    from scipy.ndimage import label as components

    texts = []
    box = dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75)
    beside = iter([(18, 18), (-18, 18), (18, -18), (-18, -18)] * 4)      # thin parts: label offsets in turn
    step = abs(x[1] - x[0]), abs(y[1] - y[0])
    for name, mask in masks.items():
        lab, n = components(mask)
        if n == 0:
            continue
        sizes = np.bincount(lab.ravel())[1:]
        for k in np.argsort(sizes)[::-1][:max_per_region]:
            if sizes[k] < min_share * sizes.max():
                break
            part = lab == k + 1
            tries = [part & ~avoid, part] if avoid is not None and np.any(part & ~avoid) else [part]
            spots = [interior_point(t, x, y) for t in tries]      # clear of the curves first, else anywhere
            fit = [fits_label(ax, (r - 0.5) * step[0], (r - 0.5) * step[1], name, fontsize) for _, _, r in spots]
            px, py, _ = spots[fit.index(True)] if any(fit) else spots[0]
            kw = dict(fontsize=fontsize, weight="bold", ha="center", va="center", bbox=box, zorder=6)
            if any(fit):
                texts.append(ax.text(px, py, name, **kw))
            else:     # thin: beside it, pointing in
                texts.append(ax.annotate(name, (px, py), xytext=next(beside), textcoords="offset points",
                                         arrowprops=dict(arrowstyle="-", lw=0.8, color="k"), **kw))
    return texts


def _curve_nodes(m) -> np.ndarray:
    """Nodes of ``m``'s grid next to its boundary curves (where a label would hide them)."""
    g = m.grid
    pts = [c[:, 0:2] for c in m.curves.values() if len(c)]
    return nodes_near(np.vstack(pts) if pts else np.zeros((0, 2)), g.axis0, g.axis1)


def label_paper_regions(ax, m, *, fontsize: float = 11) -> list:
    """Label the paper's regions (1), (3), (4) (:func:`paper_regions`) on the map ``m`` drawn on ``ax`` in its
    own space, clear of its curves; returns the texts."""
    g = m.grid
    return label_regions(ax, paper_regions(m), _to_display(g.space, g.axis0), _to_display(g.space, g.axis1),
                         fontsize=fontsize, avoid=_curve_nodes(m))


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


_PAPER_FIGURE = {("planar", "ws"): "6(a)", ("planar", "js"): "6(b)", ("spatial", "ws"): "7(a)",
                 ("spatial", "js"): "7(b)"}


def figure_planar_vs_spatial(maps: dict, *, title: str = "", overlay: bool = False, windows: dict | None = None):
    """Figs. 6 and 7 side by side: ``maps[(variant, space)]`` for variants planar/spatial, spaces ws/js.

    One row per variant: WS, JS and, where ``windows[variant]`` is given,
    the magnified T2a window (region (2)) as a third panel (its square
    marked on the JS panel). Panels are lettered (a), (b), ... and the
    paper's regions (1)-(4) labelled (:func:`paper_regions`); one legend
    below all panels.

    ``overlay``: also draw each panel's partner curves through their images
    (JS curves at their EE positions on the WS panel, WS curves at their
    motor angles on the JS panel). Off by default: the JS has curves that
    only joint commands reach (beyond T1a), and WS motor angles are only
    defined up to common 2π turns, so the overlay is busy.
    """
    variants = [v for v in ("planar", "spatial") if any(k[0] == v for k in maps)]
    windows = {v: w for v, w in (windows or {}).items() if v in variants and maps.get((v, "js")) is not None}
    ncol = 3 if windows else 2
    fig = Figure(figsize=(5.0 * ncol, 5.0 * len(variants) + 0.9), layout="constrained")
    axes = fig.subplots(len(variants), ncol, squeeze=False)
    k = 0
    strain = False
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
            draw_map(ax, base, show=space, other_maps=partners, legend=False)
            panel_title(ax, k, f"{v} model, {space.upper()} (paper Fig. {_PAPER_FIGURE[(v, space)]})", fontsize=10)
            k += 1
            if m is not None:
                label_paper_regions(ax, m)
                strain |= bool(np.any(m.regions == 3))
        if ncol == 3:
            k = _window_panel(axes[r, 2], axes[r, 1], windows.get(v), k)
    legend_below(fig, map_legend_entries(axes.ravel(), strain=strain), markerscale=4)
    if title:
        fig.suptitle(title)
    return fig


def _window_panel(ax, js_ax, window, k: int) -> int:
    """The magnified T2a window on ``ax`` (panel ``k``), its square marked on ``js_ax``; returns the next letter."""
    if window is None:
        ax.set_visible(False)
        return k
    draw_map(ax, window, legend=False)
    lo, hi = _window_extent_deg(window)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    _label_regions(ax, window, fontsize=11)
    info = window.meta.get("t2a_window", {})
    panel_title(ax, k, f"region (2), magnified: across T2a at σ = {info.get('sigma_deg', float('nan')):.0f}°",
                fontsize=10)
    _mark_window(js_ax, lo, hi, f"{panel_letter(k)}")
    return k + 1


def _mark_window(ax, lo, hi, text: str) -> None:
    """A magenta square around the window on the JS panel ``ax`` (a few degrees wider: the window is small)."""
    from matplotlib.patches import Rectangle

    pad = 6.0
    ax.add_patch(Rectangle(lo - pad, *(hi - lo + 2 * pad), fill=False, ec="m", lw=1.5, zorder=5))
    ax.annotate(text, xy=(hi[0] + pad, lo[1] - pad), xytext=(14, -14), textcoords="offset points", color="m",
                fontsize=10, weight="bold", ha="left", va="top", arrowprops=dict(arrowstyle="-", color="m"),
                bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8), zorder=6)


def _window_extent_deg(window) -> tuple[np.ndarray, np.ndarray]:
    g = window.grid
    return np.degrees([g.axis0[0], g.axis1[0]]), np.degrees([g.axis0[-1], g.axis1[-1]])


def _label_regions(ax, window, *, fontsize: float) -> np.ndarray:
    """Write (1) and (2) inside each region of a T2a window; returns the nodes (deg), shape (n0, n1, 2)."""
    g = window.grid
    one, two = region2_nodes(window)
    label_regions(ax, {"(1)": one, "(2)": two}, np.degrees(g.axis0), np.degrees(g.axis1), fontsize=fontsize,
                  max_per_region=1, avoid=_curve_nodes(window))
    return np.degrees(np.stack(np.meshgrid(g.axis0, g.axis1, indexing="ij"), axis=-1))


def figure_nb_sweep(rows: list[dict], maps: dict | None = None, *, show_nb: Sequence[int] | None = None):
    """Fig. 15: stable and unstable WS area against n_b, with the WS maps for a few n_b.

    ``rows``: dicts with ``n_b`` and ``areas`` (from each member's summary.json);
    ``maps``: n_b -> WorkspaceMap for the panels. Panels lettered (a), (b), ...,
    regions (1), (3), (4) labelled on the maps, one legend below.
    """
    rows = sorted(rows, key=lambda r: r["n_b"])
    maps = maps or {}
    show_nb = [nb for nb in (show_nb or sorted(maps)[:4]) if nb in maps]
    ncol = max(1, len(show_nb))
    fig = Figure(figsize=(4.2 * max(ncol, 2), 9.0), layout="constrained")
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
    ax.legend(loc="best", fontsize=9)
    panel_title(ax, 0, "WS area against the number of connecting constraints (paper Fig. 15)", fontsize=10)
    map_axes = []
    for k, n in enumerate(show_nb):
        a = fig.add_subplot(gs[1, k])
        draw_map(a, maps[n], legend=False)
        panel_title(a, k + 1, f"$n_b$ = {n}", fontsize=10)
        label_paper_regions(a, maps[n], fontsize=9)
        map_axes.append(a)
    legend_below(fig, map_legend_entries(map_axes, strain=any(np.any(maps[n].regions == 3) for n in show_nb)),
                 markerscale=4)
    return fig


def figure_t2a_window(window, main=None):
    """The magnified T2a window (:mod:`cpr_sim.maps.zoom`) with regions (1) and (2) labelled; beside it the
    whole JS map ``main`` (if given) with the window marked. Panels lettered, one legend below."""
    fig = Figure(figsize=(12 if main is not None else 6.5, 6.6), layout="constrained")
    axes = fig.subplots(1, 2 if main is not None else 1, squeeze=False)
    lo, hi = _window_extent_deg(window)
    info = window.meta.get("t2a_window", {})
    variant = window.meta.get("model", {}).get("variant") or getattr(window.model, "variant", "")
    k = 0
    if main is not None:
        ax = axes[0, 0]
        draw_map(ax, main, legend=False)
        panel_title(ax, 0, f"{variant} model, JS", fontsize=11)
        label_paper_regions(ax, main)
        _mark_window(ax, lo, hi, f"{panel_letter(1)} magnified")
        k = 1
    ax = axes[0, -1]
    draw_map(ax, window, legend=False)
    panel_title(ax, k, f"across T2a at σ = {info.get('sigma_deg', float('nan')):.0f}°: region (2) is\n"
                       f"{region2_width_deg(window):.2f}° wide in δ (magnified)", fontsize=11)
    Q = _label_regions(ax, window, fontsize=14)
    miss = ~window.state.arrays["solved"]
    if miss.any():
        x, y, _ = interior_point(miss, Q[:, 0, 0], Q[0, :, 1])
        ax.text(x, y, "no solution on this branch\n(snap beyond T2a)", fontsize=8, ha="center", va="center",
                color="0.3")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    legend_below(fig, map_legend_entries(axes.ravel()), markerscale=4)
    return fig


def figure_from_folders(folders: Sequence[Path]):
    """Redraw Figs. 6/7 from saved map folders (no recomputation): each folder's flood.json says its variant
    and space; a JS folder's ``t2a_window/`` (``--zoom-sigma``) is drawn as an inset."""
    maps, windows, source = {}, {}, {}
    for f in folders:
        m = load_map(f)
        if not m.complete:      # an interrupted map: its figure would look like a finished one
            raise FloodError(f"{f}: the saved map is unfinished (interrupted before its boundaries were located); "
                             f"rerun the command that made it with --out {f} to finish it, then redraw")
        key = (m.variant, m.grid.space)
        if key in maps:
            raise FloodError(f"{source[key]} and {f} are both {key[0]} {key[1].upper()} maps: give one map per model "
                             "and space")
        maps[key], source[key] = m, f
        w = Path(f) / "t2a_window"
        if m.grid.space == "js" and (w / "flood.npz").exists():     # written by --zoom-sigma
            win = load_map(w)
            if not win.complete:
                raise FloodError(f"{w}: the saved T2a window is unfinished (interrupted); rerun the command that made "
                                 f"it (with --zoom-sigma) to finish it, then redraw")
            windows[m.variant] = win
    return figure_planar_vs_spatial(maps, windows=windows)
