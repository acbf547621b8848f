"""The one schema of a validation run: a typed record for every file the runner writes.

Each record is a frozen dataclass with ``to_json()`` (the dict written to
the file, in the format the runner has always written) and
``from_json(d)``. The runner builds them, :mod:`~cpr_sim.validation.metrics`
computes every statistic from them, the report renders them and the tests
build their fixtures from them.

Files of an output folder and their records:

=================================  ==========================================
``manifest.json``                  :class:`Manifest`
``reference/curves.json``          :class:`ReferenceCurves`
``reference/identified_stiffness`` :class:`IdentifiedStiffness`
``cases/<curve>_<k>_<engine>``     :class:`RampCase` (one ramp of one engine)
``stable/<k>_<engine>``            :class:`StablePoint`
``confusion/<k>_<engine>``         :class:`PerturbedConfiguration`
``stiffness.json``                 :class:`StiffnessStudy`, merged from ``stiffness_parts/nb<n_b>``
``design/nb<n_b>_<engine>``        :class:`DesignPoint` (TL against n_b), merged from
``design/parts/*``                 its parts: :class:`~.design_sweep.RampSegment`, :class:`~.design_sweep.StablePart`
``videos/*.json``                  :class:`VideoRender`
any task that raised               :class:`TaskFailure` (its arguments, the message, the traceback)
=================================  ==========================================

Statuses, curves and reference variants are str-Enums whose values are
the strings stored in the files.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from enum import Enum
from pathlib import Path
from typing import Any, ClassVar, Union

from ..energy.curves import CurvePoint
from ..ramps import Event, EventKind

__all__ = ["Status", "Curve", "Variant", "RampEvent", "RampCase", "StablePoint", "PerturbedConfiguration",
           "StiffnessRow", "StiffnessStudy", "VideoRender", "DesignPoint", "TaskFailure", "ReferenceCurves", "IdentifiedStiffness",
           "Manifest", "TaskRecord", "task_record_from_json", "read_record", "RecordError"]


class StrEnum(str, Enum):
    """A str-Enum that prints and formats as its value (as :class:`enum.StrEnum` of Python 3.11)."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


class Status(StrEnum):
    """Outcome of a task: a ramp found its event / reached its end without one; a perturbation was decided."""

    EVENT = "event"
    NO_EVENT = "no_event"
    OK = "ok"
    FAILED = "failed"


class Curve(StrEnum):
    """The predicted stability limits the ramps cross: the in-plane fold and the out-of-plane buckling."""

    T2A = "T2a"
    TL = "TL"


class Variant(StrEnum):
    """Reference-model variants whose stability labels the perturbed configurations are compared with."""

    PLANAR = "planar"
    SPATIAL = "spatial"
    SPATIAL_PAPER = "spatial_paper"


class RecordError(ValueError):
    """A result file does not follow the schema."""


def _vec(v: Sequence[float] | None) -> tuple[float, ...] | None:
    return None if v is None else tuple(float(x) for x in v)


def _list(v: Sequence[float] | None) -> list[float] | None:
    return None if v is None else list(v)


def _opt_float(v: Any) -> float | None:
    return None if v is None else float(v)


# --------------------------------------------------------------------------------------------- ramp cases
@dataclass(frozen=True)
class RampEvent:
    """The engine's event that marks the stability limit on one ramp: where it happened (q_exp, p_exp).

    ``q_crossing_deg``: the engine's interpolated crossing of its stability eigenvalue between the last
    stable and the first unstable state, where it has one (:class:`cpr_sim.ramps.Event`); the errors
    e_q are measured from :attr:`q_critical_deg` (the crossing, else q_exp).
    """

    kind: EventKind
    q_exp_deg: tuple[float, float]
    p_exp_m: tuple[float, float, float]
    detail: str
    q_crossing_deg: tuple[float, float] | None = None

    @property
    def q_critical_deg(self) -> tuple[float, float]:
        return self.q_exp_deg if self.q_crossing_deg is None else self.q_crossing_deg

    @classmethod
    def from_event(cls, ev: Event) -> "RampEvent":
        return cls(ev.kind, _vec(ev.q_exp_deg), _vec(ev.p_exp_m), ev.detail,
                   None if ev.q_crossing_rad is None else _vec(ev.q_critical_deg))

    def to_json(self) -> dict[str, Any]:
        d = {"kind": EventKind(self.kind).value, "q_exp_deg": list(self.q_exp_deg), "p_exp_m": list(self.p_exp_m),
             "detail": self.detail}
        if self.q_crossing_deg is not None:
            d["q_crossing_deg"] = list(self.q_crossing_deg)
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "RampEvent":
        return cls(EventKind(d["kind"]), _vec(d["q_exp_deg"]), _vec(d["p_exp_m"]), d["detail"],
                   _vec(d.get("q_crossing_deg")))


