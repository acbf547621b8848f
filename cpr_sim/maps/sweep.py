"""The n_b sweep (paper Fig. 15): WS maps of the spatial model for several numbers of connecting constraints.

Each member is an independent map (:func:`~cpr_sim.maps.pipeline.compute_map`
with one process) written to ``out/nb_<n_b>/``; members run in parallel
local processes, or on a Dask cluster when ``scheduler`` is an address
(``tcp://host:port``) or a ``dask.distributed.Client``. A finished member of the same inputs (its
fingerprint, :mod:`cpr_sim.io`) is not recomputed and a partial member
resumes from its checkpoint, so an interrupted sweep continues where it
stopped; a member of other inputs is refused (``force``: recomputed). The
sweep writes ``out/sweep.json`` (stable and unstable WS area per n_b).

Workers need the same filesystem as the caller (``out`` is written by them).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

from ..progress import progress_bar
from .flood import FloodError, FloodSettings, default_grid
from .files import SUMMARY_FILE, library_versions
from ..io import ResultFileError, check_fingerprint, read_json, remove_temporaries, write_json
from ..parallel import connect_scheduler, map_tasks, worker_count
from ..params import load_robot
from .boundaries import BoundarySettings

__all__ = ["run_member", "run_sweep", "member_dir", "DEFAULT_NB"]

DEFAULT_NB = (8, 16, 24, 32, 50, 64)


def member_dir(out: Path, n_b: int) -> Path:
    return Path(out) / f"nb_{int(n_b):03d}"


def _member_inputs(robot_file: str | None, n_b: int, variant: str, space: str, grid_n: int, seed, modes):
    from ..energy import build_model

    robot = load_robot(robot_file).replace({"chains.connecting_constraints": int(n_b)})
    model = build_model(robot, variant=variant, modes=modes)
    return model, default_grid(space, grid_n)


def run_member(robot_file: str | None, n_b: int, out: str, *, variant: str = "spatial", space: str = "ws",
               grid_n: int = 41, seed=None, modes: int | None = None, force: bool = False) -> dict:
    """Compute one sweep member (one process) and return its summary (read back if already done).

    A finished member is reused only if its map was made from the same
    inputs (robot content with this n_b, grid, variant, modes, seed); a
    member of other inputs raises :class:`~cpr_sim.io.StaleResultError`
    unless ``force`` (recomputed).
    """
    from .pipeline import compute_map, load_map, map_fingerprint, summary_areas

    d = member_dir(Path(out), n_b)
    model, grid = _member_inputs(robot_file, n_b, variant, space, grid_n, seed, modes)
    settings = FloodSettings(progress=False)
    if (d / SUMMARY_FILE).exists() and (d / "curves.npz").exists() and (d / "flood.json").exists():
        fp = map_fingerprint(model, grid, seed, settings, BoundarySettings())
        try:
            stored = read_json(d / "flood.json", expect=dict).get("fingerprint")
            s = read_json(d / SUMMARY_FILE, expect=dict)
        except ResultFileError:
            stored = None
        else:
            if stored is not None and stored.get("digest") == fp["digest"]:
                # the areas from the stored map by today's rule (a summary written by an older version
                # may hold areas by another: it is brought up to date)
                areas, unit = summary_areas(load_map(d))
                if s.get("areas") != areas or s.get("area_units") != unit:
                    s = {**s, "areas": areas, "area_units": unit}
                    write_json(d / SUMMARY_FILE, s)
                return {**s, "n_b": int(n_b), "reused": True}
    compute_map(model, grid, seed=seed, out_dir=d, workers=1, settings=settings, extra_meta={"n_b": int(n_b)},
                force=force)
    s = read_json(d / SUMMARY_FILE, expect=dict)
    return {**s, "n_b": int(n_b), "reused": False}


def _validate(nbs: Sequence[int]) -> list[int]:
    nbs = [int(n) for n in nbs]
    if not nbs:
        raise FloodError("the sweep needs at least one n_b value (e.g. --nb 8 16 32 50)")
    bad = [n for n in nbs if n < 1]
    if bad:
        raise FloodError(f"n_b must be >= 1 (connecting constraints per chain), got {bad}")
    return sorted(set(nbs))


def run_sweep(nbs: Sequence[int] = DEFAULT_NB, out: Path = Path("out/sweep"), *, robot_file: str | Path | None = None,
              variant: str = "spatial", space: str = "ws", grid_n: int = 41, workers: int | None = None,
              scheduler=None, progress: bool = True, modes: int | None = None, force: bool = False,
              scheduler_timeout_s: float = 10.0) -> list[dict]:
    """Run every member; returns the member summaries sorted by n_b and writes ``out/sweep.json``.

    Inputs are checked first (n_b values, robot file, the Dask scheduler
    within ``scheduler_timeout_s``) so bad input fails before any flood.
    Members of other inputs already in ``out`` are refused unless
    ``force``. Paths are made absolute before they are sent to workers
    (Dask workers run in other working directories; they need the same
    filesystem).
    """
    from dask.distributed import Client

    from .pipeline import map_fingerprint

    nbs = _validate(nbs)
    if grid_n < 2:
        raise FloodError(f"--grid must be >= 2, got {grid_n}")
    n_workers = worker_count(workers, "--workers")
    robot = load_robot(robot_file)
    # None: the packaged default; a file is sent to workers as an absolute path
    # a file is passed to the workers by absolute path (they may run elsewhere); a packaged robot by its name
    robot_ref = None if robot_file is None else (str(Path(robot_file).absolute()) if Path(robot_file).is_file()
                                                 else str(robot_file))
    for n in nbs:
        robot.replace({"chains.connecting_constraints": n})   # validates each member's parameters
    out = Path(out).absolute()
    client = own_client = None
    if scheduler is not None:
        client = scheduler if isinstance(scheduler, Client) else None
        if client is None:
            client = own_client = connect_scheduler(scheduler, scheduler_timeout_s)
    if not force:      # refuse members of other inputs before any flood (cheap: reads flood.json)
        for n in nbs:
            d = member_dir(out, n)
            if (d / "flood.json").is_file():
                model, grid = _member_inputs(robot_ref, n, variant, space, grid_n, None, modes)
                fp = map_fingerprint(model, grid, None, FloodSettings(progress=False), BoundarySettings())
                try:
                    stored = read_json(d / "flood.json", expect=dict).get("fingerprint")
                except ResultFileError:
                    continue       # unreadable: recomputed by the member
                check_fingerprint(stored, fp, d)
    t0 = time.perf_counter()
    args = dict(variant=variant, space=space, grid_n=grid_n, modes=modes, force=force)
    bar = None
    try:
        out.mkdir(parents=True, exist_ok=True)
        remove_temporaries(out)          # left by member processes killed mid-write (an interrupted sweep)
        if client is not None:
            where = f"dask {client.scheduler.address}"
            executor = client.get_executor(pure=False)
        else:
            executor = min(n_workers, len(nbs)) if n_workers > 1 and len(nbs) > 1 else "serial"
            where = f"{n_workers} local processes" if executor != "serial" else "1 process"
        bar = progress_bar(len(nbs), f"n_b sweep ({variant} {space.upper()}, grid {grid_n})", "member",
                           enabled=progress)
        rows = map_tasks(_run_member_star, [(robot_ref, n, str(out), args) for n in nbs], executor,
                         on_result=(lambda i, r: bar.update(1)) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
        if own_client is not None:
            own_client.close()
    rows.sort(key=lambda r: r["n_b"])
    write_json(out / "sweep.json", {
        "variant": variant, "space": space, "grid_n": grid_n, "robot_file": robot.path, "ran_on": where,
        "seconds": time.perf_counter() - t0, "versions": library_versions(),
        "robot": robot.as_dict(), "modes": modes,
        "members": [{"n_b": r["n_b"], "areas": r["areas"], "curves": r["curves"], "reused": r["reused"],
                     "folder": member_dir(out, r["n_b"]).name} for r in rows]})
    return rows


def _run_member_star(item: tuple) -> dict:
    robot_file, n_b, out, kw = item
    return run_member(robot_file, n_b, out, **kw)
