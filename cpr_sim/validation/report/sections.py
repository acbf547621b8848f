"""The sections of the validation report, each written into a :class:`~.document.Doc` from the records.

Every number shown comes from :mod:`cpr_sim.validation.metrics` (through
:attr:`Results.summary <cpr_sim.validation.report.results.Results.summary>`)
or is a stored value of a record; nothing is recomputed here. Missing
parts are reported as "not run in this case".
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable, Mapping
from typing import Any

from ..metrics import GOALS, PAPER_COUNTS, PAPER_STABLE_EM_MM, PAPER_TABLES, Failure, confusion_counts, failures, \
    region_counts
from ..metrics import verdicts
from ..budget import TERM_NAMES, ErrorBudget
from ..records import Curve, DesignPoint, RampCase, StablePoint, Status, StiffnessStudy, TaskFailure, VideoRender
from .document import Cell, Doc, Table, fmt, fmt_vec, num, sci
from .results import Results

__all__ = ["SECTIONS", "TOC", "NOT_RUN", "report_failures", "write_sections"]

NOT_RUN = "not run in this case"
METRICS = (("e_q_deg", "e_q [deg]"), ("e_p_mm", "e_p [mm]"), ("e_m_mm", "e_m [mm]"))
STATS = (("mean", "Mean"), ("median", "Median"), ("max", "Max"), ("std", "Std"))
#: (anchor, text) of the table of contents, in section order.
TOC = (("provenance", "provenance"), ("parameters", "parameters"), ("maps", "maps"), ("tables", "tables"),
       ("stable", "stable points"), ("confusion", "stability"), ("stiffness", "stiffness"),
       ("design", "design sweep"), ("budget", "error budget"), ("failures", "failures"), ("videos", "videos"), ("notes", "notes"))


def _flatten(d, prefix="") -> list[tuple[str, Any]]:
    out = []
    if isinstance(d, Mapping):
        for k, v in d.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(v, Mapping) and v:
                out.extend(_flatten(v, key))
            else:
                out.append((key, v))
    return out


def _val(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_val(x) for x in v) + "]"
    if v is None:
        return "—"
    return str(v)


def _kv(label: str, value) -> list[Cell]:
    return [Cell(label, "l", header=True), Cell(value, "l")]


# ------------------------------------------------------------------------------------------ 1. provenance
def section_verdict(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    """What passed, first: per goal and engine the measured value, the goal and met / missed in words."""
    doc.h(2, "Verdict", "verdict")
    vs = verdicts(r.summary)
    if not vs:
        doc.p("No goal could be measured: no engine result in this folder (" + NOT_RUN + ").", cls="notrun")
        return
    rows = []
    for v in vs:
        unit = f" {v.unit}" if v.unit else ""
        got = "—" if v.measured is None else v.format(v.measured) + unit
        n = f"{v.n}" + (" (small sample)" if v.small_sample else "")
        rows.append([Cell(v.goal, "l"), Cell(v.engine, "l"), got,
                     f"{'≤' if v.at_most else '≥'} {v.format(v.target)}{unit}", Cell(n, "l"),
                     Cell([("b", v.word.upper())], {True: "ok", False: "miss", None: None}[v.met])])
    met = sum(v.met is True for v in vs)
    missed = sum(v.met is False for v in vs)
    doc.p([("b", f"{met} of {len(vs)} goals met, {missed} missed"),
           f", {len(vs) - met - missed} not measured." if len(vs) - met - missed else "."])
    doc.table(Table([Cell("goal", "l"), Cell("engine", "l"), "measured", "goal", Cell("cases", "l"), "verdict"], rows))
    doc.p("The verdict is written out in words (MET, MISSED, NOT MEASURED); the cell colour repeats it "
          "(green: met, red: missed). Means and rates from fewer than 5 cases are marked 'small sample': "
          "read them as indications, not as statistics. Details, tables and the reasons for every missed goal "
          "follow; provenance and parameters are collapsed below.", cls="context")


def section_provenance(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "1. How this report was made", "provenance")
    m = r.manifest
    rows = [_kv("run command", [("code", m.command if m else "unknown")])]
    if ctx.command:
        rows.append(_kv("report command", [("code", ctx.command)]))
    rows.append(_kv("run date", m.date if m else "unknown"))
    rows.append(_kv("report written", dt.datetime.now().astimezone().isoformat(timespec="seconds")))
    rows.append(_kv("robot", f"{r.robot_name} ({m.robot['path'] if m else '?'})"))
    rows.append(_kv("engines", ", ".join(m.engines if m else ()) or "none"))
    if m:
        ref = m.reference
        rows.append(_kv("reference model", f"variant {ref['variant']}; torsion reading {ref['torsion_reading']} "
                                           f"(primary); paper reading {ref['paper_reading']}"))
    if num(r.wall_time_s) is not None:
        rows.append(_kv("wall time", f"{r.wall_time_s:.1f} s"))
    rows.append(_kv("results directory", [("code", str(r.out_dir))]))
    doc.table(Table([], rows, cls="kv"))
    if m and m.versions:
        doc.h(3, "Library versions")
        doc.table(Table([Cell("library", "l"), Cell("version", "l")],
                        [[Cell(k, "l"), Cell(_val(v), "l")] for k, v in m.versions.items()]))
    case = m.case if m else {}
    doc.h(3, f"Case settings{': ' + str(case['name']) if case else ''}")
    if case:
        doc.table(Table([Cell("setting", "l"), Cell("value", "l")],
                        [[Cell([("code", k)], "l"), Cell(_val(v), "l")] for k, v in _flatten(case)]))
    else:
        doc.p("No case settings recorded in manifest.json.", cls="notrun")


# ------------------------------------------------------------------------------------------ 2. parameters
def section_parameters(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "2. Robot parameters", "parameters")
    params = r.manifest.robot["parameters"] if r.manifest else []
    if not params:
        doc.p("No parameters recorded in manifest.json.", cls="notrun")
        return
    rows, n_ass = [], 0
    for key, value, src in params:
        src = str(src or "")
        assumed = src.strip().lower().startswith("assumed")
        n_ass += assumed
        status = [("flag", "ASSUMED")] if assumed else ("given" if src.strip().lower().startswith("given")
                                                        else "unspecified")
        cls = "assumed l" if assumed else "l"
        rows.append([Cell([("code", str(key))], cls), Cell(_val(value), cls), Cell(status, cls), Cell(src, cls)])
    doc.p(f"{len(params)} parameters, {n_ass} of them assumed (not given by the paper); assumed rows are "
          "highlighted and flagged ASSUMED.")
    doc.table(Table([Cell("parameter", "l"), Cell("value", "l"), Cell("status", "l"), Cell("source", "l")], rows))


# ------------------------------------------------------------------------------------------------ 3. maps
def section_maps(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "3. Detected events on the predicted curves (paper Fig. 9)", "maps")
    if not r.curves:
        doc.p("Predicted curves (reference/curves.json): " + NOT_RUN + ".", cls="notrun")
    if not any(isinstance(c, RampCase) and c.event for c in r.cases):
        doc.p("No engine detected an event (no case files with events): " + NOT_RUN + ".", cls="notrun")
    doc.p("Solid lines: curves predicted by the reference model with the primary torsion reading "
          f"({r.primary_reading}); dashed: the paper reading ({r.paper_reading}). T2a black, TL green. "
          "Markers: each engine's detected event (filled: T2a snap, open: TL out-of-plane departure); the thin "
          "line joins it to the closest predicted point (q_t, p_t; paper Fig. 12). Grey: the ramps.")
    for name in ("js_map", "ws_map"):
        if name in ctx.figures:
            doc.img(name, ctx.figures[name])


# ---------------------------------------------------------------------------------------------- 4. tables
def section_tables(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "4. Errors at the stability limits (paper Tables 1 and 2)", "tables")
    gq = GOALS["e_q_deg"]
    doc.p("e_q = ‖q_exp − q_t‖ (motor angles, deg), e_p = ‖p_exp − p_t‖ (EE position, mm), "
          "e_m = ‖p_exp − p_m‖ (model error, mm; p_m the reference FGSP at q_exp). q_exp is the engine's "
          "critical motor angles: for a linearised event, the linear zero crossing of its stability eigenvalue "
          "between the last stable and the first unstable state (the last stable state alone lies up to a ramp "
          "step early); for a fold, the last state before it. Std is the sample "
          "standard deviation (ddof = 1). The grey columns are the paper's experiment on the prototype: ",
          ("b", "context, not targets"), " — the simulators have no friction, belt elasticity or backlash."
          + f" Goal of this validation: mean e_q ≤ {gq:g}°.")
    for number, curve in ((1, Curve.T2A), (2, Curve.TL)):
        _curve_section(doc, r, number, curve)
    if "curve_errors" in ctx.figures:
        doc.img("curve_errors", ctx.figures["curve_errors"])


#: What a dynamic ramp observes of each curve's instability.
_DYNAMIC_NAME = {Curve.T2A: "kinetic-energy snap", Curve.TL: "out-of-plane displacement threshold"}


def _curve_section(doc: Doc, r: Results, number: int, curve: Curve) -> None:
    doc.h(3, f"Table {number} — {curve} ({'in-plane snap' if curve is Curve.T2A else 'out-of-plane departure'})")
    cases = r.cases_for(curve)
    if not cases:
        doc.p(f"{curve} ramps: {NOT_RUN}.", cls="notrun")
    per = dict(r.summary.tables[curve])
    ran = [e for e in r.engines if e in per]
    doc.table(_stats_table(r, curve, per, ran))
    for e in r.engines:
        if e not in ran:
            doc.p(f"{e} on {curve}: {NOT_RUN}.", cls="notrun")
    # e_q against the paper-reading curve, and against the curve the reference model predicts with the
    # chain stiffness identified from the detailed Exudyn chain
    # and, for an engine whose event is a linearised crossing, its dynamic observation: e_q and lag
    for key, caption, missing, unit in (
            ("e_q_paper_deg", f"{curve}: e_q against the paper-reading curve ({r.paper_reading})",
             f"e_q against the paper-reading {curve} curve: not available in this case.", "e_q [deg]"),
            ("e_q_identified_deg", f"{curve}: e_q against the curve the reference model predicts with the "
                                   "chain stiffness identified from the detailed Exudyn chain (section 7)", None,
             "e_q [deg]"),
            ("e_q_dynamic_deg", f"{curve}: e_q of the dynamic observation ({_DYNAMIC_NAME[curve]}) on the same "
                                "ramps, beside the linearised crossing of the table above", None, "e_q [deg]"),
            ("dynamic_lag_deg", f"{curve}: lag of the dynamic observation past the linearised crossing (motor "
                                "angles along the ramp; > 0: later)", None, "lag [deg]")):
        have = [e for e in ran if per[e].errors[key].n]
        if have:
            doc.table(Table([Cell("", "l")] + [f"{e} {unit}" for e in have],
                            [[Cell(lab, "l", header=True)] + [fmt(getattr(per[e].errors[key], k)) for e in have]
                             for k, lab in STATS]
                            + [[Cell("n", "l", header=True)] + [str(per[e].errors[key].n) for e in have]],
                            caption=caption))
        elif ran and missing:
            doc.p(missing, cls="notrun")
    if cases:
        sub = Doc()
        sub.table(_case_rows_table(cases))
        doc.details(f"{curve}: all {len(cases)} cases", sub)


def _stats_table(r: Results, curve: Curve, per: dict, ran: list[str]) -> Table:
    """Mean / median / max / std of e_q, e_p, e_m per engine beside the paper's experiment."""
    gq = GOALS["e_q_deg"]
    groups, cols = [("", 1)], [Cell("", "l")]
    for e in ran:
        n = max(per[e].errors[m].n for m, _ in METRICS)
        groups.append((f"{e} (n = {n} of {per[e].cases})", 3))
        cols += [lab for _, lab in METRICS]
    pp = PAPER_TABLES[curve.value]
    groups.append((f"paper, experiment (n = {PAPER_COUNTS[curve.value]}) — context", 3))
    cols += [Cell(lab, "paper") for _, lab in METRICS]
    rows = []
    for key, lab in STATS:
        row = [Cell(lab, "l", header=True)]
        for e in ran:
            for m, _ in METRICS:
                v = getattr(per[e].errors[m], key)
                cls = None if m != "e_q_deg" or key != "mean" or v is None else ("ok" if v <= gq else "miss")
                row.append(Cell(fmt(v), cls))
        row += [Cell(fmt(pp[m][key]), "paper") for m, _ in METRICS]
        rows.append(row)
    return Table(cols, rows, groups=groups, caption=f"{curve}: motor-angle, EE-position and model errors per engine")