@dataclass(frozen=True)
class RampCase:
    """One engine's ramp across one predicted curve (paper Section 5.2-5.3) and its errors e_q, e_p, e_m.

    ``q_t_deg``/``p_t_m``: closest point of the predicted curve to q_exp; ``p_m_m``: the reference
    FGSP at q_exp. Errors are None when undefined (no event, reference FGSP failed). The optional
    fields at the end are absent from the file when None.

    ``event`` is the engine's linearised crossing when it has one (a limit point, an out-of-plane
    bifurcation); ``dynamic_event`` is then the dynamic observation of the same instability (snap,
    out-of-plane departure) on the same ramp, ``dynamic_lag_deg`` how far (motor angles, signed along
    the ramp) it comes after the crossing, and ``e_q_dynamic_deg`` its e_q.
    """

    curve: Curve
    index: int
    engine: str
    sigma_deg: float
    status: Status
    message: str
    event: RampEvent | None = None
    q_t_deg: tuple[float, float] | None = None
    p_t_m: tuple[float, float, float] | None = None
    p_m_m: tuple[float, float, float] | None = None
    e_q_deg: float | None = None
    e_p_mm: float | None = None
    e_m_mm: float | None = None
    e_q_paper_deg: float | None = None
    history: str | None = None
    ramp: Mapping[str, Any] | None = None
    predicted_q_deg: tuple[float, float] | None = None
    wall_s: float = 0.0
    engine_status: str | None = None
    e_q_identified_deg: float | None = None
    p_m_message: str | None = None
    dynamic_event: RampEvent | None = None
    dynamic_lag_deg: float | None = None
    e_q_dynamic_deg: float | None = None
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "curve"
    ERRORS: ClassVar[tuple[str, ...]] = ("e_q_deg", "e_p_mm", "e_m_mm", "e_q_paper_deg", "e_q_identified_deg",
                                         "e_q_dynamic_deg", "dynamic_lag_deg")

    def to_json(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "curve": self.curve.value, "index": self.index, "engine": self.engine, "sigma_deg": self.sigma_deg,
            "event": None if self.event is None else self.event.to_json(), "q_t_deg": _list(self.q_t_deg),
            "p_t_m": _list(self.p_t_m), "p_m_m": _list(self.p_m_m), "e_q_deg": self.e_q_deg,
            "e_p_mm": self.e_p_mm, "e_m_mm": self.e_m_mm, "e_q_paper_deg": self.e_q_paper_deg,
            "history": self.history}
        tail = {"ramp": None if self.ramp is None else dict(self.ramp),
                "predicted_q_deg": _list(self.predicted_q_deg), "wall_s": self.wall_s}
        head = {"status": self.status.value, "message": self.message}
        if self.engine_status is None:   # no ramp was run (no predicted curve point at this sigma)
            d.update(head)
            d.update(tail)
        else:
            d.update(tail)
            d["engine_status"] = self.engine_status
            d.update(head)
        for k in ("e_q_identified_deg", "p_m_message", "dynamic_lag_deg", "e_q_dynamic_deg"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        if self.dynamic_event is not None:
            d["dynamic_event"] = self.dynamic_event.to_json()
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "RampCase":
        return cls(curve=Curve(d["curve"]), index=int(d["index"]), engine=d["engine"], sigma_deg=d["sigma_deg"],
                   status=Status(d["status"]), message=d["message"],
                   event=None if d["event"] is None else RampEvent.from_json(d["event"]),
                   q_t_deg=_vec(d["q_t_deg"]), p_t_m=_vec(d["p_t_m"]), p_m_m=_vec(d["p_m_m"]),
                   e_q_deg=d["e_q_deg"], e_p_mm=d["e_p_mm"], e_m_mm=d["e_m_mm"], e_q_paper_deg=d["e_q_paper_deg"],
                   history=d["history"], ramp=d["ramp"], predicted_q_deg=_vec(d["predicted_q_deg"]),
                   wall_s=d["wall_s"], engine_status=d.get("engine_status"),
                   e_q_identified_deg=d.get("e_q_identified_deg"), p_m_message=d.get("p_m_message"),
                   dynamic_event=None if d.get("dynamic_event") is None else RampEvent.from_json(d["dynamic_event"]),
                   dynamic_lag_deg=d.get("dynamic_lag_deg"), e_q_dynamic_deg=d.get("e_q_dynamic_deg"))


# --------------------------------------------------------------------------------------------- stable points
@dataclass(frozen=True)
class StablePoint:
    """An engine settled at fixed motor angles in the stable region vs the reference FGSP there."""

    index: int
    engine: str
    q_deg: tuple[float, float]
    sigma_deg: float
    delta_deg: float
    converged: bool
    message: str
    ee_engine_m: tuple[float, float, float]
    ee_reference_m: tuple[float, float, float] | None
    reference_message: str
    wall_s: float
    error_mm: float | None
    #: the reference EE with each chain's stiffness identified from the detailed Exudyn chain instead of the
    #: equivalent-beam formula (None where no identified stiffness was available or that FGSP failed)
    ee_reference_identified_m: tuple[float, float, float] | None = None
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "stable"

    def to_json(self) -> dict[str, Any]:
        d = {"index": self.index, "engine": self.engine, "q_deg": list(self.q_deg), "sigma_deg": self.sigma_deg,
             "delta_deg": self.delta_deg, "converged": self.converged, "message": self.message,
             "ee_engine_m": list(self.ee_engine_m), "ee_reference_m": _list(self.ee_reference_m),
             "reference_message": self.reference_message, "wall_s": self.wall_s, "error_mm": self.error_mm}
        if self.ee_reference_identified_m is not None:
            d["ee_reference_identified_m"] = list(self.ee_reference_identified_m)
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "StablePoint":
        return cls(int(d["index"]), d["engine"], _vec(d["q_deg"]), d["sigma_deg"], d["delta_deg"],
                   bool(d["converged"]), d["message"], _vec(d["ee_engine_m"]), _vec(d["ee_reference_m"]),
                   d["reference_message"], d["wall_s"], d["error_mm"], _vec(d.get("ee_reference_identified_m")))


# ------------------------------------------------------------------------------------ perturbed configurations
@dataclass(frozen=True)
class PerturbedConfiguration:
    """A configuration near TL: the reference variants' stability labels vs the perturbed engine's answer.

    ``reference_stable`` maps each :class:`Variant` to True / False / None (reference FGSP failed);
    ``engine_stable`` is None when the engine reached no equilibrium (status ``failed``).
    ``engine_stable_dynamic``: for an engine whose verdict is linearised (MuJoCo), what its dynamic
    observation saw (absent from the file when None).
    """

    index: int
    engine: str
    q_deg: tuple[float, float]
    sigma_deg: float
    delta_deg: float
    region: str
    reference_stable: Mapping[Variant, bool | None]
    engine_stable: bool | None
    delta_pz_mm: float | None
    status: Status
    message: str
    wall_s: float
    engine_stable_dynamic: bool | None = None
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "confusion"

    @property
    def decided(self) -> bool:
        """The engine gave an answer (stable or not)."""
        return self.status is Status.OK and self.engine_stable is not None

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "engine": self.engine, "q_deg": list(self.q_deg), "sigma_deg": self.sigma_deg,
                "delta_deg": self.delta_deg, "region": self.region,
                "reference_stable": {v.value: s for v, s in self.reference_stable.items()},
                "engine_stable": self.engine_stable, "delta_pz_mm": self.delta_pz_mm, "status": self.status.value,
                "message": self.message, "wall_s": self.wall_s,
                **({} if self.engine_stable_dynamic is None else {"engine_stable_dynamic": self.engine_stable_dynamic})}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "PerturbedConfiguration":
        return cls(int(d["index"]), d["engine"], _vec(d["q_deg"]), d["sigma_deg"], d["delta_deg"], str(d["region"]),
                   {Variant(k): v for k, v in d["reference_stable"].items()}, d["engine_stable"], d["delta_pz_mm"],
                   Status(d["status"]), d["message"], d["wall_s"], d.get("engine_stable_dynamic"))


