"""The stiffness-scaled singularity measures (issue 11) classify the maps' boundaries as the former ones did.

The maps use the measures in two places: the regula falsi on sign(det T1) * (1/cond T1) that locates a
Type-1 crossing in the JS, and the rule "a WS fold is T1a if 1/cond(T1) there is below a fraction of its
median over the map" (:mod:`cpr_sim.maps.boundaries`). Each map is computed twice on a small grid: as it is,
and with the former measures (the same matrices in the solver's variables, ``inverse_condition(a.T1)``) put
in place of the new ones in the flood and the boundary location. The curves must be the same: same names,
same number of points, every point at the same place (folds and stability crossings are located without
the measures: equal to round-off; Type-1 crossings to the location tolerance, 1e-3 of a segment, each way).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cpr_sim.energy import analyse, build_model
from cpr_sim.energy.stability import inverse_condition, measures
import cpr_sim.maps.boundaries as boundaries
import cpr_sim.maps.flood_state as flood   # where the node measures are taken
from cpr_sim.maps import compute_map
from cpr_sim.maps.flood import FloodSettings, default_grid
from cpr_sim.maps.zoom import compute_t2a_window
from cpr_sim.params import load_robot

ROBOT = load_robot()
QUIET = FloodSettings(progress=False)


def _former(a):
    return {"inverse_condition_T1": inverse_condition(a.T1), "inverse_condition_T2": inverse_condition(a.T2),
            "inverse_condition_U": inverse_condition(a.U)}


def former_analyse(eq, **kw):
    a = analyse(eq, **kw)
    return dataclasses.replace(a, **_former(a))


def former_measures(eq):
    return dataclasses.replace(measures(eq), **_former(analyse(eq, maps=False)))


def both(monkeypatch, make):
    """(map with the current measures, map with the former ones)."""
    now = make()
    with monkeypatch.context() as mp:
        mp.setattr(flood, "measures", former_measures)
        mp.setattr(boundaries, "measures", former_measures)
        mp.setattr(boundaries, "analyse", former_analyse)
        before = make()
    return now, before


def same_curves(now, before):
    assert set(now.curves) == set(before.curves), (set(now.curves), set(before.curves))
    for name in now.curves:
        a, b = now.curves[name], before.curves[name]
        assert a.shape == b.shape, (name, a.shape, b.shape)
        seg = np.abs(a[:, 5:9] - b[:, 5:9]).max() if len(a) else 0
        assert seg == 0, name                                   # the same grid segments, in the same order
        assert np.allclose(a[:, 4], b[:, 4], rtol=0, atol=2e-3), name   # t along the segment


@pytest.mark.parametrize("variant", ["planar", "spatial"])
def test_ws_t1a_folds_classified_as_before(monkeypatch, variant):
    """WS 13 x 13 (0.094 m steps): the reach is T1a (the median rule), the inner folds are not."""
    model = build_model(ROBOT, variant=variant)
    now, before = both(monkeypatch, lambda: compute_map(model, default_grid("ws", 13), settings=QUIET, workers=1))
    assert "T1a" in now.curves and len(now.curves["T1a"]) >= 20
    same_curves(now, before)


def test_js_type1_crossings_located_as_before(monkeypatch):
    """The magnified planar JS window across T1a and T2a at sigma = -150 deg (11 x 11 nodes over 5 deg): the
    Type-1 crossings, located by regula falsi on sign * (1/cond T1), land at the same places."""
    model = build_model(ROBOT, variant="planar")
    now, before = both(monkeypatch, lambda: compute_t2a_window(model, -150.0, half_size_deg=2.5, n=11,
                                                             settings=QUIET, workers=1))
    assert {"T1a", "T2a"} <= set(now.curves)
    same_curves(now, before)
