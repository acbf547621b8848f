"""Figures of the validation report, drawn from its records only (never recomputes physics).

Every function takes a :class:`~cpr_sim.validation.report.results.Results`
and returns a :class:`matplotlib.figure.Figure` (no pyplot state, no
backend switch), or ``None`` when the results hold nothing to draw (the
report then says "not run in this case").

Colours are the package palette (:data:`cpr_sim.plots.COLORS`, the
paper's Fig. 9): predicted T2a black (Type 2), TL green; the "paper
reading" curves (the literal Eq. 15 torsion) are dashed. Engines get their
own marker and colour (:data:`cpr_sim.plots.ENGINE_COLORS`), used in every
figure; agreement with the reference is blue, disagreement red. Where
engines answer at the same configuration, the first engine's marker is
the largest and the later ones are drawn smaller on top of it
(:func:`engine_marker_size`), so that none hides another. Legends sit below
the panels, never on the data; panels of multi-panel figures are lettered.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from . import COLORS, ENGINE_COLORS, EXTRA_ENGINE_COLORS
from .layout import legend_below, legend_entries, panel_title
from ..validation.metrics import GOALS, agrees
from ..validation.records import Curve, DesignPoint, PerturbedConfiguration, RampCase, StablePoint

if TYPE_CHECKING:  # pragma: no cover
    from ..validation.report.results import Results

__all__ = ["ENGINE_STYLES", "CURVE_COLOURS", "ENGINE_MARKER_SIZES", "engine_style", "engine_marker_size",
           "figure_js_map", "figure_ws_map",
           "figure_curve_errors", "figure_stable_points", "figure_confusion", "figure_design_sweep"]

CURVE_COLOURS = {"T2a": COLORS["T2"], "TL": COLORS["TL"]}
ENGINE_STYLES = {name: dict(color=ENGINE_COLORS[name], marker=m)
                 for name, m in (("mujoco", "o"), ("exudyn", "s"), ("reference", "^"))}
_FALLBACK_STYLES = [dict(color=c, marker=m) for c, m in zip(EXTRA_ENGINE_COLORS, "DvP")]


def engine_style(engine: str, engines: list[str] | None = None) -> dict:
    if engine in ENGINE_STYLES:
        return ENGINE_STYLES[engine]
    others = [e for e in (engines or []) if e not in ENGINE_STYLES]
    k = others.index(engine) if engine in others else 0
    return _FALLBACK_STYLES[k % len(_FALLBACK_STYLES)]


#: Marker areas [pt²] of the 1st, 2nd, 3rd ... engine: each later one fits inside the one before.
ENGINE_MARKER_SIZES = (90.0, 36.0, 14.0, 6.0)


def engine_marker_size(engine: str, engines: list[str]) -> float:
    """Marker area of ``engine``: the earlier in ``engines``, the larger (later engines are drawn on top)."""
    k = engines.index(engine) if engine in engines else len(engines)
    return ENGINE_MARKER_SIZES[min(k, len(ENGINE_MARKER_SIZES) - 1)]


def _engine_order(res: "Results") -> list[str]:
    return list(res.engines)


def _vec(v, n: int) -> np.ndarray | None:
    """``v`` as a finite float vector of length >= n, or None."""
    if v is None:
        return None
    try:
        a = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    if a.size < n or not np.all(np.isfinite(a[:n])):
        return None
    return a


def _curve_xy(points, key: str, scale: float = 1.0) -> np.ndarray:
    """The curve's points (CurvePoints) in order of sigma; NaN rows break the line where sigma samples are missing."""
    rows = []
    for pt in points:
        v = _vec(getattr(pt, key), 2)
        if v is not None:
            rows.append((float(pt.sigma_deg), v[0] * scale, v[1] * scale))
    if not rows:
        return np.zeros((0, 2))
    a = np.array(sorted(rows))
    if len(a) > 2:
        gaps = np.diff(a[:, 0])
        step = np.median(gaps[gaps > 0]) if np.any(gaps > 0) else 0.0
        if step > 0:
            cut = np.where(gaps > 1.5 * step)[0]
            for k in cut[::-1]:
                a = np.insert(a, k + 1, np.nan, axis=0)
    return a[:, 1:3]


