"""The flood's levels: their tasks, how a chunk of them is solved (in this process or a worker), claims, the
Hermite predictions, and merging the results into the :class:`~cpr_sim.maps.flood_state.FloodState`.

Arrays in, arrays out (cheap to pickle): :class:`_Tasks` and :class:`_Results`; :func:`_solve_target` holds the
node rules of the module docstring of :mod:`cpr_sim.maps.flood`.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..energy.robot import CprModel
from ..parallel import WorkerPool, shared
from ..energy.statics import Equilibrium, SolverSettings, Status, newton, problem_indices, state_tangent
from .flood_state import (_BACK, _FILL_ROW, _V, NEIGHBOURS, FloodState, StopReason, _jump, _values_row,
                          fold_sheet_jump, node_values, same_branch, solve_node)


# --------------------------------------------------------------------------- #
# A level's tasks and their solution
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class _LevelRules:
    space: str
    problem: str
    solver: SolverSettings
    predictor_solver: SolverSettings
    use_predictor: bool
    limit: float


class _Tasks(NamedTuple):
    """The targets of one chunk of a level and their candidate neighbours, as arrays (cheap to pickle).

    Target t has the candidates ``start[t]:start[t + 1]`` (in claim order); a candidate's ``pred_z`` row is
    NaN where it has no predictor.
    """

    points: np.ndarray          # (T, 2) target grid points
    start: np.ndarray           # (T + 1,) candidate offsets
    cand_points: np.ndarray     # (C, 2)
    cand_z: np.ndarray          # (C, n_z)
    cand_lam: np.ndarray        # (C, n_c)
    pred_z: np.ndarray          # (C, n_z)
    pred_lam: np.ndarray        # (C, n_c)
    cand_n_neg: np.ndarray      # (C,) the candidates' numbers of negative H_r eigenvalues

    #: the fields with a row per candidate (the others: a row per target, and ``start``; :func:`_select`)
    PER_CANDIDATE = ("cand_points", "cand_z", "cand_lam", "pred_z", "pred_lam", "cand_n_neg")


class _Results(NamedTuple):
    """What a chunk's targets came to (arrays in target order) and the seconds the chunk took to solve."""

    used: np.ndarray            # (T,) position of the candidate a target was solved from, -1 if none
    reason: np.ndarray          # (T,) StopReason of the target (solved: expanded / strain / analysis failed)
    failed: np.ndarray          # (C,) the candidate's attempt failed
    z: np.ndarray               # (T, n_z)
    lam: np.ndarray             # (T, n_c)
    tangent: np.ndarray         # (T, n_z + n_c, 2), NaN if not known
    values: np.ndarray          # (T, len(VALUE_FIELDS))
    jump: np.ndarray            # (T,) shape change if it joins the running median, else NaN
    pred_jump: np.ndarray       # (C,) the jump of the candidate's predictor solve compared with 2 x limit, else NaN
    cand_jump: np.ndarray       # (C,) the jump of the candidate's solve compared with the limit, else NaN
    seconds: float
    node_seconds: np.ndarray    # (T,) the time each target took

    #: the fields with a row per candidate (the others: a row per target, and ``seconds``; :func:`_select`)
    PER_CANDIDATE = ("failed", "pred_jump", "cand_jump")


class _Solved(NamedTuple):
    z: np.ndarray
    lam: np.ndarray
    tangent: np.ndarray | None
    row: np.ndarray             # VALUE_FIELDS
    reason: int                 # expanded / strain limit / analysis failed
    jump: float                 # shape change from the neighbour it was started from (_jump)


