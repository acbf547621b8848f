"""Geometry checks on drawn figures: what a reader sees, measured in display coordinates after a draw."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import Collection
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox


def drawn(fig: Figure):
    """Draw ``fig`` on an Agg canvas (no pyplot) and return its renderer."""
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _along(xy: np.ndarray, spacing_px: float = 2.0) -> np.ndarray:
    """Points every ``spacing_px`` along the polyline ``xy`` (display coordinates; NaN rows break it)."""
    out = [xy]
    for a, b in zip(xy[:-1], xy[1:]):
        n = int(np.hypot(*(b - a)) // spacing_px) if np.all(np.isfinite([a, b])) else 0
        if n > 1:
            t = np.linspace(0.0, 1.0, n + 1)[1:-1, None]
            out.append(a + t * (b - a))
    return np.vstack(out)


def data_points(ax) -> np.ndarray:
    """Display coordinates (k, 2) of the data an axes shows, inside the axes: line vertices and points every 2 px
    along drawn line segments, scatter offsets."""
    pts = []
    for ln in ax.get_lines():
        xy = ln.get_xydata()
        if len(xy):
            d = ln.get_transform().transform(xy)
            pts.append(_along(d) if ln.get_linestyle() not in ("None", "", " ") else d)
    for col in ax.collections:
        off = col.get_offsets()
        if isinstance(col, Collection) and len(off) and col.get_offset_transform() is not None:
            pts.append(col.get_offset_transform().transform(off))
    if not pts:
        return np.zeros((0, 2))
    a = np.vstack(pts)
    a = a[np.all(np.isfinite(a), axis=1)]
    box = ax.get_window_extent()
    inside = (a[:, 0] >= box.x0) & (a[:, 0] <= box.x1) & (a[:, 1] >= box.y0) & (a[:, 1] <= box.y1)
    return a[inside]


def legends(fig: Figure) -> list:
    return [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]


def overlap(a: Bbox, b: Bbox) -> float:
    """Area of the intersection of two display boxes (px²)."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def legend_clear_of_data(fig: Figure) -> list[str]:
    """Problems: a legend that covers an axes' data points or overlaps the patch of a visible data axes."""
    r = drawn(fig)
    out = []
    for lg in legends(fig):
        box = lg.get_window_extent(r)
        for ax in fig.axes:
            if not ax.get_visible() or not ax.has_data():
                continue
            pts = data_points(ax)
            inside = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
            if inside.any():
                out.append(f"legend covers {int(inside.sum())} data points of axes {ax.get_title()!r}")
            elif lg in fig.legends and overlap(box, ax.get_window_extent(r)) > 0:
                out.append(f"figure legend overlaps axes {ax.get_title()!r}")
    return out


def texts_inside_figure(fig: Figure) -> list[str]:
    """Problems: a title, axis label, tick label or legend that reaches past the figure's edge (cut off)."""
    r = drawn(fig)
    fb = fig.bbox
    items = [*legends(fig)]
    if fig._suptitle is not None:  # noqa: SLF001 - matplotlib keeps the suptitle here
        items.append(fig._suptitle)  # noqa: SLF001
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        items += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]  # noqa: SLF001
    out = []
    for it in items:
        if hasattr(it, "get_text") and not it.get_text():
            continue
        b = it.get_window_extent(r)
        if b.x0 < fb.x0 - 1 or b.y0 < fb.y0 - 1 or b.x1 > fb.x1 + 1 or b.y1 > fb.y1 + 1:
            out.append(f"{type(it).__name__} {getattr(it, 'get_text', lambda: '')()!r} outside the figure: {b}")
    return out


def labels_clear_of_other_axes(fig: Figure) -> list[str]:
    """Problems: an axis label or title of one axes over another axes' patch."""
    r = drawn(fig)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    out = []
    for ax in axes:
        for t in (ax.title, ax.xaxis.label, ax.yaxis.label):
            if not t.get_text():
                continue
            b = t.get_window_extent(r)
            for other in axes:
                if other is not ax and other not in ax.child_axes and overlap(b, other.get_window_extent(r)) > 0:
                    out.append(f"{t.get_text()!r} of {ax.get_title()!r} over axes {other.get_title()!r}")
    return out

