"""Saving and loading flooded maps: npz arrays + JSON metadata (open, self-describing).

An output folder holds

* ``flood.npz`` — every per-node array of :data:`~cpr_sim.maps.flood.NODE_FIELDS`
  (grid-shaped), ``z`` (n0, n1, n_z) and ``lam`` (n0, n1, n_c) of solved
  nodes (NaN elsewhere), the grid axes ``axis0``, ``axis1``, and ``meta_json``
  (the same metadata as ``flood.json``, so the npz alone is complete);
* ``flood.json`` — model variant, robot parameters, grid, seed, field
  descriptions and units, stop-reason legend, variable names of ``z``,
  library versions, the command, and ``complete`` (false while a flood is
  being written: an interrupted run resumes from it);
* ``curves.npz`` — one (k, 14) array per boundary curve (columns in
  ``curves.json``), and ``curves.json``;
* ``summary.json`` — written by :mod:`cpr_sim.maps.pipeline`.

Writes are atomic (temporary file + rename), so a run killed mid-write
leaves the previous checkpoint intact. Plain ``numpy.load`` and ``json``
read everything; no cpr_sim needed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ..io import ResultFileError, atomic_write, dumps, load_npz, read_json, versions, write_json

from .flood import NODE_FIELDS, FloodState, Grid, StopReason

__all__ = ["library_versions", "save_flood", "load_flood", "save_curves", "load_curves", "write_json",
           "read_json", "FLOOD_FILE", "CURVES_FILE", "SUMMARY_FILE"]

FLOOD_FILE = "flood.npz"
CURVES_FILE = "curves.npz"
SUMMARY_FILE = "summary.json"
FORMAT_VERSION = 2   # 2: per-node edge bits 'failed' and 'seam' (missing in version 1 files: zero)


def library_versions() -> dict[str, str]:
    """Library versions recorded with a map (:func:`cpr_sim.io.versions`)."""
    return versions()


def flood_metadata(state: FloodState, model, *, complete: bool, extra: dict | None = None) -> dict:
    g = state.grid
    meta = {
        "format": "cpr_sim flood map", "format_version": FORMAT_VERSION, "complete": bool(complete),
        "space": g.space, "problem": "FGSP (grid over motor angles)" if g.space == "js" else "IGSP (grid over EE x, y)",
        "grid": {"shape": list(g.shape), "units": g.units, "axis0": "q_a1" if g.space == "js" else "x",
                 "axis1": "q_a2" if g.space == "js" else "y", "lower": [g.axis0[0], g.axis1[0]],
                 "upper": [g.axis0[-1], g.axis1[-1]], "step": g.step.tolist()},
        "seed_index": list(state.seed_index), "seed_point": g.point(*state.seed_index).tolist(),
        "model": {"variant": model.variant, "name": model.name, "n_z": model.layout.n_z,
                  "n_constraints": model.layout.n_constraints, "z_names": model.variable_names(),
                  "modes": model.legs[0].rod.modes, "legs": [leg.name for leg in model.legs],
                  "strain_limit": model.strain_limit, "singularity_threshold": model.singularity_threshold},
        "robot": model.params.as_dict() if model.params is not None else None,
        "robot_file": str(model.params.path) if model.params is not None and getattr(model.params, "path", None) else None,
        "fields": {k: {"dtype": dt, "fill": (None if isinstance(f, float) and np.isnan(f) else f), "description": d}
                   for k, (dt, f, d) in NODE_FIELDS.items()},
        "reason_legend": StopReason.legend(),
        "n_solved": state.n_solved, "n_attempted": state.n_attempted,
        "versions": library_versions(), "command": " ".join(sys.argv),
    }
    meta.update({k: v for k, v in state.meta.items() if k != "recent_jumps"})
    meta["recent_jumps"] = list(state.meta.get("recent_jumps", []))     # all (<= 256): a resumed flood decides alike
    if extra:
        meta.update(extra)
    return meta


def save_flood(out_dir: Path, state: FloodState, model, *, complete: bool, extra: dict | None = None) -> Path:
    """Write ``flood.npz`` and ``flood.json`` atomically; returns the npz path."""
    out_dir = Path(out_dir)
    meta = flood_metadata(state, model, complete=complete, extra=extra)
    path = out_dir / FLOOD_FILE

    def w(tmp):
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **state.arrays, z=state.z, lam=state.lam, axis0=state.grid.axis0,
                                axis1=state.grid.axis1, meta_json=np.array(dumps(meta, indent=None)))
    atomic_write(path, w)
    write_json(out_dir / "flood.json", meta)
    return path


def load_flood(path: Path) -> tuple[FloodState, dict]:
    """Read a saved flood (the folder or its ``flood.npz``): (state, metadata).

    An empty, truncated, corrupt or foreign file raises
    :class:`~cpr_sim.io.ResultFileError` naming it.
    """
    path = Path(path)
    if path.is_dir():
        path = path / FLOOD_FILE
    d = load_npz(path, required=("meta_json", "axis0", "axis1", "z", "lam"))
    try:
        meta = json.loads(str(d["meta_json"]))
        if not isinstance(meta, dict) or meta.get("format") != "cpr_sim flood map":
            raise ValueError("not a flood map")
        grid = Grid(meta["space"], d["axis0"], d["axis1"])
        shape = tuple(meta["grid"]["shape"])
        arrays = {k: d[k].copy() if k in d else np.full(shape, fill, dtype=dt)
                  for k, (dt, fill, _) in NODE_FIELDS.items()}
        if any(a.shape != shape for a in arrays.values()) or d["z"].shape[:2] != shape:
            raise ValueError("array shapes do not match the grid")
        state = FloodState(grid, arrays, d["z"].copy(), d["lam"].copy(), tuple(meta["seed_index"]),
                           {"recent_jumps": meta.get("recent_jumps", []),
                            "flood_seconds": meta.get("flood_seconds", 0.0),
                            "seams_checked": bool(meta.get("seams_checked", False))})
    except (ValueError, KeyError, TypeError) as exc:
        raise ResultFileError(f"{path}: not a cpr_sim flood map ({exc}); delete it or use another --out") from None
    return state, meta


def save_curves(out_dir: Path, curves: dict[str, np.ndarray], columns: tuple[str, ...], extra: dict | None = None) -> None:
    out_dir = Path(out_dir)

    def w(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **{k: v for k, v in curves.items()})
    atomic_write(out_dir / CURVES_FILE, w)
    write_json(out_dir / "curves.json", {"columns": list(columns), "counts": {k: int(len(v)) for k, v in curves.items()},
                                         **(extra or {})})


def load_curves(out_dir: Path) -> dict[str, np.ndarray]:
    """The boundary curves of a map folder (name -> (k, 14) array); a corrupt file raises ResultFileError."""
    path = Path(out_dir) / CURVES_FILE
    curves = load_npz(path)
    bad = [k for k, v in curves.items() if v.ndim != 2]
    if bad:
        raise ResultFileError(f"{path}: not a cpr_sim curves file (array {bad[0]!r} is not a table)")
    return curves