class _NodeKernel:
    """The constant arguments of :func:`~cpr_sim.energy.kernels.node.flood_node_kernel` for one model and problem
    (built once per chunk of a level), and the call."""

    def __init__(self, model: CprModel, space: str, problem: str) -> None:
        self.model, self.space, self.problem = model, space, problem
        self.param, self.unknown = problem_indices(model, problem)
        stacked = model.stacked_assembly_data
        md = model.measure_data
        self.compiled = stacked is not None and md.curvature_tables is not None
        if not self.compiled:
            return
        lay, sc = model.layout, model.scales
        self.head = (model.planar, *stacked, np.zeros(3))
        self.mid = (self.unknown, sc.z, sc.lam, sc.grad_rows, sc.con_rows, lay.x.start, lay.x.stop)
        self.tail = (self.param, md.energy_scale, lay.a.start, lay.a.stop, lay.d.start, lay.d.stop, lay.p.start,
                     lay.p.stop, model.out_of_plane_mask, md.material, lay.e.stop, md.curvature_tables,
                     md.leg_starts, md.radii, float(model.strain_limit), space == "js")
        self.inv_scale = 1.0 / sc.z

    def attempt(self, point: np.ndarray, z0: np.ndarray, lam0: np.ndarray, z_ref: np.ndarray,
                settings: SolverSettings) -> "_Solved | None":
        """One Newton solve at ``point`` from (z0, λ0), measured, with its tangent and its jump from ``z_ref``;
        None if it fails."""
        z0 = z0.copy()
        z0[self.param] = point
        model = self.model
        if not self.compiled:                  # legs of different shapes: the Python path
            z, lam, st, it, hist, ev = newton(model, z0, lam0, self.unknown, settings)
            if st != Status.SUCCESS:
                return None
            eq = Equilibrium(model, z, lam, True, st, "flood node", it, hist[-1], tuple(hist), self.problem, ev)
            return _solved_from_equilibrium(model, self.space, self.problem, eq, z_ref)
        from ..energy.kernels.node import flood_node_kernel

        z, lam, st, tangent, tangent_ok, row, reason, jump, plain = flood_node_kernel(
            *self.head, z0, np.ascontiguousarray(lam0), *self.mid, float(settings.tol), int(settings.max_iterations),
            bool(settings.line_search), *self.tail, np.ascontiguousarray(z_ref), self.inv_scale)
        if st != Status.SUCCESS:
            return None
        if not plain:
            jump = _jump(model, z, z_ref, self.inv_scale)
        return _Solved(z, lam, tangent if tangent_ok else None, row, int(reason), float(jump))


def _solved_from_equilibrium(model: CprModel, space: str, problem: str, eq: Equilibrium,
                             z_ref: np.ndarray) -> _Solved:
    """A :class:`_Solved` from an :class:`Equilibrium` of the Python path (continuation, no compiled kernel)."""
    row, reason = _values_row(node_values(eq, space))
    return _Solved(eq.z, eq.lam, state_tangent(model, problem, eq.z, eq.lam), row, reason,
                   _jump(model, eq.z, z_ref, 1.0 / model.scales.z))