def _draw_predicted(ax, res: "Results", key: str, scale: float = 1.0, *, label: bool = True) -> bool:
    """Predicted curves of the primary reading (solid) and of the paper reading (dashed)."""
    drawn = False
    readings = [(res.primary_reading, "-", 1.6, "")]
    if res.paper_reading and res.paper_reading != res.primary_reading:
        readings.append((res.paper_reading, "--", 1.2, f" ({res.paper_reading}, paper reading)"))
    if "identified" in res.curves:
        readings.append(("identified", ":", 1.4, " (identified stiffness)"))
    for reading, ls, lw, suffix in readings:
        for name in Curve:
            xy = _curve_xy(res.curves.points(reading, name), key, scale)
            if len(xy) == 0:
                continue
            ax.plot(xy[:, 0], xy[:, 1], ls, marker=".", ms=2.5, lw=lw, color=CURVE_COLOURS[name.value],
                    label=(f"predicted {name}{suffix}" if label else None), zorder=2)
            drawn = True
    return drawn


def _finish(ax, space: str):
    if space == "js":
        ax.set_xlabel("$q_{a1}$ [deg]")
        ax.set_ylabel("$q_{a2}$ [deg]")
    else:
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.plot([0], [0], "k+", ms=9, zorder=1)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3, alpha=0.5)


def _ramp_cases(res: "Results") -> list[RampCase]:
    return [c for c in res.cases if isinstance(c, RampCase)]


def _event_points(res: "Results", space: str):
    """Per (curve, engine): arrays of detected points and their predicted partners (q_t / p_t)."""
    # joint space: the engine's critical angles (its eigenvalue crossing where it has one), as e_q measures them
    key_exp, key_t, scale = ("q_critical_deg", "q_t_deg", 1.0) if space == "js" else ("p_exp_m", "p_t_m", 1e3)
    out = {}
    for c in _ramp_cases(res):
        e = _vec(getattr(c.event, key_exp), 2) if c.event is not None else None
        if e is None:
            continue
        t = _vec(getattr(c, key_t), 2)
        out.setdefault((c.curve.value, c.engine), []).append((e[:2] * scale, None if t is None else t[:2] * scale))
    return out


def _draw_ramps(ax, res: "Results") -> None:
    """The ramps (faint) so that a missing event still shows where it was looked for."""
    for c in _ramp_cases(res):
        if c.ramp is None:  # no ramp planned (the reference predicts no curve point there)
            continue
        a, b = _vec(c.ramp["start_deg"], 2), _vec(c.ramp["end_deg"], 2)
        if a is not None and b is not None:
            ax.plot([a[0], b[0]], [a[1], b[1]], "-", lw=0.5, color=COLORS["ramp"], zorder=1)


def _map_figure(res: "Results", space: str) -> Figure | None:
    pts = _event_points(res, space)
    fig = Figure(figsize=(7.0, 7.6), layout="constrained")
    ax = fig.subplots()
    drawn = _draw_predicted(ax, res, "q_deg" if space == "js" else "p_m", 1.0 if space == "js" else 1e3)
    if space == "js":
        _draw_ramps(ax, res)
    if not drawn and not pts:
        return None
    order = _engine_order(res)
    for (curve, engine), items in sorted(pts.items(), key=lambda kv: (kv[0][0], -engine_marker_size(kv[0][1], order))):
        st = engine_style(engine, res.engines)
        e = np.array([i[0] for i in items])
        for ee, tt in items:
            if tt is not None:
                ax.plot([ee[0], tt[0]], [ee[1], tt[1]], "-", lw=0.7, color=st["color"], alpha=0.6, zorder=3)
        face = st["color"] if curve == "T2a" else "white"
        size = engine_marker_size(engine, order)
        ax.scatter(e[:, 0], e[:, 1], marker=st["marker"], s=size, facecolors=face, edgecolors=st["color"],
                   linewidths=1.2, zorder=4 + 1.0 / size,
                   label=f"{engine}: {'$q_{exp}$' if space == 'js' else '$p_{exp}$'} at {curve}")
    _finish(ax, space)
    ax.set_title("Joint space: predicted curves and detected events" if space == "js"
                 else "Workspace: predicted curves and EE at the events")
    legend_below(fig, legend_entries([ax]), ncol=2)
    return fig


