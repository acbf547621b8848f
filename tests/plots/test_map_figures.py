"""Map figures (paper Figs. 6, 7, 15 and the region-(2) window) on hand-made maps whose regions are known.

What a reader needs, checked after a draw (``checks``): legends clear of the data and inside the figure,
titles not cut off, panels lettered in reading order, the paper's regions labelled inside the right region.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.text import Annotation

from cpr_sim.plots.maps import (draw_map, figure_nb_sweep, figure_planar_vs_spatial, figure_t2a_window,
                                paper_regions)

from . import synthetic
from .checks import drawn, legend_clear_of_data, texts_inside_figure


@pytest.fixture(scope="module")
def maps():
    out = {}
    for v in ("planar", "spatial"):
        out[(v, "ws")] = synthetic.ws_map(spatial=v == "spatial")
        out[(v, "js")] = synthetic.js_map(spatial=v == "spatial")
    return out


def _labels(ax) -> list[tuple[str, tuple[float, float]]]:
    """(text, the data point it names) of each region label on ``ax``."""
    out = []
    for t in ax.texts:
        if re.fullmatch(r"\(\d\)", t.get_text()):
            out.append((t.get_text(), t.xy if isinstance(t, Annotation) else t.get_position()))
    return out


def _node_of(m, xy, degrees: bool) -> tuple[int, int]:
    g = m.grid
    a0, a1 = (np.degrees(g.axis0), np.degrees(g.axis1)) if degrees else (g.axis0, g.axis1)
    return int(np.argmin(np.abs(a0 - xy[0]))), int(np.argmin(np.abs(a1 - xy[1])))


def test_paper_regions_are_the_constructed_ones(maps):
    for (variant, space), (m, truth) in maps.items():
        got = paper_regions(m)
        for name, mask in truth.items():
            assert np.array_equal(got[name], mask), (variant, space, name, int(got[name].sum()), int(mask.sum()))
        assert not got["(3)"].any() or space == "ws"      # (3) is a WS region (T2b limits the JS)


def test_fig6_fig7_letters_regions_and_one_legend_below(maps):
    w, wtruth = synthetic.t2a_window()
    fig = figure_planar_vs_spatial({k: v[0] for k, v in maps.items()}, windows={"planar": w, "spatial": w})
    assert legend_clear_of_data(fig) == [] and texts_inside_figure(fig) == []
    r = drawn(fig)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 6 and all(not ax.child_axes for ax in axes)      # the window is a panel, not an inset
    assert [ax.get_title()[:3] for ax in axes] == ["(a)", "(b)", "(c)", "(d)", "(e)", "(f)"]
    assert "Fig. 6(a)" in axes[0].get_title() and "Fig. 7(b)" in axes[4].get_title()
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in axes)
    lg = fig.legends[0].get_window_extent(r)
    assert lg.y1 <= min(ax.get_window_extent(r).y0 for ax in axes)       # below every panel
    names = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"stable", "unstable", "T1a (Type 1)", "T2a (Type 2)", "TL (U singular)"} <= set(names)
    expected = {0: {"(1)", "(3)"}, 1: {"(1)"}, 2: {"(1)", "(2)"}, 3: {"(1)", "(3)", "(4)"}, 4: {"(1)", "(4)"},
                5: {"(1)", "(2)"}}
    sources = [maps[("planar", "ws")], maps[("planar", "js")], (w, wtruth), maps[("spatial", "ws")],
               maps[("spatial", "js")], (w, wtruth)]
    for k, (ax, (m, truth)) in enumerate(zip(axes, sources)):
        labels = _labels(ax)
        assert {t for t, _ in labels} == expected[k], (k, labels)
        for text, xy in labels:                   # each label names a node of its own region
            assert truth[text][_node_of(m, xy, m.grid.space == "js")], (k, text, xy)


def test_region2_figure_title_inside_and_legend_clear():
    w, truth = synthetic.t2a_window()
    js, _ = synthetic.js_map(spatial=False)
    fig = figure_t2a_window(w, js)
    assert texts_inside_figure(fig) == [] and legend_clear_of_data(fig) == []
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("(a)") and titles[1].startswith("(b)")
    assert f"{synthetic.REGION2_WIDTH_DEG:.2f}° wide" in titles[1]          # the measured width, in the title
    assert {t for t, _ in _labels(fig.axes[1])} == {"(1)", "(2)"}


def test_sweep_figure_letters_and_legend_clear(maps):
    rows = [{"n_b": 8, "areas": {"stable": 0.4, "unstable": 0.6}},
            {"n_b": 64, "areas": {"stable": 0.9, "unstable": 0.01}}]
    fig = figure_nb_sweep(rows, {8: maps[("spatial", "ws")][0], 64: maps[("planar", "ws")][0]})
    assert legend_clear_of_data(fig) == [] and texts_inside_figure(fig) == []
    assert [ax.get_title()[:3] for ax in fig.axes] == ["(a)", "(b)", "(c)"]
    assert {t for t, _ in _labels(fig.axes[1])} == {"(1)", "(3)", "(4)"}


def test_single_map_legend_sits_below_the_axes(maps):
    fig = Figure(figsize=(6.5, 6.8), layout="constrained")
    ax = fig.subplots()
    draw_map(ax, maps[("spatial", "ws")][0], title="spatial model, WS")
    r = drawn(fig)
    assert ax.get_legend().get_window_extent(r).y1 <= ax.get_window_extent(r).y0
    assert legend_clear_of_data(fig) == [] and texts_inside_figure(fig) == []


def test_the_checks_catch_a_legend_on_the_data_and_a_cut_title(maps):
    """The checks above can fail: a legend put on the map and a title wider than its figure are reported."""
    fig = Figure(figsize=(4, 4))
    ax = fig.subplots()
    draw_map(ax, maps[("spatial", "ws")][0], legend=False, title="a title far too long for a figure this narrow, "
                                                                    "as the old region-(2) title was")
    ax.legend(loc="center", markerscale=4)
    assert legend_clear_of_data(fig) and texts_inside_figure(fig)
