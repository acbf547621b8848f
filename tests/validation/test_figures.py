"""Validation figures: Figure objects drawn from the records, no pyplot state, the package palette."""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.colors import to_hex
from matplotlib.figure import Figure

from cpr_sim.plots import COLORS
from cpr_sim.plots import validation as F
from cpr_sim.validation.report import load_results

from .conftest import make_results_dir


def test_figures_are_figure_objects_without_pyplot_state(tmp_path):
    r = load_results(make_results_dir(tmp_path / "run"))
    before = plt.get_fignums()
    figs = {f.__name__: f(r) for f in (F.figure_js_map, F.figure_ws_map, F.figure_curve_errors,
                                       F.figure_stable_points, F.figure_confusion)}
    assert plt.get_fignums() == before                    # nothing registered with pyplot
    assert all(isinstance(fig, Figure) for fig in figs.values()), figs
    # predicted curves in the palette's Type-2 black and TL green
    lines = {to_hex(ln.get_color()) for ln in figs["figure_js_map"].axes[0].get_lines()}
    assert {to_hex(COLORS["T2"]), to_hex(COLORS["TL"])} <= lines
    # perturbed configurations: agreement blue, disagreement red (conftest: exudyn vs planar disagrees once)
    faces = {to_hex(c) for ax in figs["figure_confusion"].axes for col in ax.collections for c in col.get_facecolors()}
    assert {to_hex(COLORS["agree"]), to_hex(COLORS["disagree"])} <= faces


def test_nothing_to_draw_gives_none(tmp_path):
    (tmp_path / "empty").mkdir()
    r = load_results(tmp_path / "empty")
    assert F.figure_js_map(r) is None and F.figure_curve_errors(r) is None
    assert F.figure_stable_points(r) is None and F.figure_confusion(r) is None