def figure_js_map(res: "Results") -> Figure | None:
    """Paper Fig. 9 (JS): predicted T2a/TL with each engine's q_exp (filled: T2a, open: TL), lines to q_t."""
    return _map_figure(res, "js")


def figure_ws_map(res: "Results") -> Figure | None:
    """Paper Fig. 9 (WS): the predicted curves' EE positions with each engine's p_exp, lines to p_t."""
    return _map_figure(res, "ws")


def figure_curve_errors(res: "Results") -> Figure | None:
    """e_q, e_p and e_m along each curve (against the curve parameter sigma), per engine; panels (a)-(c)."""
    metrics = (("e_q_deg", "$e_q$ [deg]"), ("e_p_mm", "$e_p$ [mm]"), ("e_m_mm", "$e_m$ [mm]"))
    have = [c for c in _ramp_cases(res) if any(getattr(c, m) is not None for m, _ in metrics)]
    if not have:
        return None
    fig = Figure(figsize=(11.5, 4.0), layout="constrained")
    axes = fig.subplots(1, 3)
    goal = GOALS["e_q_deg"]
    order = _engine_order(res)
    for k, (ax, (m, lab)) in enumerate(zip(axes, metrics)):
        for curve, fill in ((Curve.T2A, True), (Curve.TL, False)):
            for engine in res.engines_in_cases():
                rows = [(c.sigma_deg, getattr(c, m)) for c in have
                        if c.curve is curve and c.engine == engine and getattr(c, m) is not None]
                if not rows:
                    continue
                a = np.array(rows, dtype=float)
                st = engine_style(engine, res.engines)
                size = engine_marker_size(engine, order)
                ax.scatter(a[:, 0], a[:, 1], marker=st["marker"], s=size, edgecolors=st["color"],
                           facecolors=st["color"] if fill else "white", zorder=3 + 1.0 / size,
                           label=f"{engine} {curve}")
        if m == "e_q_deg":
            ax.axhline(goal, color=COLORS["goal"], lw=0.8, ls=":", label=f"goal {goal:g}°")
        ax.set_xlabel("curve parameter σ [deg]")
        ax.set_ylabel(lab)
        ax.set_ylim(bottom=0)
        ax.grid(True, lw=0.3, alpha=0.5)
        panel_title(ax, k, lab.split(" [")[0], fontsize=10)
    legend_below(fig, legend_entries(axes))
    fig.suptitle("Errors per configuration along the curves (filled: T2a, open: TL)", fontsize=10)
    return fig


def _stable_panel(ax, res: "Results", engine: str, vmax: float, *, label: bool):
    """One engine's stable points on ``ax``; returns the colour-mapped scatter (or None)."""
    _draw_predicted(ax, res, "q_deg", label=label)
    good, bad = [], []
    for s in res.stable:
        if s.engine != engine or not isinstance(s, StablePoint):
            continue
        q = _vec(s.q_deg, 2)
        if q is None:
            continue
        (good if s.error_mm is not None and s.converged else bad).append((q[0], q[1], s.error_mm))
    sc = None
    if good:
        a = np.array([g[:2] for g in good])
        sc = ax.scatter(a[:, 0], a[:, 1], c=[g[2] for g in good], cmap="viridis", vmin=0, vmax=vmax, s=40,
                        edgecolors="k", linewidths=0.4, zorder=4)
    if bad:
        a = np.array([b[:2] for b in bad])
        ax.scatter(a[:, 0], a[:, 1], marker="x", color=COLORS["disagree"], s=40, zorder=5, label="not converged")
    _finish(ax, "js")
    return sc