def _case_cells(c: RampCase | TaskFailure) -> list:
    if isinstance(c, TaskFailure):
        return [Cell(str(c.index), "l"), Cell(str(c.engine), "l"), "—", Cell(str(c.status), "fail l"),
                Cell("—", "l")] + ["—"] * 7 + [fmt(c.wall_s, 1)]
    ev = c.event
    return [Cell(str(c.index), "l"), Cell(c.engine, "l"), fmt(c.sigma_deg, 1),
            Cell(str(c.status), "l" if c.status is Status.EVENT else "fail l"), Cell(ev.kind if ev else "—", "l"),
            fmt_vec(ev.q_critical_deg if ev else None), fmt_vec(c.q_t_deg), fmt_vec(c.predicted_q_deg),
            fmt(c.e_q_deg), fmt(c.e_p_mm), fmt(c.e_m_mm), fmt(c.e_q_paper_deg), fmt(c.wall_s, 1)]


def _case_rows_table(cases: list[RampCase | TaskFailure]) -> Table:
    cols = [Cell("#", "l"), Cell("engine", "l"), "σ [deg]", Cell("status", "l"), Cell("event", "l"),
            "q_exp (crossing) [deg]", "q_t [deg]", "predicted on ramp [deg]", "e_q [deg]", "e_p [mm]", "e_m [mm]",
            "e_q paper [deg]", "wall [s]"]
    return Table(cols, [_case_cells(c) for c in cases])


