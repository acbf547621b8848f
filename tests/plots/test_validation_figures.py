"""Validation figures drawn from records: legends off the data, labels clear of other panels, no engine's
markers hidden under another's, lettered panels. On the conftest's test records and on the stored records of
a real quick run (``tests/validation/data/run_9778d20``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from cpr_sim.plots import validation as F
from cpr_sim.validation.report import load_results

from ..validation.conftest import make_results_dir
from .checks import drawn, labels_clear_of_other_axes, legend_clear_of_data, texts_inside_figure

STORED_RUN = Path(__file__).parents[1] / "validation" / "data" / "run_9778d20"
FIGURES = (F.figure_js_map, F.figure_ws_map, F.figure_curve_errors, F.figure_stable_points, F.figure_confusion)


@pytest.fixture(params=["test_records", "stored_run"])
def results(request, tmp_path):
    return load_results(make_results_dir(tmp_path / "run") if request.param == "test_records" else STORED_RUN)


@pytest.mark.parametrize("fn", FIGURES, ids=lambda f: f.__name__)
def test_legends_labels_and_titles_are_clear(results, fn):
    fig = fn(results)
    assert fig is not None
    assert legend_clear_of_data(fig) == []
    assert texts_inside_figure(fig) == []
    assert labels_clear_of_other_axes(fig) == []        # the stable-points figure's 2nd y-label was on panel 1
    assert all(ax.get_legend() is None for ax in fig.axes) and len(fig.legends) == 1   # one legend, below


@pytest.mark.parametrize("fn", [F.figure_curve_errors, F.figure_stable_points, F.figure_confusion],
                         ids=lambda f: f.__name__)
def test_multi_panel_figures_are_lettered(results, fn):
    fig = fn(results)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert [ax.get_title()[:3] for ax in panels] == [f"({c})" for c in "abc"[:len(panels)]]


def _markers(ax) -> list[dict]:
    """Every scatter point of ``ax``: position (display), area, zorder, face alpha, edge width."""
    drawn(ax.get_figure())                      # positions need a draw
    out = []
    for col in ax.collections:
        off = col.get_offsets()
        if not len(off) or not len(col.get_sizes()):
            continue
        xy = col.get_offset_transform().transform(off)
        faces = col.get_facecolors()
        for k, p in enumerate(xy):
            out.append({"xy": p, "s": float(col.get_sizes()[k % len(col.get_sizes())]), "z": col.get_zorder(),
                        "face_alpha": float(faces[k % len(faces)][3]) if len(faces) else 0.0,
                        "lw": float(np.atleast_1d(col.get_linewidths())[0])})
    return out


def _shared_confusion_dir(root: Path) -> Path:
    """The test records plus MuJoCo answers at Exudyn's two configurations (one agreeing with Exudyn, one not)."""
    import json
    from dataclasses import replace

    from cpr_sim.validation.records import PerturbedConfiguration

    root = make_results_dir(root)
    for f in sorted((root / "confusion").glob("*_exudyn.json")):
        c = PerturbedConfiguration.from_json(json.loads(f.read_text()))
        mj = replace(c, engine="mujoco", engine_stable=c.index == 0)
        (root / "confusion" / f.name.replace("exudyn", "mujoco")).write_text(json.dumps(mj.to_json()))
    return root


def test_confusion_shows_every_engine_at_a_shared_configuration(tmp_path):
    """Engines perturbed at the same q: the first engine's hollow ring encloses the next one's filled marker,
    which is drawn on top (the old figure drew Exudyn's squares over MuJoCo's same-sized circles)."""
    res = load_results(_shared_confusion_dir(tmp_path / "run"))
    assert res.engines[:2] == ["mujoco", "exudyn"]
    fig = F.figure_confusion(res)
    shared = 0
    for ax in fig.axes:
        ms = _markers(ax)
        for i, a in enumerate(ms):
            for b in ms[i + 1:]:
                if np.hypot(*(a["xy"] - b["xy"])) > 1.0:
                    continue
                shared += 1
                big, small = (a, b) if a["s"] > b["s"] else (b, a)
                assert big["s"] > small["s"], (a, b)
                assert small["z"] > big["z"]                          # the smaller one on top
                assert big["face_alpha"] == 0.0                       # a ring: what is inside stays visible
                # the inner marker fits inside the ring's inner edge (diameters in points: sqrt of the area)
                assert np.sqrt(small["s"]) * np.sqrt(2) <= np.sqrt(big["s"]) - big["lw"], (big, small)
    assert shared == 2 * len(fig.axes)      # two shared configurations in every variant's panel


def test_confusion_test_records_colours_agreement_on_ring_edges_and_fills(tmp_path):
    fig = F.figure_confusion(load_results(make_results_dir(tmp_path / "run")))
    colours = set()
    for ax in fig.axes:
        for col in ax.collections:
            for c in (*col.get_facecolors(), *col.get_edgecolors()):
                colours.add(tuple(np.round(c, 3)))
    for name in ("agree", "disagree"):
        assert tuple(np.round(to_rgba(F.COLORS[name]), 3)) in colours, name


def test_event_maps_draw_later_engines_smaller_on_top(results):
    fig = F.figure_js_map(results)
    order = list(results.engines)
    ax = fig.axes[0]
    by_engine = {}
    for col in ax.collections:
        lab = col.get_label()
        eng = lab.split(":")[0]
        if eng in order:
            by_engine.setdefault(eng, set()).add((float(col.get_sizes()[0]), col.get_zorder()))
    sizes = [max(s for s, _ in by_engine[e]) for e in order if e in by_engine]
    zs = [max(z for _, z in by_engine[e]) for e in order if e in by_engine]
    assert sizes == sorted(sizes, reverse=True) and zs == sorted(zs)
