"""The cross-model validation report: one self-contained HTML page, the same in Markdown, CSVs.

:func:`write_report` reads the cached results of a validation run (the
directory written by the runner: ``manifest.json``, ``reference/curves.json``,
``cases/``, ``stable/``, ``confusion/``, optional ``stiffness.json``,
``summary.json``, optional ``videos/``) and writes ``report.html``,
``report.md``, ``figures/*.png`` and ``t2a_cases.csv``, ``tl_cases.csv``,
``stable_points.csv``, ``confusion.csv`` into the same directory. It never
recomputes physics: everything shown is read from those files; only summary
statistics missing from ``summary.json`` are recomputed from the per-case
files (and the page says so).

The HTML page has no external resources and needs no JavaScript: images are
base64 PNG data URIs, the CSS is inline. Missing parts (an engine not run,
no stiffness file, no confusion cases ...) are reported as "not run in this
case"; failures are listed, never dropped; unreadable result files are
listed as failures too.

The paper's experimental numbers (Tables 1 and 2, the 12.81 mm stable-point
model error) are shown beside ours as context, not as targets: the
simulators have no friction, belt elasticity or backlash.
"""

from __future__ import annotations

import base64
import csv
import datetime as _dt
import html
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Results", "load_results", "write_report", "PAPER_TABLES", "PAPER_STABLE_EM_MM", "OK_STATUSES"]

#: The paper's experimental statistics (Table 1: T2a, Table 2: TL): e_q [deg], e_p [mm], e_m [mm].
PAPER_TABLES = {
    "T2a": {"mean": (2.68, 23.13, 19.37), "median": (2.78, 17.04, 16.46), "max": (6.56, 67.53, 45.50),
            "std": (1.59, 14.28, 10.63), "n": 38},
    "TL": {"mean": (4.17, 27.86, 20.59), "median": (3.99, 26.75, 19.50), "max": (8.03, 44.77, 31.52),
           "std": (1.98, 8.44, 5.89), "n": 22},
}
#: The paper's mean model error at stable points far from singularities (Section 5.4), mm.
PAPER_STABLE_EM_MM = 12.81
#: Case statuses that are not failures.
OK_STATUSES = ("completed", "event")
CURVES = ("T2a", "TL")
METRICS = (("e_q_deg", "e_q [deg]"), ("e_p_mm", "e_p [mm]"), ("e_m_mm", "e_m [mm]"))
STATS = (("mean", "Mean"), ("median", "Median"), ("max", "Max"), ("std", "Std"))
NOT_RUN = "not run in this case"


# --------------------------------------------------------------------------------------------------- loading
@dataclass
class Results:
    """The parsed results of one validation run (plain JSON dictionaries, as written by the runner)."""

    out_dir: Path
    manifest: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)
    cases: list = field(default_factory=list)          # each dict gets "_file": relative path
    stable: list = field(default_factory=list)
    confusion: list = field(default_factory=list)
    stiffness: dict | None = None
    summary: dict = field(default_factory=dict)
    videos: list = field(default_factory=list)         # relative paths (str) of videos/*.mp4
    stills: list = field(default_factory=list)         # relative paths (str) of videos/*.png
    video_tasks: list = field(default_factory=list)    # videos/*.json (render task records), if any
    load_errors: list = field(default_factory=list)    # (relative path, message)

    # -- derived views
    @property
    def robot_name(self) -> str:
        return str((self.manifest.get("robot") or {}).get("name") or "unknown robot")

    @property
    def reference(self) -> dict:
        return self.manifest.get("reference") or {}

    @property
    def primary_reading(self) -> str | None:
        r = self.reference.get("torsion_reading")
        if r:
            return r
        return next(iter(self.curves), None)

    @property
    def paper_reading(self) -> str | None:
        return self.reference.get("paper_reading")

    @property
    def engines(self) -> list[str]:
        """Engines the run was asked for (manifest), then any others found in the case files."""
        out = list(self.manifest.get("engines") or [])
        for e in self.engines_in_cases() + sorted({s.get("engine") for s in self.stable + self.confusion
                                                    if s.get("engine")}):
            if e not in out:
                out.append(e)
        return out

    def engines_in_cases(self) -> list[str]:
        return sorted({c.get("engine") for c in self.cases if c.get("engine")})

    def cases_for(self, curve: str, engine: str | None = None) -> list[dict]:
        return [c for c in self.cases if c.get("curve") == curve and (engine is None or c.get("engine") == engine)]

    def confusion_variants(self) -> list[str]:
        order = ["planar", "spatial", "spatial_paper"]
        found = {k for c in self.confusion for k in (c.get("reference_stable") or {})}
        return [v for v in order if v in found] + sorted(found - set(order))


def _read_json(path: Path, rel: str, errors: list):
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        errors.append((rel, f"unreadable result file: {exc}"))
        return None


def _read_dir(out_dir: Path, sub: str, errors: list) -> list[dict]:
    rows = []
    d = out_dir / sub
    if not d.is_dir():
        return rows
    for p in sorted(d.glob("*.json")):
        rel = f"{sub}/{p.name}"
        v = _read_json(p, rel, errors)
        if isinstance(v, dict):
            v["_file"] = rel
            rows.append(v)
        elif v is not None:
            errors.append((rel, "result file is not a JSON object"))
    return rows


def _case_key(c: dict):
    return (CURVES.index(c["curve"]) if c.get("curve") in CURVES else 9, str(c.get("curve")),
            c.get("index") if isinstance(c.get("index"), int) else 10**9, str(c.get("engine")), c["_file"])


def load_results(out_dir: str | Path) -> Results:
    """Parse the results directory ``out_dir`` (see the module docstring); missing parts stay empty."""
    out_dir = Path(out_dir)
    errors: list = []
    r = Results(out_dir=out_dir)
    r.manifest = _read_json(out_dir / "manifest.json", "manifest.json", errors) or {}
    r.curves = _read_json(out_dir / "reference" / "curves.json", "reference/curves.json", errors) or {}
    r.summary = _read_json(out_dir / "summary.json", "summary.json", errors) or {}
    r.stiffness = _read_json(out_dir / "stiffness.json", "stiffness.json", errors)
    if r.stiffness is not None and not isinstance(r.stiffness, dict):
        errors.append(("stiffness.json", "not a JSON object"))
        r.stiffness = None
    r.cases = sorted(_read_dir(out_dir, "cases", errors), key=_case_key)
    r.stable = sorted(_read_dir(out_dir, "stable", errors),
                      key=lambda s: (str(s.get("engine")), s.get("index") if isinstance(s.get("index"), int) else 0))
    r.confusion = sorted(_read_dir(out_dir, "confusion", errors),
                         key=lambda s: (str(s.get("engine")),
                                        s.get("index") if isinstance(s.get("index"), int) else 0))
    vd = out_dir / "videos"
    if vd.is_dir():
        r.videos = sorted(p.relative_to(out_dir).as_posix() for p in vd.rglob("*.mp4"))
        r.stills = sorted(p.relative_to(out_dir).as_posix() for p in vd.rglob("*.png"))
        r.video_tasks = _read_dir(out_dir, "videos", errors)
        for v in r.video_tasks:  # stills a render task lists elsewhere in out_dir
            for s in v.get("stills") or []:
                s = str(s)
                if s not in r.stills and s.endswith(".png") and (out_dir / s).is_file():
                    r.stills.append(s)
    r.load_errors = errors
    return r


