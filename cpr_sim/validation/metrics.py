"""Every number computed from a validation run: the paper's errors, statistics, confusion counts, failures.

The errors of one ramp (paper Eq. 25-27): :func:`e_q` (motor angles to the
closest point q_t of the predicted curve), :func:`e_p` (EE position there)
and :func:`e_m` (EE position against the reference FGSP at q_exp).
:func:`stats` is the one definition of mean / median / max / std (sample
std, ddof = 1); :func:`confusion_counts` the one confusion matrix;
:func:`failures` the one rule of what did not complete. :func:`summarize`
turns the records of an output folder into the :class:`Summary` written to
``summary.json`` (nothing is recomputed: ``cpr-sim report DIR`` rebuilds it
from the cached files).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..energy.curves import CurvePoint
from .records import (Curve, DesignPoint, PerturbedConfiguration, RampCase, StablePoint, Status, StrEnum, TaskFailure,
                      Variant)

__all__ = ["e_q", "e_p", "e_m", "closest_point", "stats", "Stats", "CurveTable", "StableStats", "ConfusionCounts",
           "confusion_counts", "agrees", "region_counts", "variants_present", "FailureKind", "Failure", "failures",
           "Summary", "summarize", "summarize_records", "PAPER_TABLES", "PAPER_COUNTS", "PAPER_STABLE_EM_MM",
           "GOALS", "Verdict", "verdicts", "SMALL_SAMPLE", "engine_pairs", "DesignStats", "design_stats"]

#: The paper's experimental numbers (Tables 1 and 2; stable points Section 5.4): context, not targets.
PAPER_TABLES = {
    "T2a": {"e_q_deg": {"mean": 2.68, "median": 2.78, "max": 6.56, "std": 1.59},
            "e_p_mm": {"mean": 23.13, "median": 17.04, "max": 67.53, "std": 14.28},
            "e_m_mm": {"mean": 19.37, "median": 16.46, "max": 45.50, "std": 10.63}},
    "TL": {"e_q_deg": {"mean": 4.17, "median": 3.99, "max": 8.03, "std": 1.98},
           "e_p_mm": {"mean": 27.86, "median": 26.75, "max": 44.77, "std": 8.44},
           "e_m_mm": {"mean": 20.59, "median": 19.50, "max": 31.52, "std": 5.89}},
    "stable_e_m_mm_mean": 12.81,
}
#: Configurations in the paper's experiment (Tables 1 and 2).
PAPER_COUNTS = {"T2a": 38, "TL": 22}
#: The paper's mean model error at stable points far from singularities (Section 5.4), mm.
PAPER_STABLE_EM_MM = PAPER_TABLES["stable_e_m_mm_mean"]
#: The goals of the validation (issue 11, full case): e_q mean per curve and engine, the engines' crossings within
#: ``e_q_engines_deg`` of each other (mean over the same ramps), every ramp finding its event, stable points
#: (mean and max against the reference; the engines' mean distance from each other) and the agreement of the
#: perturbed configurations' stability with the spatial reference.
GOALS = {"e_q_deg": 0.3, "e_q_engines_deg": 0.3, "stable_mm": 0.5, "stable_max_mm": 1.0, "stable_engines_mm": 0.3,
         "confusion_agreement": 1.0}


# ------------------------------------------------------------------------------ the errors of one ramp
def closest_point(curve: Sequence[CurvePoint], q_deg) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Closest point q_t of the polyline through ``curve`` to ``q_deg``.

    Returns (q_t (2,), p_t (3,) linearly interpolated along the segment,
    distance in degrees), or None for an empty curve.
    """
    if not curve:
        return None
    Q = np.array([c.q_deg for c in curve], float)
    P = np.array([c.p_m for c in curve], float)
    q = np.asarray(q_deg, float)
    if len(Q) == 1:
        return Q[0], P[0], float(np.linalg.norm(q - Q[0]))
    best = None
    for i in range(len(Q) - 1):
        a, b = Q[i], Q[i + 1]
        ab = b - a
        t = float(np.clip(np.dot(q - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0))
        x = a + t * ab
        dist = float(np.linalg.norm(q - x))
        if best is None or dist < best[2]:
            best = (x, P[i] + t * (P[i + 1] - P[i]), dist)
    return best


def e_q(q_exp_deg, curve: Sequence[CurvePoint]) -> float | None:
    """Paper Eq. 25: ‖q_exp − q_t‖ [deg], q_t the closest point of the predicted ``curve`` (None if empty)."""
    cp = closest_point(curve, q_exp_deg)
    return None if cp is None else cp[2]


def e_p(p_exp_m, p_t_m) -> float:
    """Paper Eq. 26: ‖p_exp − p_t‖ [mm], the EE position at the event vs at the closest predicted point."""
    return 1e3 * float(np.linalg.norm(np.asarray(p_exp_m, float) - np.asarray(p_t_m, float)))


def e_m(p_exp_m, p_m_m) -> float:
    """Paper Eq. 27: ‖p_exp − p_m‖ [mm], p_m the reference FGSP at the engine's q_exp."""
    return 1e3 * float(np.linalg.norm(np.asarray(p_exp_m, float) - np.asarray(p_m_m, float)))


# ---------------------------------------------------------------------------------------- statistics
@dataclass(frozen=True)
class Stats:
    """n / mean / median / max / std (sample, ddof = 1; 0 for one value) of the finite values given."""

    n: int
    mean: float | None
    median: float | None
    max: float | None
    std: float | None

    def to_json(self) -> dict[str, Any]:
        return {"n": self.n, "mean": self.mean, "median": self.median, "max": self.max, "std": self.std}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Stats":
        return cls(d["n"], d["mean"], d["median"], d["max"], d["std"])


def stats(values: Iterable[float | None]) -> Stats:
    """:class:`Stats` of the finite numbers in ``values`` (None and NaN skipped; the paper does not say which std)."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], float)
    if v.size == 0:
        return Stats(0, None, None, None, None)
    return Stats(int(v.size), float(v.mean()), float(np.median(v)), float(v.max()),
                 float(v.std(ddof=1)) if v.size > 1 else 0.0)


@dataclass(frozen=True)
class CurveTable:
    """Statistics of one engine's ramps across one curve (a column group of the paper's Tables 1-2)."""

    errors: Mapping[str, Stats]     # RampCase.ERRORS -> Stats
    cases: int
    events: int
    failed: int

    def to_json(self) -> dict[str, Any]:
        return {**{k: s.to_json() for k, s in self.errors.items()}, "cases": self.cases, "events": self.events,
                "failed": self.failed}


def curve_table(cases: Sequence[RampCase | TaskFailure]) -> CurveTable:
    """Statistics of the ramp records ``cases`` (a task that raised counts as a case and as failed)."""
    ok = [c for c in cases if isinstance(c, RampCase)]
    return CurveTable({k: stats(getattr(c, k) for c in ok) for k in RampCase.ERRORS}, len(cases),
                      sum(c.status is Status.EVENT for c in cases), sum(c.status is Status.FAILED for c in cases))


@dataclass(frozen=True)
class StableStats:
    """EE disagreement of one engine's settled stable points with the reference [mm]."""

    error: Stats
    not_converged: int
    tested: int

    @property
    def converged(self) -> int:
        return self.tested - self.not_converged

    def to_json(self) -> dict[str, Any]:
        e = self.error
        return {"mean_mm": e.mean, "median_mm": e.median, "max_mm": e.max, "std_mm": e.std, "n": e.n,
                "not_converged": self.not_converged}