# --------------------------------------------------------------------------------------- 5. stable points
def section_stable(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "5. Stable-point agreement", "stable")
    gs = GOALS["stable_mm"]
    doc.p("EE position of each engine's settled state vs the reference FGSP at the same motor angles, "
          "|p_engine − p_reference| in mm, over configurations in the stable region. "
          f"For context, the paper's mean model error at stable points far from singularities was "
          f"{PAPER_STABLE_EM_MM} mm (prototype vs model)." + f" Goal of this validation: mean ≤ {gs:g} mm.")
    summ = r.summary.stable_points
    engines = [e for e in r.engines if e in summ]
    if not engines:
        doc.p("Stable-point comparison: " + NOT_RUN + ".", cls="notrun")
        return
    rows = []
    for e in engines:
        s = summ[e]
        mean = s.error.mean
        cls = None if mean is None else ("ok" if mean <= gs else "miss")
        rows.append([Cell(e, "l"), Cell(fmt(mean), cls), fmt(s.error.median), fmt(s.error.max), fmt(s.error.std),
                     str(s.error.n), f"{s.converged} / {s.tested}"])
    rows.append([Cell("paper (experiment) — context", "paper"), Cell(fmt(PAPER_STABLE_EM_MM), "paper")]
                + [Cell("—", "paper")] * 5)
    doc.table(Table([Cell("engine", "l"), "Mean [mm]", "Median [mm]", "Max [mm]", "Std [mm]", "n",
                     "converged / tested"], rows, caption="Stable points: EE position disagreement"))
    for e in r.engines:
        if e not in engines:
            doc.p(f"{e} stable points: {NOT_RUN}.", cls="notrun")
    if "stable_points" in ctx.figures:
        doc.img("stable_points", ctx.figures["stable_points"])
    sub = Doc()
    sub.table(Table([Cell("#", "l"), Cell("engine", "l"), "q [deg]", Cell("converged", "l"), "EE engine [mm]",
                     "EE reference [mm]", "error [mm]", Cell("message", "l")],
                    [_stable_cells(x) for x in r.stable]))
    doc.details(f"All {len(r.stable)} stable-point comparisons", sub)


