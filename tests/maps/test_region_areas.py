"""Region areas against exact areas: whole grids, half-planes on non-uniform grids, discs under refinement.

The maps here are made by hand (regions known by construction), so the check is of the area rule alone
(:func:`~cpr_sim.maps.boundaries.region_areas`, :meth:`~cpr_sim.maps.flood_state.Grid.node_areas`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.maps.boundaries import region_areas
from cpr_sim.maps.flood import NODE_FIELDS, FloodState, Grid, StopReason


def _state(grid: Grid, solved: np.ndarray, stable: np.ndarray) -> FloodState:
    arrays = {k: np.full(grid.shape, fill, dtype=dt) for k, (dt, fill, _) in NODE_FIELDS.items()}
    arrays["solved"] = solved
    arrays["stable"] = solved & stable
    arrays["reason"] = np.where(solved, StopReason.EXPANDED, StopReason.NOT_REACHED).astype(np.int8)
    z = np.zeros(grid.shape + (1,))
    return FloodState(grid, arrays, z, z.copy(), (0, 0))


@pytest.mark.parametrize("n", [2, 3, 9, 200])
def test_a_region_that_fills_the_grid_has_the_grids_area(n):
    """Exact for every grid size (the former count of whole cells gave 4x at n = 2, 1.27x at n = 9)."""
    g = Grid.uniform("ws", (-0.6, -0.3), (0.6, 0.5), n)
    full = np.ones(g.shape, bool)
    a = region_areas(_state(g, full, full))
    assert a["stable"] == pytest.approx(1.2 * 0.8, rel=1e-12)
    assert a["unstable"] == 0.0 and a["strain"] == 0.0


def test_node_areas_sum_to_the_extent_of_a_non_uniform_grid():
    rng = np.random.default_rng(3)
    g = Grid("js", np.sort(rng.uniform(-3.0, 2.0, 17)), np.sort(rng.uniform(-1.0, 1.5, 11)))
    w = g.node_areas()
    assert w.shape == g.shape and np.all(w > 0)
    assert w.sum() == pytest.approx((g.axis0[-1] - g.axis0[0]) * (g.axis1[-1] - g.axis1[0]), rel=1e-12)


def test_a_half_plane_split_between_nodes_is_measured_exactly_on_a_non_uniform_grid():
    """A region boundary half-way between two node rows: each side gets exactly its part of the grid."""
    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(0.0, 1.0, 23))
    y = np.sort(rng.uniform(0.0, 2.0, 9))
    g = Grid("ws", x, y)
    k = 13
    c = 0.5 * (x[k] + x[k + 1])                  # the boundary
    solved = np.ones(g.shape, bool)
    stable = (x[:, None] < c) & np.ones(g.shape, bool)
    a = region_areas(_state(g, solved, stable))
    assert a["stable"] == pytest.approx((c - x[0]) * (y[-1] - y[0]), rel=1e-12)
    assert a["unstable"] == pytest.approx((x[-1] - c) * (y[-1] - y[0]), rel=1e-12)


def test_a_disc_converges_to_pi_r_squared_under_refinement():
    """A disc of radius 0.4 m inside a 1.2 m square: the area error shrinks with the step h (it is O(h) at a
    curved boundary, with cancellations); within 0.5 % from 200 nodes per axis."""
    r = 0.4
    errors = []
    for n in (25, 50, 100, 200):
        g = Grid.uniform("ws", (-0.6, -0.6), (0.6, 0.6), n)
        X, Y = np.meshgrid(g.axis0, g.axis1, indexing="ij")
        inside = np.hypot(X, Y) < r
        a = region_areas(_state(g, inside, inside))
        errors.append(abs(a["stable"] - math.pi * r * r) / (math.pi * r * r))
    assert errors[-1] < 5e-3, errors
    assert max(errors[2:]) < errors[0], errors


def test_a_region_touching_the_edge_counts_half_cells_there():
    """A stable strip along the lower edge of axis 0, one node wide: half a cell wide."""
    g = Grid.uniform("ws", (0.0, 0.0), (1.0, 1.0), 11)
    solved = np.ones(g.shape, bool)
    stable = np.zeros(g.shape, bool)
    stable[0, :] = True
    a = region_areas(_state(g, solved, stable))
    assert a["stable"] == pytest.approx(0.05 * 1.0, rel=1e-12)
    assert a["stable"] + a["unstable"] == pytest.approx(1.0, rel=1e-12)
