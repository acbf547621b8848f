"""A magnified JS window across the T2a fold: the small stable region (2) (paper Fig. 6(b), magnified).

Closing the clamps at a fixed σ, the opened configurations first reach the
Type-1 curve T1a (the EE at its largest reach for that σ), go on stable
through the thin region (2) that only joint commands reach, and end at the
fold T2a (no FGSP solution beyond on this branch: the snap). On the default
robot region (2) is ~0.7° wide in δ, less than the 2.4° step of a 200 × 200
JS map, so it is shown on its own fine window:

* :func:`t2a_window` traces the fold at σ with the reference model
  (:func:`~cpr_sim.energy.curves.trace_curves`, bisection to 1e-6 rad) and
  returns a square grid centred on it plus a seed on the opened branch,
  reached along the protocol's approach path (so the window's flood is on
  the branch that folds, not on the sagging one that coexists below the
  fold);
* :func:`compute_t2a_window` floods it (:func:`~cpr_sim.maps.pipeline.compute_map`).

Regions (1) and (2) of the window are the stable nodes on the seed's and on
the other side of T1a (oriented sign of det T1): :func:`region2_nodes`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..energy.curves import reference_state, trace_curves
from ..paths import sd_to_q
from .flood import FloodError, FloodSettings, Grid
from ..energy.robot import CprModel
from ..energy.statics import Equilibrium
from .pipeline import WorkspaceMap, compute_map

__all__ = ["t2a_window", "compute_t2a_window", "region2_nodes", "region2_width_deg", "DEFAULT_SIGMA_DEG"]

DEFAULT_SIGMA_DEG = -150.0


def t2a_window(model: CprModel, sigma_deg: float = DEFAULT_SIGMA_DEG, *, half_size_deg: float = 2.5,
               n: int = 51) -> tuple[Grid, Equilibrium, dict]:
    """(grid, seed, fold) for a JS window of ±``half_size_deg`` around the T2a fold at ``sigma_deg``.

    ``fold`` holds the traced fold point (``sigma_deg``, ``delta_deg``,
    ``q_deg``). :class:`FloodError` if the model has no T2a fold at that σ
    (e.g. σ = −90°, the hanging direction, where the fold curve ends).
    """
    if not math.isfinite(sigma_deg):
        raise FloodError(f"the T2a window needs a finite sigma (deg), got {sigma_deg}")
    if not (half_size_deg > 0 and n >= 5):
        raise FloodError(f"the T2a window needs half_size_deg > 0 and n >= 5, got {half_size_deg}, {n}")
    pts = trace_curves(model.params, model.variant, [float(sigma_deg)], model=model)["T2a"]
    if not pts:
        raise FloodError(f"the {model.variant} model has no T2a fold at sigma = {sigma_deg} deg (closing the clamps "
                         "there never fails); pick a sigma away from -90 deg, e.g. -150")
    f = pts[0]
    q_f = np.asarray(f.q_deg, float)
    grid = Grid.uniform("js", np.radians(q_f - half_size_deg), np.radians(q_f + half_size_deg), n)
    # seed on the opened branch, 0.8 half-sizes above the fold in delta (inside the window: |dq| = 0.8 h)
    seed_q = sd_to_q(f.sigma_deg, f.delta_deg + 0.8 * half_size_deg)
    seed = reference_state(model, seed_q, f.sigma_deg)
    if not seed.success:
        raise FloodError(f"cannot reach the T2a window's seed {seed_q} deg on the opened branch: {seed.message}")
    return grid, seed, {"sigma_deg": f.sigma_deg, "delta_deg": f.delta_deg, "q_deg": list(f.q_deg)}


def compute_t2a_window(model: CprModel, sigma_deg: float = DEFAULT_SIGMA_DEG, *, half_size_deg: float = 2.5,
                       n: int = 51, out_dir: Path | None = None, workers: int | None = None,
                       settings: FloodSettings = FloodSettings(), force: bool = False,
                       window: tuple[Grid, Equilibrium, dict] | None = None) -> WorkspaceMap:
    """Flood the :func:`t2a_window` (saved to ``out_dir`` like any map, with the traced fold in its metadata;
    a saved window of other inputs is refused unless ``force``, as by :func:`compute_map`). ``window``: the
    :func:`t2a_window` of these arguments if already traced (the CLI traces it before the main map, so that
    a σ without a fold is refused before anything is flooded)."""
    grid, seed, fold = window if window is not None else t2a_window(model, sigma_deg, half_size_deg=half_size_deg,
                                                                    n=n)
    m = compute_map(model, grid, seed=seed, out_dir=out_dir, workers=workers, settings=settings, force=force,
                    extra_meta={"t2a_window": {**fold, "half_size_deg": half_size_deg}})
    m.meta["t2a_window"] = {**fold, "half_size_deg": half_size_deg}
    return m


def region2_nodes(m: WorkspaceMap) -> tuple[np.ndarray, np.ndarray]:
    """(region (1) mask, region (2) mask): stable nodes on the seed's side of T1a and beyond it."""
    a = m.state.arrays
    s0 = int(a["sign_T1"][m.state.seed_index])
    stable = a["solved"] & a["stable"]
    return stable & (a["sign_T1"] == s0), stable & (a["sign_T1"] == -s0)


def _delta_deg(q_rad: np.ndarray) -> np.ndarray:
    q = np.degrees(q_rad)
    return 0.5 * (q[..., 0] - q[..., 1])


def region2_width_deg(m: WorkspaceMap) -> float:
    """Median δ-width of region (2): from T2a to T1a at the window's T1a points (degrees)."""
    t1, t2 = m.curves.get("T1a"), m.curves.get("T2a")
    if t1 is None or t2 is None or not len(t1) or not len(t2):
        return math.nan
    s1 = 0.5 * np.degrees(t1[:, 0] + t1[:, 1])
    s2 = 0.5 * np.degrees(t2[:, 0] + t2[:, 1])
    d1, d2 = _delta_deg(t1[:, :2]), _delta_deg(t2[:, :2])
    order = np.argsort(s2)
    return float(np.median(d1 - np.interp(s1, s2[order], d2[order])))