def stable_stats(points: Sequence[StablePoint | TaskFailure]) -> StableStats:
    ok = [p for p in points if isinstance(p, StablePoint)]
    return StableStats(stats(p.error_mm for p in ok), sum(not (isinstance(p, StablePoint) and p.converged)
                                                          for p in points), len(points))


# ------------------------------------------------------------------------------------- engine against engine
def engine_pairs(cases: Sequence[RampCase | TaskFailure], stable: Sequence[StablePoint | TaskFailure]
                 ) -> dict[str, dict[str, Stats]]:
    """How far the engines are apart at the same configurations, per pair ``"a–b"``: ``"stable"`` |p_a − p_b|
    (mm) of the stable points both settled, and per curve ‖q_a − q_b‖ (deg) of the crossings both found."""
    engines = sorted({r.engine for r in [*cases, *stable] if r.engine is not None})
    out: dict[str, dict[str, Stats]] = {}
    for i, a in enumerate(engines):
        for b in engines[i + 1:]:
            pa = {p.index: p for p in stable if isinstance(p, StablePoint) and p.engine == a and p.converged}
            pb = {p.index: p for p in stable if isinstance(p, StablePoint) and p.engine == b and p.converged}
            d = {"stable": stats(1e3 * float(np.linalg.norm(np.subtract(pa[k].ee_engine_m, pb[k].ee_engine_m)))
                                 for k in sorted(set(pa) & set(pb)))}
            for curve in Curve:
                ca = {c.index: c for c in cases if isinstance(c, RampCase) and c.curve is curve and c.engine == a
                      and c.event is not None}
                cb = {c.index: c for c in cases if isinstance(c, RampCase) and c.curve is curve and c.engine == b
                      and c.event is not None}
                d[curve.value] = stats(float(np.linalg.norm(np.subtract(ca[k].event.q_critical_deg,
                                                                        cb[k].event.q_critical_deg)))
                                       for k in sorted(set(ca) & set(cb)))
            out[f"{a}–{b}"] = d
    return out