def _solve_target(kern: _NodeKernel, point: np.ndarray, tasks: _Tasks, t: int, rules: _LevelRules,
                  pred_jump: np.ndarray, cand_jump: np.ndarray) -> tuple[int, int, list[int], _Solved | None, float]:
    """Solve target ``t`` of ``tasks`` from its candidates in order (module docstring: the node rules).

    Returns (position of the candidate used or -1, stop reason, failed positions, the solution, its jump).
    ``pred_jump``/``cand_jump`` (the target's candidate rows) receive every jump compared with the level's
    limit (the only input of the outcome that is not in ``tasks``: a result computed with another limit
    holds if each of these lies on the same side of both).
    Per candidate: Newton from the predictor (if any; accepted within twice the jump limit), else Newton
    from the candidate's own state, then the continuation from that state (half steps first: the full
    step was just tried); a converged jump beyond the limit must pass :func:`same_branch`, and a JS step
    must not cross an in-plane fold (:func:`fold_sheet_jump`).
    """
    failed: list[int] = []
    reason = int(StopReason.NO_SOLUTION)
    model, space, problem = kern.model, rules.space, rules.problem
    inv_scale = 1.0 / model.scales.z
    c0, c1 = int(tasks.start[t]), int(tasks.start[t + 1])
    for pos in range(c1 - c0):
        c = c0 + pos
        z_c, lam_c = tasks.cand_z[c], tasks.cand_lam[c]
        sol = None
        if rules.use_predictor and np.isfinite(tasks.pred_z[c, 0]):
            sol = kern.attempt(point, tasks.pred_z[c], tasks.pred_lam[c], z_c, rules.predictor_solver)
            if sol is not None:
                pred_jump[pos] = sol.jump
            if sol is not None and sol.jump > 2.0 * rules.limit:
                sol = None
        if sol is None:
            # (the full step from the neighbour's own state also after a failed predictor: on the stretched
            # line q_a1 = q_a2 it converges where the continuation's half steps fail)
            sol = kern.attempt(point, z_c, lam_c, z_c, rules.solver)
        start = None
        if sol is None:
            start = Equilibrium(model, z_c.copy(), lam_c.copy(), True, Status.SUCCESS, "flood neighbour", 0, 0.0,
                                (), problem)
            eq = solve_node(model, space, point, start, rules.solver, warm_newton=False)
            if eq.success:
                sol = _solved_from_equilibrium(model, space, problem, eq, z_c)
        if sol is None:
            failed.append(pos)
            reason = int(StopReason.NO_SOLUTION)
            continue
        jump = sol.jump
        cand_jump[pos] = jump
        if jump > rules.limit:
            if start is None:
                start = Equilibrium(model, z_c.copy(), lam_c.copy(), True, Status.SUCCESS, "flood neighbour", 0,
                                    0.0, (), problem)
            eq = Equilibrium(model, sol.z, sol.lam, True, Status.SUCCESS, "flood node", 0, 0.0, (), problem)
            if not same_branch(model, space, tasks.cand_points[c], eq, start, rules.solver, inv_scale):
                failed.append(pos)
                reason = int(StopReason.BRANCH_JUMP)
                continue
        if space == "js" and _row_crosses_fold(sol, int(tasks.cand_n_neg[c])):
            failed.append(pos)
            reason = int(StopReason.BRANCH_JUMP)
            continue
        return pos, sol.reason, failed, sol, (jump if jump <= rules.limit else math.nan)
    return -1, reason, failed, None, math.nan


def _row_crosses_fold(sol: _Solved, n_neg_parent: int) -> bool:
    """:func:`fold_sheet_jump` on a solution's value row."""
    if sol.reason == StopReason.ANALYSIS_FAILED:
        return False
    row = sol.row
    return fold_sheet_jump({"negative_eigenvalues": row[_V["negative_eigenvalues"]],
                            "lowest_mode_out_of_plane": row[_V["lowest_mode_out_of_plane"]]}, n_neg_parent)


def _solve_tasks(model: CprModel, rules: _LevelRules, tasks: _Tasks) -> _Results:
    """Solve every target of ``tasks`` (in this process or a worker): a :class:`_Results`."""
    t0 = time.perf_counter()
    kern = _NodeKernel(model, rules.space, rules.problem)
    n_t = tasks.points.shape[0]
    n_z, n_c = tasks.cand_z.shape[1], tasks.cand_lam.shape[1]
    used = np.full(n_t, -1, np.int32)
    reason = np.zeros(n_t, np.int8)
    failed = np.zeros(tasks.cand_z.shape[0], bool)
    z = np.full((n_t, n_z), np.nan)
    lam = np.full((n_t, n_c), np.nan)
    tangent = np.full((n_t, n_z + n_c, 2), np.nan)
    values = np.tile(_FILL_ROW, (n_t, 1))
    jump = np.full(n_t, np.nan)
    pred_jump = np.full(failed.size, np.nan)
    cand_jump = np.full(failed.size, np.nan)
    node_seconds = np.zeros(n_t)
    for t in range(n_t):
        ts = time.perf_counter()
        c0, c1 = int(tasks.start[t]), int(tasks.start[t + 1])
        pos, why, bad, sol, jv = _solve_target(kern, tasks.points[t], tasks, t, rules, pred_jump[c0:c1],
                                               cand_jump[c0:c1])
        node_seconds[t] = time.perf_counter() - ts
        used[t], reason[t] = pos, why
        failed[int(tasks.start[t]) + np.asarray(bad, dtype=np.int64)] = True
        if sol is not None:
            z[t], lam[t], values[t], jump[t] = sol.z, sol.lam, sol.row, jv
            if sol.tangent is not None:
                tangent[t] = sol.tangent
    return _Results(used, reason, failed, z, lam, tangent, values, jump, pred_jump, cand_jump,
                    time.perf_counter() - t0, node_seconds)