def _stable_cells(x: StablePoint | TaskFailure) -> list:
    if isinstance(x, TaskFailure):
        return [Cell(str(x.index), "l"), Cell(str(x.engine), "l"), "—", Cell("None", "fail"), "—", "—", "—",
                Cell(x.message, "l")]
    return [Cell(str(x.index), "l"), Cell(x.engine, "l"), fmt_vec(x.q_deg),
            Cell(str(x.converged), None if x.converged else "fail"), fmt_vec(x.ee_engine_m, 1, 1e3),
            fmt_vec(x.ee_reference_m, 1, 1e3), fmt(x.error_mm), Cell(x.message, "l")]


# ------------------------------------------------------------------------------------------- 6. confusion
def section_confusion(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "6. Stability: reference prediction vs engine perturbation", "confusion")
    doc.p("Each configuration is perturbed in the engine; the perturbation decays (stable) or grows "
          "(unstable). Rows: what the reference model says, for each reference variant present (planar, "
          "spatial with the primary torsion reading, spatial with the paper reading). Agreement = fraction of "
          "the decided cases on the diagonal; undetermined/failed cases are counted apart.")
    variants = r.confusion_variants()
    engines = [e for e in r.engines if any(c.engine == e for c in r.confusion)]
    if not variants or not engines:
        doc.p("Stability confusion matrices: " + NOT_RUN + ".", cls="notrun")
        return
    for e in engines:
        doc.h(3, f"{e}")
        mine = [c for c in r.confusion if c.engine == e]
        for v in variants:
            doc.table(_confusion_table(e, v, confusion_counts(mine, v)))
    rows = []
    for e in engines:
        for reg, (n, per) in region_counts([c for c in r.confusion if c.engine == e], variants).items():
            rows.append([Cell(e, "l"), Cell(reg, "l"), str(n)] + [f"{a} / {d}" for a, d in per.values()])
    if rows:
        doc.table(Table([Cell("engine", "l"), Cell("region", "l"), "n"] + [f"agree with {v}" for v in variants],
                        rows, caption="Agreement by region of the map"))
    if "confusion" in ctx.figures:
        doc.img("confusion", ctx.figures["confusion"])


