"""The flood's compiled per-chunk kernels (``cpr_sim.energy.kernels.flood``) against their numpy twins.

Independent truth: :func:`cpr_sim.maps.flood_levels.predictions_numpy` (the vectorised numpy version the
flood used before the kernel) and a plain numpy comparison of task rows. Bitwise equality is required: an
early-started node is reused only if its task is bitwise the one its level builds, and the maps of earlier
versions are reproduced bit for bit.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from cpr_sim.energy import build_model
from cpr_sim.maps import flood_levels as L
from cpr_sim.maps import flood_pool as P
from cpr_sim.maps.flood import FloodSettings, default_grid, flood
from cpr_sim.maps.flood_state import NEIGHBOURS
from cpr_sim.params import load_robot

QUIET = FloodSettings(progress=False)


@pytest.fixture(scope="module", params=["spatial", "planar"])
def flooded(request):
    model = build_model(load_robot(), variant=request.param)
    return model, flood(model, default_grid("js", 21), settings=QUIET)


def _claims(state, rng, n=400):
    """Random claims (solved candidate, direction, target inside the grid), as the flood makes them."""
    n0, n1 = state.grid.shape
    si, sj = np.nonzero(state.arrays["solved"])
    rows = []
    while len(rows) < n:
        r = rng.integers(si.size)
        k = int(rng.integers(4))
        ti, tj = si[r] + NEIGHBOURS[k][0], sj[r] + NEIGHBOURS[k][1]
        if 0 <= ti < n0 and 0 <= tj < n1:
            rows.append((si[r], sj[r], k, ti, tj))
    return tuple(np.array(c, np.int64) for c in zip(*rows))


def _kinds(state, ci, cj, ck):
    """Which rows have a solved node behind the candidate (the cubic or quadratic case) and which do not."""
    n0, n1 = state.grid.shape
    nb = np.asarray(NEIGHBOURS)
    bi, bj = ci - nb[ck, 0], cj - nb[ck, 1]
    inside = (bi >= 0) & (bi < n0) & (bj >= 0) & (bj < n1)
    back = np.zeros(ci.size, bool)
    back[inside] = state.arrays["solved"][bi[inside], bj[inside]]
    return back


@pytest.mark.parametrize("limit", [1e9, 1e-3])
def test_hermite_predictions_equal_the_numpy_twin_bitwise(flooded, limit):
    model, state = flooded
    rng = np.random.default_rng(3)
    ci, cj, ck, ti, tj = _claims(state, rng)
    inv = 1.0 / model.scales.z
    st = copy.deepcopy(state)
    nan_nodes = [(int(ci[r]), int(cj[r])) for r in rng.choice(ci.size, 20, replace=False)]
    for i, j in nan_nodes:                  # tangents that failed: no predictor from those candidates
        st.tangent[i, j] = np.nan
    failed = set(nan_nodes)
    got = L._predictions(model, st, ci, cj, ck, ti, tj, limit, inv, "fgsp", set(failed))
    want = L.predictions_numpy(model, st, ci, cj, ck, ti, tj, limit, inv, "fgsp", set(failed))
    for g, w in zip(got, want):
        assert g.shape == w.shape and np.array_equal(g.view(np.int64), w.view(np.int64))
    nan_rows = np.isnan(got[0][:, 0])
    assert nan_rows.any() and not nan_rows.all()
    assert _kinds(state, ci, cj, ck)[~nan_rows].any() and (~_kinds(state, ci, cj, ck))[~nan_rows].any()
    if limit < 1:       # a tiny limit: back nodes on "another branch", the tangent step only
        first = np.concatenate([st.z[ci, cj], st.lam[ci, cj]], 1)[:, :model.layout.n_z]
        axis = np.where(np.asarray(NEIGHBOURS)[ck, 0] != 0, 0, 1)
        h = np.where(axis == 0, st.grid.axis0[ti] - st.grid.axis0[ci], st.grid.axis1[tj] - st.grid.axis1[cj])
        first = first + st.tangent[ci, cj, :model.layout.n_z, axis] * h[:, None]
        np.testing.assert_array_equal(got[0][~nan_rows], first[~nan_rows])


def test_missing_tangents_are_computed_before_predicting(flooded):
    """A resumed flood's nodes have no tangents: the kernel flags them, they are computed, the rows are the
    twin's (which computes them first)."""
    model, state = flooded
    ci, cj, ck, ti, tj = _claims(state, np.random.default_rng(5), 100)
    inv = 1.0 / model.scales.z
    a, b = copy.deepcopy(state), copy.deepcopy(state)
    a.tangent[:] = np.nan
    b.tangent[:] = np.nan
    got = L._predictions(model, a, ci, cj, ck, ti, tj, 1e9, inv, "fgsp", set())
    want = L.predictions_numpy(model, b, ci, cj, ck, ti, tj, 1e9, inv, "fgsp", set())
    assert np.isfinite(got[0]).all()
    for g, w in zip(got, want):
        assert np.array_equal(g.view(np.int64), w.view(np.int64))


def _same_rows_numpy(a, ta, b, tb):
    out = []
    for p, q in zip(ta, tb):
        ra, rb = slice(a.start[p], a.start[p + 1]), slice(b.start[q], b.start[q + 1])
        ok = ra.stop - ra.start == rb.stop - rb.start and a.points[p].tobytes() == b.points[q].tobytes()
        if ok:
            ok = np.array_equal(a.cand_n_neg[ra], b.cand_n_neg[rb]) and all(
                getattr(a, f)[ra].tobytes() == getattr(b, f)[rb].tobytes()
                for f in ("cand_points", "cand_z", "cand_lam", "pred_z", "pred_lam"))
        out.append(ok)
    return np.array(out)


def test_same_task_rows_is_a_bitwise_comparison(flooded):
    model, state = flooded
    ci, cj, ck, ti, tj = _claims(state, np.random.default_rng(7), 60)
    start = np.arange(0, 61, 2)                 # 30 targets, two candidates each
    tasks = L._Tasks(np.column_stack((ti[::2], tj[::2])).astype(float), start,
                     np.column_stack((ci, cj)).astype(float), state.z[ci, cj], state.lam[ci, cj],
                     *L._predictions(model, state, ci, cj, ck, ti, tj, 1e9, 1.0 / model.scales.z, "fgsp", set()),
                     state.arrays["negative_eigenvalues"][ci, cj].astype(np.int64))
    other = L._Tasks(*(np.array(x, copy=True) for x in tasks))
    other.cand_z[4, 3] = np.nextafter(other.cand_z[4, 3], np.inf)      # target 2: one ulp
    other.pred_lam[9, 0] = -other.pred_lam[9, 0] if other.pred_lam[9, 0] else -0.0   # target 4: a sign
    other.pred_z[13] = np.nan                                           # target 6: no predictor
    other.cand_n_neg[17] += 1                                           # target 8: another count
    other.points[10, 1] = np.nextafter(other.points[10, 1], 0)          # target 10: the point
    rng = np.random.default_rng(1)
    ta = np.arange(30)
    tb = ta.copy()
    tb[20:] = rng.permutation(tb[20:])                                  # some pairs of different targets
    got = P._same_rows(tasks, ta, other, tb)
    np.testing.assert_array_equal(got, _same_rows_numpy(tasks, ta, other, tb))
    assert not got[[2, 4, 6, 8, 10]].any() and got[[0, 1, 3, 5, 7, 9]].all()
    assert P._same_rows(tasks, ta, tasks, ta).all()
