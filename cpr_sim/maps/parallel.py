"""Local parallelism for one map: a tiled flood and parallel boundary location.

Tiled flood (``workers > 1``):

1. a coarse flood on every ``stride``-th node (sequential, ~1/stride² of
   the work) seeds the whole connected region;
2. the grid is cut into strips along axis 0; each strip is flooded in its
   own process from the coarse nodes (and any node already solved, when
   resuming) inside it, never leaving the strip;
3. a sequential pass continues from the merged frontier, i.e. across the
   strip borders and into anything the coarse pass did not reach.

Every node is still warm-started from a solved grid neighbour and obeys the
same stop rules, so the result equals a sequential flood up to which
neighbour a node was first solved from. After each strip returns the
merged state is checkpointed, so an interrupted run resumes.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace

import numpy as np

from ..energy.flooding import EDGE_BITS, NODE_FIELDS, FloodSettings, FloodState, Grid, _store, flood, node_values, \
    seed_equilibrium
from ..energy.robot import CprModel
from .boundaries import BoundarySettings, Crossing, locate_crossing, median_inverse_condition_T1

__all__ = ["default_workers", "tiled_flood", "parallel_locate"]


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def _single_threaded_blas() -> None:
    """Worker initializer: one BLAS thread per process.

    The matrices are small, so BLAS threads only oversubscribe the cores when
    every core already runs a worker (2 workers x 2 OpenBLAS threads on 2 cores
    made each node ~35 % slower); results are unchanged.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:   # optional: without it the workers keep the BLAS default
        return
    global _BLAS_LIMIT
    _BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")


_BLAS_LIMIT = None


def _pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_blas)


def _substate(state: FloodState, sl: slice) -> FloodState:
    g = Grid(state.grid.space, state.grid.axis0[sl], state.grid.axis1)
    arrays = {k: v[sl].copy() for k, v in state.arrays.items()}
    si = state.seed_index
    return FloodState(g, arrays, state.z[sl].copy(), state.lam[sl].copy(),
                      (min(max(si[0] - (sl.start or 0), 0), g.shape[0] - 1), si[1]), dict(state.meta))


def _flood_strip(model: CprModel, sub: FloodState, settings: FloodSettings, k: int):
    # no progress bars in the workers (the parent shows one per finished strip)
    out = flood(model, sub.grid, state=sub, settings=replace(settings, progress=False))
    return k, out


def _embed_coarse(state: FloodState, coarse: FloodState, stride: int) -> None:
    a, c = state.arrays, coarse.arrays
    n0, n1 = coarse.grid.shape
    for ci in range(n0):
        for cj in range(n1):
            if c["solved"][ci, cj]:
                i, j = ci * stride, cj * stride
                for key in NODE_FIELDS:
                    if key not in EDGE_BITS:      # neighbour bits of the coarse grid mean other nodes
                        a[key][i, j] = c[key][ci, cj]
                state.z[i, j] = coarse.z[ci, cj]
                state.lam[i, j] = coarse.lam[ci, cj]


def _coarse_seed(model: CprModel, grid: Grid, coarse_grid: Grid, cij, eq):
    """The fine seed's equilibrium continued to the coarse seed node (same branch); its point if that fails."""
    from ..energy.flooding import solve_node

    e = solve_node(model, grid.space, coarse_grid.point(*cij), eq, replace(FloodSettings().solver, throw=False))
    return e if e.success else coarse_grid.point(*cij)


