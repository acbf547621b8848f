"""Same path, same branch: every engine settled on a grid of joint-space configurations.

Each configuration q = (σ + δ, σ − δ) is reached from the assembly pose along
the default approach path (:func:`cpr_sim.paths.default_approach`) by the
reference model (static continuation), MuJoCo (driven and settled) and
Exudyn (static march). A configuration *agrees* when

* every engine reached it and the EE positions lie within ``tol_m`` of each
  other (the same equilibrium), or
* every engine reports that the target lies past a fold on that path (the
  reference's continuation and Exudyn's march stall at the fold, MuJoCo snaps
  on the way: :func:`cpr_sim.mujoco.runner.snap_on_path`).

Anything else — one engine reaching the target while another reports a fold,
or all reaching it on different equilibria — is a disagreement, listed with
every engine's message. Run with ``cpr-sim branches``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from ..params import RobotParams
from ..parallel import map_tasks, one_blas_thread
from ..paths import default_approach, sd_to_q

__all__ = ["Outcome", "Landing", "GridPoint", "BranchStudy", "default_grid", "settle_one", "run_branch_study",
           "PAST_FOLD_MARKERS"]

#: Phrases with which the engines say that the path crossed a fold: the reference's stalled continuation,
#: Exudyn's lost static solution, MuJoCo's snap on the path.
PAST_FOLD_MARKERS = ("past a fold", "static solution lost", "stalled at")


class Outcome(str, Enum):
    """How one engine ended on one configuration."""

    REACHED = "reached"
    PAST_FOLD = "past_fold"
    FAILED = "failed"


@dataclass(frozen=True)
class Landing:
    """One engine's answer at one configuration."""

    engine: str
    outcome: Outcome
    ee_position_m: tuple[float, float, float]
    stable: bool | None
    message: str
    wall_s: float


@dataclass(frozen=True)
class GridPoint:
    """One configuration and every engine's landing on it."""

    sigma_deg: float
    delta_deg: float
    landings: tuple[Landing, ...]
    tol_m: float

    @property
    def q_deg(self) -> tuple[float, float]:
        return sd_to_q(self.sigma_deg, self.delta_deg)

    @property
    def spread_m(self) -> float:
        """Largest EE distance between two engines that reached the target (NaN if fewer than two did)."""
        pts = [np.asarray(x.ee_position_m) for x in self.landings if x.outcome is Outcome.REACHED]
        if len(pts) < 2:
            return math.nan
        return max(float(np.linalg.norm(a - b)) for i, a in enumerate(pts) for b in pts[i + 1:])

    @property
    def verdict(self) -> str:
        """``same equilibrium`` (all reached it, within ``tol_m``), ``same branch, beyond tolerance`` (all reached
        it, within 10 ``tol_m``: the engines' accuracy, not another branch, which lies centimetres away),
        ``all past a fold`` or ``disagree``."""
        outs = {x.outcome for x in self.landings}
        if outs == {Outcome.REACHED} and self.spread_m <= self.tol_m:
            return "same equilibrium"
        if outs == {Outcome.REACHED} and self.spread_m <= 10.0 * self.tol_m:
            return "same branch, beyond tolerance"
        if outs == {Outcome.PAST_FOLD}:
            return "all past a fold"
        return "disagree"