# ------------------------------------------------------------------------------------- confusion counts
@dataclass(frozen=True)
class ConfusionCounts:
    """One engine against one reference variant: reference label (rows) × engine answer (columns).

    ``fp``: the model says stable, the engine's perturbation grows; ``fn`` the reverse. Configurations
    the engine did not decide are counted apart per reference label; ``no_reference``: the reference
    FGSP failed (no label).
    """

    tp: int
    tn: int
    fp: int
    fn: int
    stable_undetermined: int
    unstable_undetermined: int
    no_reference: int
    by_region: Mapping[str, tuple[int, int]]   # region -> (agree, decided), regions with a decided case

    @property
    def decided(self) -> int:
        return self.tp + self.tn + self.fp + self.fn

    @property
    def agree(self) -> int:
        return self.tp + self.tn

    @property
    def agreement(self) -> float | None:
        return self.agree / self.decided if self.decided else None

    def to_json(self) -> dict[str, Any]:
        return {"tp": self.tp, "tn": self.tn, "fp": self.fp, "fn": self.fn, "n": self.decided,
                "agreement": self.agreement,
                "by_region": {r: {"agree": a, "n": n} for r, (a, n) in self.by_region.items()}}


def confusion_counts(records: Sequence[PerturbedConfiguration | TaskFailure], variant: Variant) -> ConfusionCounts:
    """Confusion counts of ``records`` (one engine) against the reference ``variant``."""
    k = dict(tp=0, tn=0, fp=0, fn=0, stable_undetermined=0, unstable_undetermined=0, no_reference=0)
    regions: dict[str, list[int]] = {}
    for c in records:
        ref = c.reference_stable.get(variant) if isinstance(c, PerturbedConfiguration) else None
        if ref is None:
            k["no_reference"] += 1
        elif not c.decided:
            k["stable_undetermined" if ref else "unstable_undetermined"] += 1
        else:
            eng = c.engine_stable
            k[("tp" if eng else "fp") if ref else ("fn" if eng else "tn")] += 1
            reg = regions.setdefault(c.region, [0, 0])
            reg[0] += int(ref == eng)
            reg[1] += 1
    return ConfusionCounts(**k, by_region={r: (a, n) for r, (a, n) in regions.items()})


def agrees(c: PerturbedConfiguration, variant: Variant) -> bool | None:
    """Does the engine's answer match the reference ``variant``'s label (None: undecided or no label)?"""
    ref = c.reference_stable.get(variant)
    return None if ref is None or not c.decided else c.engine_stable == ref