def _confusion_table(engine: str, variant, k) -> Table:
    ag = k.agreement
    cap = (f"{engine} vs reference {variant}: agreement "
           + (f"{100 * ag:.1f} % ({k.agree} of {k.decided})" if ag is not None else "— (none decided)"))
    if k.no_reference:
        cap += f"; {k.no_reference} without a reference label (reference FGSP failed)"
    rows = [[Cell("reference: stable", "l", header=True), Cell(str(k.tp), "ok"),
             Cell(str(k.fp), "miss" if k.fp else None), str(k.stable_undetermined)],
            [Cell("reference: unstable", "l", header=True), Cell(str(k.fn), "miss" if k.fn else None),
             Cell(str(k.tn), "ok"), str(k.unstable_undetermined)]]
    return Table([Cell("", "l"), "engine: perturbation decays", "engine: perturbation grows",
                  "undetermined / failed"], rows, caption=cap)


# ------------------------------------------------------------------------------------------- 7. stiffness
def section_stiffness(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "7. Equivalent stiffness: identified vs Eq. 15", "stiffness")
    st = r.stiffness
    if isinstance(st, TaskFailure):
        doc.p("Equivalent-stiffness identification failed (see Failures): " + st.message, cls="notrun")
        return
    if not isinstance(st, StiffnessStudy) or not st.rows:
        doc.p("Equivalent-stiffness identification: " + NOT_RUN + ".", cls="notrun")
        return
    doc.p("K = diag(K_x, K_y, K_z): in-plane bending, out-of-plane bending, torsion, identified on the detailed "
          "rod-by-rod model vs the readings of the paper's Eq. 15 (values as stored, SI). Ratio = identified / Eq. 15.")
    readings = list(dict.fromkeys(k for row in st.rows for k in row.eq15))
    comps = ("K_x", "K_y", "K_z")
    groups = [("", 2), ("identified", 3)] + [(f"Eq. 15 {rd}", 3) for rd in readings] + \
             [(f"ratio to {rd}", 3) for rd in readings]
    cols = [Cell("chain", "l"), "n_b"] + list(comps) * (1 + 2 * len(readings))
    rows = []
    for row in st.rows:
        cells = [Cell(row.chain, "l"), str(row.n_b)] + [sci(x) for x in row.identified]
        for rd in readings:
            cells += [sci(x) for x in row.eq15.get(rd, (None,) * 3)]
        for rd in readings:
            for a, b in zip(row.identified, row.eq15.get(rd, (None,) * 3)):
                a, b = num(a), num(b)
                cells.append(f"{a / b:.3g}" if a is not None and b not in (None, 0.0) else "—")
        rows.append(cells)
    doc.table(Table(cols, rows, groups=groups, caption="Equivalent-beam stiffness of the chains"))
    if st.notes:
        doc.ul(list(st.notes))


