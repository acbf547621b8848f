"""The flood's per-chunk array work in compiled loops: the Hermite predictions of a level's tasks, and the
bitwise comparison of two sets of tasks.

On a worker pool this process builds and checks the tasks of every chunk it sends
(:mod:`cpr_sim.maps.flood_pool`) while the workers solve: done with numpy, the tens of small array
operations per call cost ~1.5 ms of this process's CPU per chunk of ~25 targets (1.1 s per 200 x 200
spatial flood, measured with cProfile), time taken from the workers on a two-core machine. These loops do
the same arithmetic, operation by operation in the same order (so the same bits), as their numpy twin
:func:`cpr_sim.maps.flood_levels.predictions_numpy`, which the tests compare them with.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["hermite_predictions", "same_task_rows"]

@njit(cache=True)
def hermite_predictions(z, lam, tangent, solved, axis0, axis1, ci, cj, ck, ti, tj, limit, inv_scale, d0, d1,
                        n_a, neighbours):
    """Predicted [z; λ] at the targets (ti, tj) from the candidates (ci, cj) along the claim direction ``ck``
    (a row of ``neighbours``, :data:`cpr_sim.maps.flood_state.NEIGHBOURS` as an int64 array).

    Returns (pred_z (C, n_z), pred_lam (C, n_c), missing (C,)): the rows of
    :func:`cpr_sim.maps.flood_levels.predictions_numpy` (cubic Hermite from the candidate and the solved node
    behind it on the same branch, else the quadratic one, else the tangent step; NaN where the candidate's
    tangent is unknown), and per row whether the candidate's or the solved back node's tangent is NaN (the
    caller computes missing tangents and calls again)."""
    n0, n1 = solved.shape
    n_c_rows = ci.size
    n_z, n_c = z.shape[2], lam.shape[2]
    n_y = n_z + n_c
    pred_z = np.empty((n_c_rows, n_z))
    pred_lam = np.empty((n_c_rows, n_c))
    missing = np.zeros(n_c_rows, np.bool_)
    y_c = np.empty(n_y)
    y_b = np.empty(n_y)
    out = np.empty(n_y)
    for r in range(n_c_rows):
        a, b, k = ci[r], cj[r], ck[r]
        di, dj = neighbours[k, 0], neighbours[k, 1]
        axis = 0 if di != 0 else 1
        if axis == 0:
            c0, c1, c2 = axis0[a], axis0[ti[r]], axis0[min(max(a - di, 0), n0 - 1)]
        else:
            c0, c1, c2 = axis1[b], axis1[tj[r]], axis1[min(max(b - dj, 0), n1 - 1)]
        h = c1 - c0
        hb = c0 - c2
        bi, bj = a - di, b - dj
        inside = bi >= 0 and bi < n0 and bj >= 0 and bj < n1
        if not inside:
            bi, bj = a, b
        back = inside and solved[bi, bj]
        if math.isnan(tangent[a, b, 0, 0]) or (back and math.isnan(tangent[bi, bj, 0, 0])):
            missing[r] = True
        for m in range(n_z):
            y_c[m] = z[a, b, m]
            y_b[m] = z[bi, bj, m]
        for m in range(n_c):
            y_c[n_z + m] = lam[a, b, m]
            y_b[n_z + m] = lam[bi, bj, m]
        # the same branch: the chains' shapes within the limit (NaN fails), motors within pi
        dmax = 0.0
        nan = False
        for m in range(d0, d1):
            v = abs((z[bi, bj, m] - z[a, b, m]) * inv_scale[m])
            if math.isnan(v):
                nan = True
            elif v > dmax:
                dmax = v
        same = (not nan) and dmax <= limit
        for m in range(n_a):
            if not abs(z[bi, bj, m] - z[a, b, m]) <= math.pi:
                same = False
        back = back and same
        has_c = True
        has_b = back
        for m in range(n_y):
            if not math.isfinite(tangent[a, b, m, axis]):
                has_c = False
            if has_b and not math.isfinite(tangent[bi, bj, m, axis]):
                has_b = False
        hbb = hb if back else 1.0
        hh2 = h * h
        hh3 = h ** 3.0
        for m in range(n_y):
            m_c = tangent[a, b, m, axis]
            m_b = tangent[bi, bj, m, axis]
            first = y_c[m] + m_c * h
            if not has_c:
                out[m] = np.nan
            elif has_b:
                e1 = (y_b[m] - y_c[m] + m_c * hbb) / (hbb * hbb)
                e2 = (m_b - m_c) / hbb
                out[m] = first + (3.0 * e1 + e2) * hh2 + (e2 + 2.0 * e1) / hbb * hh3
            elif back:
                e1 = (y_b[m] - y_c[m] + m_c * hbb) / (hbb * hbb)
                out[m] = first + e1 * hh2
            else:
                out[m] = first
        for m in range(n_z):
            pred_z[r, m] = out[m]
        for m in range(n_c):
            pred_lam[r, m] = out[n_z + m]
    return pred_z, pred_lam, missing


@njit(cache=True)
def _rows_equal(x, ra, y, rb):
    for m in range(x.shape[1]):
        if x[ra, m] != y[rb, m]:
            return False
    return True


@njit(cache=True)
def same_task_rows(a_start, a_points, a_cand_points, a_cand_z, a_cand_lam, a_pred_z, a_pred_lam, a_n_neg, ta,
                   b_start, b_points, b_cand_points, b_cand_z, b_cand_lam, b_pred_z, b_pred_lam, b_n_neg, tb):
    """For each pair k: is target ``ta[k]`` of task set a bitwise the same task as ``tb[k]`` of b (point,
    candidates in order, their states, predictors, negative-eigenvalue counts)? The float arrays are passed as
    their int64 views (bitwise equality: NaN equals NaN, −0 differs from +0)."""
    out = np.zeros(ta.size, np.bool_)
    for k in range(ta.size):
        p, q = ta[k], tb[k]
        na, nb = a_start[p + 1] - a_start[p], b_start[q + 1] - b_start[q]
        if na != nb or not _rows_equal(a_points, p, b_points, q):
            continue
        ok = True
        for s in range(na):
            u, v = a_start[p] + s, b_start[q] + s
            if (a_n_neg[u] != b_n_neg[v] or not _rows_equal(a_cand_points, u, b_cand_points, v)
                    or not _rows_equal(a_cand_z, u, b_cand_z, v) or not _rows_equal(a_cand_lam, u, b_cand_lam, v)
                    or not _rows_equal(a_pred_z, u, b_pred_z, v) or not _rows_equal(a_pred_lam, u, b_pred_lam, v)):
                ok = False
                break
        out[k] = ok
    return out


def compile_flood_kernels() -> None:
    """Compile (or load) both kernels for the argument types the flood passes (for ``scripts/setup.sh``)."""
    n_z, n_c = 3, 1
    z, lam = np.zeros((2, 2, n_z)), np.zeros((2, 2, n_c))
    tangent = np.zeros((2, 2, n_z + n_c, 2))
    idx = np.zeros(1, np.int64)
    axis = np.array([0.0, 1.0])
    hermite_predictions(z, lam, tangent, np.ones((2, 2), np.bool_), axis, axis, idx, idx, idx, idx + 1, idx, 1.0,
                        np.ones(n_z), 2, 3, 2, np.array([(1, 0), (-1, 0), (0, 1), (0, -1)], np.int64))
    start, rows = np.array([0, 1], np.int64), np.zeros((1, 2), np.int64)
    same_task_rows(start, rows, rows, rows, rows, rows, rows, idx, idx, start, rows, rows, rows, rows, rows, rows,
                   idx, idx)