def region_counts(records: Sequence[PerturbedConfiguration | TaskFailure], variants: Sequence[Variant]
                  ) -> dict[str, tuple[int, dict[Variant, tuple[int, int]]]]:
    """Per region (sorted): (configurations, {variant: (agree, decided)}) of one engine's ``records``."""
    confs = [c for c in records if c.region is not None]
    out = {}
    for reg in sorted({c.region for c in confs}):
        mine = [c for c in confs if c.region == reg]
        per = {}
        for v in variants:
            a, n = confusion_counts(mine, v).by_region.get(reg, (0, 0))
            per[v] = (a, n)
        out[reg] = (len(mine), per)
    return out


def variants_present(records: Iterable[PerturbedConfiguration | TaskFailure]) -> list[Variant]:
    """The reference variants labelled in ``records``, in the order planar, spatial, spatial_paper."""
    found = {v for c in records if isinstance(c, PerturbedConfiguration) for v in c.reference_stable}
    return [v for v in Variant if v in found]


# -------------------------------------------------------------------------------------------- failures
class FailureKind(StrEnum):
    """Why a result counts as not completed."""

    FAILED = "failed"                 # the task raised, the engine failed, or no ramp could be planned
    NO_EVENT = "no_event"             # the ramp reached its end without the event
    NOT_CONVERGED = "not converged"   # a stable point did not settle
    NO_REFERENCE = "no reference"     # the reference FGSP failed, so there is no error
    UNREADABLE = "unreadable"         # a result file that does not follow the schema


@dataclass(frozen=True)
class Failure:
    """One result that did not complete: its file, why, the message and (for a task that raised) the traceback."""

    file: str
    kind: FailureKind
    message: str
    traceback: str = ""
    label: str = ""   # curve/index/engine, as listed in summary.json


def _label(r: Any) -> str:
    curve = r.curve if isinstance(r, (RampCase, TaskFailure)) else None
    return f"{curve or ''}/{r.index}/{r.engine}"


def _failure_of(r: Any) -> Failure | None:
    """The failure of one task record, or None if it completed."""
    if isinstance(r, TaskFailure):
        return Failure(r.file or "", FailureKind.FAILED, r.message, r.traceback, _label(r))
    if isinstance(r, RampCase) and r.status is not Status.EVENT:
        return Failure(r.file or "", FailureKind(r.status.value), r.message, "", _label(r))
    if isinstance(r, StablePoint) and not r.converged:
        return Failure(r.file or "", FailureKind.NOT_CONVERGED, r.message, "", _label(r))
    if isinstance(r, StablePoint) and r.error_mm is None:
        return Failure(r.file or "", FailureKind.NO_REFERENCE, r.reference_message or r.message, "", _label(r))
    if isinstance(r, PerturbedConfiguration) and r.status is not Status.OK:
        return Failure(r.file or "", FailureKind(r.status.value), r.message, "", _label(r))
    if isinstance(r, DesignPoint) and r.status is Status.FAILED:
        return Failure(r.file or "", FailureKind.FAILED, r.message, "", f"n_b = {r.n_b}/{r.engine}")
    return None


def failures(records: Iterable[Any], unreadable: Iterable[tuple[str, str]] = ()) -> list[Failure]:
    """Every record of ``records`` that did not complete, after the ``unreadable`` (file, message) pairs.

    Ramps: status other than ``event``; stable points: raised, not converged or no reference;
    perturbed configurations: not decided; stiffness and video tasks: raised.
    """
    out = [Failure(f, FailureKind.UNREADABLE, m) for f, m in unreadable]
    for r in records:
        f = _failure_of(r)
        if f is not None:
            out.append(f)
    return out


# --------------------------------------------------------------------------------------------- verdict
#: below this many cases a mean or a rate is reported with a small-sample warning
SMALL_SAMPLE = 5


