"""The reference model's T2a and TL curves traced in σ/δ joint-space coordinates (:mod:`cpr_sim.paths`).

* **T2a** (exterior boundary, in-plane fold → snap): at fixed σ the clamps
  are closed (δ decreasing) until the chains can no longer carry the EE.
* **TL** (inner boundary, out-of-plane leg singularity): at fixed σ the
  clamps are opened (δ increasing) until the twist mode goes soft.

:func:`trace_curves` follows both curves by continuation in σ and a march
in δ with bisection (:func:`~cpr_sim.energy.ramp.locate_stability_loss`) to
1e-6 rad. The validation protocol (:mod:`cpr_sim.validation.protocol`) and
the magnified JS windows of the maps (:mod:`cpr_sim.maps.zoom`) use it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..progress import progress_bar
from ..params import RobotParams
from ..paths import APPROACH_DELTA_DEG, approach_waypoints, sd_to_q
from .ramp import locate_stability_loss
from .robot import CprModel, build_model
from .stability import analyse
from .statics import Equilibrium, solve_fgsp

__all__ = ["CurvePoint", "reference_state", "trace_curves"]

_MARCH_DEG = 2.0
_TOL_RAD = 1e-6


@dataclass(frozen=True)
class CurvePoint:
    sigma_deg: float
    delta_deg: float
    q_deg: tuple[float, float]
    p_m: tuple[float, float, float]
    kind: str          # "fold" or "TL"/"T2" (classification of the stability loss)

    def to_dict(self):
        return asdict(self)


def reference_state(model: CprModel, q_deg, sigma_deg: float | None = None) -> Equilibrium:
    """The reference FGSP at ``q_deg`` reached along the protocol's approach path."""
    q = np.radians(q_deg)
    if sigma_deg is None:
        sigma_deg = 0.5 * (q_deg[0] + q_deg[1])
    return solve_fgsp(model, q, waypoints=approach_waypoints(sigma_deg))


def _march(model: CprModel, eq: Equilibrium, sigma: float, delta: float, direction: float, limit: float,
           criterion: str):
    """Step δ from ``delta`` in ``direction`` until the criterion fails; bisect. Returns (CurvePoint | None)."""
    d = delta
    while (limit - d) * direction > 0:
        d_next = d + direction * min(_MARCH_DEG, abs(limit - d))
        e = solve_fgsp(model, np.radians(sd_to_q(sigma, d_next)), initial=eq, continuation=False)
        bad = (not e.success) if criterion == "solvable" else (not e.success or not analyse(e).stable)
        if bad:
            last, _ = locate_stability_loss(model, eq, np.radians(sd_to_q(sigma, d_next)), tol_rad=_TOL_RAD,
                                      criterion=criterion)
            a = analyse(last)
            kind = "fold" if criterion == "solvable" else ("TL" if a.t2_null_qp_fraction < 1e-3 else "T2")
            qd = np.degrees(last.q_a)
            return CurvePoint(sigma, float(0.5 * (qd[0] - qd[1])), (float(qd[0]), float(qd[1])),
                              tuple(float(v) for v in last.ee_position), kind)
        eq, d = e, d_next
    return None


def trace_curves(robot: RobotParams, variant: str, sigmas_deg, *, progress: bool = False,
                 model: CprModel | None = None) -> dict[str, list[CurvePoint]]:
    """Predicted T2a (fold on closing) and TL (stability loss on opening) at each σ (ascending order).

    Continuation in σ at δ = 40°, then a march in δ and a bisection to 1e-6 rad
    for each σ. A σ where a curve is not met within δ ∈ (0.5°, 179.5°) is
    left out of that curve.
    """
    model = build_model(robot, variant=variant) if model is None else model
    sig = sorted(float(s) for s in sigmas_deg)
    out = {"T2a": [], "TL": []}
    base = reference_state(model, sd_to_q(sig[0], APPROACH_DELTA_DEG), sig[0])
    if not base.success:
        raise RuntimeError(f"reference model: cannot reach sigma = {sig[0]} deg: {base.message}")
    bar = progress_bar(len(sig), f"tracing curves ({variant}, {robot.chains.torsion_reading})", "sigma",
                       enabled=progress)
    prev = {"T2a": None, "TL": None}
    for s in sig:
        bar.update(1)
        e = solve_fgsp(model, np.radians(sd_to_q(s, APPROACH_DELTA_DEG)), initial=base)
        if not e.success:
            raise RuntimeError(f"reference model: continuation in sigma failed at {s} deg: {e.message}")
        base = e
        for kind, direction, limit, crit in (("T2a", -1.0, 0.5, "solvable"), ("TL", 1.0, 179.5, "stable")):
            start_delta = APPROACH_DELTA_DEG
            start_eq = base
            if prev[kind] is not None:  # start a little on the stable side of the previous crossing
                guess = prev[kind] - direction * 8.0
                if (guess - APPROACH_DELTA_DEG) * direction > 0:
                    e2 = solve_fgsp(model, np.radians(sd_to_q(s, guess)), initial=base)
                    if e2.success and analyse(e2).stable:
                        start_delta, start_eq = guess, e2
            pt = _march(model, start_eq, s, start_delta, direction, limit, crit)
            if pt is not None:
                out[kind].append(pt)
                prev[kind] = pt.delta_deg
    return out
