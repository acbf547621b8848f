"""The paper's experimental protocol (Section 5) with simulators standing in for the prototype.

The σ/δ coordinates, the approach path and the traced T2a/TL curves are the
reference model's (:mod:`cpr_sim.energy.curves`, re-exported here); this
module adds what only the validation needs: the reference model with
identified chain stiffnesses (:func:`model_with_stiffness`). The closest
point q_t of a traced curve to an engine's q_exp is
:func:`cpr_sim.validation.metrics.closest_point`.
"""

from __future__ import annotations

import numpy as np

from ..energy.curves import APPROACH_DELTA_DEG, CurvePoint, approach_waypoints, reference_state, sd_to_q, trace_curves
from ..energy.robot import CprModel
from ..params import RobotParams
from ..energy import build_rfrfr

__all__ = ["APPROACH_DELTA_DEG", "sd_to_q", "approach_waypoints", "CurvePoint", "trace_curves",
           "reference_state", "model_with_stiffness"]


def model_with_stiffness(robot: RobotParams, variant: str, stiffness: dict[str, tuple[float, float, float]]) -> CprModel:
    """The reference model with each leg's (K_x, K_y, K_z) replaced, e.g. by identified values.

    ``stiffness`` maps ``"inner"`` and ``"outer"`` (ONE outer chain; the
    lumped outer leg gets twice it, as in :func:`cpr_sim.chains.leg_stiffnesses`).
    """
    import dataclasses

    m = build_rfrfr(robot, variant=variant)
    legs = []
    for leg in m.legs:
        k = np.asarray(stiffness["inner" if leg.name == "inner" else "outer"], float)
        if leg.name == "outer":
            k = 2.0 * k
        legs.append(dataclasses.replace(leg, rod=dataclasses.replace(leg.rod, stiffness_nm2=tuple(k))))
    return dataclasses.replace(m, legs=tuple(legs), name=m.name + " [identified stiffness]")