@dataclass(frozen=True)
class Verdict:
    """One goal for one engine: the measured value, the goal, and met / missed / not measured."""

    goal: str                 # what is measured, e.g. "T2a e_q mean"
    engine: str
    measured: float | None
    target: float
    unit: str                 # "deg", "mm", "%", "" (a count)
    at_most: bool             # the goal is measured <= target (else >=)
    n: int                    # how many cases the measurement rests on

    @property
    def met(self) -> bool | None:
        if self.measured is None:
            return None
        return self.measured <= self.target if self.at_most else self.measured >= self.target

    @property
    def word(self) -> str:
        return {True: "met", False: "missed", None: "not measured"}[self.met]

    @property
    def small_sample(self) -> bool:
        return 0 < self.n < SMALL_SAMPLE

    def format(self, v: float) -> str:
        """A value of this goal as the report and the terminal show it."""
        return f"{v:.0f}" if self.unit in ("", "%") else f"{v:.2f}"

    def line(self) -> str:
        """One line for the terminal: ``MET          T2a e_q mean, mujoco: 0.99 deg (goal <= 1.00 deg, n = 3; small sample)``."""
        unit = f" {self.unit}" if self.unit else ""
        got = "—" if self.measured is None else self.format(self.measured) + unit
        cmp = "<=" if self.at_most else ">="
        warn = "; small sample" if self.small_sample else ""
        return f"{self.word.upper():12s} {self.goal}, {self.engine}: {got} " \
               f"(goal {cmp} {self.format(self.target)}{unit}, n = {self.n}{warn})"

    def to_json(self) -> dict[str, Any]:
        return {"goal": self.goal, "engine": self.engine, "measured": self.measured, "target": self.target,
                "unit": self.unit, "at_most": self.at_most, "n": self.n, "verdict": self.word}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Verdict":
        return cls(d["goal"], d["engine"], d["measured"], d["target"], d["unit"], d["at_most"], d["n"])


def verdicts(summary: "Summary") -> tuple[Verdict, ...]:
    """Every goal of :data:`GOALS` per engine: e_q mean per curve, every ramp finding its event, stable-point
    EE error mean, agreement of the perturbed configurations with the (spatial) reference."""
    out: list[Verdict] = []
    for curve in (Curve.T2A, Curve.TL):
        for eng, t in summary.tables.get(curve, {}).items():
            e = t.errors["e_q_deg"]
            out.append(Verdict(f"{curve.value} e_q mean", eng, e.mean, GOALS["e_q_deg"], "deg", True, e.n))
            out.append(Verdict(f"{curve.value} events found", eng, float(t.events) if t.cases else None,
                               float(t.cases), "", False, t.cases))
    for eng, st in summary.stable_points.items():
        out.append(Verdict("stable points EE error mean", eng, st.error.mean, GOALS["stable_mm"], "mm", True,
                           st.error.n))
        out.append(Verdict("stable points EE error max", eng, st.error.max, GOALS["stable_max_mm"], "mm", True,
                           st.error.n))
    for pair, d in summary.engine_pairs.items():
        for curve in (Curve.T2A, Curve.TL):
            e = d.get(curve.value)
            if e is not None and e.n:
                out.append(Verdict(f"{curve.value} engines apart (mean)", pair, e.mean, GOALS["e_q_engines_deg"],
                                   "deg", True, e.n))
        e = d.get("stable")
        if e is not None and e.n:
            out.append(Verdict("stable points engines apart (mean)", pair, e.mean, GOALS["stable_engines_mm"], "mm",
                               True, e.n))
    for eng, d in summary.design.items():
        if d.decided:
            out.append(Verdict("design sweep: TL where the reference predicts it, none where none", eng,
                               100.0 * d.agree / d.decided, 100.0, "%", False, d.decided))
    for eng, per in summary.confusion.items():
        k = per.get(Variant.SPATIAL)
        if k is not None:
            a = None if k.agreement is None else 100.0 * k.agreement
            out.append(Verdict("stability agreement (spatial reference)", eng, a,
                               100.0 * GOALS["confusion_agreement"], "%", False, k.decided))
    return tuple(out)


