"""Local parallelism for one map: the flood's worker processes and parallel boundary location.

The flood itself is level-synchronous (:func:`~cpr_sim.maps.flood.flood`
with ``workers=``): the nodes of one breadth-first level are solved in
parallel, so the map does not depend on the number of processes. (An earlier
version flooded strips of the grid in parallel from a coarse seeding pass;
where the JS is multi-valued, near q_a1 = q_a2, strips reached different
sheets and the map showed rectangular patches along the strip borders.)
Boundary crossings are independent of each other and are located in chunks
(:func:`parallel_locate`).
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed

from .flood import FloodState
from ..energy.robot import CprModel
from .boundaries import BoundarySettings, Crossing, locate_all, locate_list, median_inverse_condition_T1

__all__ = ["default_workers", "parallel_locate"]


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def _single_threaded_blas() -> None:
    """Worker initializer: one BLAS thread per process (small matrices; every core already runs a worker)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:   # optional: without it the workers keep the BLAS default
        return
    global _BLAS_LIMIT
    _BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")


_BLAS_LIMIT = None


def _pool(workers: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_blas)


def _locate_chunk(model, state, chunk, med, settings):
    return locate_list(model, state, chunk, med, settings)


def parallel_locate(model: CprModel, state: FloodState, crossings: list[Crossing], *,
                    settings: BoundarySettings = BoundarySettings(), workers: int | None = None,
                    progress: bool = True) -> list:
    """Locate ``crossings`` in ``workers`` processes (chunks of the list); order preserved."""
    workers = default_workers() if workers is None else int(workers)
    med = median_inverse_condition_T1(state)
    if workers <= 1 or len(crossings) < 16:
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
