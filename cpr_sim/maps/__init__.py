"""Joint-space and workspace maps: boundaries, parallel flooding, the full pipeline and the n_b sweep.

* :mod:`.boundaries` — regions, crossing detection, location by bisection / regula falsi, classification;
* :mod:`.parallel` — boundary location over local processes (the flood parallelises itself by levels);
* :mod:`.pipeline` — :func:`compute_map` (flood → curves → saved data + summary.json), :func:`load_map`;
* :mod:`.sweep` — the n_b sweep (paper Fig. 15), local processes or a Dask cluster.

The flood itself is :mod:`cpr_sim.maps.flood`; file formats :mod:`cpr_sim.maps.files`.
"""

from .boundaries import BoundarySettings, find_crossings, locate_crossing, region_areas, region_map
from .flood import FloodSettings, Grid, default_grid
from .pipeline import WorkspaceMap, compute_map, load_map

__all__ = ["BoundarySettings", "find_crossings", "locate_crossing", "region_areas", "region_map",
           "FloodSettings", "Grid", "default_grid", "WorkspaceMap", "compute_map", "load_map"]