# --------------------------------------------------------------------------------------------- summary
@dataclass(frozen=True, repr=False)
class Summary:
    """What ``summary.json`` holds: Tables 1-2 per engine, stable points, confusion, notes, goals, failures."""

    tables: Mapping[Curve, Mapping[str, CurveTable]]
    stable_points: Mapping[str, StableStats]
    confusion: Mapping[str, Mapping[Variant, ConfusionCounts]]
    notes: tuple[str, ...]
    engines: tuple[str, ...]
    failures: tuple[Failure, ...]     # the tasks that failed (FailureKind.FAILED)
    wall_time_s_this_run: float | None = None
    engine_pairs: Mapping[str, Mapping[str, Stats]] = field(default_factory=dict)
    design: Mapping[str, DesignStats] = field(default_factory=dict)
    paper: Mapping[str, Any] = field(default_factory=lambda: PAPER_TABLES)
    goals: Mapping[str, float] = field(default_factory=lambda: GOALS)

    def __repr__(self) -> str:
        vs = verdicts(self)
        met, missed = sum(v.met is True for v in vs), sum(v.met is False for v in vs)
        lines = [f"Summary({', '.join(self.engines) or 'no engine'}: {met} of {len(vs)} goals met, {missed} missed, "
                 f"{len(self.failures)} failed task(s))"] + ["  " + v.line() for v in vs]
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        d = {"tables": {c.value: {e: t.to_json() for e, t in ts.items()} for c, ts in self.tables.items()},
             "paper": self.paper, "stable_points": {e: s.to_json() for e, s in self.stable_points.items()},
             "confusion": {e: {v.value: k.to_json() for v, k in cs.items()} for e, cs in self.confusion.items()},
             "notes": list(self.notes), "goals": self.goals, "engines": list(self.engines),
             "failures": [{"file": f.label, "message": f.message} for f in self.failures],
             "engine_pairs": {p: {k: v.to_json() for k, v in d.items()} for p, d in self.engine_pairs.items()},
             "design_sweep": {e: d.to_json() for e, d in self.design.items()},
             "verdict": [v.to_json() for v in verdicts(self)]}
        if self.wall_time_s_this_run is not None:
            d["wall_time_s_this_run"] = self.wall_time_s_this_run
        return d


@dataclass(frozen=True)
class DesignStats:
    """One engine's design sweep: runs decided, how many agree with the reference on whether there is TL, and
    the engine-minus-reference TL delta where both have one (deg)."""

    decided: int
    agree: int
    failed: int
    tl_difference: Stats

    def to_json(self) -> dict[str, Any]:
        return {"decided": self.decided, "agree": self.agree, "failed": self.failed,
                "tl_difference_deg": self.tl_difference.to_json()}


def design_stats(design: Sequence[DesignPoint | TaskFailure]) -> dict[str, DesignStats]:
    """Per engine, the :class:`DesignStats` of its design-sweep records."""
    out = {}
    for eng in sorted({d.engine for d in design if d.engine is not None}):
        ds = [d for d in design if d.engine == eng]
        ok = [d for d in ds if isinstance(d, DesignPoint) and d.agrees is not None]
        out[eng] = DesignStats(len(ok), sum(d.agrees for d in ok), len(ds) - len(ok),
                               stats(d.tl_difference_deg for d in ok))
    return out


def summarize_records(cases: Sequence[RampCase | TaskFailure], stable: Sequence[StablePoint | TaskFailure],
                      confusion: Sequence[PerturbedConfiguration | TaskFailure],
                      design: Sequence[DesignPoint | TaskFailure] = ()) -> Summary:
    """The :class:`Summary` of the task records of one run (in file order)."""
    engines = sorted({r.engine for r in [*cases, *stable, *confusion] if r.engine is not None})
    tables: dict[Curve, dict[str, CurveTable]] = {}
    for curve in Curve:
        tables[curve] = {}
        for eng in engines:
            cs = [c for c in cases if c.curve is curve and c.engine == eng]
            if cs:
                tables[curve][eng] = curve_table(cs)
    sp = {}
    for eng in engines:
        s = [c for c in stable if c.engine == eng]
        if s:
            sp[eng] = stable_stats(s)
    conf: dict[str, dict[Variant, ConfusionCounts]] = {}
    for eng in engines:
        cs = [c for c in confusion if c.engine == eng and isinstance(c, PerturbedConfiguration) and c.decided]
        if cs:
            per = {v: confusion_counts(cs, v) for v in Variant}
            conf[eng] = {v: k for v, k in per.items() if k.decided}
    failed = tuple(f for f in failures([*cases, *stable, *confusion]) if f.kind is FailureKind.FAILED)
    failed += tuple(f for f in failures(design) if f.kind is FailureKind.FAILED)
    return Summary(tables, sp, conf, tuple(_notes(tables, sp, conf)), tuple(engines), failed,
                   engine_pairs=engine_pairs(cases, stable), design=design_stats(design))


