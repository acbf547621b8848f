"""The moving panel of a composite video: the joint-space map above, the stability trace below.

Top, (σ, δ) = ((q₁ + q₂)/2, (q₁ − q₂)/2): the reference model's predicted
T2a (black) and TL (green) curves, the ramp's path (grey), the events (×) and
the operating point (red disc) where the robot is now. Bottom, against the
motor angle that moves most: the lowest stability eigenvalue (its sign is
stability) or, for an engine without one, the out-of-plane EE displacement
Δz; the whole trace faint, the part already run solid, the same red disc.

The figure is drawn once; each :meth:`RampPanel.frame` restores that
background and draws only the moving artists (blitting on the Agg canvas,
no backend switch), so a frame costs a few milliseconds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from . import COLORS

__all__ = ["RampPanel", "map_limits"]

_MARKER = "#d62728"


def map_limits(path_sd: np.ndarray, curves: Mapping[str, np.ndarray], *, near_deg: float = 40.0,
               pad_deg: float = 6.0) -> tuple[tuple[float, float], tuple[float, float]]:
    """(σ, δ) limits of the map: the path, and the predicted points within ``near_deg`` of it in σ and δ."""
    p = np.asarray(path_sd, float)
    p = p[np.all(np.isfinite(p), axis=1)]
    lo, hi = p.min(axis=0), p.max(axis=0)
    pts = [p]
    for xy in curves.values():
        xy = np.asarray(xy, float).reshape(-1, 2)
        near = np.all((xy >= lo - near_deg) & (xy <= hi + near_deg), axis=1)
        pts.append(xy[near])
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0) - pad_deg, allp.max(axis=0) + pad_deg
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


class RampPanel:
    """The map + trace panel of a ramp (module docstring), ``width_px`` x ``height_px``.

    ``path_sd_deg`` (N, 2): (σ, δ) of the shown rows; ``x_deg`` (N,): the motor angle of the trace;
    ``y`` (N,): its values (NaN where undefined) with ``y_label``; ``curves``: predicted curves by name
    (``"T2a"``, ``"TL"``), each (M, 2) in (σ, δ) degrees; ``events``: (label, σ, δ, x) of each event.
    """

    def __init__(self, path_sd_deg: np.ndarray, x_deg: np.ndarray, x_label: str, y: np.ndarray, y_label: str,
                 curves: Mapping[str, np.ndarray], events: Sequence[tuple[str, float, float, float]],
                 width_px: int, height_px: int, *, title: str = "") -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        dpi = 100.0
        fs = max(6.0, height_px / 48.0)
        self.figure = fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)
        self.width_px, self.height_px = int(width_px), int(height_px)
        top, bot = fig.subplots(2, 1, gridspec_kw=dict(height_ratios=(1.25, 1.0)))
        fig.subplots_adjust(left=0.17, right=0.96, top=0.93, bottom=0.1, hspace=0.75)
        self.ax_map, self.ax_trace = top, bot
        path = np.asarray(path_sd_deg, float)
        colours = {"T2a": COLORS["T2"], "TL": COLORS["TL"]}
        for name, xy in curves.items():
            xy = np.asarray(xy, float).reshape(-1, 2)
            if len(xy):
                top.plot(xy[:, 0], xy[:, 1], "-", marker=".", ms=3, lw=1.6, color=colours.get(name, "#7f7f7f"),
                         label=f"predicted {name}")
        top.plot(path[:, 0], path[:, 1], "-", lw=1.0, color=COLORS["ramp"], label="ramp", zorder=1)
        for k, (label, s, d, _) in enumerate(events):
            top.plot([s], [d], "x", ms=fs, mew=1.5, color="#444444", label="event" if k == 0 else None)
        (sx, sy) = map_limits(path, curves)
        top.set_xlim(*sx)
        top.set_ylim(*sy)
        top.set_xlabel("σ = (q₁ + q₂)/2 [deg]", fontsize=fs)
        top.set_ylabel("δ = (q₁ − q₂)/2 [deg]", fontsize=fs)
        top.set_title(title or "joint space: predicted curves, operating point", fontsize=fs)
        top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=4, fontsize=0.85 * fs, frameon=False,
                   handlelength=1.2, columnspacing=0.8)
        self.x, self.y = np.asarray(x_deg, float), np.asarray(y, float)
        bot.plot(self.x, self.y, "-", lw=1.0, color="#c8c8c8")
        fin = np.isfinite(self.y)
        if fin.any() and np.nanmin(self.y) < 0 < np.nanmax(self.y) or "eigenvalue" in y_label:
            bot.axhline(0.0, color="#888888", lw=0.8, ls=":")
        for label, _, _, x in events:
            bot.axvline(x, color="#444444", lw=0.8, ls="--")
        bot.set_xlabel(x_label, fontsize=fs)
        bot.set_ylabel(y_label, fontsize=0.9 * fs)
        bot.set_title("stability trace" if "eigenvalue" in y_label else "out-of-plane displacement", fontsize=fs)
        if np.isfinite(self.x).any():
            lo, hi = np.nanmin(self.x), np.nanmax(self.x)
            pad = max(0.5, 0.03 * (hi - lo))
            bot.set_xlim(lo - pad, hi + pad)
        if fin.any():
            lo, hi = float(np.nanmin(self.y)), float(np.nanmax(self.y))
            pad = max(1e-12, 0.08 * (hi - lo) or 0.1 * abs(hi) or 1.0)
            bot.set_ylim(lo - pad, hi + pad)
        for ax in (top, bot):
            ax.tick_params(labelsize=0.85 * fs)
            ax.grid(True, lw=0.3, alpha=0.5)
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(fig.bbox)
        ms = max(4.0, 0.9 * fs)
        (self.marker,) = top.plot([np.nan], [np.nan], "o", ms=ms, color=_MARKER, mec="white", mew=1.0,
                                  animated=True, zorder=5)
        (self.done,) = bot.plot([], [], "-", lw=1.8, color=_MARKER, animated=True, zorder=4)
        (self.trace_marker,) = bot.plot([np.nan], [np.nan], "o", ms=ms, color=_MARKER, mec="white", mew=1.0,
                                        animated=True, zorder=5)

    def frame(self, sd_deg: Sequence[float], x_deg: float, y: float, index: int) -> np.ndarray:
        """The panel with the operating point at (σ, δ) ``sd_deg`` and the trace run up to row ``index`` and
        (``x_deg``, ``y``); RGB (height, width, 3)."""
        c = self.canvas
        c.restore_region(self._background)
        self.marker.set_data([float(sd_deg[0])], [float(sd_deg[1])])
        self.done.set_data(np.append(self.x[:index + 1], x_deg), np.append(self.y[:index + 1], y))
        self.trace_marker.set_data([float(x_deg)], [float(y)])
        for a, ax in ((self.done, self.ax_trace), (self.trace_marker, self.ax_trace), (self.marker, self.ax_map)):
            ax.draw_artist(a)
        img = np.asarray(c.buffer_rgba())[:self.height_px, :self.width_px, :3]
        if img.shape[:2] != (self.height_px, self.width_px):      # figsize in inches may round a pixel off
            img = np.pad(img, ((0, self.height_px - img.shape[0]), (0, self.width_px - img.shape[1]), (0, 0)),
                         mode="edge")
        return img.copy()

    def marker_position(self) -> tuple[float, float]:
        """(σ, δ) of the operating point as drawn (the marker artist's data)."""
        x, y = self.marker.get_data()
        return (float(np.asarray(x)[0]), float(np.asarray(y)[0]))