# --------------------------------------------------------------------------------------------- statistics
def _num(v) -> float | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


def stats(values) -> dict:
    """mean / median / max / std (sample, ddof=1; 0 for one value) / n of the finite numbers in ``values``.

    The same definition as :func:`cpr_sim.validation.metrics.stats` (the paper does not say which std).
    """
    a = np.array([x for x in (_num(v) for v in values) if x is not None], dtype=float)
    if a.size == 0:
        return {"mean": None, "median": None, "max": None, "std": None, "n": 0}
    return {"mean": float(a.mean()), "median": float(np.median(a)), "max": float(a.max()),
            "std": float(a.std(ddof=1)) if a.size > 1 else 0.0, "n": int(a.size)}


def _fmt(v, digits: int = 2) -> str:
    x = _num(v)
    if x is None:
        return "—"
    return f"{x:.{digits}f}"


def _fmt_vec(v, digits: int = 2, scale: float = 1.0) -> str:
    if not isinstance(v, (list, tuple)) or not v:
        return "—"
    parts = [_fmt(x * scale if _num(x) is not None else None, digits) for x in v]
    return "(" + ", ".join(parts) + ")"


# ------------------------------------------------------------------ a tiny document model, rendered twice
@dataclass
class Cell:
    text: Any                  # str or list of inlines
    cls: str | None = None
    span: int = 1
    header: bool = False


@dataclass
class Table:
    columns: list              # list of str/Cell (the last header row)
    rows: list                 # list of list of str/Cell
    groups: list | None = None  # optional first header row: list of (label, span)
    caption: str | None = None
    cls: str | None = None


# inlines: plain str, ("code", s), ("b", s), ("a", text, href), ("flag", s), ("em", s)
def _h_inl(x) -> str:
    if isinstance(x, str):
        return html.escape(x)
    if isinstance(x, list):
        return "".join(_h_inl(i) for i in x)
    kind = x[0]
    if kind == "code":
        return f"<code>{html.escape(x[1])}</code>"
    if kind == "b":
        return f"<strong>{html.escape(x[1])}</strong>"
    if kind == "em":
        return f"<em>{html.escape(x[1])}</em>"
    if kind == "flag":
        return f'<span class="flag">{html.escape(x[1])}</span>'
    if kind == "a":
        return f'<a href="{html.escape(x[2], quote=True)}">{html.escape(x[1])}</a>'
    if kind == "tb":
        return f"<details><summary>traceback</summary><pre>{html.escape(x[1])}</pre></details>"
    raise ValueError(kind)


