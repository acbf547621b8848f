"""The design sweep checked by the detailed models: TL on the symmetric opening against n_b (paper Fig. 15).

The paper's design conclusion — more spacers (connecting constraints n_b)
remove the out-of-plane buckling TL — comes from the reference model. For
each n_b of the case's ``[design_sweep]`` this module asks an engine for its
TL on the opening ramp at σ (default −90°, the symmetric opening), found as
an eigenvalue crossing (Exudyn's static ramp, MuJoCo's quasi-static ramp
with the linearised test: the same criterion as the reference), and for one
stable point, so that the report can put the three models' TL angle against
n_b beside the reference's (both readings of Eq. 15) and say where they agree.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..energy.curves import reference_state, trace_curves
from ..params import RobotParams
from ..paths import approach_waypoints, sd_to_q
from ..ramps import Ramp
from .cases import DesignSweepSpec
from .records import DesignPoint, Status

__all__ = ["design_point", "opening_ramp", "reference_tl_delta"]

#: the clamps meet at delta = 180 deg: the opening ramps stop short of it
DELTA_MAX_DEG = 179.5


def reference_tl_delta(robot: RobotParams, variant: str, sigma_deg: float) -> float | None:
    """delta (deg) of the reference model's TL at ``sigma_deg`` (None: none below 179.5 deg)."""
    pts = trace_curves(robot, variant, [sigma_deg])["TL"]
    return pts[0].delta_deg if pts else None


def opening_ramp(spec: DesignSweepSpec, tl_reference_deg: float | None) -> Ramp:
    """The opening ramp at ``spec.sigma_deg``: 8 deg before the reference's TL to 10 deg past it (at most 179.5),
    or from ``spec.no_tl_from_deg`` to 179.5 where the reference predicts none."""
    if tl_reference_deg is None:
        lo, hi = spec.no_tl_from_deg, DELTA_MAX_DEG
    else:
        lo, hi = tl_reference_deg - 8.0, min(tl_reference_deg + 10.0, DELTA_MAX_DEG)
    steps = max(4, math.ceil((hi - lo) * spec.steps_per_deg))
    s = spec.sigma_deg
    return Ramp.from_degrees(sd_to_q(s, lo), sd_to_q(s, hi), 2.0, steps=steps)


def _engine_tl(robot: RobotParams, engine: str, ramp: Ramp, sigma_deg: float):
    """(delta of the first out-of-plane crossing or None, status, message) of ``engine`` on ``ramp``."""
    approach = approach_waypoints(sigma_deg)
    if engine == "exudyn":
        from ..exudyn import ExudynSettings, run_ramp

        h = run_ramp(robot, ramp, approach=approach, settings=ExudynSettings(dynamics_after_limit_point=False),
                     progress=False, record_state=False)
    elif engine == "mujoco":
        from ..mujoco.quasistatic import run_quasistatic_ramp

        h = run_quasistatic_ramp(robot, ramp, approach=approach, record_state=False)
    else:
        raise ValueError(f"the design sweep runs the detailed engines (mujoco, exudyn), not {engine!r}")
    ev = next((e for e in h.events if e.kind == "bifurcation" and e.out_of_plane), None)
    if ev is not None:
        q = ev.q_critical_deg
        return 0.5 * (q[0] - q[1]), Status.EVENT, h.message
    if h.status == "failed":
        return None, Status.FAILED, h.message
    return None, Status.NO_EVENT, h.message or "ramp completed without an out-of-plane crossing"


def design_point(robot: RobotParams, paper: RobotParams, variant: str, engine: str, n_b: int,
                 spec: DesignSweepSpec, stable_q_deg: tuple[float, float] | None) -> DesignPoint:
    """``engine`` at ``n_b`` spacers: TL on the opening at ``spec.sigma_deg`` and the EE error at ``stable_q_deg``.

    ``robot`` / ``paper``: the case's robot with its primary and its paper torsion reading (n_b is set here).
    """
    from .engines import engine as get_engine
    from ..energy import build_model

    t0 = time.perf_counter()
    rb = robot.replace({"chains.connecting_constraints": int(n_b)})
    pb = paper.replace({"chains.connecting_constraints": int(n_b)})
    s = spec.sigma_deg
    tl_ref = reference_tl_delta(rb, variant, s)
    tl_paper = reference_tl_delta(pb, variant, s)
    ramp = opening_ramp(spec, tl_ref)
    d0, d1 = ramp.to_dict()["start_deg"], ramp.to_dict()["end_deg"]
    span = (0.5 * (d0[0] - d0[1]), 0.5 * (d1[0] - d1[1]))
    tl, status, message = _engine_tl(rb, engine, ramp, s)
    err = None
    if stable_q_deg is not None:
        q = tuple(float(x) for x in stable_q_deg)
        sigma_q = 0.5 * (q[0] + q[1])
        ref = reference_state(build_model(rb, variant=variant), q, sigma_q)
        st = get_engine(engine).settle(rb, np.radians(q), approach=approach_waypoints(sigma_q))
        if ref.success and st.converged:
            err = 1e3 * float(np.linalg.norm(np.asarray(st.ee_position_m) - np.asarray(ref.ee_position)))
        else:
            message += (f"; stable point {q} deg: "
                        + ("; ".join(m for ok, m in ((ref.success, f"reference: {ref.message}"),
                                                     (st.converged, f"{engine}: {st.message}")) if not ok)))
    return DesignPoint(int(n_b), engine, s, status, message, tl, tl_ref, tl_paper, span, stable_q_deg, err,
                       time.perf_counter() - t0)
