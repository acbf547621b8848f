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

from ..progress import progress_bar
from .flood import FloodState
from ..energy.robot import CprModel
from ..parallel import available_cores, map_tasks
from .boundaries import BoundarySettings, Crossing, locate_all, locate_crossing, median_inverse_condition_T1

__all__ = ["default_workers", "parallel_locate"]


def default_workers() -> int:
    """Processes when ``workers`` is not given: every core this process may use."""
    return available_cores()


def _locate_chunk(model, state, chunk, med, settings):
    """(index, point) of each located crossing of ``chunk`` = [(index, crossing), ...]."""
    out = []
    for k, c in chunk:
        bp = locate_crossing(model, state, c, median_ic_T1=med, settings=settings)
        if bp is not None:
            out.append((k, bp))
    return out


def parallel_locate(model: CprModel, state: FloodState, crossings: list[Crossing], *,
                    settings: BoundarySettings = BoundarySettings(), workers: int | None = None,
                    progress: bool = True) -> list:
    """Locate ``crossings`` in ``workers`` processes; the points come back in the order of ``crossings``.

    (The chunks are interleaved for load balance; the results are put back
    in crossing order, so the saved curves do not depend on ``workers``.)
    """
    workers = default_workers() if workers is None else int(workers)
    med = median_inverse_condition_T1(state)
    if workers <= 1 or len(crossings) < 16:
        return locate_all(model, state, crossings, settings, progress=progress)
    n_chunks = min(len(crossings), 4 * workers)
    indexed = list(enumerate(crossings))
    chunks = [indexed[k::n_chunks] for k in range(n_chunks)]
    bar = progress_bar(len(crossings), f"boundaries ({workers} processes)", "crossing", enabled=progress)
    results = map_tasks(_locate_chunk, [(model, state, ch, med, settings) for ch in chunks], workers, star=True,
                        on_result=(lambda k, r: bar.update(len(chunks[k]))) if bar is not None else None)
    if bar is not None:
        bar.close()
    return [bp for _, bp in sorted((kb for r in results for kb in r), key=lambda kb: kb[0])]