@dataclass(frozen=True)
class BranchStudy:
    """The grid, the engines and the tolerance, with every point's landings."""

    robot: str
    engines: tuple[str, ...]
    tol_m: float
    points: tuple[GridPoint, ...] = field(default_factory=tuple)

    def counts(self) -> dict[str, int]:
        out = {"same equilibrium": 0, "same branch, beyond tolerance": 0, "all past a fold": 0, "disagree": 0}
        for p in self.points:
            out[p.verdict] += 1
        return out

    def summary(self) -> str:
        c = self.counts()
        spreads = [p.spread_m for p in self.points if np.isfinite(p.spread_m)
                   and p.verdict in ("same equilibrium", "same branch, beyond tolerance")]
        return (f"{len(self.points)} configurations, engines {', '.join(self.engines)}: {c['same equilibrium']} on the "
                f"same equilibrium within {self.tol_m * 1e3:g} mm, {c['same branch, beyond tolerance']} on the same "
                f"branch but farther apart"
                + (f" (spread over both: mean {np.mean(spreads) * 1e3:.2f} mm, max {np.max(spreads) * 1e3:.2f} mm)"
                   if spreads else "")
                + f", {c['all past a fold']} past a fold in every engine, {c['disagree']} disagree")

    def pair_spreads_m(self) -> dict[str, list[float]]:
        """EE distance per engine pair over the configurations all engines reached."""
        out: dict[str, list[float]] = {}
        for p in self.points:
            if {x.outcome for x in p.landings} != {Outcome.REACHED}:
                continue
            for i, a in enumerate(p.landings):
                for b in p.landings[i + 1:]:
                    d = float(np.linalg.norm(np.subtract(a.ee_position_m, b.ee_position_m)))
                    out.setdefault(f"{a.engine}-{b.engine}", []).append(d)
        return out

    def to_json(self) -> dict[str, Any]:
        return {"robot": self.robot, "engines": list(self.engines), "tol_m": self.tol_m, "counts": self.counts(),
                "points": [{"sigma_deg": p.sigma_deg, "delta_deg": p.delta_deg, "q_deg": list(p.q_deg),
                            "verdict": p.verdict, "spread_m": p.spread_m,
                            "landings": [{**asdict(x), "outcome": x.outcome.value} for x in p.landings]}
                           for p in self.points]}

    def rows(self) -> list[dict[str, Any]]:
        """One CSV row per configuration and engine."""
        out = []
        for p in self.points:
            for x in p.landings:
                out.append({"sigma_deg": p.sigma_deg, "delta_deg": p.delta_deg, "q1_deg": p.q_deg[0],
                            "q2_deg": p.q_deg[1], "engine": x.engine, "outcome": x.outcome.value,
                            "x_mm": x.ee_position_m[0] * 1e3, "y_mm": x.ee_position_m[1] * 1e3,
                            "z_mm": x.ee_position_m[2] * 1e3, "stable": x.stable, "verdict": p.verdict,
                            "spread_mm": p.spread_m * 1e3, "wall_s": x.wall_s, "message": x.message})
        return out


def default_grid() -> list[tuple[float, float]]:
    """56 (σ, δ) configurations (deg): σ from −150° to 60° every 30°, δ in {−70, −40, 5, 15, 40, 70, 100}.

    They span the joint space the prototype reaches, both signs of δ, targets near and past the T2a fold
    (small δ) and the stable interior; none lies beyond TL (the symmetric opening loses stability out of
    plane near δ ≈ 170°).
    """
    return [(float(s), float(d)) for s in range(-150, 61, 30) for d in (-70, -40, 5, 15, 40, 70, 100)]


def settle_one(robot: RobotParams, engine_name: str, q_rad: Sequence[float]) -> Landing:
    """Settle ``engine_name`` at ``q_rad`` along the default approach path (one task)."""
    import time

    from .engines import engine

    t0 = time.perf_counter()
    with one_blas_thread():
        st = engine(engine_name).settle(robot, q_rad, approach=default_approach(q_rad))
    msg = st.message
    if st.converged:
        out = Outcome.REACHED
    elif any(m in msg for m in PAST_FOLD_MARKERS):
        out = Outcome.PAST_FOLD
    else:
        out = Outcome.FAILED
    return Landing(engine_name, out, tuple(float(v) for v in st.ee_position_m), st.stable, msg,
                   time.perf_counter() - t0)


def _task(item: tuple[RobotParams, str, tuple[float, float]]) -> Landing:
    return settle_one(*item)


def run_branch_study(robot: RobotParams, grid: Sequence[tuple[float, float]] | None = None, *,
                     engines: Sequence[str] = ("reference", "mujoco", "exudyn"), tol_m: float = 1e-3,
                     executor: Any = "serial", on_result: Callable[[int, Landing], None] | None = None) -> BranchStudy:
    """Settle every engine at every (σ, δ) of ``grid`` (deg; :func:`default_grid`) and compare the landings.

    ``tol_m``: the largest EE distance between engines that still counts as the same equilibrium (1 mm: the
    engines' discretisation and the reference's N_f move the stable points by tenths of a millimetre,
    README "One physical robot"; another branch is centimetres away).
    """
    grid = list(default_grid() if grid is None else grid)
    items = [(robot, e, tuple(math.radians(v) for v in sd_to_q(s, d))) for s, d in grid for e in engines]
    results = map_tasks(_task, items, executor, on_result=on_result)
    n = len(engines)
    points = tuple(GridPoint(s, d, tuple(results[k * n:(k + 1) * n]), tol_m) for k, (s, d) in enumerate(grid))
    return BranchStudy(str(robot.path), tuple(engines), tol_m, points)


def write_study(study: BranchStudy, out: Path) -> list[Path]:
    """``branches.json`` and ``branches.csv`` in ``out``; returns the paths."""
    import csv
    import io

    from ..io import write_json, write_text

    out = Path(out)
    buf = io.StringIO()
    rows = study.rows()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]) if rows else ["sigma_deg"])
    w.writeheader()
    w.writerows(rows)
    return [write_json(out / "branches.json", study.to_json()), write_text(out / "branches.csv", buf.getvalue())]