# ------------------------------------------------------------------------------------------- design sweep
@dataclass(frozen=True)
class DesignPoint:
    """One engine at one number of spacers n_b (paper Fig. 15): its TL on the symmetric opening and a stable point.

    ``tl_delta_deg``: delta (deg) of the engine's out-of-plane eigenvalue crossing on the opening ramp at
    ``sigma_deg`` over ``ramp_delta_deg`` (None: no crossing on the ramp); ``reference_tl_delta_deg`` and
    ``paper_tl_delta_deg``: where the reference model puts TL with the case's primary reading and the
    paper's (None: it predicts none below 179.5 deg). ``stable_error_mm``: |EE engine - reference| at
    ``stable_q_deg`` (None if either did not converge). ``status``: ``event`` (a crossing), ``no_event``
    (the ramp completed without one), ``failed``; ``message`` says why.
    """

    n_b: int
    engine: str
    sigma_deg: float
    status: Status
    message: str
    tl_delta_deg: float | None
    reference_tl_delta_deg: float | None
    paper_tl_delta_deg: float | None
    ramp_delta_deg: tuple[float, float]
    stable_q_deg: tuple[float, float] | None
    stable_error_mm: float | None
    wall_s: float
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "design"
    index = property(lambda self: self.n_b, doc="n_b (the design sweep is indexed by it)")

    @property
    def tl_difference_deg(self) -> float | None:
        """Engine minus reference TL delta (deg), where both have one."""
        if self.tl_delta_deg is None or self.reference_tl_delta_deg is None:
            return None
        return self.tl_delta_deg - self.reference_tl_delta_deg

    @property
    def agrees(self) -> bool | None:
        """Does the engine find TL where the reference predicts it, and none where it predicts none?
        (None when the engine did not finish.)"""
        if self.status is Status.FAILED:
            return None
        return (self.tl_delta_deg is None) == (self.reference_tl_delta_deg is None)

    def to_json(self) -> dict[str, Any]:
        return {"n_b": self.n_b, "engine": self.engine, "sigma_deg": self.sigma_deg, "status": self.status.value,
                "message": self.message, "tl_delta_deg": self.tl_delta_deg,
                "reference_tl_delta_deg": self.reference_tl_delta_deg, "paper_tl_delta_deg": self.paper_tl_delta_deg,
                "ramp_delta_deg": list(self.ramp_delta_deg), "stable_q_deg": _list(self.stable_q_deg),
                "stable_error_mm": self.stable_error_mm, "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "DesignPoint":
        return cls(int(d["n_b"]), d["engine"], float(d["sigma_deg"]), Status(d["status"]), d["message"],
                   _opt_float(d["tl_delta_deg"]), _opt_float(d["reference_tl_delta_deg"]),
                   _opt_float(d["paper_tl_delta_deg"]), _vec(d["ramp_delta_deg"]), _vec(d["stable_q_deg"]),
                   _opt_float(d["stable_error_mm"]), float(d["wall_s"]))


# ---------------------------------------------------------------------------------------------- stiffness
@dataclass(frozen=True)
class StiffnessRow:
    """One chain at one n_b: (K_x, K_y, K_z) identified on the detailed Exudyn chain and by each Eq. 15 reading."""

    chain: str
    n_b: int
    identified: tuple[float, float, float]
    eq15: Mapping[str, tuple[float, float, float]]
    raw: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"chain": self.chain, "n_b": self.n_b, "identified": list(self.identified),
                "eq15": {k: list(v) for k, v in self.eq15.items()}, "raw": dict(self.raw)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "StiffnessRow":
        return cls(d["chain"], int(d["n_b"]), _vec(d["identified"]), {k: _vec(v) for k, v in d["eq15"].items()},
                   dict(d["raw"]))


@dataclass(frozen=True)
class StiffnessStudy:
    """Identified vs Eq. 15 chain stiffnesses and where the reference model puts TL with each (sigma = -90)."""

    rows: tuple[StiffnessRow, ...]
    tl_delta_deg: Mapping[str, float | None]
    notes: tuple[str, ...]
    wall_s: float | None = None     # the task's wall time (None in files written before it was recorded)
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "stiffness"

    def to_json(self) -> dict[str, Any]:
        return {"rows": [r.to_json() for r in self.rows], "tl_delta_deg": dict(self.tl_delta_deg),
                "notes": list(self.notes), "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "StiffnessStudy":
        w = d.get("wall_s")
        return cls(tuple(StiffnessRow.from_json(r) for r in d["rows"]), dict(d["tl_delta_deg"]), tuple(d["notes"]),
                   None if w is None else float(w))


# ------------------------------------------------------------------------------------------------- videos
@dataclass(frozen=True)
class VideoRender:
    """The MuJoCo video of one ramp through a predicted curve: file, stills (in time order, with captions),
    frame count, the events of the rendered ramp, and what it shows.

    ``curve``: the curve the ramp crosses (T2a: the snap, TL: the buckling); ``title``: one line saying which
    ramp; ``slow_motion``: one line per event window (its span and rate); ``wall_s``: simulating and rendering.
    """

    video: str
    stills: tuple[str, ...]
    frames: int
    events: tuple[Event, ...]
    still_captions: tuple[str, ...] = ()
    curve: Curve | None = None
    title: str = ""
    slow_motion: tuple[str, ...] = ()
    wall_s: float | None = None
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    kind: ClassVar[str] = "video"

    def __post_init__(self) -> None:
        if self.curve is not None:
            object.__setattr__(self, "curve", Curve(self.curve))
        if self.still_captions and len(self.still_captions) != len(self.stills):
            raise RecordError(f"VideoRender: {len(self.stills)} stills but {len(self.still_captions)} captions")

    def to_json(self) -> dict[str, Any]:
        d: dict[str, Any] = {"video": self.video, "stills": list(self.stills), "frames": self.frames,
                             "events": [e.to_dict() for e in self.events]}
        # the fields added later only when set, so that a record of an older run writes back unchanged
        extra = {"still_captions": list(self.still_captions), "curve": None if self.curve is None else
                 self.curve.value, "title": self.title, "slow_motion": list(self.slow_motion), "wall_s": self.wall_s}
        d.update({k: v for k, v in extra.items() if v not in (None, "", [])})
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "VideoRender":
        evs = tuple(Event.from_dict(e) for e in d["events"])
        return cls(d["video"], tuple(d["stills"]), int(d["frames"]), evs, tuple(d.get("still_captions", ())),
                   d.get("curve"), str(d.get("title", "")), tuple(d.get("slow_motion", ())), d.get("wall_s"))


# ------------------------------------------------------------------------------------------------ failures
@dataclass(frozen=True)
class TaskFailure:
    """A task that raised: its arguments (as planned), the exception message and the traceback."""

    args: Mapping[str, Any]
    message: str
    traceback: str
    wall_s: float
    file: str | None = field(default=None, compare=False)  # where it was read from (not written)

    status: ClassVar[Status] = Status.FAILED

    # the planned arguments that identify the task (None where a task kind has no such argument)
    engine = property(lambda self: self.args.get("engine"), doc="engine of the task, or None")
    index = property(lambda self: self.args.get("index"), doc="index of the task, or None")
    curve = property(lambda self: None if self.args.get("curve") is None else Curve(self.args["curve"]),
                     doc="the curve a ramp task crosses, or None")
    region = property(lambda self: None if self.args.get("region") is None else str(self.args["region"]),
                      doc="the map region of a perturbed configuration, or None")

    def to_json(self) -> dict[str, Any]:
        return {**self.args, "status": Status.FAILED.value, "message": self.message, "traceback": self.traceback,
                "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "TaskFailure":
        args = {k: v for k, v in d.items() if k not in ("status", "message", "traceback", "wall_s", FINGERPRINT)}
        return cls(args, d["message"], d["traceback"], d["wall_s"])

    @staticmethod
    def is_failure(d: Mapping[str, Any]) -> bool:
        """Is the JSON object ``d`` the record of a task that raised?"""
        return d.get("status") == Status.FAILED.value and "traceback" in d


#: The key under which the runner stores the fingerprint of a result's inputs (cpr_sim.io.fingerprint) in every
#: file it writes; the records do not carry it (the runner checks it before reading a record).
FINGERPRINT = "fingerprint"

TaskRecord = Union[RampCase, StablePoint, PerturbedConfiguration, StiffnessStudy, VideoRender, DesignPoint,
                   TaskFailure]
_BY_KIND: dict[str, type] = {c.kind: c for c in (RampCase, StablePoint, PerturbedConfiguration, StiffnessStudy,
                                                 VideoRender, DesignPoint)}


def task_record_from_json(kind: str, d: Mapping[str, Any]) -> TaskRecord:
    """The record of a task file of ``kind`` ("curve", "stable", "confusion", "stiffness", "video", "design")."""
    if not isinstance(d, Mapping):
        raise RecordError("result file is not a JSON object")
    if TaskFailure.is_failure(d):
        return TaskFailure.from_json(d)
    try:
        return _BY_KIND[kind].from_json(d)
    except KeyError as exc:
        raise RecordError(f"missing key {exc} for a {kind} result") from None
    except (TypeError, ValueError) as exc:
        raise RecordError(f"ill-formed {kind} result: {exc}") from None


def read_record(path: str | Path, kind: str, file: str | None = None) -> TaskRecord:
    """Read the task file ``path`` of ``kind`` (``file``: its name in the output folder, kept on the record).

    Raises :class:`RecordError` (or OSError) if the file is unusable.
    """
    try:
        d = json.loads(Path(path).read_text())
    except ValueError as exc:
        raise RecordError(f"unreadable result file: {exc}") from None
    return replace(task_record_from_json(kind, d), file=file)


# ------------------------------------------------------------------------------------------ reference curves
@dataclass(frozen=True)
class ReferenceCurves:
    """The predicted T2a and TL curves per torsion reading (and ``identified``): sigma-ordered CurvePoints."""

    readings: Mapping[str, Mapping[Curve, tuple[CurvePoint, ...]]]

    def points(self, reading: str | None, curve: Curve | str) -> tuple[CurvePoint, ...]:
        """The points of ``curve`` for ``reading`` (empty if the reading or the curve was not traced)."""
        return tuple(self.readings.get(reading, {}).get(Curve(curve), ()))

    def delta_at(self, reading: str, curve: Curve | str, sigma_deg: float) -> float | None:
        """delta of the predicted ``curve`` at ``sigma_deg`` (None where the reference predicts none)."""
        for p in self.points(reading, curve):
            if abs(p.sigma_deg - sigma_deg) < 1e-9:
                return p.delta_deg
        return None

    def __contains__(self, reading: object) -> bool:
        return reading in self.readings

    def __bool__(self) -> bool:
        return bool(self.readings)

    def to_json(self) -> dict[str, Any]:
        return {r: {c.value: [p.to_dict() for p in pts] for c, pts in cs.items()} for r, cs in self.readings.items()}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "ReferenceCurves":
        def point(p):
            return CurvePoint(p["sigma_deg"], p["delta_deg"], tuple(p["q_deg"]), tuple(p["p_m"]), p["kind"])

        return cls({r: {Curve(c): tuple(point(p) for p in pts) for c, pts in cs.items()} for r, cs in d.items()
                    if r != FINGERPRINT})

    @classmethod
    def from_traced(cls, traced: Mapping[str, Mapping[str, Sequence[CurvePoint]]]) -> "ReferenceCurves":
        """From ``{reading: trace_curves(...)}``."""
        return cls({r: {Curve(c): tuple(pts) for c, pts in cs.items()} for r, cs in traced.items()})


@dataclass(frozen=True)
class IdentifiedStiffness:
    """(K_x, K_y, K_z) of one chain of the detailed Exudyn model, used for the ``identified`` curves."""

    chains_nm2: Mapping[str, tuple[float, float, float]]
    note: str = ("(K_x, K_y, K_z) of one chain of the detailed Exudyn model (cpr_sim.exudyn.identify), "
                 "used for the 'identified' curves")

    def to_json(self) -> dict[str, Any]:
        return {"chains_nm2": {k: list(v) for k, v in self.chains_nm2.items()}, "note": self.note}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "IdentifiedStiffness":
        return cls({k: _vec(v) for k, v in d["chains_nm2"].items()}, d["note"])


# ------------------------------------------------------------------------------------------------ manifest
@dataclass(frozen=True)
class Manifest:
    """How a run was made: command, date, case settings, engines, robot parameters, versions, reference.

    Keys the schema does not know (written by newer runners) are kept in ``extra`` and written back.
    """

    command: str
    date: str
    case: Mapping[str, Any]
    engines: tuple[str, ...]
    robot: Mapping[str, Any]
    versions: Mapping[str, str]
    reference: Mapping[str, str]
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def robot_name(self) -> str:
        return str(self.robot["name"])

    @property
    def torsion_reading(self) -> str:
        return self.reference["torsion_reading"]

    @property
    def paper_reading(self) -> str:
        return self.reference["paper_reading"]

    def to_json(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        d["engines"] = list(self.engines)
        return {**d, **self.extra}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Manifest":
        known = {f.name for f in fields(cls)} - {"extra"}
        missing = known - set(d)
        if missing:
            raise RecordError(f"manifest.json: missing key(s) {', '.join(sorted(missing))}")
        return cls(d["command"], d["date"], d["case"], tuple(d["engines"]), d["robot"], d["versions"], d["reference"],
                   {k: v for k, v in d.items() if k not in known})
