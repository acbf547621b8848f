"""The saved boundary curves do not depend on the number of processes that located them."""

from __future__ import annotations

import numpy as np

from cpr_sim import load_robot
from cpr_sim.energy import build_model
from cpr_sim.maps.flood import FloodSettings, default_grid, flood
from cpr_sim.maps.boundaries import curves_from_points, find_crossings
from cpr_sim.maps.parallel import parallel_locate


def test_curve_rows_are_in_crossing_order_whatever_the_workers():
    model = build_model(load_robot(), variant="planar")
    state = flood(model, default_grid("ws", 13), settings=FloodSettings(progress=False))
    crossings = find_crossings(state)
    assert len(crossings) >= 16          # enough for the parallel path (it runs serially below 16)
    serial = curves_from_points(parallel_locate(model, state, crossings, workers=1, progress=False))
    two = curves_from_points(parallel_locate(model, state, crossings, workers=2, progress=False))
    assert serial.keys() == two.keys()
    for k in serial:                      # same rows in the same order, bit for bit (same computation)
        assert np.array_equal(serial[k], two[k], equal_nan=True), k