# ----------------------------------------------------------------------------------------- 8. design sweep
def section_design(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "8. Design sweep: TL against the number of spacers (paper Fig. 15)", "design")
    pts = [d for d in r.design if isinstance(d, DesignPoint)]
    if not r.design:
        doc.p("Design sweep (the case's [design_sweep] nb): " + NOT_RUN + ".", cls="notrun")
        return
    sig = pts[0].sigma_deg if pts else -90.0
    doc.p(f"The paper's design conclusion — more spacers per chain remove the out-of-plane buckling TL — checked "
          f"by the detailed models: for each n_b, δ of TL on the opening at σ = {sig:g}° in the reference model "
          f"(the case's reading, {r.primary_reading}, and the paper's literal Eq. 15, {r.paper_reading}, whose "
          "trend is the paper's Fig. 15) and each engine's out-of-plane eigenvalue crossing on a static / "
          "quasi-static ramp from 8° before the reference's TL to 10° past it (where the reference predicts none: "
          "150° to 179.5°, where the clamps meet). Last column: the engines' EE error against the reference at "
          "one stable point with the same n_b.")
    nbs = sorted({d.n_b for d in pts})
    engines = [e for e in r.engines if any(d.engine == e for d in pts)]
    by = {(d.n_b, d.engine): d for d in pts}
    rows = []
    for nb in nbs:
        any_d = next(d for d in pts if d.n_b == nb)
        cells = [str(nb), fmt(any_d.reference_tl_delta_deg) if any_d.reference_tl_delta_deg is not None else "none",
                 fmt(any_d.paper_tl_delta_deg) if any_d.paper_tl_delta_deg is not None else "none"]
        for e in engines:
            d = by.get((nb, e))
            if d is None:
                cells += [Cell("not run", "notrun"), "—", "—"]
                continue
            tl = "failed" if d.status is Status.FAILED else (fmt(d.tl_delta_deg) if d.tl_delta_deg is not None
                                                            else "none")
            agree = {True: ("agrees", "ok"), False: ("disagrees", "miss"), None: ("—", None)}[d.agrees]
            diff = d.tl_difference_deg
            cells += [Cell(tl, None if d.status is not Status.FAILED else "fail"),
                      Cell([("b", agree[0])] + ([f" ({diff:+.2f}°)"] if diff is not None else []), agree[1]),
                      fmt(d.stable_error_mm)]
        rows.append(cells)
    groups = [("", 3)] + [(e, 3) for e in engines]
    cols = ["n_b", f"reference TL δ [deg]", f"paper reading TL δ [deg]"] + \
           ["TL δ [deg]", "with the reference", "stable point [mm]"] * len(engines)
    doc.table(Table(cols, rows, groups=groups, caption=f"TL on the opening at σ = {sig:g}° against n_b"))
    agreed = [d for d in pts if d.agrees is True]
    decided = [d for d in pts if d.agrees is not None]
    diffs = [abs(d.tl_difference_deg) for d in pts if d.tl_difference_deg is not None]
    doc.p([("b", f"{len(agreed)} of {len(decided)}"), " engine runs agree with the reference on whether there is TL"
           + (f"; where both find it, the engines' TL lies within {max(diffs):.2f}° of the reference's "
              f"(mean {sum(diffs) / len(diffs):.2f}°)" if diffs else "") + "."])
    skipped = [(nb, e) for nb in nbs for e in r.engines if e in ("mujoco", "exudyn") and (nb, e) not in by
               and not any(isinstance(x, TaskFailure) and x.args.get("n_b") == nb and x.engine == e
                           for x in r.design)]
    if skipped:
        doc.p("Not run (the case's max_nb): " + ", ".join(f"{e} at n_b = {nb}" for nb, e in skipped) + ".",
              cls="notrun")
    if "design_sweep" in ctx.figures:
        doc.img("design_sweep", ctx.figures["design_sweep"])


