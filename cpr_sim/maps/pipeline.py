"""One JS or WS map end to end: flood → boundaries → saved data and ``summary.json``.

:func:`compute_map` is what ``cpr-sim workspace`` calls. With ``out_dir`` it
checkpoints the flood (``flood.npz``/``flood.json``, see
:mod:`cpr_sim.maps.files`) and, when run again on the same folder,
resumes: a complete flood is reused, a partial one is continued, and the
boundaries are recomputed only if ``curves.npz`` is missing.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .flood import (FloodError, FloodSettings, FloodState, Grid, default_seed, flood, flood_pool, mark_seams,
                    seed_equilibrium)
from ..energy.robot import CprModel
from ..energy.stability import SINGULARITY_MEASURES
from .files import (CURVES_FILE, FLOOD_FILE, SUMMARY_FILE, library_versions, load_curves, load_flood,
                                   save_curves, save_flood, write_json)
from .boundaries import (ROW_COLUMNS, BoundarySettings, curves_from_points, find_crossings, region_areas,
                         region_map)
from ..io import ResultFileError, StaleResultError, check_fingerprint, fingerprint
from ..parallel import WorkerPool, connect_scheduler
from .parallel import default_workers, parallel_locate

__all__ = ["WorkspaceMap", "compute_map", "load_map", "summary", "map_fingerprint", "CHECKPOINT_INTERVAL_S"]

CHECKPOINT_INTERVAL_S = 10.0

log = logging.getLogger("cpr_sim")


@dataclass
class WorkspaceMap:
    """A computed map: the flood state, its boundary curves (name -> (k, 14) array, columns ``ROW_COLUMNS``)."""

    model: CprModel | None
    state: FloodState
    curves: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __repr__(self) -> str:      # not the model, the arrays and the curves' rows
        g = self.grid
        unit, scale = ("m^2", 1.0) if g.space == "ws" else ("deg^2", (180.0 / np.pi) ** 2)
        areas = ", ".join(f"{k} {v * scale:.4g}" for k, v in self.areas().items())
        curves = ", ".join(f"{k} {len(v)}" for k, v in self.curves.items()) or "none"
        unfinished = "" if self.complete else "UNFINISHED (interrupted: rerun to finish), "
        return (f"WorkspaceMap({g.space.upper()} {g.shape[0]} x {g.shape[1]}, {self.variant} model: {unfinished}"
                f"{self.state.n_solved} nodes solved; areas ({unit}) {areas}; curve points {curves})")

    @property
    def variant(self) -> str:
        """The model variant the map was computed with ('planar', 'spatial'; '?' if a saved map lacks it)."""
        if self.model is not None:
            return self.model.variant
        stored = self.meta.get("model")
        return str(stored.get("variant", "?")) if isinstance(stored, dict) else str(self.meta.get("variant", "?"))

    @property
    def complete(self) -> bool:
        """Flooded, seams checked and boundaries located (False for a saved map an interrupt left unfinished)."""
        return bool(self.meta.get("complete", True)) and self.meta.get("curves_saved", True)

    @property
    def grid(self) -> Grid:
        return self.state.grid

    @property
    def regions(self) -> np.ndarray:
        return region_map(self.state)

    def areas(self) -> dict[str, float]:
        return region_areas(self.state)


def summary_areas(m: WorkspaceMap) -> tuple[dict[str, float], str]:
    """The map's region areas as ``summary.json`` holds them (m² for the WS, deg² for the JS) and their unit."""
    areas = m.areas()
    if m.grid.space == "js":
        return {k: v * (180.0 / np.pi) ** 2 for k, v in areas.items()}, "deg^2"
    return areas, "m^2"


def summary(m: WorkspaceMap, *, variant: str, timings: dict | None = None) -> dict:
    g = m.grid
    areas, unit = summary_areas(m)
    return {
        "space": g.space, "model_variant": variant,
        "grid": {"shape": list(g.shape), "units": g.units, "lower": [g.axis0[0], g.axis1[0]],
                 "upper": [g.axis0[-1], g.axis1[-1]], "step": g.step.tolist()},
        "nodes": {"solved": m.state.n_solved, "attempted": m.state.n_attempted},
        "area_units": unit, "areas": areas,
        "curves": {k: {"points": int(len(v))} for k, v in m.curves.items()},
        "robot": {"n_b": m.meta.get("n_b"), "file": m.meta.get("robot_file")},
        "timings_s": timings or {}, "versions": library_versions(),
    }


