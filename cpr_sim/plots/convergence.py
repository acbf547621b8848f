"""Figures of the convergence study (:mod:`cpr_sim.validation.convergence`), from its result only.

:func:`figure_convergence` draws one panel per (quantity, refined
parameter): rows stable point / T2a / TL, columns N_f, MuJoCo nodes per
span, time step, ramp rate, Exudyn elements per span. ``kind="values"``:
the quantity against the refinement (the stable point as x − x∞ and
y − y∞), the extrapolated limit as a line with its error band;
``kind="errors"``: |Q − Q∞| on a log scale, the limit's error estimate
dotted (errors below it are not resolved). The default level is marked
with a star in both. Finer levels are always to the right (the time-step
and rate axes run from large to small).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatterSciNotation, LogLocator

from . import COLORS, ENGINE_COLORS

if TYPE_CHECKING:  # pragma: no cover
    from ..validation.convergence import ConvergenceResult, StudyResult

__all__ = ["figure_convergence", "COLUMN_ORDER"]

COLUMN_ORDER = ("modes", "segments_per_span", "timestep_s", "rate_deg_per_s", "elements_per_segment")
_ROW_ORDER = ("stable", "T2a", "T2a_linearised", "TL", "TL_linearised")
_XLABELS = {"modes": "reference: N_f", "segments_per_span": "MuJoCo: nodes per span",
            "timestep_s": "MuJoCo: time step (s)", "rate_deg_per_s": "MuJoCo: ramp rate (deg/s)",
            "elements_per_segment": "Exudyn: elements per span"}
_YLABELS = {"stable": ("EE − limit (mm)", "|EE − limit| (mm)"), "T2a": ("T2a δ (deg)", "|δ − limit| (deg)"),
            "TL": ("TL δ (deg)", "|δ − limit| (deg)"),
            "T2a_linearised": ("T2a δ, linearised (deg)", "|δ − limit| (deg)"),
            "TL_linearised": ("TL δ, linearised (deg)", "|δ − limit| (deg)")}


def _axis(ax, parameter: str, levels) -> None:
    if parameter in ("timestep_s", "rate_deg_per_s"):
        ax.set_xscale("log")
        ax.invert_xaxis()
    ax.set_xticks(list(levels))
    ax.set_xticklabels([f"{v:g}" for v in levels], fontsize=7)
    ax.minorticks_off()


def _values(ax, s: "StudyResult", colour: str) -> None:
    lv = np.array(s.levels)
    ok = np.array([m.ok for m in s.measurements])
    if s.quantity == "stable":
        for c, marker in (("x_mm", "o"), ("y_mm", "s")):
            lim = s.extrapolations[c].limit
            y = np.array([m.values.get(c, np.nan) - lim if m.ok else np.nan for m in s.measurements])
            ax.plot(lv[ok], y[ok], marker=marker, ms=4, color=colour, label=f"{c[0]} − {lim:.3f}",
                    ls="-" if c == "x_mm" else "--")
        centre, band = 0.0, s.limit_error
        dm = s.default_measurement
        for c in ("x_mm", "y_mm"):
            if dm.ok:
                ax.plot([s.default_level], [dm.values[c] - s.extrapolations[c].limit], "*", ms=11, color="k",
                        zorder=5)
        ax.legend(fontsize=6, loc="best")
    else:
        e = s.extrapolations["delta_deg"]
        y = np.array([m.values.get("delta_deg", np.nan) if m.ok else np.nan for m in s.measurements])
        ax.plot(lv[ok], y[ok], "o-", ms=4, color=colour)
        centre, band = e.limit, e.error
        dm = s.default_measurement
        if dm.ok:
            ax.plot([s.default_level], [dm.values["delta_deg"]], "*", ms=11, color="k", zorder=5)
    if np.isfinite(centre) and np.isfinite(band):
        ax.axhline(centre, color=COLORS["text"], lw=0.8)
        ax.axhspan(centre - band, centre + band, color=COLORS["ramp"], alpha=0.4, lw=0)


def _errors(ax, s: "StudyResult", colour: str) -> None:
    lv = np.array(s.levels)
    err = np.array([np.nan if e is None else e for e in s.errors], dtype=float)
    show = np.isfinite(err) & (err > 0)
    ax.plot(lv[show], err[show], "o-", ms=4, color=colour)
    if s.default_error is not None and s.default_error > 0:
        ax.plot([s.default_level], [s.default_error], "*", ms=11, color="k", zorder=5)
    if np.isfinite(s.limit_error) and s.limit_error > 0:
        ax.axhline(s.limit_error, color=COLORS["text"], lw=0.8, ls=":")
    if np.any(show):
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))


def figure_convergence(result: "ConvergenceResult", kind: str = "values") -> Figure | None:
    """The convergence figure of ``result`` (module docstring); None if it holds no study."""
    if kind not in ("values", "errors"):
        raise ValueError(f"kind must be 'values' or 'errors', got {kind!r}")
    cols = sorted(dict.fromkeys((s.parameter, tuple(s.fixed.items())) for s in result.studies),
                  key=lambda c: (COLUMN_ORDER.index(c[0]), c[1]))
    found = list(dict.fromkeys(s.quantity for s in result.studies))
    rows = [q for q in _ROW_ORDER if q in found] + [q for q in found if q not in _ROW_ORDER]
    if not cols or not rows:
        return None
    fig = Figure(figsize=(3.0 * len(cols), 2.4 * len(rows)), constrained_layout=True)
    axes = fig.subplots(len(rows), len(cols), squeeze=False)
    for i, q in enumerate(rows):
        for j, (p, fixed) in enumerate(cols):
            ax = axes[i][j]
            s = result.study(p, q, dict(fixed))
            if s is None:
                ax.set_axis_off()
                continue
            colour = ENGINE_COLORS.get(s.model, "k")
            (_values if kind == "values" else _errors)(ax, s, colour)
            _axis(ax, p, s.levels)
            ax.tick_params(labelsize=7)
            below = [r for r in rows[i + 1:] if result.study(p, r, dict(fixed)) is not None]
            if not below:
                ax.set_xlabel(_XLABELS[p] + "".join(f"\n({k} = {v:g})" for k, v in fixed), fontsize=8)
            if j == 0 or result.study(cols[j - 1][0], q, dict(cols[j - 1][1])) is None:
                labels = _YLABELS.get(q, (f"{q} δ (deg)", f"|{q} δ − limit| (deg)"))
                ax.set_ylabel(labels[0 if kind == "values" else 1], fontsize=8)
            ax.grid(True, lw=0.3, alpha=0.5)
            if kind == "values" and ax.get_yscale() == "linear":
                ax.ticklabel_format(axis="y", useOffset=False)    # absolute values, no '+1.723e2' offset
    title = ("quantity against refinement (line: extrapolated limit, band: its error estimate)" if kind == "values"
             else "error against the extrapolated limit (dotted: the limit's error estimate)")
    fig.suptitle(f"Convergence of every model: {title}; ★ default", fontsize=9)
    return fig
