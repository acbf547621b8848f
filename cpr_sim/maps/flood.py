"""Flooding of the joint space (JS) and the Cartesian workspace (WS), paper Section 4.2.

A :class:`Grid` discretises either the motor angles (``space="js"``, nodes
solved by the FGSP) or the end-effector position (``space="ws"``, nodes
solved by the IGSP). :func:`flood` explores it breadth-first from a seed:
each node is warm-started from a solved grid neighbour; if that fails it is
retried from every other solved neighbour before it is given up. The
exploration

* continues through unstable nodes (the paper's unstable regions (3), (4)),
* stops at nodes without a solution (no convergence from any solved
  neighbour, or a jump to another branch, see :class:`FloodSettings`; in
  the JS also a step past an in-plane fold, see :func:`fold_sheet_jump`),
  at strain violations and at the grid edge.

It runs level by level (all nodes one grid step further from the seed
at once, in a fixed order), which makes the map independent of how many
processes solve a level; on a worker pool the next level's nodes start
while a level ends wherever their inputs are final, and are kept only if
they are what the level-synchronous flood computes. Where the solution set is multi-valued over the
grid (the JS near q_a1 = q_a2, see :func:`mark_seams`), each node holds the
state the breadth-first front reached first; the seams between sheets are
marked afterwards.

Every node's result is kept in a :class:`FloodState` (grid-shaped arrays,
documented in :data:`NODE_FIELDS`), including the full state ``z``/``λ`` of
solved nodes so that an interrupted flood resumes (:func:`flood` continues
from any partially filled state: its frontier is every solved node with a
neighbour not yet tried from it).

Node (i, j) is ``grid.point(i, j) = (axis0[i], axis1[j])``: (q_a1, q_a2) in
rad for the JS, (x, y) in m for the WS.

Defaults (see :func:`default_grid`): JS q_a1, q_a2 ∈ [−330°, 150°], i.e. ±240°
about the hanging assembly pose (−90°, −90°). The configuration depends on
the difference q_a1 − q_a2 without periodicity (the chains wind up) and on
the mean angle with period 2π; gravity breaks the rotation invariance, so
the mean angle matters too. ±240° covers every distinct mean angle at small
differences and the differences up to the T2b folds that end the JS. WS: the
square |x|, |y| ≤ 0.6 m about the motor axis (the link is 0.564 m long).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from ..progress import progress_bar
from ..energy.robot import CprModel
from ..parallel import WorkerDied, WorkerPool
from ..energy.stability import measures
from ..energy.statics import Equilibrium, SolverSettings, solve_fgsp, state_tangent
from .flood_state import (JS_DEFAULT_RANGE_DEG, JS_DEFAULT_SEED_DEG, NEIGHBOURS, NODE_FIELDS, VALUE_FIELDS,
                          WS_DEFAULT_HALF_SIZE_M, WS_DEFAULT_SEED_M, FloodError, FloodSettings, FloodState, Grid,
                          StopReason, _RecentJumps, _store, _unwound, default_grid, default_seed, fold_sheet_jump,
                          node_values, same_branch, seed_equilibrium, solve_node)
from .flood_levels import (_Claims, _LevelRules, _NodeKernel, _build_tasks, _claim, _merge, _signals_held,
                           _solve_level, _undo_claims)
from .flood_pool import _Pipeline

__all__ = ["Grid", "default_grid", "FloodSettings", "FloodState", "StopReason", "NODE_FIELDS", "VALUE_FIELDS",
           "flood", "solve_node", "node_values", "seed_equilibrium", "FloodError", "NEIGHBOURS",
           "same_branch", "fold_sheet_jump", "mark_seams", "flood_pool", "warm_worker"]
# (the grid, settings, state and node rules live in flood_state, the levels' tasks and merging in flood_levels,
# the pool pipeline in flood_pool; the names above are imported here for the package's users)


# --------------------------------------------------------------------------- #
# Breadth-first flood
# --------------------------------------------------------------------------- #
def warm_worker() -> None:
    """Load the compiled kernels a flood node needs (a :class:`~cpr_sim.parallel.WorkerPool` ``warm`` function:
    new worker processes do it while the seed and the flood's first, small levels are solved in the parent).

    numba loads a cached kernel on its first call, so this solves one node of the default robot (the
    kernels' argument types do not depend on the robot or the variant).
    """
    from ..energy import build_model
    from ..params import load_robot

    model = build_model(load_robot(), variant="spatial")
    eq = solve_fgsp(model, np.radians([-80.0, -100.0]), approach=())
    _NodeKernel(model, "js", "fgsp").attempt(eq.q_a, eq.z, eq.lam, eq.z, SolverSettings())
    state_tangent(model, "igsp", eq.z, eq.lam)
    measures(eq)


def flood_pool(workers: int, *, client=None) -> WorkerPool:
    """Workers for :func:`flood` (``pool=``) and the boundaries: a :class:`~cpr_sim.parallel.WorkerPool` of
    ``workers`` processes (or a Dask ``client``'s workers) that start with the kernels loaded: forked from a
    fork server that imported :mod:`cpr_sim.maps.warm_kernels` (or, without fork servers, each running
    :func:`warm_worker`)."""
    return WorkerPool(workers, client=client, warm=warm_worker, warm_module="cpr_sim.maps.warm_kernels")


def _start(model: CprModel, grid: Grid, seed, state: FloodState | None, settings: FloodSettings) -> FloodState:
    """A new flood state solved at ``seed`` (checked before any other work), or the given one checked."""
    if state is None:
        ij, eq = seed_equilibrium(model, grid, seed, settings.solver)
        state = FloodState.empty(grid, model, ij)
        _store(state, *ij, eq, node_values(eq, grid.space))
        state.arrays["depth"][ij] = 0
        if state.arrays["reason"][ij] != StopReason.EXPANDED:
            raise FloodError(f"the seed node {grid._fmt(grid.point(*ij))} converged but cannot be expanded "
                             f"({StopReason(state.arrays['reason'][ij]).name.lower()}); choose another seed")
    elif state.grid.shape != grid.shape:
        raise FloodError(f"the saved flood has grid shape {state.grid.shape}, not {grid.shape}")
    lay = model.layout
    shape = grid.shape + (lay.n_z + lay.n_constraints, 2)
    if state.tangent is None or state.tangent.shape != shape:
        state.tangent = np.full(shape, np.nan)
    return state


def flood(model: CprModel, grid: Grid, *, seed: "Sequence[float] | Equilibrium | None" = None,
          state: FloodState | None = None, settings: FloodSettings = FloodSettings(), workers: int = 1,
          pool: WorkerPool | None = None, checkpoint: Callable[[FloodState], None] | None = None,
          desc: str | None = None, on_level: Callable[[dict], None] | None = None) -> FloodState:
    """Breadth-first flood of ``grid`` (module docstring); returns the filled :class:`FloodState`.

    The flood goes level by level: every node of the current frontier (in
    order of BFS depth, then index) claims its untried unsolved neighbours;
    each claimed node is solved from its claimants in that order, the
    first success wins. The nodes of a level are independent, so with
    ``workers > 1`` (or a ``pool`` from :func:`flood_pool`, which may be a
    Dask cluster's) they are solved in parallel, and a node of the next
    level starts as soon as the nodes its task depends on are solved (its
    result is checked against the level's own task and limit: :class:`_Pipeline`);
    the map does not depend on the number of workers (tested). The
    branch-jump limit comes from the running median of the accepted jumps
    at the start of each level.

    ``state``: continue a previous (interrupted or partial) flood; without it
    a new one starts at ``seed`` (checked before any other work).
    ``checkpoint(state)`` is called after a level once ``settings.save_every``
    nodes were attempted since the last call, and at the end.
    ``on_level(info)`` (instrumentation) is called after each level with
    ``info`` = {"level", "targets", "chunks" (chunk sizes; [] if the level
    was solved in this process), "wall_s", "node_seconds" (per target, in
    target order)}.
    ``state.meta["flood_profile"]`` records where the time went (seconds
    spent building the levels' tasks, waiting for the solves, merging, and
    the solves' own compute time summed over processes; for the levels
    sent to workers, their wall time and compute time: the processes were
    busy ``parallel_busy_s / (processes · parallel_wall_s)`` of it) and, on
    a pool, how many targets started before their level (``early_targets``)
    and how many of those results held (``early_used``, :class:`_Pipeline`).
    """
    own_pool = None
    if pool is None and workers > 1:
        pool = own_pool = flood_pool(workers)      # its processes start while the seed is solved
    try:
        state = _start(model, grid, seed, state, settings)
    except BaseException:
        if own_pool is not None:
            own_pool.terminate()
        raise
    a = state.arrays
    problem = "fgsp" if grid.space == "js" else "igsp"
    step = float(np.max(grid.step)) * 1.001
    solver = replace(settings.solver, max_step_rad=step, max_step_m=step)
    predictor_solver = replace(solver, min_step_fraction=1.0)   # Newton only, no continuation
    use_predictor = (grid.space == "js") if settings.predictor is None else bool(settings.predictor)
    inv_scale = 1.0 / model.scales.z
    recent = _RecentJumps(state.meta.get("recent_jumps", []), 256)
    model_ref = pool.share(model) if pool is not None and pool.parallel else None
    n_nodes = grid.shape[0] * grid.shape[1]
    n_workers = pool.size if pool is not None else 1
    bar = progress_bar(n_nodes, desc or f"{grid.space.upper()} flood ({model.variant}"
                       + (f", {n_workers} processes" if n_workers > 1 else "") + f"; at most {n_nodes} grid nodes)",
                       "node", enabled=settings.progress, initial=state.n_attempted)   # nodes tried at least once
    shown = state.n_attempted
    since_save = 0
    levels = 0
    t0 = time.perf_counter()
    profile = {"build_s": 0.0, "solve_wall_s": 0.0, "merge_s": 0.0, "busy_s": 0.0,
               "parallel_wall_s": 0.0, "parallel_busy_s": 0.0, "chunks": 0, "levels_in_process": 0,
               "level_sizes": []}
    tangent_failed: set[tuple[int, int]] = set()
    frontier = np.array(sorted(state.frontier(), key=lambda ij: (int(a["depth"][ij]), ij)),
                        dtype=np.int64).reshape(-1, 2)
    claims: _Claims | None = None
    merged: np.ndarray | None = None
    pipe = _Pipeline(model, state, pool, model_ref, inv_scale, tangent_failed, profile) \
        if pool is not None and pool.parallel else None
    try:
        while frontier.shape[0]:
            levels += 1
            tb = time.perf_counter()
            limit = settings.max_jump * recent.median() if len(recent) >= 8 else settings.first_jump
            rules = _LevelRules(grid.space, problem, solver, predictor_solver, use_predictor, limit)
            claims = _claim(state, frontier)
            n_t = claims.tij.shape[0]
            merged = np.zeros(n_t, bool)        # targets of this level whose outcome is stored
            tasks = _build_tasks(model, state, claims, rules, inv_scale, tangent_failed)
            nxt: list[np.ndarray] = []
            jumps: list[tuple[np.ndarray, np.ndarray]] = []
            profile["level_sizes"].append(n_t)
            ts = time.perf_counter()
            profile["build_s"] += ts - tb

            # A level is kept whole or not at all: here its outcomes are merged after it, with SIGINT/SIGTERM
            # held back; on a pool its parts are merged as they come back (the next level's early starts read
            # them) and an unfinished level is rolled back (_Pipeline.rollback). Either way an interrupt drops
            # the unfinished level (its claims are undone below) and a resumed flood repeats it exactly.
            if pipe is not None and pipe.takes(n_t):
                parts, chunk_sizes = pipe.solve_level(levels, claims, tasks, rules, merged, jumps, nxt)
                profile["parallel_wall_s"] += time.perf_counter() - ts
                in_process = False
            else:
                parts = _solve_level(model, tasks, rules, profile)
                chunk_sizes, in_process = [], True
            tm = time.perf_counter()
            profile["solve_wall_s"] += tm - ts
            with _signals_held():
                if in_process:
                    for idx, res in parts:
                        _merge(state, claims, idx, res, merged, jumps, nxt)
                if jumps:
                    t_idx = np.concatenate([t for t, _ in jumps])
                    values = np.concatenate([v for _, v in jumps])
                    for jv in values[np.argsort(t_idx, kind="stable")]:
                        recent.append(jv)
                if pipe is not None:
                    pipe.committed()
            profile["merge_s"] += time.perf_counter() - tm
            if on_level is not None:
                secs = np.zeros(n_t)
                for idx, res in parts:
                    secs[idx] = res.node_seconds
                on_level({"level": levels, "targets": n_t, "wall_s": tm - ts, "node_seconds": secs,
                          "chunks": chunk_sizes})
            since_save += n_t
            tried = state.n_attempted      # a node whose claims failed may be tried again from another side
            bar.update(tried - shown)
            shown = tried
            nx = np.concatenate(nxt) if nxt else np.zeros((0, 2), np.int64)
            frontier = nx[np.lexsort((nx[:, 1], nx[:, 0]))] if nx.shape[0] else nx
            if checkpoint is not None and since_save >= settings.save_every:
                state.meta["recent_jumps"] = list(recent)
                checkpoint(state)
                since_save = 0
    except BaseException as exc:
        # keep the finished levels; the unfinished one is dropped (on a pool: its merged part rolled back)
        # and its claims are untried again, so the state is at a level boundary and a resumed flood solves
        # those nodes as the uninterrupted one would.
        if pipe is not None:
            pipe.rollback(merged)
        _undo_claims(state, claims, merged)
        if isinstance(exc, (KeyboardInterrupt, WorkerDied)):
            # The worker processes ignore SIGINT (cpr_sim.parallel): stop them now rather than wait for their
            # chunks. A worker that died (killed, out of memory) ends the flood the same way: what the finished
            # levels hold is saved. (Any other error saves nothing; the state in memory is consistent.)
            if own_pool is not None:
                own_pool.terminate()
                own_pool = None
            state.meta["recent_jumps"] = list(recent)
            if checkpoint is not None:
                state.meta["interrupted"] = True       # the checkpoint saves now, whatever its own schedule
                checkpoint(state)
        raise
    finally:
        if pipe is not None:
            pipe.close()
        if own_pool is not None:
            own_pool.close()
        bar.close()
    state.meta["recent_jumps"] = list(recent)
    state.meta["flood_seconds"] = state.meta.get("flood_seconds", 0.0) + time.perf_counter() - t0
    state.meta["levels"] = state.meta.get("levels", 0) + levels
    state.meta["flood_profile"] = {**{k: v for k, v in profile.items() if k != "level_sizes"},
                                   "processes": n_workers, "levels": levels,
                                   "largest_level": max(profile["level_sizes"], default=0),
                                   "median_level": float(np.median(profile["level_sizes"]))
                                   if profile["level_sizes"] else 0.0}
    if checkpoint is not None:
        checkpoint(state)
    return state


# --------------------------------------------------------------------------- #
# Sheet seams
# --------------------------------------------------------------------------- #
def mark_seams(model: CprModel, state: FloodState, settings: FloodSettings = FloodSettings()) -> int:
    """Mark grid edges whose two solved nodes lie on different branches (sheets); returns their number.

    Where the solution set over the grid is multi-valued (the JS near the
    stretched line q_a1 = q_a2: inside the cusp of the T2a folds two stable
    configurations exist, the opened one and the sagging one, joined through
    the hanging pose), two flood fronts can arrive on different sheets and
    meet along a seam. A node that failed from one side (the fold) is then
    solved from the other, and nothing in the per-node data shows the fold.
    An edge between solved nodes is a seam candidate if solving across it
    failed during the flood (``failed`` bit) or if its scaled shape change
    exceeds ``settings.max_jump`` × the median over all edges; a candidate
    is a seam unless Newton from one end, at the other end's point, returns
    that end's stored state (:func:`same_branch`, either way round). Sets
    the symmetric ``seam`` bits and ``state.meta["seams_checked"]``.
    """
    a = state.arrays
    grid = state.grid
    n0, n1 = grid.shape
    d = model.layout.d
    inv_z = 1.0 / model.scales.z
    inv = inv_z[d]
    step = float(np.max(grid.step)) * 1.001
    # Newton only (same_branch), full steps from one grid step away: where it converges it does so in a few
    # iterations, and a line search only prolongs the failures (as for the boundary bisection)
    solver = replace(settings.solver, max_step_rad=step, max_step_m=step, line_search=False, max_iterations=8)
    problem = "fgsp" if grid.space == "js" else "igsp"
    ok = a["solved"]
    edges = []
    jumps = []
    for k in (0, 2):                       # (1, 0) and (0, 1): every edge once, from its lower node
        di, dj = NEIGHBOURS[k]
        back = NEIGHBOURS.index((-di, -dj))
        A = (slice(0, n0 - di), slice(0, n1 - dj))
        B = (slice(di, n0), slice(dj, n1))
        both = ok[A] & ok[B]
        zb = _unwound(model, np.nan_to_num(state.z[B]), np.nan_to_num(state.z[A]))
        dz = (zb[..., d] - state.z[A][..., d]) * inv
        jump = np.where(both, np.max(np.abs(dz), axis=-1, initial=0.0, where=both[..., None]), np.nan)
        failed = (((a["failed"][A] >> k) & 1) | ((a["failed"][B] >> back) & 1)).astype(bool)
        edges.append((k, back, both, jump, failed))
        jumps.append(jump[both])
    all_j = np.concatenate(jumps) if jumps else np.zeros(0)
    if all_j.size == 0:
        state.meta["seams_checked"] = True
        return 0
    limit = settings.max_jump * float(np.median(all_j))
    a["seam"][:] = 0
    count = 0
    for k, back, both, jump, failed in edges:
        di, dj = NEIGHBOURS[k]
        cand = both & (failed | (jump > limit))
        for i, j in zip(*np.nonzero(cand)):
            i, j = int(i), int(j)
            ii, jj = i + di, j + dj
            ea = state.equilibrium(model, i, j, problem)
            eb = state.equilibrium(model, ii, jj, problem)
            if same_branch(model, grid.space, grid.point(ii, jj), ea, eb, solver, inv_z) or \
                    same_branch(model, grid.space, grid.point(i, j), eb, ea, solver, inv_z):
                continue
            a["seam"][i, j] |= np.uint8(1 << k)
            a["seam"][ii, jj] |= np.uint8(1 << back)
            count += 1
    state.meta["seams_checked"] = True
    return count