def load_map(out_dir: Path) -> WorkspaceMap:
    """Read a saved map (no recomputation): flood arrays, curves and metadata, from the folder a
    ``compute_map(out_dir=...)`` or ``cpr-sim workspace --out`` wrote. A map an interrupt left unfinished
    loads too; its :attr:`WorkspaceMap.complete` is False (and its repr says so)."""
    out_dir = Path(out_dir)
    if out_dir.is_file():
        raise FloodError(f"load_map takes the map's folder (the one holding {FLOOD_FILE}), got the file {out_dir}")
    if not (out_dir / FLOOD_FILE).is_file():
        raise FloodError(f"{out_dir}: no saved map ({FLOOD_FILE}) there; compute one with compute_map(out_dir=...) "
                         "or `cpr-sim workspace --out DIR`")
    state, meta = load_flood(out_dir)
    has_curves = (out_dir / CURVES_FILE).exists()
    curves = load_curves(out_dir) if has_curves else {}
    return WorkspaceMap(None, state, curves, {**meta, "curves_saved": has_curves})


def map_fingerprint(model: CprModel, grid: Grid, seed, settings: FloodSettings,
                    boundary_settings: BoundarySettings) -> dict:
    """What a saved map depends on (:func:`cpr_sim.io.fingerprint`): robot content, grid, variant, modes,
    flood and boundary settings (not the progress bar or checkpoint schedule), the seed."""
    from dataclasses import replace as dc_replace

    s = dc_replace(settings, progress=False, save_every=1)    # how often it saves does not change the map
    if hasattr(seed, "z"):                         # an Equilibrium picks the branch
        seed_part = {"equilibrium_z": np.asarray(seed.z, float).tolist()}
        seed_label = "seed = an equilibrium"
    else:   # a point (the default one is the same input whether it is given or not), labelled in the user's units
        p = np.ravel(np.asarray(default_seed(grid.space) if seed is None else seed, float))
        seed_part = [float(v) for v in p]
        seed_label = f"seed = {grid._fmt(p)}" if p.size == 2 else f"seed = {seed_part}"
    return fingerprint(robot=model.params, grid=grid, variant=model.variant, modes=model.legs[0].rod.modes,
                       settings={"flood": s, "boundaries": boundary_settings,
                                 "strain_limit": model.strain_limit,
                                 "singularity_threshold": model.singularity_threshold,
                                 "singularity_measures": SINGULARITY_MEASURES},
                       seed=seed_part, labels_of={"seed": seed_label})


def _remove_map_files(out: Path) -> None:
    for name in (FLOOD_FILE, "flood.json", CURVES_FILE, "curves.json", SUMMARY_FILE):
        if (out / name).is_file():
            (out / name).unlink()


