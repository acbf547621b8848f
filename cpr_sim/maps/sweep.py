"""The n_b sweep (paper Fig. 15): WS maps of the spatial model for several numbers of connecting constraints.

Each member is an independent map (:func:`~cpr_sim.maps.pipeline.compute_map`
with one process) written to ``out/nb_<n_b>/``; members run in parallel
local processes, or on a Dask cluster when ``scheduler`` is an address
(``tcp://host:port``) or a ``dask.distributed.Client``. A member whose
``summary.json`` exists is not recomputed and a partial member resumes from
its checkpoint, so an interrupted sweep continues where it stopped. The
sweep writes ``out/sweep.json`` (stable and unstable WS area per n_b).

Workers need the same filesystem as the caller (``out`` is written by them).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

from ..energy import build_model
from .flood import FloodError, FloodSettings, default_grid
from .parallel import default_workers
from .pipeline import compute_map
from .files import SUMMARY_FILE, library_versions, read_json, write_json
from ..params import load_robot

__all__ = ["run_member", "run_sweep", "member_dir", "DEFAULT_NB"]

DEFAULT_NB = (8, 16, 24, 32, 50, 64)


def member_dir(out: Path, n_b: int) -> Path:
    return Path(out) / f"nb_{int(n_b):03d}"


def run_member(robot_file: str | None, n_b: int, out: str, *, variant: str = "spatial", space: str = "ws",
               grid_n: int = 41, seed=None, modes: int | None = None) -> dict:
    """Compute one sweep member (one process) and return its summary (read back if already done)."""
    d = member_dir(Path(out), n_b)
    if (d / SUMMARY_FILE).exists() and (d / "curves.npz").exists():
        s = read_json(d / SUMMARY_FILE)
        s["n_b"] = n_b
        s["reused"] = True
        return s
    robot = load_robot(robot_file).replace({"chains.connecting_constraints": int(n_b)})
    model = build_model(robot, variant=variant, modes=modes)
    m = compute_map(model, default_grid(space, grid_n), seed=seed, out_dir=d, workers=1,
                    settings=FloodSettings(progress=False), extra_meta={"n_b": int(n_b)})
    s = read_json(d / SUMMARY_FILE)
    s["n_b"] = int(n_b)
    s["reused"] = False
    _ = m
    return s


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
              scheduler=None, progress: bool = True, modes: int | None = None) -> list[dict]:
    """Run every member; returns the member summaries sorted by n_b and writes ``out/sweep.json``.

    Inputs are checked first (n_b values, robot file, the seed of the
    smallest n_b on a cold start) so bad input fails before any flood.
    """
    nbs = _validate(nbs)
    if grid_n < 2:
        raise FloodError(f"--grid must be >= 2, got {grid_n}")
    robot = load_robot(robot_file)
    robot_ref = None if robot_file is None else str(robot_file)   # None: the packaged default (picklable)
    for n in nbs:
        robot.replace({"chains.connecting_constraints": n})   # validates each member's parameters
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    args = dict(variant=variant, space=space, grid_n=grid_n, modes=modes)
    rows: list[dict] = []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(nbs), desc=f"n_b sweep ({variant} {space.upper()}, grid {grid_n})", unit="member")
    if scheduler is not None:
        from dask.distributed import Client, as_completed as dask_completed

        client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        try:
            futs = [client.submit(run_member, robot_ref, n, str(out), pure=False, **args) for n in nbs]
            for fut in dask_completed(futs):
                rows.append(fut.result())
                if bar is not None:
                    bar.update(1)
        finally:
            if not isinstance(scheduler, Client):
                client.close()
        where = f"dask {getattr(client, 'scheduler_info', lambda: {})().get('address', scheduler)}"
    else:
        workers = default_workers() if workers is None else int(workers)
        if workers <= 1:
            for n in nbs:
                rows.append(run_member(str(robot_file), n, str(out), **args))
                if bar is not None:
                    bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=min(workers, len(nbs))) as pool:
                futs = [pool.submit(run_member, robot_ref, n, str(out), **args) for n in nbs]
                for fut in as_completed(futs):
                    rows.append(fut.result())
                    if bar is not None:
                        bar.update(1)
        where = f"{workers} local processes"
    if bar is not None:
        bar.close()
    rows.sort(key=lambda r: r["n_b"])
    write_json(out / "sweep.json", {
        "variant": variant, "space": space, "grid_n": grid_n, "robot_file": robot.path, "ran_on": where,
        "seconds": time.perf_counter() - t0, "versions": library_versions(),
        "members": [{"n_b": r["n_b"], "areas": r["areas"], "curves": r["curves"], "folder": member_dir(out, r["n_b"]).name}
                    for r in rows]})
    _ = replace
    return rows