# ----------------------------------------------------------------------------------------- 9. error budget
def section_budget(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "9. Error budget: where the reference–engine difference comes from", "budget")
    b: ErrorBudget | None = ctx.budget
    if b is None or not b.columns:
        doc.p("Error budget: " + NOT_RUN + " (no engine results).", cls="notrun")
        return
    doc.p("For each engine, the measured mean difference from the reference (stable points: EE position in mm; "
          "T2a and TL: e_q in deg) beside the parts it splits into, each measured on its own: the reference's "
          "and the engine's discretisation (default against the converged limit, from the convergence study; "
          "MuJoCo's ramps by the linearised test) and the model form (the engine's converged limit against the "
          "reference's: what no refinement removes, the equivalent beam included); |engine − reference| is at "
          "most their sum. δ errors count × √2 as motor angles (an upper estimate); the study measures one "
          "configuration per quantity, the run's mean is over its cases. Beside them (not counted): the "
          "reference with each chain's stiffness identified on the detailed Exudyn chain by end moments, how "
          "far the engines are apart, and for ramps the dynamic observation's lag past the linearised crossing "
          "(the goals use the linearised criterion). 'Unexplained' is what the parts cannot account for even "
          "when they add.", cls=None)
    doc.p(f"Discretisation errors and converged limits from {b.convergence_source}.", cls="context")
    names = list(TERM_NAMES)
    cols = [Cell("quantity", "l"), Cell("engine", "l"), "measured mean", "max", "n"] + names + \
           ["sum of the parts", "unexplained"]
    rows = []
    for c in b.columns:
        unit = f" {c.unit}"
        cells = [Cell(c.quantity, "l"), Cell(c.engine, "l"), fmt(c.measured_mean) + unit if c.measured_mean is not None
                 else "—", fmt(c.measured_max), str(c.n)]
        for n in names:
            t = c.term(n)
            cells.append("n/a" if t is None else ("—" if t.value is None else fmt(t.value)))
        cells += [fmt(c.parts_sum), Cell(fmt(c.unexplained), None if not c.unexplained else "miss")]
        rows.append(cells)
    doc.table(Table(cols, rows, caption="Error budget (mm for stable points, deg for T2a and TL)"))
    sub = Doc()
    sub.ul([[("b", f"{c.quantity}, {c.engine}, {t.name}: "), ("—" if t.value is None else fmt(t.value)),
             f" — {t.source}" + (f" (n = {t.n})" if t.n else "")] for c in b.columns for t in c.terms])
    doc.details("How each part was measured", sub)


# -------------------------------------------------------------------------------------------- 10. failures
def report_failures(r: Results, extra_errors=()) -> list[Failure]:
    """Every result of ``r`` that did not complete (:func:`cpr_sim.validation.metrics.failures`)."""
    stiffness = [r.stiffness] if r.stiffness is not None else []
    return failures([*r.cases, *r.stable, *r.confusion, *stiffness, *r.video_tasks, *r.design],
                    [*r.load_errors, *extra_errors])


def section_failures(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "10. Failures", "failures")
    f = report_failures(r, ctx.errors)
    if not f:
        doc.p("None: every case completed (status “completed” or “event”), every stable point converged and "
              "every perturbation was decided.")
        return
    doc.p(f"{len(f)} case(s) did not complete; they are recorded here, never dropped. (A ramp with status "
          "“no_event” reached its end without a detected event.)")
    doc.table(Table([Cell("file", "l"), Cell("status", "l"), Cell("message", "l")],
                    [[Cell([("code", x.file)], "l"), Cell(str(x.kind), "fail l"),
                      Cell([x.message] + ([("tb", x.traceback)] if x.traceback else []), "l")] for x in f]))
    pm = [(c.file, c.p_m_message) for c in r.cases if isinstance(c, RampCase) and c.p_m_message]
    if pm:
        doc.p("Events without a model error e_m (the reference FGSP at q_exp failed):")
        doc.ul([[("code", a), ": " + b] for a, b in pm])


# ---------------------------------------------------------------------------------------------- 9. videos
def _event_text(e) -> str:
    return f"{e.kind} at t = {e.time_s:.2f} s, q = ({e.q_exp_deg[0]:.2f}, {e.q_exp_deg[1]:.2f}) deg"


def _still_caption(k: int, still: str, v: VideoRender) -> str:
    """Caption of still ``k`` of ``v``: the one recorded with it (time, motor angles, event), else from its name."""
    if k < len(v.still_captions):
        return v.still_captions[k]
    ev = v.events[0] if v.events else None
    if ev is None:
        return f"still {still}"
    if still.endswith("_before.png"):
        return f"at the {ev.kind}: {_event_text(ev)} (last frame before it)"
    if still.endswith("_after.png"):
        return f"after the {ev.kind}: later frame of the same ramp ({still})"
    return f"still {still} ({_event_text(ev)})"


