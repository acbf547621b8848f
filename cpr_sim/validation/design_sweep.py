"""The design sweep checked by the detailed models: TL on the symmetric opening against n_b (paper Fig. 15).

The paper's design conclusion — more spacers (connecting constraints n_b)
remove the out-of-plane buckling TL — comes from the reference model. For
each n_b of the case's ``[design_sweep]`` this module asks an engine for its
TL on the opening ramp at σ (default −90°, the symmetric opening), found as
an eigenvalue crossing (Exudyn's static ramp, MuJoCo's quasi-static ramp
with the linearised test: the same criterion as the reference), and for one
stable point, so that the report can put the three models' TL angle against
n_b beside the reference's (both readings of Eq. 15) and say where they agree.

A design point is computed in parts, each a validation task of its own: the
opening ramp in one or more consecutive segments (:func:`ramp_segment`; the
runner splits the long ones, MuJoCo's at many spacers, so that no task holds
up the run) and the stable point (:func:`stable_part`); :func:`merge_parts`
makes the :class:`~cpr_sim.validation.records.DesignPoint` of them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..energy.curves import reference_state, trace_curves
from ..params import RobotParams
from ..paths import approach_waypoints, sd_to_q
from ..ramps import Ramp
from .cases import DesignSweepSpec
from .records import DesignPoint, Status

__all__ = ["design_point", "opening_ramp", "reference_tl_delta", "segment_ramp", "RampSegment", "StablePart",
           "ramp_segment", "stable_part", "merge_parts"]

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


def _delta_span(ramp: Ramp) -> tuple[float, float]:
    d = ramp.to_dict()
    return 0.5 * (d["start_deg"][0] - d["start_deg"][1]), 0.5 * (d["end_deg"][0] - d["end_deg"][1])


def segment_ramp(ramp: Ramp, sigma_deg: float, segment: int, segments: int) -> Ramp:
    """Part ``segment`` (0-based) of ``segments`` of the opening ``ramp``: its states ``i`` from
    ``floor(segment * steps / segments)`` to ``floor((segment + 1) * steps / segments)`` (neighbouring parts share
    their boundary state), at the same rate. Each part is reached from the assembly pose on its own, which
    the in-plane quasi-static path (MuJoCo) and the static path (Exudyn) allow: the state at a motor angle
    does not depend on the path to it as long as no fold lies between (none does on the opening)."""
    n = ramp.steps
    if not 0 <= segment < segments <= n:
        raise ValueError(f"segment {segment} of {segments} of a ramp of {n} steps")
    a, b = (segment * n) // segments, ((segment + 1) * n) // segments
    lo, hi = _delta_span(ramp)
    h = (hi - lo) / n
    return Ramp.from_degrees(sd_to_q(sigma_deg, lo + a * h), sd_to_q(sigma_deg, lo + b * h), math.degrees(ramp.rate_rad_per_s),
                             steps=b - a)


def _engine_tl(robot: RobotParams, engine: str, ramp: Ramp, sigma_deg: float):
    """(delta of the first out-of-plane crossing or None, status, message, (lowest out-of-plane omega^2 at the
    ramp's first and last state)) of ``engine`` on ``ramp``."""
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
    ends = (None, None)
    if len(h):
        f, lam = np.asarray(h["load_step"], float), np.asarray(h["lowest_out_of_plane_eigenvalue"], float)
        ok = np.isfinite(f) & np.isfinite(lam)
        if np.any(ok):
            f, lam = f[ok], lam[ok]
            ends = (float(lam[np.argmin(f)]), float(lam[np.argmax(f)]))
    ev = next((e for e in h.events if e.kind == "bifurcation" and e.out_of_plane), None)
    if ev is not None:
        q = ev.q_critical_deg
        return 0.5 * (q[0] - q[1]), Status.EVENT, h.message, ends
    if h.status == "failed":
        return None, Status.FAILED, h.message, ends
    return None, Status.NO_EVENT, h.message or "ramp completed without an out-of-plane crossing", ends


@dataclass(frozen=True)
class RampSegment:
    """One part of a design point's opening ramp (a validation task of its own; :func:`merge_parts`).

    ``ramp_delta_deg``: the whole opening's delta span, ``segment_delta_deg`` this part's;
    ``out_of_plane_ends``: the lowest out-of-plane omega^2 (rad^2/s^2) at the part's first and last state
    (None where not evaluated), for a crossing that falls exactly on a boundary between parts.
    """

    n_b: int
    engine: str
    sigma_deg: float
    segment: int
    segments: int
    status: Status
    message: str
    tl_delta_deg: float | None
    reference_tl_delta_deg: float | None
    paper_tl_delta_deg: float | None
    ramp_delta_deg: tuple[float, float]
    segment_delta_deg: tuple[float, float]
    out_of_plane_ends: tuple[float | None, float | None]
    wall_s: float

    def to_json(self) -> dict[str, Any]:
        return {"n_b": self.n_b, "engine": self.engine, "sigma_deg": self.sigma_deg, "segment": self.segment,
                "segments": self.segments, "status": self.status.value, "message": self.message,
                "tl_delta_deg": self.tl_delta_deg, "reference_tl_delta_deg": self.reference_tl_delta_deg,
                "paper_tl_delta_deg": self.paper_tl_delta_deg, "ramp_delta_deg": list(self.ramp_delta_deg),
                "segment_delta_deg": list(self.segment_delta_deg), "out_of_plane_ends": list(self.out_of_plane_ends),
                "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "RampSegment":
        opt = (lambda v: None if v is None else float(v))
        return cls(int(d["n_b"]), d["engine"], float(d["sigma_deg"]), int(d["segment"]), int(d["segments"]),
                   Status(d["status"]), d["message"], opt(d["tl_delta_deg"]), opt(d["reference_tl_delta_deg"]),
                   opt(d["paper_tl_delta_deg"]), tuple(float(x) for x in d["ramp_delta_deg"]),
                   tuple(float(x) for x in d["segment_delta_deg"]), tuple(opt(x) for x in d["out_of_plane_ends"]),
                   float(d["wall_s"]))


@dataclass(frozen=True)
class StablePart:
    """The stable-point part of a design point: |EE engine - reference| (mm) at ``stable_q_deg``."""

    n_b: int
    engine: str
    stable_q_deg: tuple[float, float]
    stable_error_mm: float | None
    message: str
    wall_s: float

    def to_json(self) -> dict[str, Any]:
        return {"n_b": self.n_b, "engine": self.engine, "stable_q_deg": list(self.stable_q_deg),
                "stable_error_mm": self.stable_error_mm, "message": self.message, "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "StablePart":
        err = d["stable_error_mm"]
        return cls(int(d["n_b"]), d["engine"], tuple(float(x) for x in d["stable_q_deg"]),
                   None if err is None else float(err), d["message"], float(d["wall_s"]))


def _with_nb(robot: RobotParams, n_b: int) -> RobotParams:
    return robot.replace({"chains.connecting_constraints": int(n_b)})


def ramp_segment(robot: RobotParams, paper: RobotParams, variant: str, engine: str, n_b: int, spec: DesignSweepSpec,
                 segment: int = 0, segments: int = 1) -> RampSegment:
    """``engine``'s part ``segment`` of ``segments`` of the opening ramp at ``n_b`` spacers (:func:`segment_ramp`).

    ``robot`` / ``paper``: the case's robot with its primary and its paper torsion reading (n_b is set here).
    """
    t0 = time.perf_counter()
    rb = _with_nb(robot, n_b)
    s = spec.sigma_deg
    tl_ref = reference_tl_delta(rb, variant, s)
    tl_paper = reference_tl_delta(_with_nb(paper, n_b), variant, s)
    ramp = opening_ramp(spec, tl_ref)
    part = segment_ramp(ramp, s, segment, segments)
    tl, status, message, ends = _engine_tl(rb, engine, part, s)
    return RampSegment(int(n_b), engine, s, int(segment), int(segments), status, message, tl, tl_ref, tl_paper,
                       _delta_span(ramp), _delta_span(part), ends, time.perf_counter() - t0)


def stable_part(robot: RobotParams, variant: str, engine: str, n_b: int, stable_q_deg: tuple[float, float]
                ) -> StablePart:
    """``engine`` and the reference at ``stable_q_deg`` with ``n_b`` spacers: their EE distance (mm)."""
    from .engines import engine as get_engine
    from ..energy import build_model

    t0 = time.perf_counter()
    rb = _with_nb(robot, n_b)
    q = tuple(float(x) for x in stable_q_deg)
    sigma_q = 0.5 * (q[0] + q[1])
    ref = reference_state(build_model(rb, variant=variant), q, sigma_q)
    st = get_engine(engine).settle(rb, np.radians(q), approach=approach_waypoints(sigma_q))
    err, message = None, "converged"
    if ref.success and st.converged:
        err = 1e3 * float(np.linalg.norm(np.asarray(st.ee_position_m) - np.asarray(ref.ee_position)))
    else:
        message = (f"stable point {q} deg: "
                   + "; ".join(m for ok, m in ((ref.success, f"reference: {ref.message}"),
                                               (st.converged, f"{engine}: {st.message}")) if not ok))
    return StablePart(int(n_b), engine, q, err, message, time.perf_counter() - t0)


def merge_parts(ramps: Sequence[RampSegment], stable: StablePart | None) -> DesignPoint:
    """The design point of its ramp parts (in order) and its stable-point part.

    The TL is the first out-of-plane crossing along the ramp: in the first part that has one, or on the
    boundary between two parts when the lowest out-of-plane omega^2 is positive at the end of one and not at
    the start of the next. A part that failed before any crossing fails the point (as the whole ramp would
    have stopped there); parts after the first crossing do not change it.
    """
    ramps = sorted(ramps, key=lambda r: r.segment)
    if not ramps or [r.segment for r in ramps] != list(range(ramps[0].segments)):
        raise ValueError(f"merge_parts: the ramp parts are incomplete ({[r.segment for r in ramps]})")
    first = ramps[0]
    tl, status, notes = None, Status.NO_EVENT, []
    for k, r in enumerate(ramps):
        tag = f"part {r.segment + 1}/{r.segments} ({r.segment_delta_deg[0]:.2f}-{r.segment_delta_deg[1]:.2f} deg): "
        notes.append(tag + r.message if r.segments > 1 else r.message)
        if r.status is Status.EVENT:
            tl, status = r.tl_delta_deg, Status.EVENT
            break
        if r.status is Status.FAILED:
            status = Status.FAILED
            break
        nxt = ramps[k + 1] if k + 1 < len(ramps) else None
        a, b = r.out_of_plane_ends[1], (nxt.out_of_plane_ends[0] if nxt is not None else None)
        if a is not None and b is not None and a > 0 >= b:
            tl, status = r.segment_delta_deg[1], Status.EVENT
            notes.append(f"out-of-plane crossing on the boundary between parts {k + 1} and {k + 2} "
                         f"(omega^2 {a:.4g} -> {b:.4g} rad^2/s^2)")
            break
    message = "; ".join(notes)
    err, q, wall = None, None, sum(r.wall_s for r in ramps)
    if stable is not None:
        err, q, wall = stable.stable_error_mm, stable.stable_q_deg, wall + stable.wall_s
        if stable.stable_error_mm is None:
            message += "; " + stable.message
    return DesignPoint(first.n_b, first.engine, first.sigma_deg, status, message, tl, first.reference_tl_delta_deg,
                       first.paper_tl_delta_deg, first.ramp_delta_deg, q, err, wall)


def design_point(robot: RobotParams, paper: RobotParams, variant: str, engine: str, n_b: int,
                 spec: DesignSweepSpec, stable_q_deg: tuple[float, float] | None, *, segments: int = 1) -> DesignPoint:
    """``engine`` at ``n_b`` spacers: TL on the opening at ``spec.sigma_deg`` and the EE error at ``stable_q_deg``,
    all in this process (the validation runs the same parts as separate tasks: :func:`ramp_segment`,
    :func:`stable_part`, :func:`merge_parts`).

    ``robot`` / ``paper``: the case's robot with its primary and its paper torsion reading (n_b is set here).
    """
    ramps = [ramp_segment(robot, paper, variant, engine, n_b, spec, j, segments) for j in range(segments)]
    stable = None if stable_q_deg is None else stable_part(robot, variant, engine, n_b, stable_q_deg)
    return merge_parts(ramps, stable)
