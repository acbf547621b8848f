"""Local parallelism for one map: the flood's workers and parallel boundary location.

The flood itself is level-synchronous (:func:`~cpr_sim.maps.flood.flood`
with ``workers=`` or ``pool=``): the nodes of one breadth-first level are
solved in parallel, so the map does not depend on the number of processes.
(An earlier version flooded strips of the grid in parallel from a coarse
seeding pass; where the JS is multi-valued, near q_a1 = q_a2, strips reached
different sheets and the map showed rectangular patches along the strip
borders.) Boundary crossings are independent of each other and are located
in chunks (:func:`parallel_locate`), on the same workers as the flood when
given its pool: the flooded state is sent to each worker once
(:meth:`~cpr_sim.parallel.WorkerPool.share`), not with every chunk.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..progress import progress_bar
from .flood import FloodState, flood_pool
from ..energy.robot import CprModel
from ..parallel import WorkerPool, available_cores, shared
from .boundaries import BoundarySettings, Crossing, locate_all, locate_crossing, median_inverse_condition_T1

__all__ = ["default_workers", "parallel_locate", "crossing_cost"]

#: relative cost of locating a crossing of each kind, measured on the 200 x 200 spatial JS map (one process, load
#: average ~3): stability 10.4 ms, type1 9.8 ms, seam 29.5 ms, fold 51.4 ms per crossing (the bisections beyond a
#: fold solve more points, and half of them fail). No strain crossings there: taken as a regula falsi.
_KIND_COST = {"fold": 5.0, "seam": 3.0, "strain": 1.0, "stability": 1.0, "type1": 1.0}


def default_workers() -> int:
    """Processes when ``workers`` is not given: every core this process may use."""
    return available_cores()


def crossing_cost(c: Crossing) -> float:
    """Relative cost of locating ``c`` (by its kind), for longest-first scheduling."""
    return _KIND_COST.get(c.kind, 1.0)


def _locate_chunk(model_ref, state_ref, chunk, med, settings):
    """(index, point) of each located crossing of ``chunk`` = [(index, crossing), ...]."""
    model, state = shared(model_ref), shared(state_ref)
    out = []
    for k, c in chunk:
        bp = locate_crossing(model, state, c, median_ic_T1=med, settings=settings)
        if bp is not None:
            out.append((k, bp))
    return out


def _chunks(crossings: list[Crossing], n_procs: int) -> list[list[tuple[int, Crossing]]]:
    """Crossings in chunks for ``n_procs`` processes: the costly kinds first (a fixed shuffle within a kind,
    so that neighbouring crossings of one curve do not share a chunk), in chunks that shrink towards the end
    (guided scheduling: a chunk holds 1 / (3 n_procs) of the remaining cost, at least one crossing)."""
    cost = np.array([crossing_cost(c) for c in crossings])
    perm = np.random.default_rng(0).permutation(len(crossings))
    order = perm[np.argsort(-cost[perm], kind="stable")]
    out, pos = [], 0
    left = float(cost.sum())
    while pos < len(order):
        budget, take, acc = left / (3.0 * n_procs), 0, 0.0
        while pos + take < len(order) and (take == 0 or acc + cost[order[pos + take]] <= budget):
            acc += cost[order[pos + take]]
            take += 1
        out.append([(int(k), crossings[k]) for k in order[pos:pos + take]])
        pos += take
        left -= acc
    return out


def parallel_locate(model: CprModel, state: FloodState, crossings: list[Crossing], *,
                    settings: BoundarySettings = BoundarySettings(), workers: int | None = None,
                    progress: bool = True, pool: WorkerPool | None = None) -> list:
    """Locate ``crossings`` in ``workers`` processes (or on ``pool``); the points come back in the order of
    ``crossings``, so the saved curves do not depend on the workers.

    Chunks go out costly kinds first and shrink towards the end, so the workers finish together; the model
    and the flooded state are sent to each worker once.
    """
    workers = default_workers() if workers is None else int(workers)
    med = median_inverse_condition_T1(state)
    own = None
    if pool is None and workers > 1 and len(crossings) >= 16:
        pool = own = flood_pool(workers)
    if pool is None or not pool.parallel or len(crossings) < 16:
        return locate_all(model, state, crossings, settings, progress=progress)
    try:
        chunks = _chunks(crossings, pool.size)
        model_ref = pool.share(model)
        state_ref = pool.share(replace(state, tangent=None))       # the flood's in-memory tangents are not needed
        bar = progress_bar(len(crossings), f"boundaries ({pool.size} processes)", "crossing", enabled=progress)
        results = pool.map(_locate_chunk, [(model_ref, state_ref, ch, med, settings) for ch in chunks], star=True,
                           on_result=(lambda k, r: bar.update(len(chunks[k]))) if bar is not None else None)
        if bar is not None:
            bar.close()
    except BaseException:
        if own is not None:
            own.terminate()
            own = None
        raise
    finally:
        if own is not None:
            own.close()
    return [bp for _, bp in sorted((kb for r in results for kb in r), key=lambda kb: kb[0])]