def _video_order(v) -> tuple[int, str]:
    curve = getattr(v, "curve", None)
    return (0 if curve is Curve.T2A else 1 if curve is Curve.TL else 2, str(v.file))


def section_videos(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "11. Videos", "videos")
    shown: set[str] = set()
    if any(isinstance(v, VideoRender) for v in r.video_tasks):
        doc.p("Each video shows MuJoCo's robot from the front (the motion plane) and from the side (the "
              "out-of-plane axis to the right, where TL's buckling shows), both framed to what the robot "
              "occupies over the whole ramp, beside the joint-space map (the reference model's predicted T2a "
              "and TL curves, the ramp, the moving operating point) and the EE's out-of-plane displacement "
              "against the motor angle. Around each detected event the video slows down and a banner names "
              "it; the stills are taken before the event, at the EE's fastest motion and after it.")
    for v in sorted(r.video_tasks, key=_video_order):
        if isinstance(v, TaskFailure):
            doc.p(f"Rendering {v.file} failed (see Failures): {v.message}", cls="notrun")
        elif isinstance(v, VideoRender):
            events = "; ".join(_event_text(e) for e in v.events) or "no event detected"
            name = f"{v.curve} video" if v.curve is not None else "MuJoCo ramp"
            doc.h(3, f"{name}: " + (v.title or v.video))
            doc.video(v.video, f"{name} ({v.frames} frames): {events}")
            text = ["The video is embedded in this page; the file beside it: ", ("a", v.video, v.video), "."]
            if v.slow_motion:
                text.append(" Slow motion: " + "; ".join(v.slow_motion) + ".")
            if v.wall_s is not None:
                text.append(f" Simulated and rendered in {v.wall_s:.0f} s.")
            doc.p(*text)
            shown.add(v.video)
            for k, still in enumerate(v.stills):          # in the order they were taken
                doc.img(still, _still_caption(k, still, v))
                shown.add(still)
    if not r.videos and not r.stills:
        doc.p("Videos: " + NOT_RUN + ".", cls="notrun")
        return
    for name in r.videos:
        if name not in shown:
            doc.video(name, f"video {name}")
    for still in r.stills:
        if still not in shown:
            doc.img(still, f"still: {still}")


# ----------------------------------------------------------------------------------------------- 10. notes
def section_notes(doc: Doc, r: Results, ctx: "ReportContext") -> None:
    doc.h(2, "12. Why we miss the goal where we do", "notes")
    notes = r.summary.notes
    if not notes:
        doc.p("No notes: every goal of this validation is met.", cls="notrun")
    else:
        doc.ul(list(notes))
    doc.p("Paper context: the text of Section 5.2 gives a mean T2a model error of 18.56 mm while Table 1 lists "
          "19.37 mm; the tables above quote Table 1.", cls="context")


# ------------------------------------------------------------------------------------------------- all
class ReportContext:
    """What the sections need besides the records: the report command, figure captions, figure errors."""

    def __init__(self, command: str | None, figures: Mapping[str, str], errors=(), budget: ErrorBudget | None = None):
        self.command = command
        self.figures = dict(figures)
        self.errors = list(errors)
        self.budget = budget


SECTIONS: tuple[Callable[[Doc, Results, ReportContext], None], ...] = (
    section_verdict, section_provenance, section_parameters, section_maps, section_tables, section_stable,
    section_confusion, section_stiffness, section_design, section_budget, section_failures, section_videos,
    section_notes)

#: sections shown collapsed (``<details>``) under their title: long reference material, not results
COLLAPSED = {section_provenance: "1. How this report was made (command, versions, case settings)",
             section_parameters: "2. Robot parameters (given and assumed values)"}


def write_sections(r: Results, ctx: ReportContext) -> Doc:
    """The report body: every section of :data:`SECTIONS` in order, the verdict first."""
    doc = Doc()
    for section in SECTIONS:
        if section in COLLAPSED:
            sub = Doc()
            section(sub, r, ctx)
            doc.details(COLLAPSED[section], sub)
        else:
            section(doc, r, ctx)
    return doc