def compute_map(model: CprModel, grid: Grid, *, seed=None, out_dir: Path | None = None,
                workers: int | None = None, settings: FloodSettings = FloodSettings(),
                boundary_settings: BoundarySettings = BoundarySettings(), resume: bool = True,
                extra_meta: dict | None = None, force: bool = False, scheduler=None,
                scheduler_timeout_s: float = 10.0) -> WorkspaceMap:
    """Flood ``grid``, locate and classify the boundaries, save everything to ``out_dir`` (if given).

    Bad input (seed outside the grid, non-converging seed) raises
    :class:`FloodError` before any node is flooded. A saved map in
    ``out_dir`` is resumed only if it was made from the same inputs
    (:func:`map_fingerprint`: robot content, grid, variant, modes, settings,
    seed); otherwise :class:`~cpr_sim.io.StaleResultError` names what
    differs, unless ``force`` (the old map is then replaced). A corrupt or
    truncated ``flood.npz`` / ``curves.npz`` is noted and recomputed.

    The flood and the boundaries run on one set of ``workers`` processes
    (started once, while the seed is solved), or on the workers of a Dask
    cluster: ``scheduler`` = its address (``tcp://host:port``, reached within
    ``scheduler_timeout_s``) or a ``dask.distributed.Client``. The map is the
    same in every case.
    """
    if not isinstance(model, CprModel):
        raise TypeError(f"compute_map takes the reference model (cpr_sim.energy.build_model(robot)), got "
                        f"{type(model).__name__}")
    if not isinstance(grid, Grid):
        raise TypeError(f"compute_map takes a Grid (cpr_sim.maps.flood.default_grid('js', n) or Grid.uniform(...)), "
                        f"got {type(grid).__name__} {grid!r:.40}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))):
        raise FloodError(f"workers must be a whole number of processes >= 1 (or None: one per core), got {workers!r}")
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise FloodError(f"workers must be >= 1, got {workers}")
    client = own_client = None
    if scheduler is not None:
        from dask.distributed import Client

        client = scheduler if isinstance(scheduler, Client) else None
        if client is None:
            client = own_client = connect_scheduler(scheduler, scheduler_timeout_s)
    try:
        return _compute_map(model, grid, seed, out_dir, workers, settings, boundary_settings, resume, extra_meta,
                            force, client)
    finally:
        if own_client is not None:
            own_client.close()


def _compute_map(model: CprModel, grid: Grid, seed, out_dir, workers: int, settings: FloodSettings,
                 boundary_settings: BoundarySettings, resume: bool, extra_meta, force: bool, client) -> WorkspaceMap:
    out = Path(out_dir) if out_dir is not None else None
    fp = map_fingerprint(model, grid, seed, settings, boundary_settings)
    extra = {**dict(extra_meta or {}), "fingerprint": fp}
    state = None
    meta = None
    replaced = False
    if out is not None and resume and (out / FLOOD_FILE).exists():
        try:
            state, meta = load_flood(out)
        except ResultFileError as exc:
            log.warning("%s; computing the map again", exc)
            state = None
        if meta is not None:
            try:
                check_fingerprint(meta.get("fingerprint"), fp, out)
            except StaleResultError:
                if not force:
                    raise
                log.warning("%s: replacing the map of other inputs (--force)", out)
                state = meta = None
                replaced = True
            if state is None:
                _remove_map_files(out)
    if state is not None:
        complete = bool(meta.get("complete"))
    else:
        seed_equilibrium(model, grid, seed, settings.solver)   # validate the seed before anything else
        complete = False

    last_save = [time.perf_counter()]

    def checkpoint(s: FloodState) -> None:
        # at most every CHECKPOINT_INTERVAL_S: a 200 x 200 spatial flood takes 0.26 s to write, and the
        # floods call this every save_every nodes; an interrupted run loses at most that much work
        forced = bool(s.meta.pop("interrupted", False))      # set by an interrupted flood
        if out is not None and (forced or time.perf_counter() - last_save[0] >= CHECKPOINT_INTERVAL_S):
            save_flood(out, s, model, complete=False, extra=extra)
            last_save[0] = time.perf_counter()

    timings = {}
    t0 = time.perf_counter()
    curves = None
    # one pool for the flood and the boundaries (its processes start while the seed is solved)
    with (flood_pool(workers, client=client) if (workers > 1 or client is not None) else WorkerPool(1)) as pool:
        if not complete:
            state = flood(model, grid, seed=seed, state=state, settings=settings, pool=pool,
                          checkpoint=checkpoint)
        timings["flood"] = time.perf_counter() - t0
        if not complete or not state.meta.get("seams_checked"):
            t_s = time.perf_counter()
            timings["seams"] = mark_seams(model, state, settings)
            timings["seam_check"] = time.perf_counter() - t_s
            complete = False      # the saved flood lacks the seam bits: rewrite it, and the curves below
            if out is not None:
                save_flood(out, state, model, complete=True, extra=extra)
        if out is not None and resume and complete and (out / CURVES_FILE).exists():
            try:
                curves = load_curves(out)
            except ResultFileError as exc:
                log.warning("%s; locating the boundaries again", exc)
        if curves is None:
            t1 = time.perf_counter()
            crossings = find_crossings(state)
            pts = parallel_locate(model, state, crossings, settings=boundary_settings, workers=workers,
                                  progress=settings.progress, pool=pool)
            curves = curves_from_points(pts)
            timings["boundaries"] = time.perf_counter() - t1
            timings["crossings"] = len(crossings)
            if out is not None:
                save_curves(out, curves, ROW_COLUMNS, {"space": grid.space, "variant": model.variant,
                                                       "point_units": grid.units,
                                                       "other_units": "m" if grid.space == "js" else "rad"})
        n_workers = pool.size
    m = WorkspaceMap(model, state, curves, {**extra, "robot_file": str(getattr(model.params, "path", None)),
                                            "replaced_other_inputs": replaced})
    timings["workers"] = n_workers
    if client is not None:
        timings["scheduler"] = str(client.scheduler.address)
    if out is not None:
        write_json(out / SUMMARY_FILE, summary(m, variant=model.variant, timings=timings))
    m.meta["timings"] = timings
    return m