def _solve_chunk(model_ref, rules: _LevelRules, tasks: _Tasks) -> _Results:
    """A worker's chunk of a level (the model is shared once per worker: :func:`cpr_sim.parallel.shared`)."""
    return _solve_tasks(shared(model_ref), rules, tasks)


def _chunks(n: int, n_procs: int, salt: int, dask: bool, *, div: float = 2.0,
            smallest: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """How a level's n tasks go to ``n_procs`` processes: (an order of the task indices, chunk boundaries in it).

    Shuffled (a fixed permutation per level, so that the costly nodes next to a fold do not share a chunk), in
    chunks that shrink as the level proceeds (guided scheduling: size = remaining / (``div`` n_procs), at least
    ``smallest``; the defaults are the flood's, other values are for benchmarks/replay_flood_levels.py),
    so the processes finish together; on a Dask cluster (milliseconds of scheduling and round trips per task)
    one interleaved chunk per worker.

    Simulated from the node times of a 1-process 200 x 200 spatial JS flood (``benchmarks/sim_flood_schedule.py``)
    with the measured 0.33 ms per local chunk: guided chunks of shuffled nodes keep 2 processes 96 % busy in
    the levels they solve (slowest first: 90 %, one interleaved chunk per process: 94 %); with 7 ms per chunk
    (Dask) one interleaved chunk per worker does best (88 %; guided: 67 %)."""
    if dask:
        parts = [np.arange(k, n, n_procs) for k in range(min(n_procs, n))]
        return np.concatenate(parts), np.r_[0, np.cumsum([p.size for p in parts])]
    bounds, pos = [0], 0
    while pos < n:
        pos += min(n - pos, max(smallest, math.ceil((n - pos) / (div * n_procs))))
        bounds.append(pos)
    return np.random.default_rng(salt).permutation(n), np.array(bounds)


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM back in the main thread: their handlers run when the block ends."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[tuple[int, object]] = []
    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        old[sig] = signal.signal(sig, lambda signum, frame: pending.append((signum, frame)))
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        for signum, frame in pending[:1]:
            handler = old[signum]
            if callable(handler):
                handler(signum, frame)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(signum)


class _Claims(NamedTuple):
    """A level's claims: candidate (i, j, k) rows grouped by target, targets in the order of their first claim."""

    cands: np.ndarray           # (C, 3) claimant i, j and the direction k (NEIGHBOURS) to its target
    start: np.ndarray           # (T + 1,) target t has the candidates start[t]:start[t + 1], in claim order
    tij: np.ndarray             # (T, 2) the targets


def _claim(state: FloodState, frontier: np.ndarray) -> _Claims:
    """Every frontier node (rows of ``frontier``, in order) claims its untried unsolved neighbours (in the
    order of NEIGHBOURS); each target's candidates are its claimants in that order, the targets ordered by
    their first claim.

    The claims are marked ``tried`` on the claimants, so an interrupt can undo them (:func:`_undo_claims`).
    """
    a = state.arrays
    n0, n1 = state.grid.shape
    tried, solved = a["tried"], a["solved"]
    fi, fj = frontier[:, 0], frontier[:, 1]
    rows = []
    for k, (di, dj) in enumerate(NEIGHBOURS):
        ti, tj = fi + di, fj + dj
        ok = (ti >= 0) & (ti < n0) & (tj >= 0) & (tj < n1) & ((tried[fi, fj] >> k) & 1 == 0)
        ok[ok] = ~solved[ti[ok], tj[ok]]
        rows.append(np.column_stack((np.flatnonzero(ok) * 4 + k, fi[ok], fj[ok], np.full(int(ok.sum()), k), ti[ok], tj[ok])))
    c = np.concatenate(rows).astype(np.int64) if rows else np.zeros((0, 6), np.int64)
    c = c[np.argsort(c[:, 0], kind="stable")]                  # claim order: frontier position, then k
    lin = c[:, 4] * n1 + c[:, 5]
    uniq, first, inverse = np.unique(lin, return_index=True, return_inverse=True)
    rank = np.empty(uniq.size, np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(uniq.size)   # targets in the order of their first claim
    order = np.argsort(rank[inverse], kind="stable")
    c = c[order]
    counts = np.bincount(rank[inverse], minlength=uniq.size)
    np.bitwise_or.at(tried, (c[:, 1], c[:, 2]), (1 << c[:, 3]).astype(np.uint8))
    tij = c[np.r_[0, np.cumsum(counts)[:-1]], 4:6] if c.shape[0] else np.zeros((0, 2), np.int64)
    return _Claims(np.ascontiguousarray(c[:, 1:4]), np.r_[0, np.cumsum(counts)].astype(np.int64),
                   np.ascontiguousarray(tij))


def _ensure_tangents(model: CprModel, state: FloodState, problem: str, ni: np.ndarray, nj: np.ndarray,
                     failed: set) -> int:
    """Compute the missing tangents of the solved nodes (ni, nj) (a resumed flood's, the seed's): the same
    numbers the node's own solve gave (:func:`~cpr_sim.energy.statics.state_tangent`). Returns how many it
    computed."""
    missing = state.arrays["solved"][ni, nj] & np.isnan(state.tangent[ni, nj, 0, 0])
    computed = 0
    for i, j in set(zip(ni[missing].tolist(), nj[missing].tolist())):
        if (i, j) in failed:
            continue
        tan = state_tangent(model, problem, state.z[i, j], state.lam[i, j])
        if tan is None:
            failed.add((i, j))
        else:
            state.tangent[i, j] = tan
            computed += 1
    return computed


_NB = np.array(NEIGHBOURS, dtype=np.int64)     # NEIGHBOURS as the kernel takes them


def _predictions(model: CprModel, state: FloodState, ci, cj, ck, ti, tj, limit: float, inv_scale: np.ndarray,
                 problem: str, tangent_failed: set) -> tuple[np.ndarray, np.ndarray]:
    """Predicted [z; λ] at the targets (ti, tj) from the candidates (ci, cj) (claim direction ``ck``): the
    compiled :func:`~cpr_sim.energy.kernels.flood.hermite_predictions` (the rows of :func:`predictions_numpy`),
    after computing the tangents it found missing (a resumed flood's, the seed's)."""
    from ..energy.kernels.flood import hermite_predictions

    d = model.layout.d
    ci, cj, ck, ti, tj = (np.ascontiguousarray(x, dtype=np.int64) for x in (ci, cj, ck, ti, tj))
    args = (state.z, state.lam, state.tangent, state.arrays["solved"], state.grid.axis0, state.grid.axis1,
            ci, cj, ck, ti, tj, float(limit), np.ascontiguousarray(inv_scale, dtype=np.float64), int(d.start),
            int(d.stop), int(model.n_motors), _NB)
    pred_z, pred_lam, missing = hermite_predictions(*args)
    if missing.any():
        n0, n1 = state.grid.shape
        mi, mj, mk = ci[missing], cj[missing], ck[missing]
        bi, bj = mi - _NB[mk, 0], mj - _NB[mk, 1]
        inside = (bi >= 0) & (bi < n0) & (bj >= 0) & (bj < n1)
        bi, bj = bi[inside], bj[inside]
        back = state.arrays["solved"][bi, bj]
        if _ensure_tangents(model, state, problem, np.r_[mi, bi[back]], np.r_[mj, bj[back]], tangent_failed):
            pred_z, pred_lam, _ = hermite_predictions(*args)
    return pred_z, pred_lam


def predictions_numpy(model: CprModel, state: FloodState, ci, cj, ck, ti, tj, limit: float, inv_scale: np.ndarray,
                      problem: str, tangent_failed: set) -> tuple[np.ndarray, np.ndarray]:
    """Predicted [z; λ] at the targets (ti, tj) from the candidates (ci, cj) (claim direction ``ck``), vectorised
    with numpy: the twin the tests compare :func:`~cpr_sim.energy.kernels.flood.hermite_predictions` with.

    With the line coordinate s (the candidate at 0, the target at h, the node behind at −h_b) and the
    tangents T along the line: the cubic Hermite extrapolation from the candidate and the node behind it
    (where that is solved, its shape within ``limit`` of the candidate's — the same branch — and both tangents
    are known), else the quadratic one (tangent at the candidate only), else the candidate's tangent step
    y + h T; NaN rows where the candidate's tangent is unknown (then no predictor).
    """
    grid = state.grid
    n0, n1 = grid.shape
    nb = np.asarray(NEIGHBOURS)
    di, dj = nb[ck, 0], nb[ck, 1]
    axis = np.where(di != 0, 0, 1)
    coord = np.where(axis[:, None] == 0, grid.axis0[np.column_stack((ci, ti, np.clip(ci - di, 0, n0 - 1)))],
                     grid.axis1[np.column_stack((cj, tj, np.clip(cj - dj, 0, n1 - 1)))])
    h = coord[:, 1] - coord[:, 0]
    hb = coord[:, 0] - coord[:, 2]
    bi, bj = ci - di, cj - dj
    inside = (bi >= 0) & (bi < n0) & (bj >= 0) & (bj < n1)
    bi, bj = np.where(inside, bi, ci), np.where(inside, bj, cj)
    back = inside & state.arrays["solved"][bi, bj]
    _ensure_tangents(model, state, problem, np.r_[ci, bi[back]], np.r_[cj, bj[back]], tangent_failed)
    y_c = np.concatenate([state.z[ci, cj], state.lam[ci, cj]], axis=1)
    y_b = np.concatenate([state.z[bi, bj], state.lam[bi, bj]], axis=1)
    m_c = state.tangent[ci, cj, :, axis]          # d[z; λ]/d(the line's grid coordinate), (C, n_z + n_c)
    m_b = state.tangent[bi, bj, :, axis]
    d = model.layout.d
    n_a = model.n_motors
    z_c, z_b = state.z[ci, cj], state.z[bi, bj]
    with np.errstate(invalid="ignore"):
        same = (np.max(np.abs((z_b[:, d] - z_c[:, d]) * inv_scale[d]), axis=1, initial=0.0) <= limit) & \
            np.all(np.abs(z_b[:, :n_a] - z_c[:, :n_a]) <= math.pi, axis=1)
    back &= same
    has_c = np.all(np.isfinite(m_c), axis=1)
    has_b = back & np.all(np.isfinite(m_b), axis=1)
    hh, hbb = h[:, None], np.where(back, hb, 1.0)[:, None]
    with np.errstate(invalid="ignore"):
        d1 = (y_b - y_c + m_c * hbb) / hbb ** 2
        d2 = (m_b - m_c) / hbb
        cubic = y_c + m_c * hh + (3.0 * d1 + d2) * hh ** 2 + (d2 + 2.0 * d1) / hbb * hh ** 3
        quad = y_c + m_c * hh + d1 * hh ** 2
        first = y_c + m_c * hh
    pred = np.where(has_b[:, None], cubic, np.where((back & ~has_b)[:, None], quad, first))
    pred[~has_c] = np.nan
    n_z = model.layout.n_z
    return pred[:, :n_z], pred[:, n_z:]


def _build_tasks(model: CprModel, state: FloodState, claims: _Claims, rules: _LevelRules, inv_scale: np.ndarray,
                 tangent_failed: set) -> _Tasks:
    """The level's :class:`_Tasks` (all targets of ``claims``)."""
    grid = state.grid
    cands, start, tij = claims
    ci, cj, ck = cands[:, 0], cands[:, 1], cands[:, 2]
    owner = np.repeat(np.arange(tij.shape[0]), np.diff(start))
    ti, tj = tij[owner, 0], tij[owner, 1]
    lay = model.layout
    if rules.use_predictor and cands.shape[0]:
        pred_z, pred_lam = _predictions(model, state, ci, cj, ck, ti, tj, rules.limit, inv_scale, rules.problem,
                                        tangent_failed)
    else:
        pred_z = np.full((cands.shape[0], lay.n_z), np.nan)
        pred_lam = np.full((cands.shape[0], lay.n_constraints), np.nan)
    points = np.column_stack((grid.axis0[tij[:, 0]], grid.axis1[tij[:, 1]]))
    cand_points = np.column_stack((grid.axis0[ci], grid.axis1[cj]))
    return _Tasks(points, start, cand_points, state.z[ci, cj], state.lam[ci, cj], pred_z, pred_lam,
                  state.arrays["negative_eigenvalues"][ci, cj].astype(np.int64))


def _ranges(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)]), vectorised."""
    n = hi - lo
    if n.size == 0 or n.sum() == 0:
        return np.zeros(0, np.int64)
    return np.repeat(lo - np.r_[0, np.cumsum(n)[:-1]], n) + np.arange(int(n.sum()))


def _select(rec, start: np.ndarray, rows: np.ndarray):
    """The targets ``rows`` of ``rec`` (a :class:`_Tasks` or :class:`_Results`; ``start``: its candidate
    offsets), in that order, as a record of their own: per-target arrays by row, per-candidate ones
    (``PER_CANDIDATE``) by the rows' candidates; a task's ``start`` renumbered, a result's ``seconds`` 0."""
    lo, hi = start[rows], start[rows + 1]
    cs = _ranges(lo, hi)
    out = {}
    for f in rec._fields:
        if f == "start":
            out[f] = np.r_[0, np.cumsum(hi - lo)]
        elif f == "seconds":
            out[f] = 0.0
        else:
            out[f] = getattr(rec, f)[cs if f in rec.PER_CANDIDATE else rows]
    return type(rec)(**out)