def figure_stable_points(res: "Results") -> Figure | None:
    """JS map of the stable points, coloured by the EE disagreement |p_engine - p_reference| [mm], one panel per
    engine ((a), (b), ...), one colour bar, the legend below."""
    found = {s.engine or "?" for s in res.stable}
    engines = [e for e in res.engines if e in found] + sorted(found - set(res.engines))
    if not engines:
        return None
    fig = Figure(figsize=(5.0 * len(engines) + 1.2, 5.6), layout="constrained")
    axes = fig.subplots(1, len(engines), squeeze=False)
    errs = [s.error_mm for s in res.stable if isinstance(s, StablePoint) and s.error_mm is not None]
    vmax = max(errs) if errs else 1.0
    vmax = vmax if vmax > 0 else 1.0
    sc = None
    for k, (ax, engine) in enumerate(zip(axes[0], engines)):
        panel = _stable_panel(ax, res, engine, vmax, label=k == 0)
        panel_title(ax, k, f"{engine}: stable-point EE error", fontsize=10)
        sc = panel if panel is not None else sc
    if sc is not None:
        fig.colorbar(sc, ax=list(axes[0]), label="|p_engine − p_reference| [mm]", shrink=0.85)
    legend_below(fig, legend_entries(axes[0]), ncol=2)
    return fig


def _agreement(c: PerturbedConfiguration, variant) -> tuple[str, str]:
    ok = agrees(c, variant)
    if ok is None:
        return COLORS["undetermined"], "undetermined / failed"
    return (COLORS["agree"], "agree") if ok else (COLORS["disagree"], "disagree")


