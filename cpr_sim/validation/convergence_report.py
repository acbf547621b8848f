"""The convergence study as a Markdown report section: summary, one table per study, rate lags, cross-model limits.

Reads a :class:`~cpr_sim.validation.convergence.ConvergenceResult` only (no physics).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from .convergence import ConvergenceResult, StudyResult

__all__ = ["markdown", "fmt", "refined", "QUANTITY_TITLES", "PARAMETER_TITLES"]

QUANTITY_TITLES = {"stable": "stable point: EE position", "T2a": "T2a: fold on a closing ramp",
                   "TL": "TL: out-of-plane buckling on an opening ramp",
                   "T2a_linearised": "T2a: fold on a closing ramp, MuJoCo quasi-static with the linearised test",
                   "TL_linearised": "TL: out-of-plane eigenvalue crossing, MuJoCo quasi-static with the linearised "
                                    "test"}
PARAMETER_TITLES = {"modes": "N_f (modes per strain)", "segments_per_span": "nodes per span",
                    "timestep_s": "time step (s)", "rate_deg_per_s": "ramp rate (deg/s)",
                    "elements_per_segment": "elements per span"}


def _unit(quantity: str) -> str:
    return "mm" if quantity == "stable" else "deg"


def _quantities(result: "ConvergenceResult") -> list[str]:
    """The quantities of ``result``: stable, T2a, TL first, then any other (e.g. another detection method)."""
    found = list(dict.fromkeys(s.quantity for s in result.studies))
    order = ("stable", "T2a", "T2a_linearised", "TL", "TL_linearised")
    return sorted(found, key=lambda q: (order + tuple(found)).index(q))


def fmt(v: float | None, digits: int = 4) -> str:
    """A number for a table: fixed ``digits`` decimals, small ones in exponent form, missing as a dash."""
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "–"
    if v != 0 and abs(v) < 10 ** (-digits + 1):
        return f"{v:.2e}"
    return f"{v:.{digits}f}"


_FIXED_TITLES = {"timestep_s": "dt = {:g} s", "segments_per_span": "{:g} nodes per span", "modes": "N_f = {:g}",
                 "rate_deg_per_s": "{:g} deg/s", "elements_per_segment": "{:g} elements per span"}


def refined(s: "StudyResult") -> str:
    """What a study refines, with the settings it holds fixed at non-default values."""
    fixed = ", ".join(_FIXED_TITLES.get(k, k + " = {:g}").format(v) for k, v in s.fixed.items()
                      if k in _FIXED_TITLES)
    return PARAMETER_TITLES[s.parameter] + (f" at {fixed}" if fixed else "")


def _level(parameter: str, v: float) -> str:
    return f"{v:g}" if parameter in ("timestep_s", "rate_deg_per_s") else f"{int(v)}"


def _target_line(result: "ConvergenceResult", q: str) -> str:
    t = result.targets.get(q)
    if t is None:
        return ""
    if q == "stable":
        q1, q2 = t.sigma_deg + t.delta_deg, t.sigma_deg - t.delta_deg
        return f"q = ({q1:g}, {q2:g}) deg (sigma = {t.sigma_deg:g}, delta = {t.delta_deg:g}) via the default approach"
    return (f"sigma = {t.sigma_deg:g} deg, delta {t.start_delta_deg:.3f} -> {t.end_delta_deg:.3f} deg "
            f"(reference crossing at the default N_f: {t.delta_deg:.3f} deg), {t.steps} static steps, "
            f"MuJoCo at {t.rate_deg_per_s:g} deg/s unless the rate is the refined parameter")


def _limit_text(s: "StudyResult") -> str:
    parts = []
    for c in s.components:
        e = s.extrapolations[c]
        order = "" if e.order is None else (f", observed order {e.order:.2f}" if s.kind == "algebraic"
                                            else f", ratio per level {e.order:.3f}")
        parts.append(f"{c} = {fmt(e.limit)} ± {fmt(e.error)} ({e.method}{order})")
    return "; ".join(parts)


def _study_table(s: "StudyResult") -> list[str]:
    unit = _unit(s.quantity)
    cols = ["x (mm)", "y (mm)"] if s.quantity == "stable" else ["delta (deg)"]
    head = [PARAMETER_TITLES[s.parameter], *cols, f"|error| vs limit ({unit})", "wall (s)", "CPU (s)", "note"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for lv, m, err in zip(s.levels, s.measurements, s.errors):
        mark = " (default)" if lv == s.default_level else ""
        vals = [fmt(m.values.get(c)) for c in s.components] if m.ok else ["–"] * len(s.components)
        note = "" if m.ok else m.message[:120]
        lines.append("| " + " | ".join([_level(s.parameter, lv) + mark, *vals, fmt(err), f"{m.wall_s:.1f}",
                                        f"{m.cpu_s:.1f}", note]) + " |")
    return lines


def _summary(result: "ConvergenceResult") -> list[str]:
    head = ["model", "quantity", "refined", "default", "limit ± estimate", "error of the default",
            "default wall / CPU (s)", "finest wall / CPU (s)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in result.studies:
        lim = ", ".join(fmt(s.extrapolations[c].limit) for c in s.components)
        d, f = s.default_measurement, s.measurements[-1]
        lines.append("| " + " | ".join([
            s.model, s.quantity, refined(s), _level(s.parameter, s.default_level),
            f"{lim} ± {fmt(s.limit_error)} {_unit(s.quantity)}", f"{fmt(s.default_error)} {_unit(s.quantity)}",
            f"{d.wall_s:.1f} / {d.cpu_s:.1f}", f"{f.wall_s:.1f} / {f.cpu_s:.1f}"]) + " |")
    return lines


def _rate_lags(result: "ConvergenceResult") -> list[str]:
    """MuJoCo's dynamic detections against their rate -> 0 limit and the static crossings of the other models."""
    lines: list[str] = []
    for q in ("T2a", "TL"):
        s = result.study("rate_deg_per_s", q)
        if s is None:
            continue
        t = result.targets[q]
        sign = 1.0 if t.end_delta_deg > t.start_delta_deg else -1.0   # "past" along the ramp
        static = {name: result.study(p, qq) for name, p, qq in (("MuJoCo linearised", "segments_per_span",
                                                                   f"{q}_linearised"),
                                                                  ("Exudyn", "elements_per_segment", q),
                                                                  ("reference", "modes", q))}
        static = {k: v.extrapolations["delta_deg"].limit for k, v in static.items() if v is not None}
        head = ["rate (deg/s)", "delta (deg)", "lag past rate -> 0 (deg)",
                *[f"past the {k} limit (deg)" for k in static]]
        lines += [f"**{q}** (MuJoCo {'snap' if q == 'T2a' else 'out-of-plane departure'}; positive = later "
                  f"along the ramp). Rate -> 0 limit: {_limit_text(s)}.", "",
                  "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for lv, m, dev in zip(s.levels, s.measurements, s.deviations or ()):
            if not m.ok:
                lines.append(f"| {lv:g} | – | – |" + " – |" * len(static))
                continue
            v = m.values["delta_deg"]
            lines.append("| " + " | ".join([f"{lv:g}", fmt(v), fmt(None if dev is None else sign * dev),
                                            *[fmt(sign * (v - lim)) for lim in static.values()]]) + " |")
        lines.append("")
    return lines


_COLUMN_TITLES = {"modes": "reference", "segments_per_span": "MuJoCo: nodes", "timestep_s": "MuJoCo: time step",
                  "rate_deg_per_s": "MuJoCo: rate -> 0", "elements_per_segment": "Exudyn"}


def _cross_model(result: "ConvergenceResult") -> list[str]:
    order = list(_COLUMN_TITLES)
    cols = sorted(dict.fromkeys((s.parameter, tuple(s.fixed.items())) for s in result.studies),
                  key=lambda c: (order.index(c[0]), c[1]))
    head = ["quantity"]
    for p, fixed in cols:
        head.append(_COLUMN_TITLES[p] + ("" if not fixed else " (" + ", ".join(f"{k} = {v:g}" for k, v in fixed) + ")"))
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for q in _quantities(result):
        cells = [q]
        for p, fixed in cols:
            s = result.study(p, q, dict(fixed))
            cells.append("–" if s is None else ", ".join(fmt(s.extrapolations[c].limit, 3) for c in s.components)
                         + f" ± {fmt(s.limit_error, 3)}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def markdown(result: "ConvergenceResult") -> str:
    """The report section (Markdown) of ``result``."""
    r = result.robot
    ms = {m.key: m for s in result.studies for m in s.measurements}.values()   # each level once
    wall, cpu = sum(m.wall_s for m in ms) / 60, sum(m.cpu_s for m in ms) / 60
    out = ["# Convergence of the models", "",
           f"Robot {r['name']} ({Path(r['path']).name}), torsion reading `{r['torsion_reading']}`. Command: "
           f"`{result.command}`. {len(ms)} levels: {wall:.0f} min wall and {cpu:.0f} min CPU summed over the levels "
           f"(run over worker processes). cpr_sim {result.versions.get('cpr_sim', '?')}, "
           f"mujoco {result.versions.get('mujoco', '?')}, exudyn {result.versions.get('exudyn', '?')}.", "",
           "One parameter is refined at a time, the others at their defaults. The limit is extrapolated from the "
           "last three levels: Richardson extrapolation with the observed order (Q = Q_inf + C h^p, h = 1/n for "
           "nodes and elements, the time step, the ramp rate), Aitken's delta-squared for N_f (Q = Q_inf + C rho^N, "
           "spectral convergence). Its error estimate is the larger of the correction |Q_inf - Q_finest| and the "
           "change of the limit when the fit moves one level coarser; below the resolution of the solver or "
           "detector (or without monotone convergence) the finest level is the limit and the last change its error. "
           "The stable point's error is the distance in the motion plane (x, y). Wall times were measured on a "
           "shared, loaded machine (CPU times are the process's own).", "",
           "Configurations:", ""]
    out += [f"* {q}: {_target_line(result, q)}" for q in _quantities(result) if q in result.targets]
    out += ["", "## Summary", "", *_summary(result), "",
            "![quantity against refinement](convergence_values.png)", "",
            "![error against the limit](convergence_errors.png)", "",
            "## Limits of every model", "", *_cross_model(result), ""]
    if any(s.parameter == "rate_deg_per_s" for s in result.studies):
        out += ["## MuJoCo's dynamic detection: lag against the ramp rate", "", *_rate_lags(result)]
    out += ["## Every level", ""]
    for s in result.studies:
        out += [f"### {s.model}, {refined(s)}: {QUANTITY_TITLES.get(s.quantity, s.quantity)}", "",
                *_study_table(s), "", f"Limit: {_limit_text(s)}. Error of the default "
                f"({_level(s.parameter, s.default_level)}): {fmt(s.default_error)} {_unit(s.quantity)}.", ""]
    return "\n".join(out) + "\n"
