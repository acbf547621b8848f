"""The cross-model validation report: one self-contained HTML page, the same in Markdown, CSVs.

:func:`write_report` reads the records of a validation run (the folder the
runner wrote: ``manifest.json``, ``reference/curves.json``, ``cases/``,
``stable/``, ``confusion/``, optional ``stiffness.json``, optional
``videos/``; see :mod:`cpr_sim.validation.records`) and writes
``report.html``, ``report.md``, ``figures/*.png`` and ``t2a_cases.csv``,
``tl_cases.csv``, ``stable_points.csv``, ``confusion.csv`` into the same
folder. It never recomputes physics; every statistic comes from
:mod:`cpr_sim.validation.metrics`.

The parts, one job each: :mod:`.results` (loading), :mod:`.document` (the
document model rendered to HTML and Markdown), :mod:`.sections` (what the
report says), :mod:`.csvs` (tables derived from the record types) and the
page shell and CSS in ``templates/`` (package data, rendered with Jinja2).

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

from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import jinja2
from markupsafe import Markup

from ...plots import figure_paths, save_figure
from ...plots import validation as figures
from ...io import write_json
from ..budget import error_budget, load_convergence
from .csvs import write_csvs
from .results import Results, load_results
from .sections import TOC, ReportContext, write_sections

__all__ = ["Results", "load_results", "write_report", "FIGURE_CAPTIONS"]

FIGURE_CAPTIONS = {
    "js_map": "Joint space: predicted T2a (black) and TL (green), paper reading dashed, with each engine's q_exp.",
    "ws_map": "Workspace: EE positions of the predicted curves with each engine's p_exp (mm).",
    "curve_errors": "Errors per configuration along T2a and TL, per engine.",
    "stable_points": "Stable points in the joint space, coloured by the EE disagreement with the reference model.",
    "confusion": "Perturbed configurations in the joint space, coloured by agreement with each reference variant.",
    "design_sweep": "TL against the number of spacers n_b (the trend of the paper's Fig. 15) in the reference "
                    "model (both readings) and each engine, and the engines' stable-point error at each n_b.",
}
_FIGURES = {"js_map": figures.figure_js_map, "ws_map": figures.figure_ws_map,
            "curve_errors": figures.figure_curve_errors, "stable_points": figures.figure_stable_points,
            "confusion": figures.figure_confusion, "design_sweep": figures.figure_design_sweep}


def _make_figures(r: Results, fig_dir: Path, formats: Sequence[str] = ()
                  ) -> tuple[dict[str, str], dict[str, Path], list[tuple[str, str]]]:
    """Draw and save every figure (PNG, embedded; also each of ``formats`` beside it); a figure that fails is
    listed (as a failure of the report), not fatal."""
    captions, paths, errors = {}, {}, []
    for name, fn in _FIGURES.items():
        try:
            fig = fn(r)
        except Exception as exc:  # noqa: BLE001 - a broken figure must not lose the report
            errors.append(("figures", f"figure {name}: {type(exc).__name__}: {exc}"))
            continue
        if fig is None:
            continue
        paths[name] = save_figure(fig, fig_dir / f"{name}.png", dpi=110, tight=True, formats=formats)
        captions[name] = FIGURE_CAPTIONS[name]
    return captions, paths, errors


def _templates() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.PackageLoader("cpr_sim.validation.report", "templates"),
                              autoescape=lambda name: bool(name) and name.endswith(".html.j2"),
                              keep_trailing_newline=True, undefined=jinja2.StrictUndefined)


def _stills(r: Results) -> dict[str, bytes]:
    out = {}
    for s in r.stills:
        try:
            out[s] = (r.out_dir / s).read_bytes()
        except OSError:
            pass
    return out


def _videos(r) -> dict[str, bytes]:
    """The videos of the results folder, embedded in report.html so that the page works when shared alone."""
    out = {}
    for name in r.videos:
        p = Path(r.out_dir) / name
        if p.is_file():
            out[name] = p.read_bytes()
    return out


def write_report(out_dir: str | Path, *, command: str | None = None,
                 figure_formats: Sequence[str] = (),
                 convergence: str | Path | Sequence[str | Path] | None = None) -> dict[str, Path]:
    """Write report.html, report.md, figures/*.png and the CSVs into ``out_dir`` from its records.

    ``command`` (optional) is the command line that asked for the report; the run's own command comes
    from manifest.json. ``figure_formats``: also write each figure in these formats ("svg", "pdf")
    beside its PNG (the page embeds the PNG). ``convergence``: convergence studies (``cpr-sim convergence``
    folders or their convergence.json) for the error budget's discretisation and model-form parts, the
    first that has a quantity used for it (default: the packaged studies whose fingerprints match the run,
    if any); the budget is also written as ``error_budget.json``.
    Returns the written paths: keys ``html``, ``markdown``, ``error_budget``,
    ``t2a_cases``, ``tl_cases``, ``stable_points``, ``confusion``, ``figure_<name>`` for each figure and
    ``figure_<name>_<format>`` for each further format.
    """
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise FileNotFoundError(f"no results directory {out_dir}")
    r = load_results(out_dir)
    figure_paths(out_dir / "figures" / "x.png", figure_formats)     # an unknown format fails before any work
    given = [] if convergence is None else ([convergence] if isinstance(convergence, (str, Path)) else list(convergence))
    conv = [load_convergence(c) for c in given] or None
    budget = error_budget(r, conv, None if not given else
                          "the convergence stud" + ("y" if len(given) == 1 else "ies") + " in "
                          + ", ".join(str(c) for c in given))
    captions, fig_paths, fig_errors = _make_figures(r, out_dir / "figures", figure_formats)
    doc = write_sections(r, ReportContext(command, captions, fig_errors, budget))
    title = f"cpr_sim cross-model validation — {r.robot_name}"
    images = {n: p.read_bytes() for n, p in fig_paths.items()}
    stills = _stills(r)
    env = _templates()
    css = resources.files("cpr_sim.validation.report").joinpath("templates", "report.css").read_text("utf-8")
    html_path = out_dir / "report.html"
    html_path.write_text(env.get_template("page.html.j2").render(
        title=title, css=Markup(css), toc=TOC,
        body=Markup(doc.to_html(images, stills, _videos(r)))), encoding="utf-8")
    md_images = {n: f"figures/{p.name}" for n, p in fig_paths.items()}
    md_images.update({s: s for s in stills})
    md_path = out_dir / "report.md"
    md_path.write_text(env.get_template("report.md.j2").render(title=title, body=doc.to_md(md_images)),
                       encoding="utf-8")
    out = {"html": html_path, "markdown": md_path,
           "error_budget": write_json(out_dir / "error_budget.json", budget.to_json())}
    out.update(write_csvs(r))
    out.update({f"figure_{n}": p for n, p in fig_paths.items()})
    out.update({f"figure_{n}_{q.suffix[1:]}": q for n, p in fig_paths.items()
                for q in figure_paths(p, figure_formats)[1:]})
    return out