def _subset(tasks: _Tasks, idx: np.ndarray) -> _Tasks:
    """The targets ``idx`` of ``tasks`` (and their candidates), as a :class:`_Tasks` of their own."""
    return _select(tasks, tasks.start, idx)


def _slice(tasks: _Tasks, a: int, b: int) -> _Tasks:
    """The targets a..b-1 of ``tasks`` (views: a chunk pickles only its own rows)."""
    c0, c1 = int(tasks.start[a]), int(tasks.start[b])
    return _Tasks(**{f: tasks.start[a:b + 1] - c0 if f == "start" else
                     getattr(tasks, f)[c0:c1] if f in _Tasks.PER_CANDIDATE else getattr(tasks, f)[a:b]
                     for f in _Tasks._fields})


def _joined(results: list[_Results]) -> _Results:
    """The chunks' results of a level as one :class:`_Results` (in chunk order)."""
    if len(results) == 1:
        return results[0]
    return _Results(*(np.concatenate([getattr(r, f) for r in results]) for f in _Results._fields[:-2]),
                    sum(r.seconds for r in results), np.concatenate([r.node_seconds for r in results]))


def _merge(state: FloodState, claims: _Claims, idx: np.ndarray, res: _Results, merged: np.ndarray,
           jumps: list, nxt: list) -> None:
    """Store the results ``res`` of the targets ``idx`` of a level: solved nodes, failed claims, stop reasons.

    Every target of a level is a different node, so merging in any order gives the same state (the
    running-median jumps are appended in target order after the level). ``merged`` (T,) marks the targets
    stored.
    """
    a = state.arrays
    if idx.size == 0:
        return
    cands, start, tij = claims
    lo = start[idx]
    bad = _ranges(lo, start[idx + 1])[res.failed]
    if bad.size:
        np.bitwise_or.at(a["failed"], (cands[bad, 0], cands[bad, 1]), (1 << cands[bad, 2]).astype(np.uint8))
    ii, jj = tij[idx, 0], tij[idx, 1]
    ok = res.used >= 0
    a["reason"][ii[~ok], jj[~ok]] = res.reason[~ok]
    merged[idx] = True
    if not np.any(ok):
        return
    ii, jj = ii[ok], jj[ok]
    used = lo[ok] + res.used[ok]
    a["depth"][ii, jj] = a["depth"][cands[used, 0], cands[used, 1]] + 1
    a["tried"][ii, jj] |= (1 << _BACK[cands[used, 2]]).astype(np.uint8)          # not back where it came from
    for k, n in _V.items():
        a[k][ii, jj] = res.values[ok, n]
    state.z[ii, jj] = res.z[ok]
    state.lam[ii, jj] = res.lam[ok]
    state.tangent[ii, jj] = res.tangent[ok]
    reason = res.reason[ok]
    a["reason"][ii, jj] = reason
    a["solved"][ii, jj] = True
    jv = res.jump[ok]
    has = np.isfinite(jv)
    jumps.append((idx[ok][has], jv[has]))
    exp = reason == StopReason.EXPANDED
    nxt.append(np.column_stack((ii[exp], jj[exp])))