def figure_confusion(res: "Results") -> Figure | None:
    """JS scatter of the perturbed configurations, one panel per reference variant ((a), (b), ...).

    Colour says agreement with that variant's label; the marker says the
    engine: the first engine a large ring, later ones smaller filled markers
    inside it (:func:`engine_marker_size`), so that engines answering at the
    same configuration are all visible. One legend below: engines, then colours.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    variants = res.confusion_variants()
    if not variants:
        return None
    fig = Figure(figsize=(5.0 * len(variants), 5.6), layout="constrained")
    axes = fig.subplots(1, len(variants), squeeze=False)
    order = _engine_order(res)
    engines_seen, colours_seen = {}, {}
    for k, (ax, var) in enumerate(zip(axes[0], variants)):
        _draw_predicted(ax, res, "q_deg", label=False)
        drawn = False
        for c in res.confusion:
            if not isinstance(c, PerturbedConfiguration) or _vec(c.q_deg, 2) is None:
                continue
            st = engine_style(c.engine, res.engines)
            col, lab = _agreement(c, var)
            size = engine_marker_size(c.engine, order)
            ring = size == ENGINE_MARKER_SIZES[0]
            size *= 1.8 if ring else 0.9        # a wider ring: room for the filled markers inside
            ax.scatter([c.q_deg[0]], [c.q_deg[1]], marker=st["marker"], s=size, facecolors="none" if ring else col,
                       edgecolors=col if ring else "k", linewidths=2.0 if ring else 0.4, zorder=4 + 1.0 / size)
            engines_seen[c.engine] = Line2D([], [], ls="", marker=st["marker"], ms=np.sqrt(size) * 0.8,
                                            mfc="none" if ring else "0.5", mec="k", mew=1.5 if ring else 0.4)
            colours_seen[lab] = Patch(color=col)
            drawn = True
        _finish(ax, "js")
        panel_title(ax, k, f"reference variant: {var}", fontsize=10)
        if not drawn:
            ax.text(0.5, 0.5, "no confusion cases in this run", transform=ax.transAxes, ha="center",
                    color=COLORS["text"])
    shades = ("agree", "disagree", "undetermined / failed")
    entries = {**{e: engines_seen[e] for e in sorted(engines_seen, key=lambda e: engine_marker_size(e, order),
                                                     reverse=True)},
               **{lab: colours_seen[lab] for lab in shades if lab in colours_seen}}
    legend_below(fig, entries)
    fig.suptitle("Stability: engine perturbation response vs the reference model", fontsize=10)
    return fig


def figure_design_sweep(res: "Results") -> Figure | None:
    """TL on the case's opening against the number of spacers n_b (paper Fig. 15's trend), and the stable points.

    (a) delta of TL: the reference model with the case's reading (solid) and the paper's literal Eq. 15
    (dashed, the trend of the paper's Fig. 15), each engine's eigenvalue crossing (markers); an n_b where a
    model finds no TL below 179.5 deg is drawn as an open marker on the "none" line above the axis' data.
    (b) the engines' stable-point EE error against the reference at each n_b (mm).
    """
    pts = [d for d in res.design if isinstance(d, DesignPoint)]
    if not pts:
        return None
    order = [e for e in _engine_order(res) if any(d.engine == e for d in pts)]
    nbs = sorted({d.n_b for d in pts})
    none_y = 182.0
    fig = Figure(figsize=(10.5, 4.6), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    ref = {d.n_b: d.reference_tl_delta_deg for d in pts}
    paper = {d.n_b: d.paper_tl_delta_deg for d in pts}
    for values, style, label in ((ref, "-", f"reference ({res.primary_reading or 'primary reading'})"),
                                 (paper, "--", f"reference ({res.paper_reading or 'paper reading'}, paper Fig. 15)")):
        xs = [n for n in nbs if values.get(n) is not None]
        ax.plot(xs, [values[n] for n in xs], style, color=COLORS["TL"], lw=1.6, label=label)
        gone = [n for n in nbs if values.get(n) is None]
        if gone:
            ax.plot(gone, [none_y] * len(gone), "x" if style == "-" else "+", color=COLORS["TL"], ms=9, mew=1.6,
                    ls="none", label=f"{label.split(' (')[0]} ({'case' if style == '-' else 'paper'}): no TL")
    for k, e in enumerate(order):
        st = engine_style(e, order)
        got = [d for d in pts if d.engine == e and d.tl_delta_deg is not None]
        none = [d for d in pts if d.engine == e and d.tl_delta_deg is None and d.status.value == "no_event"]
        size = engine_marker_size(e, order)
        ax.scatter([d.n_b for d in got], [d.tl_delta_deg for d in got], s=size, marker=st["marker"],
                   color=st["color"], zorder=3 + k, label=f"{e}: eigenvalue crossing")
        if none:
            ax.scatter([d.n_b for d in none], [none_y] * len(none), s=size, marker=st["marker"], facecolors="none",
                       edgecolors=st["color"], zorder=3 + k, label=f"{e}: no crossing up to 179.5°")
        errs = [d for d in pts if d.engine == e and d.stable_error_mm is not None]
        bx.plot([d.n_b for d in errs], [d.stable_error_mm for d in errs], marker=st["marker"], color=st["color"],
                ms=6 - k, label=e)
    ax.axhline(180.0, color="0.6", lw=0.8, ls=":")
    ax.text(0.01, none_y, "none", transform=ax.get_yaxis_transform(), va="center", fontsize=8, color="0.3")
    for a in (ax, bx):
        a.set_xscale("log")
        a.set_xticks(nbs)
        a.set_xticklabels([str(n) for n in nbs])
        a.minorticks_off()
        a.set_xlabel("spacers per chain n_b")
        a.grid(alpha=0.3)
    sig = pts[0].sigma_deg
    ax.set_ylabel(f"δ of TL at σ = {sig:g}° [deg]")
    panel_title(ax, 0, f"TL on the opening at σ = {sig:g}° against n_b", fontsize=10)
    bx.set_ylabel("stable-point |p_engine − p_reference| [mm]")
    bx.set_ylim(bottom=0.0)
    q = next((d.stable_q_deg for d in pts if d.stable_q_deg is not None), None)
    panel_title(bx, 1, "stable point" + ("" if q is None else f" q = ({q[0]:g}, {q[1]:g})°"), fontsize=10)
    legend_below(fig, legend_entries([ax]), ncol=3)
    return fig
