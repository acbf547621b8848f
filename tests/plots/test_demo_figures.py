"""``cpr-sim demo`` figures: the elastica drawn beside the model, axis labels, legends off the data."""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.demo import demo_figures
from cpr_sim.oracles.elastica import MATTIASSON_TIP_LOAD_TABLE
from cpr_sim.params import load_robot

from .checks import labels_clear_of_other_axes, legend_clear_of_data, texts_inside_figure


@pytest.fixture(scope="module")
def demo():
    return demo_figures(load_robot(None))


def test_cantilevers_draw_the_elastica_beside_the_model(demo):
    summary, figs = demo
    ax = figs["cantilevers"].axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    solid = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
    assert len(dashed) == len(solid) == len(MATTIASSON_TIP_LOAD_TABLE)
    for (alpha, (x_tip, d_tip, _)), ela, model in zip(sorted(MATTIASSON_TIP_LOAD_TABLE.items()), dashed, solid):
        e, m = ela.get_xydata(), model.get_xydata()
        # the dashed line is the elastica (Mattiasson's table, 5 digits: 1e-4) and not a copy of the model
        assert abs(e[-1, 0] - x_tip) < 1e-4 and abs(-e[-1, 1] - d_tip) < 1e-4, alpha
        # the model's tip on it: 8 modes reproduce the planar elastica to ~1e-8 L (summary), 1e-6 L allowed
        assert np.hypot(*(m[-1] - e[-1])) < 1e-6, alpha
    labels = [t.get_text() for t in figs["cantilevers"].legends[0].get_texts()]
    assert "elastica (shooting solution)" in labels and "elastica" in ax.get_title()
    assert max(r["tip_error_over_L"] for r in summary["cantilevers"]) < 1e-6


@pytest.mark.parametrize("name, xlabel, ylabel", [("cantilevers", "x / L", "y / L"), ("shapes", "x [m]", "y [m]"),
                                                  ("opening_path", "opening d", "lowest eigenvalue")])
def test_labels_present_and_legends_clear(demo, name, xlabel, ylabel):
    fig = demo[1][name]
    ax = fig.axes[0]
    assert ax.get_xlabel().startswith(xlabel) and ax.get_ylabel().startswith(ylabel)
    assert legend_clear_of_data(fig) == [] and texts_inside_figure(fig) == [] and labels_clear_of_other_axes(fig) == []
    assert len(fig.legends) == 1 and ax.get_legend() is None


def test_shapes_legend_names_the_chains(demo):
    labels = {t.get_text() for t in demo[1]["shapes"].legends[0].get_texts()}
    assert {"inner", "outer", "end-effector", "motor axis"} <= labels