#: the smallest level sent to the workers: local ones (a chunk's round trip ~0.12 ms, a node ~1 ms) and a Dask
#: cluster's (milliseconds per task and round trip); measured in benchmarks/NOTES.md
MIN_PARALLEL_LEVEL = {"local": 4, "dask": 16}


def _min_parallel(pool: WorkerPool) -> int:
    return MIN_PARALLEL_LEVEL["dask" if pool.client is not None else "local"]


def _solve_level(model: CprModel, tasks: _Tasks, rules: _LevelRules, profile: dict) -> list[tuple[np.ndarray,
                                                                                                  _Results]]:
    """Solve every target of a level in this process (without a pool, small levels, and levels while the
    workers start; on a pool: :class:`_Pipeline`); returns [(target indices, their results)], for :func:`_merge`."""
    res = _solve_tasks(model, rules, tasks)
    profile["busy_s"] += res.seconds
    profile["levels_in_process"] += 1
    return [(np.arange(tasks.points.shape[0]), res)]


def _undo_claims(state: FloodState, claims: _Claims | None, merged: np.ndarray | None) -> None:
    """Mark the claims of an unfinished level untried again, so that a resumed flood repeats the level."""
    if claims is None:
        return
    a = state.arrays
    cands, start, _ = claims
    owner = np.repeat(np.arange(start.size - 1), np.diff(start))
    undo = cands[~merged[owner]]
    np.bitwise_and.at(a["tried"], (undo[:, 0], undo[:, 1]), (~(1 << undo[:, 2]) & 0xFF).astype(np.uint8))