def _md_esc(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _m_inl(x) -> str:
    if isinstance(x, str):
        return _md_esc(x)
    if isinstance(x, list):
        return "".join(_m_inl(i) for i in x)
    kind = x[0]
    if kind == "code":
        return "`" + x[1].replace("`", "'").replace("\n", " ") + "`"
    if kind in ("b", "flag"):
        return f"**{_md_esc(x[1])}**"
    if kind == "em":
        return f"*{_md_esc(x[1])}*"
    if kind == "a":
        return f"[{_md_esc(x[1])}]({x[2]})"
    if kind == "tb":
        return " (traceback in report.html)"
    raise ValueError(kind)


def _cell(c) -> Cell:
    return c if isinstance(c, Cell) else Cell(c)


class Doc:
    """Blocks rendered both to HTML and to Markdown, so that the two reports say the same."""

    def __init__(self):
        self.blocks: list = []

    def h(self, level: int, text: str, anchor: str | None = None):
        self.blocks.append(("h", level, text, anchor))

    def p(self, *inlines, cls: str | None = None):
        self.blocks.append(("p", list(inlines), cls))

    def ul(self, items: list):
        self.blocks.append(("ul", items))

    def table(self, t: Table):
        self.blocks.append(("table", t))

    def img(self, name: str, caption: str):
        self.blocks.append(("img", name, caption))

    def pre(self, text: str):
        self.blocks.append(("pre", text))

    def details(self, summary: str, doc: "Doc"):
        self.blocks.append(("details", summary, doc))

    # -- HTML
    def to_html(self, images: dict[str, bytes], stills: dict[str, bytes]) -> str:
        out = []
        for b in self.blocks:
            k = b[0]
            if k == "h":
                _, lvl, text, anchor = b
                a = f' id="{anchor}"' if anchor else ""
                out.append(f"<h{lvl}{a}>{html.escape(text)}</h{lvl}>")
            elif k == "p":
                cls = f' class="{b[2]}"' if b[2] else ""
                out.append(f"<p{cls}>{_h_inl(b[1])}</p>")
            elif k == "ul":
                out.append("<ul>" + "".join(f"<li>{_h_inl(i)}</li>" for i in b[1]) + "</ul>")
            elif k == "pre":
                out.append(f"<pre>{html.escape(b[1])}</pre>")
            elif k == "img":
                _, name, cap = b
                data = images.get(name) if name in images else stills.get(name)
                if data is None:
                    continue
                uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
                out.append(f'<figure><img src="{uri}" alt="{html.escape(cap, quote=True)}">'
                           f"<figcaption>{html.escape(cap)}</figcaption></figure>")
            elif k == "details":
                out.append(f"<details><summary>{html.escape(b[1])}</summary>{b[2].to_html(images, stills)}"
                           "</details>")
            elif k == "table":
                out.append(_table_html(b[1]))
        return "\n".join(out)

    # -- Markdown
    def to_md(self, image_paths: dict[str, str]) -> str:
        out = []
        for b in self.blocks:
            k = b[0]
            if k == "h":
                out.append("#" * b[1] + " " + b[2])
            elif k == "p":
                out.append(_m_inl(b[1]))
            elif k == "ul":
                out.append("\n".join("- " + _m_inl(i) for i in b[1]))
            elif k == "pre":
                out.append("```\n" + b[1] + "\n```")
            elif k == "img":
                _, name, cap = b
                if name in image_paths:
                    out.append(f"![{_md_esc(cap)}]({image_paths[name]})\n\n*{_md_esc(cap)}*")
            elif k == "details":
                out.append(f"**{b[1]}**\n\n" + b[2].to_md(image_paths))
            elif k == "table":
                out.append(_table_md(b[1]))
        return "\n\n".join(out) + "\n"


def _cls(c: str | None) -> str:
    return f' class="{c}"' if c else ""


def _table_html(t: Table) -> str:
    cls = f' class="{t.cls}"' if t.cls else ""
    s = [f"<table{cls}>"]
    if t.caption:
        s.append(f"<caption>{html.escape(t.caption)}</caption>")
    s.append("<thead>")
    if t.groups:
        s.append("<tr>" + "".join(
            f'<th colspan="{span}" class="group">{html.escape(lab)}</th>' if span > 1 else
            f'<th class="group">{html.escape(lab)}</th>' for lab, span in t.groups) + "</tr>")
    if t.columns:
        s.append("<tr>" + "".join(f"<th{_cls(_cell(c).cls)}>{_h_inl(_cell(c).text)}</th>" for c in t.columns)
                 + "</tr>")
    s.append("</thead><tbody>")
    for row in t.rows:
        tds = []
        for c in row:
            c = _cell(c)
            tag = "th" if c.header else "td"
            attrs = (f' class="{c.cls}"' if c.cls else "") + (f' colspan="{c.span}"' if c.span > 1 else "")
            tds.append(f"<{tag}{attrs}>{_h_inl(c.text)}</{tag}>")
        rcls = ' class="assumed"' if any("assumed" in (_cell(c).cls or "").split() for c in row) else ""
        s.append(f"<tr{rcls}>" + "".join(tds) + "</tr>")
    s.append("</tbody></table>")
    return "".join(s)


def _table_md(t: Table) -> str:
    cols = [_m_inl(_cell(c).text) for c in t.columns]
    if not cols:  # Markdown needs a header row
        cols = [" "] * max((sum(_cell(c).span for c in row) for row in t.rows), default=1)
    if t.groups:  # flatten the group row into the column names
        names, k = [], 0
        for lab, span in t.groups:
            for _ in range(span):
                if k < len(cols):
                    names.append(f"{lab} {cols[k]}".strip() if lab else cols[k])
                k += 1
        cols = names + cols[len(names):]
    lines = []
    if t.caption:
        lines.append(f"*{_md_esc(t.caption)}*\n")
    lines.append("| " + " | ".join(cols) + " |")
    lines.append("|" + "|".join(["---"] * len(cols)) + "|")
    for row in t.rows:
        cells = []
        for c in row:
            c = _cell(c)
            cells.extend([_m_inl(c.text)] + [""] * (c.span - 1))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------ CSS
_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;max-width:1180px;
margin:0 auto;padding:1em 2em;color:#222;line-height:1.4}
h1{font-size:1.6em;border-bottom:3px solid #1f4e9c;padding-bottom:.2em}
h2{font-size:1.25em;margin-top:1.8em;border-bottom:1px solid #ccc;padding-bottom:.1em;color:#1f4e9c}
h3{font-size:1.05em;margin-top:1.2em}
table{border-collapse:collapse;margin:.6em 0 1em 0;font-size:.86em}
th,td{border:1px solid #bbb;padding:.22em .55em;text-align:right;vertical-align:top}
th{background:#eef2f8}
th.group{background:#dde5f2;text-align:center}
td.l,th.l{text-align:left}
caption{caption-side:top;text-align:left;font-weight:600;padding:.2em 0}
td.paper,th.paper{background:#f4f4f4;color:#555;font-style:italic}
tr.assumed td{background:#fff3cd}
span.flag{background:#e0a800;color:#000;font-weight:700;font-size:.78em;padding:0 .35em;border-radius:3px}
td.fail{background:#f8d7da}
td.ok{background:#d4edda}
td.miss{background:#f8d7da}
p.notrun{color:#8a6d00;background:#fff8e1;padding:.3em .6em;border-left:4px solid #e0a800}
p.context{color:#555;font-size:.9em}
figure{margin:.8em 0}
figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.85em;color:#555}
code,pre{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.88em;background:#f6f8fa}
pre{padding:.6em;overflow-x:auto;white-space:pre-wrap}
details{margin:.5em 0}
summary{cursor:pointer;color:#1f4e9c}
"""


# --------------------------------------------------------------------------------------------- sections
def _flatten(d, prefix="") -> list[tuple[str, Any]]:
    out = []
    if isinstance(d, dict):
        for k, v in d.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(v, dict) and v:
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


def _section_provenance(doc: Doc, r: Results, command: str | None):
    doc.h(2, "1. How this report was made", "provenance")
    m = r.manifest
    rows = [[Cell("run command", "l", header=True), Cell([("code", str(m.get("command") or "unknown"))], "l")]]
    if command:
        rows.append([Cell("report command", "l", header=True), Cell([("code", command)], "l")])
    rows.append([Cell("run date", "l", header=True), Cell(str(m.get("date") or "unknown"), "l")])
    rows.append([Cell("report written", "l", header=True),
                 Cell(_dt.datetime.now().astimezone().isoformat(timespec="seconds"), "l")])
    rb = m.get("robot") or {}
    rows.append([Cell("robot", "l", header=True), Cell(f"{r.robot_name} ({rb.get('path', '?')})", "l")])
    rows.append([Cell("engines", "l", header=True), Cell(", ".join(m.get("engines") or []) or "none", "l")])
    ref = r.reference
    if ref:
        rows.append([Cell("reference model", "l", header=True),
                     Cell(f"variant {ref.get('variant', '?')}; torsion reading {ref.get('torsion_reading', '?')} "
                          f"(primary); paper reading {ref.get('paper_reading', '?')}", "l")])
    wt = _num(r.summary.get("wall_time_s", r.summary.get("wall_time_s_this_run")))
    if wt is not None:
        rows.append([Cell("wall time", "l", header=True), Cell(f"{wt:.1f} s", "l")])
    rows.append([Cell("results directory", "l", header=True), Cell([("code", str(r.out_dir))], "l")])
    doc.table(Table([], rows, cls="kv"))
    vers = m.get("versions") or {}
    if vers:
        doc.h(3, "Library versions")
        doc.table(Table([Cell("library", "l"), Cell("version", "l")],
                        [[Cell(k, "l"), Cell(_val(v), "l")] for k, v in vers.items()]))
    case = m.get("case") or {}
    doc.h(3, f"Case settings{': ' + str(case.get('name')) if isinstance(case, dict) and case.get('name') else ''}")
    if case:
        doc.table(Table([Cell("setting", "l"), Cell("value", "l")],
                        [[Cell([("code", k)], "l"), Cell(_val(v), "l")] for k, v in _flatten(case)]))
    else:
        doc.p("No case settings recorded in manifest.json.", cls="notrun")


def _section_parameters(doc: Doc, r: Results):
    doc.h(2, "2. Robot parameters", "parameters")
    params = (r.manifest.get("robot") or {}).get("parameters") or []
    if not params:
        doc.p("No parameters recorded in manifest.json.", cls="notrun")
        return
    rows, n_ass = [], 0
    for item in params:
        key, value, src = (list(item) + [None, None, ""])[:3]
        src = str(src or "")
        assumed = src.strip().lower().startswith("assumed")
        n_ass += assumed
        status = [("flag", "ASSUMED")] if assumed else ("given" if src.strip().lower().startswith("given")
                                                        else "unspecified")
        cls = "assumed l" if assumed else "l"
        rows.append([Cell([("code", str(key))], cls), Cell(_val(value), cls),
                     Cell(status, cls), Cell(src, cls)])
    doc.p(f"{len(params)} parameters, {n_ass} of them assumed (not given by the paper); assumed rows are "
          "highlighted and flagged ASSUMED.")
    doc.table(Table([Cell("parameter", "l"), Cell("value", "l"), Cell("status", "l"), Cell("source", "l")], rows))


def _case_table_stats(r: Results, curve: str, engine: str) -> tuple[dict, bool]:
    """The summary's statistics of (curve, engine), or computed from the case files (flag True)."""
    s = ((r.summary.get("tables") or {}).get(curve) or {}).get(engine)
    if isinstance(s, dict) and s:
        return s, False
    cases = r.cases_for(curve, engine)
    if not cases:
        return {}, False
    keys = [m for m, _ in METRICS] + ["e_q_paper_deg", "e_q_identified_deg"]
    return {k: stats(c.get(k) for c in cases) for k in keys}, True


def _section_maps(doc: Doc, r: Results, figs: dict):
    doc.h(2, "3. Detected events on the predicted curves (paper Fig. 9)", "maps")
    if not r.curves:
        doc.p("Predicted curves (reference/curves.json): " + NOT_RUN + ".", cls="notrun")
    if not any(c.get("event") for c in r.cases):
        doc.p("No engine detected an event (no case files with events): " + NOT_RUN + ".", cls="notrun")
    doc.p("Solid lines: curves predicted by the reference model with the primary torsion reading "
          f"({r.primary_reading}); dashed: the paper reading ({r.paper_reading}). T2a black, TL green. "
          "Markers: each engine's detected event (filled: T2a snap, open: TL out-of-plane departure); the thin "
          "line joins it to the closest predicted point (q_t, p_t; paper Fig. 12). Grey: the ramps.")
    for name in ("js_map", "ws_map"):
        if name in figs:
            doc.img(name, figs[name])


def _section_tables(doc: Doc, r: Results, figs: dict):
    doc.h(2, "4. Errors at the stability limits (paper Tables 1 and 2)", "tables")
    goals = r.summary.get("goals") or {}
    gq = _num(goals.get("e_q_deg"))
    doc.p("e_q = ‖q_exp − q_t‖ (motor angles, deg), e_p = ‖p_exp − p_t‖ (EE position, mm), "
          "e_m = ‖p_exp − p_m‖ (model error, mm; p_m the reference FGSP at q_exp). Std is the sample "
          "standard deviation (ddof = 1). The grey columns are the paper's experiment on the prototype: ",
          ("b", "context, not targets"), " — the simulators have no friction, belt elasticity or backlash."
          + (f" Goal of this validation: mean e_q ≤ {gq:g}°." if gq is not None else ""))
    engines = r.engines
    for num, curve in ((1, "T2a"), (2, "TL")):
        doc.h(3, f"Table {num} — {curve} ({'in-plane snap' if curve == 'T2a' else 'out-of-plane departure'})")
        cases = r.cases_for(curve)
        ran = [e for e in engines if r.cases_for(curve, e)]
        if not cases:
            doc.p(f"{curve} ramps: {NOT_RUN}.", cls="notrun")
        groups, cols = [("", 1)], [Cell("", "l")]
        per = {}
        recomputed = []
        for e in ran:
            s, rec = _case_table_stats(r, curve, e)
            per[e] = s
            if rec:
                recomputed.append(e)
            n = max([int(_num((s.get(m) or {}).get("n")) or 0) for m, _ in METRICS] + [0])
            groups.append((f"{e} (n = {n} of {len(r.cases_for(curve, e))})", 3))
            cols += [lab for _, lab in METRICS]
        pp = PAPER_TABLES[curve]
        groups.append((f"paper, experiment (n = {pp['n']}) — context", 3))
        cols += [Cell(lab, "paper") for _, lab in METRICS]
        rows = []
        for key, lab in STATS:
            row = [Cell(lab, "l", header=True)]
            for e in ran:
                for m, _ in METRICS:
                    v = (per[e].get(m) or {}).get(key)
                    cls = None
                    if m == "e_q_deg" and key == "mean" and gq is not None and _num(v) is not None:
                        cls = "ok" if v <= gq else "miss"
                    row.append(Cell(_fmt(v), cls))
            row += [Cell(_fmt(x), "paper") for x in pp[key]]
            rows.append(row)
        doc.table(Table(cols, rows, groups=groups,
                        caption=f"{curve}: motor-angle, EE-position and model errors per engine"))
        for e in engines:
            if e not in ran:
                doc.p(f"{e} on {curve}: {NOT_RUN}.", cls="notrun")
        if recomputed:
            doc.p("Statistics for " + ", ".join(recomputed) + " are not in summary.json; computed here from the "
                  "case files.", cls="context")
        # e_q against the paper-reading curve, and against the curve the reference model predicts with the
        # chain stiffness identified from the detailed Exudyn chain
        for key, caption, missing in (
                ("e_q_paper_deg", f"{curve}: e_q against the paper-reading curve ({r.paper_reading})",
                 f"e_q against the paper-reading {curve} curve: not available in this case."),
                ("e_q_identified_deg", f"{curve}: e_q against the curve the reference model predicts with the "
                                       "chain stiffness identified from the detailed Exudyn chain (section 7)", None)):
            t = _eq_table(per, ran, key, caption)
            if t is not None:
                doc.table(t)
            elif ran and missing:
                doc.p(missing, cls="notrun")
        # per-case details
        if cases:
            sub = Doc()
            sub.table(_case_rows_table(cases))
            doc.details(f"{curve}: all {len(cases)} cases", sub)
    if "curve_errors" in figs:
        doc.img("curve_errors", figs["curve_errors"])


def _eq_table(per: dict, engines: list[str], key: str, caption: str) -> Table | None:
    """Statistics of one e_q column (``key``) per engine, or None if no engine has it."""
    have = [e for e in engines if _num((per[e].get(key) or {}).get("n"))]
    if not have:
        return None
    return Table([Cell("", "l")] + [f"{e} e_q [deg]" for e in have],
                 [[Cell(lab, "l", header=True)] + [_fmt((per[e][key] or {}).get(k)) for e in have]
                  for k, lab in STATS]
                 + [[Cell("n", "l", header=True)] + [str(int(per[e][key].get("n") or 0)) for e in have]],
                 caption=caption)


def _case_rows_table(cases: list[dict]) -> Table:
    rows = []
    for c in cases:
        ev = c.get("event") or {}
        st = str(c.get("status"))
        rows.append([Cell(str(c.get("index", "")), "l"), Cell(str(c.get("engine", "")), "l"),
                     _fmt(c.get("sigma_deg"), 1), Cell(st, "l" if st in OK_STATUSES else "fail l"),
                     Cell(str(ev.get("kind", "—")) if isinstance(ev, dict) else "—", "l"),
                     _fmt_vec(ev.get("q_exp_deg") if isinstance(ev, dict) else None),
                     _fmt_vec(c.get("q_t_deg")), _fmt_vec(c.get("predicted_q_deg")),
                     _fmt(c.get("e_q_deg")), _fmt(c.get("e_p_mm")), _fmt(c.get("e_m_mm")),
                     _fmt(c.get("e_q_paper_deg")), _fmt(c.get("wall_s"), 1)])
    cols = [Cell("#", "l"), Cell("engine", "l"), "σ [deg]", Cell("status", "l"), Cell("event", "l"),
            "q_exp [deg]", "q_t [deg]", "predicted on ramp [deg]", "e_q [deg]", "e_p [mm]", "e_m [mm]",
            "e_q paper [deg]", "wall [s]"]
    return Table(cols, rows)


def _section_stable(doc: Doc, r: Results, figs: dict):
    doc.h(2, "5. Stable-point agreement", "stable")
    goals = r.summary.get("goals") or {}
    gs = _num(goals.get("stable_mm"))
    doc.p("EE position of each engine's settled state vs the reference FGSP at the same motor angles, "
          "|p_engine − p_reference| in mm, over configurations in the stable region. "
          f"For context, the paper's mean model error at stable points far from singularities was "
          f"{PAPER_STABLE_EM_MM} mm (prototype vs model)."
          + (f" Goal of this validation: mean ≤ {gs:g} mm." if gs is not None else ""))
    engines = [e for e in r.engines if any(s.get("engine") == e for s in r.stable)]
    summ = r.summary.get("stable_points") or {}
    if not engines:
        doc.p("Stable-point comparison: " + NOT_RUN + ".", cls="notrun")
        return
    rows, recomputed = [], []
    for e in engines:
        s = summ.get(e)
        mine = [x for x in r.stable if x.get("engine") == e]
        if not isinstance(s, dict) or not s:
            recomputed.append(e)
            st = stats(x.get("error_mm") for x in mine)
            s = {"mean_mm": st["mean"], "median_mm": st["median"], "max_mm": st["max"], "std_mm": st["std"],
                 "n": st["n"]}
        conv = sum(1 for x in mine if x.get("converged"))
        mean = _num(s.get("mean_mm"))
        cls = None if gs is None or mean is None else ("ok" if mean <= gs else "miss")
        rows.append([Cell(e, "l"), Cell(_fmt(s.get("mean_mm")), cls), _fmt(s.get("median_mm")),
                     _fmt(s.get("max_mm")), _fmt(s.get("std_mm")), str(s.get("n", "—")), f"{conv} / {len(mine)}"])
    rows.append([Cell("paper (experiment) — context", "paper"), Cell(_fmt(PAPER_STABLE_EM_MM), "paper")]
                + [Cell("—", "paper")] * 5)
    doc.table(Table([Cell("engine", "l"), "Mean [mm]", "Median [mm]", "Max [mm]", "Std [mm]", "n",
                     "converged / tested"], rows, caption="Stable points: EE position disagreement"))
    for e in r.engines:
        if e not in engines:
            doc.p(f"{e} stable points: {NOT_RUN}.", cls="notrun")
    if recomputed:
        doc.p("Statistics for " + ", ".join(recomputed) + " are not in summary.json; computed here from the "
              "stable-point files.", cls="context")
    if "stable_points" in figs:
        doc.img("stable_points", figs["stable_points"])
    sub = Doc()
    sub.table(Table([Cell("#", "l"), Cell("engine", "l"), "q [deg]", Cell("converged", "l"), "EE engine [mm]",
                     "EE reference [mm]", "error [mm]", Cell("message", "l")],
                    [[Cell(str(x.get("index", "")), "l"), Cell(str(x.get("engine")), "l"), _fmt_vec(x.get("q_deg")),
                      Cell(str(x.get("converged")), None if x.get("converged") else "fail"),
                      _fmt_vec(x.get("ee_engine_m"), 1, 1e3), _fmt_vec(x.get("ee_reference_m"), 1, 1e3),
                      _fmt(x.get("error_mm")), Cell(str(x.get("message") or ""), "l")] for x in r.stable]))
    doc.details(f"All {len(r.stable)} stable-point comparisons", sub)


def confusion_counts(r: Results, engine: str, variant: str) -> dict:
    """Counts from the confusion files: keys (reference stable?, engine stable?) and 'undetermined'."""
    out = {"ref_stable_eng_stable": 0, "ref_stable_eng_unstable": 0, "ref_unstable_eng_stable": 0,
           "ref_unstable_eng_unstable": 0, "ref_stable_undetermined": 0, "ref_unstable_undetermined": 0,
           "no_reference": 0}
    for c in r.confusion:
        if c.get("engine") != engine:
            continue
        ref = (c.get("reference_stable") or {}).get(variant)
        if not isinstance(ref, bool):
            out["no_reference"] += 1
            continue
        rs = "ref_stable" if ref else "ref_unstable"
        eng = c.get("engine_stable")
        if c.get("status") != "ok" or not isinstance(eng, bool):
            out[f"{rs}_undetermined"] += 1
        else:
            out[f"{rs}_eng_{'stable' if eng else 'unstable'}"] += 1
    agree = out["ref_stable_eng_stable"] + out["ref_unstable_eng_unstable"]
    decided = agree + out["ref_stable_eng_unstable"] + out["ref_unstable_eng_stable"]
    out["agree"], out["decided"] = agree, decided
    out["agreement"] = agree / decided if decided else None
    return out


def _section_confusion(doc: Doc, r: Results, figs: dict):
    doc.h(2, "6. Stability: reference prediction vs engine perturbation", "confusion")
    doc.p("Each configuration is perturbed in the engine; the perturbation decays (stable) or grows "
          "(unstable). Rows: what the reference model says, for each reference variant present (planar, "
          "spatial with the primary torsion reading, spatial with the paper reading). Agreement = fraction of "
          "the decided cases on the diagonal; undetermined/failed cases are counted apart.")
    variants = r.confusion_variants()
    engines = [e for e in r.engines if any(c.get("engine") == e for c in r.confusion)]
    if not variants or not engines:
        doc.p("Stability confusion matrices: " + NOT_RUN + ".", cls="notrun")
        return
    summ = r.summary.get("confusion") or {}
    for e in engines:
        doc.h(3, f"{e}")
        for v in variants:
            k = confusion_counts(r, e, v)
            ag = k["agreement"]
            cap = (f"{e} vs reference {v}: agreement "
                   + (f"{100 * ag:.1f} % ({k['agree']} of {k['decided']})" if ag is not None else "— (none decided)"))
            if k["no_reference"]:
                cap += f"; {k['no_reference']} without a reference label (reference FGSP failed)"
            rows = [[Cell("reference: stable", "l", header=True), Cell(str(k["ref_stable_eng_stable"]), "ok"),
                     Cell(str(k["ref_stable_eng_unstable"]), "miss" if k["ref_stable_eng_unstable"] else None),
                     str(k["ref_stable_undetermined"])],
                    [Cell("reference: unstable", "l", header=True),
                     Cell(str(k["ref_unstable_eng_stable"]), "miss" if k["ref_unstable_eng_stable"] else None),
                     Cell(str(k["ref_unstable_eng_unstable"]), "ok"), str(k["ref_unstable_undetermined"])]]
            doc.table(Table([Cell("", "l"), "engine: perturbation decays", "engine: perturbation grows",
                             "undetermined / failed"], rows, caption=cap))
            sv = (summ.get(e) or {}).get(v) if isinstance(summ.get(e), dict) else None
            if isinstance(sv, dict) and _num(sv.get("agreement")) is not None and ag is not None \
                    and abs(float(sv["agreement"]) - ag) > 1e-9 and abs(float(sv["agreement"]) - 100 * ag) > 1e-6:
                doc.p(f"Note: summary.json gives agreement {sv['agreement']} for {e}/{v}, the case files "
                      f"{ag:.4f}.", cls="notrun")
    # by region
    regions = sorted({str(c.get("region")) for c in r.confusion if c.get("region") is not None})
    if regions:
        rows = []
        for e in engines:
            for reg in regions:
                cs = [c for c in r.confusion if c.get("engine") == e and str(c.get("region")) == reg]
                if not cs:
                    continue
                row = [Cell(e, "l"), Cell(reg, "l"), str(len(cs))]
                for v in variants:
                    dec = [c for c in cs if c.get("status") == "ok" and isinstance(c.get("engine_stable"), bool)
                           and isinstance((c.get("reference_stable") or {}).get(v), bool)]
                    ok = sum(1 for c in dec if c["engine_stable"] == c["reference_stable"][v])
                    row.append(f"{ok} / {len(dec)}")
                rows.append(row)
        doc.table(Table([Cell("engine", "l"), Cell("region", "l"), "n"] + [f"agree with {v}" for v in variants],
                        rows, caption="Agreement by region of the map"))
    if "confusion" in figs:
        doc.img("confusion", figs["confusion"])


def _section_stiffness(doc: Doc, r: Results):
    doc.h(2, "7. Equivalent stiffness: identified vs Eq. 15", "stiffness")
    st = r.stiffness
    if isinstance(st, dict) and st.get("status") == "failed":
        doc.p("Equivalent-stiffness identification failed (see Failures): " + str(st.get("message") or ""),
              cls="notrun")
        return
    if not st or not st.get("rows"):
        doc.p("Equivalent-stiffness identification: " + NOT_RUN + ".", cls="notrun")
        return
    doc.p("K = diag(K_x, K_y, K_z): in-plane bending, out-of-plane bending, torsion, identified on the detailed "
          "rod-by-rod model vs the readings of the paper's Eq. 15 (values as stored, SI). Ratio = identified / Eq. 15.")
    readings = []
    for row in st["rows"]:
        for k in (row.get("eq15") or {}):
            if k not in readings:
                readings.append(k)
    comps = ("K_x", "K_y", "K_z")
    groups = [("", 2), ("identified", 3)] + [(f"Eq. 15 {rd}", 3) for rd in readings] + \
             [(f"ratio to {rd}", 3) for rd in readings]
    cols = [Cell("chain", "l"), "n_b"] + list(comps) * (1 + 2 * len(readings))
    rows = []
    for row in st["rows"]:
        ident = row.get("identified") or [None] * 3
        cells = [Cell(str(row.get("chain", "?")), "l"), str(row.get("n_b", "—"))]
        cells += [_sci(x) for x in ident]
        eq = row.get("eq15") or {}
        for rd in readings:
            cells += [_sci(x) for x in (eq.get(rd) or [None] * 3)]
        for rd in readings:
            ref = eq.get(rd) or [None] * 3
            for a, b in zip(ident, ref):
                a, b = _num(a), _num(b)
                cells.append(f"{a / b:.3g}" if a is not None and b not in (None, 0.0) else "—")
        rows.append(cells)
    doc.table(Table(cols, rows, groups=groups, caption="Equivalent-beam stiffness of the chains"))
    notes = st.get("notes") or []
    if notes:
        doc.ul([str(n) for n in notes])


def _sci(v) -> str:
    x = _num(v)
    return "—" if x is None else f"{x:.4g}"


def failures(r: Results) -> list[tuple[str, str, str, str]]:
    """(file, status, message, traceback) of every task that did not complete, and every unreadable file.

    Ramp cases: status not in :data:`OK_STATUSES`; stable points: failed, not converged or no error
    (reference FGSP failed); confusion: status not "ok"; stiffness.json and videos/*.json: status "failed".
    """
    out = [(f, "unreadable", msg, "") for f, msg in r.load_errors]

    def tb(d):
        return str(d.get("traceback") or "")

    for c in r.cases:
        st = str(c.get("status"))
        if st not in OK_STATUSES:
            out.append((c["_file"], st, str(c.get("message") or ""), tb(c)))
    for s in r.stable:
        if s.get("status") == "failed":
            out.append((s["_file"], "failed", str(s.get("message") or ""), tb(s)))
        elif not s.get("converged"):
            out.append((s["_file"], "not converged", str(s.get("message") or ""), tb(s)))
        elif _num(s.get("error_mm")) is None:
            out.append((s["_file"], "no reference", str(s.get("reference_message") or s.get("message") or ""),
                        tb(s)))
    for c in r.confusion:
        if c.get("status") != "ok":
            out.append((c["_file"], str(c.get("status")), str(c.get("message") or ""), tb(c)))
    if isinstance(r.stiffness, dict) and r.stiffness.get("status") == "failed":
        out.append(("stiffness.json", "failed", str(r.stiffness.get("message") or ""), tb(r.stiffness)))
    for v in r.video_tasks:
        if v.get("status") == "failed":
            out.append((v["_file"], "failed", str(v.get("message") or ""), tb(v)))
    return out


def _section_failures(doc: Doc, r: Results):
    doc.h(2, "8. Failures", "failures")
    f = failures(r)
    if not f:
        doc.p("None: every case completed (status “completed” or “event”), every stable point converged and every "
              "perturbation was decided.")
        return
    doc.p(f"{len(f)} case(s) did not complete; they are recorded here, never dropped. (A ramp with status "
          "“no_event” reached its end without a detected event.)")
    doc.table(Table([Cell("file", "l"), Cell("status", "l"), Cell("message", "l")],
                    [[Cell([("code", a)], "l"), Cell(b, "fail l"), Cell([c] + ([("tb", t)] if t else []), "l")]
                     for a, b, c, t in f]))
    pm = [(c["_file"], str(c["p_m_message"])) for c in r.cases if c.get("p_m_message")]
    if pm:
        doc.p("Events without a model error e_m (the reference FGSP at q_exp failed):")
        doc.ul([[("code", a), ": " + b] for a, b in pm])


def _section_videos(doc: Doc, r: Results):
    doc.h(2, "9. Videos", "videos")
    for v in r.video_tasks:
        if v.get("status") == "failed":
            doc.p(f"Rendering {v['_file']} failed (see Failures): {v.get('message', '')}", cls="notrun")
        else:
            evs = v.get("events") or []
            kinds = ", ".join(str(e.get("kind", "?")) for e in evs if isinstance(e, dict)) or "none"
            doc.p(f"{v.get('video', v['_file'])}: {v.get('frames', '?')} frames; events in the rendered ramp: "
                  f"{kinds}.")
    if not r.videos and not r.stills:
        doc.p("Videos: " + NOT_RUN + ".", cls="notrun")
        return
    if r.videos:
        doc.p("Videos (relative links; open them next to this report):")
        doc.ul([[("a", v, v)] for v in r.videos])
    for s in r.stills:
        doc.img(s, f"still: {s}")


def _section_notes(doc: Doc, r: Results):
    doc.h(2, "10. Why we miss the goal where we do", "notes")
    notes = r.summary.get("notes") or []
    if not notes:
        doc.p("No notes recorded in summary.json.", cls="notrun")
    else:
        doc.ul([str(n) for n in notes])
    doc.p("Paper context: the text of Section 5.2 gives a mean T2a model error of 18.56 mm while Table 1 lists "
          "19.37 mm; the tables above quote Table 1.", cls="context")


# ------------------------------------------------------------------------------------------------- CSVs
def _csv_val(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def _vec_cols(name: str, v, n: int) -> dict:
    v = v if isinstance(v, (list, tuple)) else []
    return {f"{name}_{k}": _csv_val(v[k] if k < len(v) else None) for k in range(n)}


def _write_csv(path: Path, rows: list[dict], columns: list[str]):
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: _csv_val(row.get(k)) for k in columns})


def _case_csv_rows(cases: list[dict]) -> tuple[list[dict], list[str]]:
    rows = []
    for c in cases:
        ev = c.get("event") if isinstance(c.get("event"), dict) else {}
        ramp = c.get("ramp") if isinstance(c.get("ramp"), dict) else {}
        row = {"file": c["_file"], "curve": c.get("curve"), "index": c.get("index"), "engine": c.get("engine"),
               "sigma_deg": c.get("sigma_deg"), "status": c.get("status"), "event_kind": ev.get("kind")}
        row.update(_vec_cols("q_exp_deg", ev.get("q_exp_deg"), 2))
        row.update(_vec_cols("p_exp_m", ev.get("p_exp_m"), 3))
        row.update(_vec_cols("q_t_deg", c.get("q_t_deg"), 2))
        row.update(_vec_cols("p_t_m", c.get("p_t_m"), 3))
        row.update(_vec_cols("p_m_m", c.get("p_m_m"), 3))
        row.update(_vec_cols("predicted_q_deg", c.get("predicted_q_deg"), 2))
        row.update({k: c.get(k) for k in ("e_q_deg", "e_p_mm", "e_m_mm", "e_q_paper_deg", "wall_s", "history")})
        row.update(_vec_cols("ramp_start_deg", ramp.get("start_deg"), 2))
        row.update(_vec_cols("ramp_end_deg", ramp.get("end_deg"), 2))
        row.update({"ramp_rate_deg_per_s": ramp.get("rate_deg_per_s"), "ramp_steps": ramp.get("steps"),
                    "event_detail": ev.get("detail"), "message": c.get("message"),
                    "p_m_message": c.get("p_m_message")})
        rows.append(row)
    cols = ["file", "curve", "index", "engine", "sigma_deg", "status", "event_kind", "q_exp_deg_0", "q_exp_deg_1",
            "p_exp_m_0", "p_exp_m_1", "p_exp_m_2", "q_t_deg_0", "q_t_deg_1", "p_t_m_0", "p_t_m_1", "p_t_m_2",
            "p_m_m_0", "p_m_m_1", "p_m_m_2", "predicted_q_deg_0", "predicted_q_deg_1", "e_q_deg", "e_p_mm",
            "e_m_mm", "e_q_paper_deg", "ramp_start_deg_0", "ramp_start_deg_1", "ramp_end_deg_0", "ramp_end_deg_1",
            "ramp_rate_deg_per_s", "ramp_steps", "wall_s", "history", "event_detail", "message", "p_m_message"]
    return rows, cols


def _write_csvs(r: Results) -> dict[str, Path]:
    out = {}
    for curve, name in (("T2a", "t2a_cases"), ("TL", "tl_cases")):
        rows, cols = _case_csv_rows(r.cases_for(curve))
        p = r.out_dir / f"{name}.csv"
        _write_csv(p, rows, cols)
        out[name] = p
    rows = []
    for s in r.stable:
        row = {"file": s["_file"], "index": s.get("index"), "engine": s.get("engine"),
               "converged": s.get("converged"), "error_mm": s.get("error_mm"), "status": s.get("status"),
               "message": s.get("message"), "reference_message": s.get("reference_message")}
        row.update(_vec_cols("q_deg", s.get("q_deg"), 2))
        row.update(_vec_cols("ee_engine_m", s.get("ee_engine_m"), 3))
        row.update(_vec_cols("ee_reference_m", s.get("ee_reference_m"), 3))
        rows.append(row)
    cols = ["file", "index", "engine", "q_deg_0", "q_deg_1", "converged", "ee_engine_m_0", "ee_engine_m_1",
            "ee_engine_m_2", "ee_reference_m_0", "ee_reference_m_1", "ee_reference_m_2", "error_mm", "status",
            "message", "reference_message"]
    p = r.out_dir / "stable_points.csv"
    _write_csv(p, rows, cols)
    out["stable_points"] = p
    variants = r.confusion_variants()
    rows = []
    for c in r.confusion:
        ref = c.get("reference_stable") or {}
        row = {"file": c["_file"], "index": c.get("index"), "engine": c.get("engine"), "region": c.get("region"),
               "engine_stable": c.get("engine_stable"), "delta_pz_mm": c.get("delta_pz_mm"),
               "status": c.get("status"), "message": c.get("message")}
        row.update(_vec_cols("q_deg", c.get("q_deg"), 2))
        for v in variants:
            rv = ref.get(v)
            row[f"reference_stable_{v}"] = rv
            eng = c.get("engine_stable")
            row[f"agrees_{v}"] = (eng == rv) if isinstance(eng, bool) and isinstance(rv, bool) \
                and c.get("status") == "ok" else None
        rows.append(row)
    cols = (["file", "index", "engine", "q_deg_0", "q_deg_1", "region"] + [f"reference_stable_{v}" for v in variants]
            + ["engine_stable", "delta_pz_mm"] + [f"agrees_{v}" for v in variants] + ["status", "message"])
    p = r.out_dir / "confusion.csv"
    _write_csv(p, rows, cols)
    out["confusion"] = p
    return out


# ----------------------------------------------------------------------------------------------- figures
FIGURE_CAPTIONS = {
    "js_map": "Joint space: predicted T2a (black) and TL (green), paper reading dashed, with each engine's q_exp.",
    "ws_map": "Workspace: EE positions of the predicted curves with each engine's p_exp (mm).",
    "curve_errors": "Errors per configuration along T2a and TL, per engine.",
    "stable_points": "Stable points in the joint space, coloured by the EE disagreement with the reference model.",
    "confusion": "Perturbed configurations in the joint space, coloured by agreement with each reference variant.",
}


def _make_figures(r: Results, fig_dir: Path) -> tuple[dict[str, str], dict[str, Path], list[str]]:
    from . import figures as F

    makers = {"js_map": F.figure_js_map, "ws_map": F.figure_ws_map, "curve_errors": F.figure_curve_errors,
              "stable_points": F.figure_stable_points, "confusion": F.figure_confusion}
    captions, paths, errors = {}, {}, []
    for name, fn in makers.items():
        try:
            fig = fn(r)
        except Exception as exc:  # a broken figure must not lose the report; it is listed instead
            errors.append(f"figure {name}: {type(exc).__name__}: {exc}")
            continue
        if fig is None:
            continue
        paths[name] = F.save_png(fig, fig_dir / f"{name}.png")
        captions[name] = FIGURE_CAPTIONS[name]
    return captions, paths, errors


# -------------------------------------------------------------------------------------------- the report
def write_report(out_dir: str | Path, *, command: str | None = None) -> dict[str, Path]:
    """Write report.html, report.md, figures/*.png and the CSVs into ``out_dir`` from its cached results.

    ``command`` (optional) is the command line that asked for the report; the run's own command comes
    from manifest.json. Returns the written paths: keys ``html``, ``markdown``, ``t2a_cases``,
    ``tl_cases``, ``stable_points``, ``confusion`` and ``figure_<name>`` for each figure.
    """
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise FileNotFoundError(f"no results directory {out_dir}")
    r = load_results(out_dir)
    fig_dir = out_dir / "figures"
    captions, fig_paths, fig_errors = _make_figures(r, fig_dir)
    r.load_errors.extend(("figures", e) for e in fig_errors)

    title = f"cpr_sim cross-model validation — {r.robot_name}"
    doc = Doc()
    _section_provenance(doc, r, command)
    _section_parameters(doc, r)
    _section_maps(doc, r, captions)
    _section_tables(doc, r, captions)
    _section_stable(doc, r, captions)
    _section_confusion(doc, r, captions)
    _section_stiffness(doc, r)
    _section_failures(doc, r)
    _section_videos(doc, r)
    _section_notes(doc, r)

    images = {n: p.read_bytes() for n, p in fig_paths.items()}
    stills = {}
    for s in r.stills:
        try:
            stills[s] = (out_dir / s).read_bytes()
        except OSError:
            pass
    toc = " · ".join(f'<a href="#{a}">{html.escape(t)}</a>' for a, t in (
        ("provenance", "provenance"), ("parameters", "parameters"), ("maps", "maps"), ("tables", "tables"),
        ("stable", "stable points"), ("confusion", "stability"), ("stiffness", "stiffness"),
        ("failures", "failures"), ("videos", "videos"), ("notes", "notes")))
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>\n"
            f"<h1>{html.escape(title)}</h1>\n<p class=\"context\">{toc}</p>\n"
            + doc.to_html(images, stills) + "\n</body></html>\n")
    html_path = out_dir / "report.html"
    html_path.write_text(page, encoding="utf-8")
    md_images = {n: f"figures/{p.name}" for n, p in fig_paths.items()}
    md_images.update({s: s for s in stills})
    md_path = out_dir / "report.md"
    md_path.write_text(f"# {title}\n\n" + doc.to_md(md_images), encoding="utf-8")

    out = {"html": html_path, "markdown": md_path}
    out.update(_write_csvs(r))
    out.update({f"figure_{n}": p for n, p in fig_paths.items()})
    return out