def tiled_flood(model: CprModel, grid: Grid, *, seed=None, state: FloodState | None = None,
                settings: FloodSettings = FloodSettings(), workers: int | None = None,
                stride: int | None = None, checkpoint: Callable[[FloodState], None] | None = None) -> FloodState:
    """Flood ``grid`` with ``workers`` processes (module docstring); ``workers=1`` is the plain :func:`flood`."""
    workers = default_workers() if workers is None else int(workers)
    n0, n1 = grid.shape
    if workers <= 1 or n0 < 8 * workers:
        return flood(model, grid, seed=seed, state=state, settings=settings, checkpoint=checkpoint)
    t_start = time.perf_counter()
    if state is None:
        ij, eq = seed_equilibrium(model, grid, seed, settings.solver)
        stride = stride or max(2, min(n0, n1) // 25)   # 8 on a 200 x 200 grid: 2.4 s of 24 s (5: 5.0 s)
        coarse_grid = grid.subgrid(stride)
        # snap the seed to a coarse node and solve it warm from the fine seed: same branch
        cij = (min(round(ij[0] / stride), coarse_grid.shape[0] - 1), min(round(ij[1] / stride), coarse_grid.shape[1] - 1))
        coarse = flood(model, coarse_grid, seed=_coarse_seed(model, grid, coarse_grid, cij, eq), settings=settings,
                       desc=f"coarse pass (every {stride}th node)")
        state = FloodState.empty(grid, model, ij)
        _store(state, *ij, eq, node_values(eq, grid.space))
        _embed_coarse(state, coarse, stride)
        state.meta["coarse_stride"] = stride
        state.meta["recent_jumps"] = coarse.meta.get("recent_jumps", [])
        if checkpoint:
            checkpoint(state)
    state.meta["coarse_wall_seconds"] = time.perf_counter() - t_start
    t_strips = time.perf_counter()
    n_strips = min(n0 // 4, 4 * workers)
    edges = np.linspace(0, n0, n_strips + 1).round().astype(int)
    strips = [slice(int(edges[k]), int(edges[k + 1])) for k in range(n_strips)]
    bar = None
    if settings.progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_strips, desc=f"{grid.space.upper()} flood ({model.variant}, {workers} processes)",
                   unit="strip", mininterval=0.5)
    with _pool(workers) as pool:
        futs = [pool.submit(_flood_strip, model, _substate(state, sl), settings, k) for k, sl in enumerate(strips)]
        for fut in as_completed(futs):
            k, sub = fut.result()
            sl = strips[k]
            for key in NODE_FIELDS:
                state.arrays[key][sl] = sub.arrays[key]
            state.z[sl] = sub.z
            state.lam[sl] = sub.lam
            state.meta["strip_seconds"] = state.meta.get("strip_seconds", 0.0) + sub.meta.get("flood_seconds", 0.0)
            if bar is not None:
                bar.update(1)
            if checkpoint:
                checkpoint(state)
    if bar is not None:
        bar.close()
    state.meta["strips_wall_seconds"] = time.perf_counter() - t_strips
    # strip borders: a node's "tried" bits towards the next strip are unset, so the frontier holds them
    t_stitch = time.perf_counter()
    n_before = state.n_attempted
    state = flood(model, grid, state=state, settings=replace(settings, progress=False), checkpoint=checkpoint)
    state.meta["stitch_wall_seconds"] = time.perf_counter() - t_stitch
    state.meta["stitch_nodes"] = state.n_attempted - n_before
    return state


def _locate_chunk(model, state, chunk, med, settings):
    out = []
    for c in chunk:
        bp = locate_crossing(model, state, c, median_ic_T1=med, settings=settings)
        if bp is not None:
            out.append(bp)
    return out


def parallel_locate(model: CprModel, state: FloodState, crossings: list[Crossing], *,
                    settings: BoundarySettings = BoundarySettings(), workers: int | None = None,
                    progress: bool = True) -> list:
    """Locate ``crossings`` in ``workers`` processes (chunks of the list); order preserved."""
    workers = default_workers() if workers is None else int(workers)
    med = median_inverse_condition_T1(state)
    if workers <= 1 or len(crossings) < 16:
        from .boundaries import locate_all

        return locate_all(model, state, crossings, settings, progress=progress)
    n_chunks = min(len(crossings), 4 * workers)
    chunks = [crossings[k::n_chunks] for k in range(n_chunks)]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(crossings), desc=f"boundaries ({workers} processes)", unit="crossing", mininterval=0.5)
    results: list[list] = [None] * n_chunks  # type: ignore[list-item]
    with _pool(workers) as pool:
        futs = {pool.submit(_locate_chunk, model, state, ch, med, settings): k for k, ch in enumerate(chunks)}
        for fut in as_completed(futs):
            k = futs[fut]
            results[k] = fut.result()
            if bar is not None:
                bar.update(len(chunks[k]))
    if bar is not None:
        bar.close()
    return [bp for r in results for bp in r]