def summarize(out: str | Path, case=None) -> Summary:
    """The :class:`Summary` of the output folder ``out`` (its task files; unreadable ones are skipped)."""
    from .report.results import load_results

    r = load_results(out)

    def by_file(records):
        return sorted(records, key=lambda x: x.file or "")

    return summarize_records(by_file(r.cases), by_file(r.stable), by_file(r.confusion), by_file(r.design))


def _curve_notes(curve: Curve, eng: str, t: CurveTable) -> list[str]:
    notes = []
    m = t.errors["e_q_deg"].mean
    if t.events < t.cases:
        notes.append(f"{curve}/{eng}: {t.cases - t.events} of {t.cases} ramps produced no "
                     f"{curve} event (see the failures section).")
    if m is not None and m > GOALS["e_q_deg"]:
        notes.append(f"{curve}/{eng}: mean e_q {m:.2f} deg > {GOALS['e_q_deg']:g} deg; the error budget (section 9) "
                     "splits it into the reference's and the engine's discretisation (their defaults against the "
                     "converged limits of the convergence study) and the model form (the converged limits against "
                     "each other).")
    md, lag = t.errors["e_q_dynamic_deg"].mean, t.errors["dynamic_lag_deg"].mean
    if md is not None and lag is not None and m is not None and md > GOALS["e_q_deg"]:
        why = ("a dynamic ramp passes a fold late (delayed bifurcation, the lag shrinks roughly as rate^(2/3)) "
               "and the snap is recorded where the kinetic energy takes off" if curve is Curve.T2A else
               "the out-of-plane threshold is crossed where the imperfection-driven displacement reaches it, "
               "which moves with the imperfection size, the threshold and the ramp rate (slow growth past the "
               "crossing)")
        notes.append(f"{curve}/{eng}: the dynamic observation lies {lag:+.2f} deg (mean, along the ramp) from "
                     f"the linearised crossing (mean e_q {md:.2f} deg against {m:.2f} deg): {why}.")
    mi = t.errors["e_q_identified_deg"].mean
    if curve is Curve.TL and mi is not None and m is not None and mi < m:
        notes.append(f"TL/{eng}: with the chain stiffness identified on the detailed Exudyn chain by end moments "
                     f"(section 7) instead of the formula, the reference's TL lies closer to this engine at its "
                     f"default discretisation (mean e_q {mi:.2f} deg instead of {m:.2f} deg). Which beam is the "
                     "better model is told by the converged limits, not by the engines' defaults: compare the error "
                     "budget's 'model form' with its 'equivalent beam (formula − identified)' (section 9).")
    mp = t.errors["e_q_paper_deg"].mean
    if curve is Curve.TL and mp is not None and m is not None and mp > 3 * max(m, 0.1):
        notes.append(f"TL/{eng}: against the paper's literal Eq. 15 the mean e_q is {mp:.1f} deg "
                     f"(vs {m:.2f} deg with the rods' own torsion): Appendix A neglects each rod's "
                     "Saint-Venant torsion G J, which dominates the chain's torsional stiffness.")
    return notes


def _notes(tables, sp, conf) -> list[str]:
    notes = []
    for curve, ts in tables.items():
        for eng, t in ts.items():
            notes += _curve_notes(curve, eng, t)
    for eng, s in sp.items():
        if s.error.mean is not None and s.error.mean > GOALS["stable_mm"]:
            notes.append(f"stable points/{eng}: mean EE error {s.error.mean:.2f} mm > {GOALS['stable_mm']:g} mm; "
                         "the error budget (section 9) splits it.")
    for eng, c in conf.items():
        k = c.get(Variant.SPATIAL)
        if k is not None and k.agreement < GOALS["confusion_agreement"]:
            notes.append(f"confusion/{eng}: the spatial reference agrees on {100 * k.agreement:.0f} % "
                         f"of the configurations (goal {100 * GOALS['confusion_agreement']:.0f} %).")
    return notes
