"""Layout helpers shared by the figures: panel letters, one legend below the panels, labels placed in empty room.

Legends never sit on the data: a figure with several panels (or a crowded
one) gets one compact legend below the panels (:func:`legend_below`, which
needs a figure made with ``layout="constrained"``); region labels go to the
most interior point of their region (:func:`interior_point`).
"""

from __future__ import annotations

import string
from collections.abc import Iterable, Sequence

import numpy as np

__all__ = ["panel_letter", "panel_title", "legend_entries", "legend_below", "interior_point", "nodes_near",
           "fits_label"]


def panel_letter(k: int) -> str:
    """``(a)``, ``(b)``, ... for panel ``k`` = 0, 1, ..."""
    return f"({string.ascii_lowercase[k]})"


def panel_title(ax, k: int, text: str, **kw) -> None:
    """Title ``(letter) text`` on ``ax`` (panel ``k``)."""
    ax.set_title(f"{panel_letter(k)} {text}", **kw)


def legend_entries(axes: Iterable, first: dict | None = None) -> dict:
    """Label -> handle over ``axes`` (first occurrence wins, labels starting with ``_`` skipped), after ``first``."""
    out = dict(first or {})
    for ax in axes:
        handles, labels = ax.get_legend_handles_labels()
        for h, lab in zip(handles, labels):
            if lab and not lab.startswith("_") and lab not in out:
                out[lab] = h
    return out


def legend_below(fig, entries: dict, *, ncol: int | None = None, fontsize: float = 8, **kw):
    """One legend for the whole figure below its panels (``fig`` needs ``layout="constrained"``), or None.

    ``ncol`` defaults to as many columns as fit about 22 characters each in
    the figure's width (at most the number of entries).
    """
    if not entries:
        return None
    if ncol is None:
        width_in = fig.get_figwidth()
        longest = max(len(str(k)) for k in entries)
        per = max(1, int(width_in * 72 / (fontsize * 0.6 * (longest + 6))))
        ncol = min(len(entries), per)
    return fig.legend(list(entries.values()), list(entries.keys()), loc="outside lower center", ncol=ncol,
                      fontsize=fontsize, frameon=False, **kw)


def interior_point(mask: np.ndarray, x: Sequence[float], y: Sequence[float]) -> tuple[float, float, float]:
    """(x, y, r) of the node of ``mask`` (indexed [i, j] over x[i], y[j]) farthest from the mask's edge, with that
    distance r in grid steps: where a label of the region overlaps the least of its boundary. Among nodes within
    half a step of the largest distance (a band or a ring has many), the one nearest their mean is taken."""
    from scipy.ndimage import distance_transform_edt

    d = distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
    cand = np.argwhere(d >= d.max() - 0.5)
    i, j = cand[int(np.argmin(np.sum((cand - cand.mean(axis=0)) ** 2, axis=1)))]
    return float(x[i]), float(y[j]), float(d[i, j])


def nodes_near(points: np.ndarray, x: Sequence[float], y: Sequence[float], *, cells: int = 1) -> np.ndarray:
    """Mask (len(x), len(y)) of the grid nodes within ``cells`` grid steps of any of ``points`` (k, 2) (uniform
    axes ``x``, ``y``, same units as the points): the nodes a label should keep clear of."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    out = np.zeros((len(x), len(y)), bool)
    pts = np.asarray(points, float).reshape(-1, 2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        return out
    i = np.rint((pts[:, 0] - x[0]) / (x[1] - x[0])).astype(int)
    j = np.rint((pts[:, 1] - y[0]) / (y[1] - y[0])).astype(int)
    keep = (i >= 0) & (i < len(x)) & (j >= 0) & (j < len(y))
    out[i[keep], j[keep]] = True
    if cells > 0:
        from scipy.ndimage import binary_dilation

        out = binary_dilation(out, iterations=int(cells))
    return out


def fits_label(ax, radius_x: float, radius_y: float, text: str, fontsize: float) -> bool:
    """Whether ``text`` at ``fontsize`` fits in a free area of half-size ``radius_x`` x ``radius_y`` (data units)
    on ``ax``, judged from the axes' current size and limits (about 0.6 em per character)."""
    fig = ax.get_figure()
    box = ax.get_position()
    w_pt, h_pt = box.width * fig.get_figwidth() * 72, box.height * fig.get_figheight() * 72
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    sx, sy = w_pt / abs(x1 - x0), h_pt / abs(y1 - y0)          # points per data unit
    if ax.get_aspect() == 1.0:                                   # equal aspect: the box shrinks to the tighter one
        sx = sy = min(sx, sy)
    return radius_x * sx >= 0.32 * fontsize * len(text) + 2 and radius_y * sy >= 0.6 * fontsize + 2
