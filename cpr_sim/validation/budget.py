"""The error budget of a validation run: where the reference–engine difference comes from.

For stable points (EE position, mm), T2a and TL (e_q, motor angles, deg)
and each engine, the measured difference from the reference model is set
beside the parts it splits into, each measured on its own. With the
reference at its default (D_ref), its converged limit (L_ref), the engine's
limit (L_eng) and the engine at its default (D_eng),

    |D_eng − D_ref| ≤ |D_ref − L_ref| + |L_ref − L_eng| + |L_eng − D_eng|,

so the parts are:

* **reference discretisation** — the reference at its default N_f against
  its converged limit (the convergence study, ``cpr-sim convergence``);
* **engine discretisation** — the engine at its default nodes / elements per
  span and time step against its converged limit (the same study; for
  MuJoCo's T2a/TL its quasi-static ramps with the linearised test, the
  criterion e_q uses);
* **model form** — the engine's converged limit against the reference's
  (the same study): what refinement cannot remove, i.e. the equivalent beam
  and every other modelling difference, at the study's one configuration per
  quantity.

Beside them (context, not counted):

* **equivalent beam (formula − identified)** — the reference with the
  equivalent-beam formula (the case's torsion reading) against the reference
  with each chain's stiffness identified on the detailed Exudyn chain by end
  moments (this run). Where the converged limits agree better than this, the
  identification is not the chains' effective stiffness in the robot;
* **engine against engine** — how far MuJoCo and Exudyn are apart at the
  same configurations (this run);
* **detection method** — how far each engine's dynamic observation (snap,
  out-of-plane departure) lies past its linearised crossing (this run; the
  goals use the linearised criterion).

The convergence study's δ errors (deg) are converted to motor angles by √2
(a change of δ at fixed σ moves q by (+Δδ, −Δδ)): an upper estimate of their
effect on e_q. A convergence study is used for a model only while its
fingerprint (robot parameters and the model's default settings) matches the
run's (:func:`cpr_sim.validation.convergence.model_fingerprints`); several
studies may be given (e.g. the packaged full study and a later study of
MuJoCo's linearised ramps), the first that has a quantity is used for it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .convergence import LEVEL_SETTINGS
from .convergence_measures import CURVES
from .metrics import closest_point, stats
from .records import Curve, RampCase, StablePoint

if TYPE_CHECKING:  # pragma: no cover
    from .convergence import ConvergenceResult
    from .report.results import Results

__all__ = ["BudgetTerm", "BudgetColumn", "ErrorBudget", "error_budget", "find_convergence", "load_convergence",
           "QUANTITIES", "DISCRETISATION_PARAMETERS", "PRIMARY_PARAMETER", "TERM_NAMES"]

#: the budget's quantities, their unit and the convergence study's quantity name
QUANTITIES = (("stable points", "mm", "stable"), ("T2a", "deg", "T2a"), ("TL", "deg", "TL"))
#: the discretisation parameters of each model in the convergence study (the ramp rate is the dynamic
#: detection's, not a discretisation of the linearised criterion)
DISCRETISATION_PARAMETERS = LEVEL_SETTINGS
#: the parameter whose extrapolated limit is each model's converged value (the model-form part)
PRIMARY_PARAMETER = {"reference": "modes", "mujoco": "segments_per_span", "exudyn": "elements_per_segment"}
#: the budget's terms in the report's column order
TERM_NAMES = ("reference discretisation", "engine discretisation", "model form", "equivalent beam (formula − identified)",
              "engine against engine", "detection method (dynamic − linearised)")
_NAMES = {"modes": "N_f", "segments_per_span": "nodes per span", "timestep_s": "time step",
          "elements_per_segment": "elements per span"}


@dataclass(frozen=True)
class BudgetTerm:
    """One part of the budget: its value (None: not measured, ``source`` says why) and how it was measured."""

    name: str
    value: float | None
    source: str
    part: bool          # a part of the reference–engine difference (else shown beside it)
    n: int = 0          # cases it rests on (0: a convergence-study value)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "value": self.value, "source": self.source, "part": self.part, "n": self.n}


@dataclass(frozen=True)
class BudgetColumn:
    """The budget of one quantity for one engine."""

    quantity: str
    engine: str
    unit: str
    measured_mean: float | None
    measured_max: float | None
    n: int
    terms: tuple[BudgetTerm, ...]

    @property
    def parts_sum(self) -> float | None:
        """Sum of the measured parts (None if none is measured)."""
        v = [t.value for t in self.terms if t.part and t.value is not None]
        return float(sum(v)) if v else None

    @property
    def unexplained(self) -> float | None:
        """How much of the mean difference the measured parts cannot explain even when they add (≥ 0)."""
        if self.measured_mean is None or self.parts_sum is None:
            return None
        return max(0.0, self.measured_mean - self.parts_sum)

    def term(self, name: str) -> BudgetTerm | None:
        return next((t for t in self.terms if t.name == name), None)

    def to_json(self) -> dict[str, Any]:
        return {"quantity": self.quantity, "engine": self.engine, "unit": self.unit,
                "measured_mean": self.measured_mean, "measured_max": self.measured_max, "n": self.n,
                "parts_sum": self.parts_sum, "unexplained": self.unexplained,
                "terms": [t.to_json() for t in self.terms]}


@dataclass(frozen=True)
class ErrorBudget:
    """Every engine's budget for stable points, T2a and TL, and where the discretisation errors came from."""

    columns: tuple[BudgetColumn, ...]
    convergence_source: str

    def column(self, quantity: str, engine: str) -> BudgetColumn | None:
        return next((c for c in self.columns if c.quantity == quantity and c.engine == engine), None)

    def to_json(self) -> dict[str, Any]:
        return {"convergence_source": self.convergence_source, "columns": [c.to_json() for c in self.columns]}


# --------------------------------------------------------------------------------------- convergence study
def load_convergence(path: str | Path) -> "ConvergenceResult":
    """A convergence study from its ``convergence.json`` (or the folder holding it); one-line errors."""
    from .convergence import ConvergenceResult

    p = Path(path)
    if p.is_dir():
        p = p / "convergence.json"
    if not p.is_file():
        raise FileNotFoundError(f"{path}: no convergence study here (expected convergence.json written by "
                                "cpr-sim convergence --out DIR)")
    try:
        return ConvergenceResult.from_json(json.loads(p.read_text()))
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{p}: not a convergence study of this cpr_sim ({type(exc).__name__}: {exc})") from None


def find_convergence(fingerprints: Mapping[str, str]) -> tuple[tuple["ConvergenceResult", ...], str]:
    """The packaged convergence studies (``cpr_sim/data/convergence``) matching any of the run's model
    ``fingerprints``, and a description of them (() and why not, if none matches)."""
    from ..data import packaged, packaged_names
    from .convergence import ConvergenceResult

    found, names = [], []
    for name in packaged_names("convergence"):
        res = ConvergenceResult.from_json(json.loads(packaged("convergence", name).read_text()))
        if any(res.fingerprints.get(m) == fp for m, fp in fingerprints.items()):
            found.append(res)
            names.append(f"{name!r} ({res.command})")
    if not found:
        return (), "no packaged convergence study matches this robot and these settings"
    return tuple(found), ("the packaged convergence stud" + ("y " if len(names) == 1 else "ies ") + "; ".join(names))


@dataclass(frozen=True)
class _Source:
    """A convergence study and, per model, whether it was made for the run's inputs."""

    study: "ConvergenceResult"
    matches: Mapping[str, bool]

    def lookup(self, model: str, parameter: str, quantity: str):
        return self.study.study(parameter, quantity) if self.matches.get(model, False) else None


def _lookup(sources: Sequence[_Source], model: str, parameter: str, quantity: str):
    return next((st for src in sources if (st := src.lookup(model, parameter, quantity)) is not None), None)


def _study_quantity(model: str, quantity: str) -> str:
    """The study quantity of a budget quantity: MuJoCo's ramps by the linearised test (the validation's e_q)."""
    return f"{quantity}_linearised" if model == "mujoco" and quantity != "stable" else quantity


def _not_matched(sources: Sequence[_Source], model: str) -> str | None:
    if not sources:
        return "no convergence study"
    if not any(src.matches.get(model, False) for src in sources):
        return f"the convergence study was made for other inputs (robot or {model} settings)"
    return None


def _discretisation(sources: Sequence[_Source], model: str, quantity: str, label: str,
                    levels: Mapping[str, Mapping[str, float]]) -> BudgetTerm:
    name = "reference discretisation" if model == "reference" else "engine discretisation"
    why = _not_matched(sources, model)
    if why is not None:
        return BudgetTerm(name, None, f"not measured for these inputs: {why}; run `cpr-sim convergence --out DIR` "
                                      f"and `cpr-sim report OUT --convergence DIR`", True)
    scale = 1.0 if quantity == "stable" else math.sqrt(2.0)
    unit = "mm" if quantity == "stable" else "deg (√2 × the δ error)"

    def collect(sq: str) -> tuple[float, list[str]]:
        total, bits = 0.0, []
        for par in DISCRETISATION_PARAMETERS[model]:
            st = _lookup(sources, model, par, sq)
            if st is None:
                continue
            level = float(levels.get(model, {}).get(par, st.default_level))
            err = st.error_at(level)
            if err is None:
                bits.append(f"{_NAMES.get(par, par)} {level:g}: not studied at this level (levels "
                            + ", ".join(f"{v:g}" for v in st.levels) + ")")
                continue
            v = scale * float(err)
            total += v
            diverging = any("not converging" in (e.method or "") for e in st.extrapolations.values())
            bits.append(f"{_NAMES.get(par, par)} {level:g}: {v:.3g}"
                        + (" (NOT converging over the levels studied: the spread of the levels, not an error bound)"
                           if diverging else ""))
        return total, bits

    sq = _study_quantity(model, quantity)
    total, bits = collect(sq)
    if bits and all("not studied" in b for b in bits):
        return BudgetTerm(name, None, f"not measured at the run's levels: {label}: " + ", ".join(bits), True)
    if bits:
        how = " (quasi-static ramps, linearised test: e_q's criterion)" if sq != quantity else ""
        return BudgetTerm(name, total, f"default against the converged limit{how}, {label}: " + ", ".join(bits)
                          + f" {unit}", True)
    if sq != quantity:
        total, bits = collect(quantity)
        if bits:
            # only MuJoCo's dynamic ramps were studied: the snap and the out-of-plane departure, not the linearised
            # crossing e_q is measured from, so this is context, not a part of the difference
            return BudgetTerm(name, total, "of MuJoCo's DYNAMIC detection (the study has no quasi-static "
                                           f"{sq} levels: `cpr-sim convergence --models mujoco --quantities {sq}`), "
                                           "not of the linearised crossing e_q uses, so not counted as a part; default "
                                           f"against the converged limit, {label}: " + ", ".join(bits) + f" {unit}",
                              False)
    return BudgetTerm(name, None, f"{label} has no {model} study of {sq}", True)


def _model_form(sources: Sequence[_Source], engine: str, quantity: str) -> BudgetTerm:
    name = "model form"
    why = _not_matched(sources, engine) or _not_matched(sources, "reference")
    if why is not None:
        return BudgetTerm(name, None, f"not measured for these inputs: {why}", True)
    sq = _study_quantity(engine, quantity)
    ref = _lookup(sources, "reference", PRIMARY_PARAMETER["reference"], quantity)
    eng = _lookup(sources, engine, PRIMARY_PARAMETER[engine], sq)
    if ref is None or eng is None:
        missing = " and ".join(f"{m} {q}" for m, q, st in (("reference", quantity, ref), (engine, sq, eng))
                               if st is None)
        return BudgetTerm(name, None, f"not measured: no convergence study of {missing}", True)
    comps = [c for c in ref.components if c in eng.components]
    d = np.array([eng.extrapolations[c].limit - ref.extrapolations[c].limit for c in comps])
    if not np.all(np.isfinite(d)):
        return BudgetTerm(name, None, "not measured: a converged limit is missing (a study without limit)", True)
    scale, unit = (1.0, "mm") if quantity == "stable" else (math.sqrt(2.0), "deg (√2 × the δ difference)")
    value = scale * float(np.linalg.norm(d))
    err = scale * math.hypot(ref.limit_error, eng.limit_error)
    lim = lambda st: ", ".join(f"{st.extrapolations[c].limit:.3f}" for c in comps)   # noqa: E731
    where = ("the EE at the study's stable point" if quantity == "stable" else
             f"δ of the study's {quantity} ramp")
    src = (f"|{engine} − reference| of the converged limits ({_NAMES[PRIMARY_PARAMETER[engine]]} and N_f → ∞; "
           f"{where}): {engine} {lim(eng)} ± {eng.limit_error:.2g}, reference {lim(ref)} ± {ref.limit_error:.2g}; "
           f"{value:.3g} ± {err:.2g} {unit}" + (" (within the limits' error estimates)" if value <= err else ""))
    return BudgetTerm(name, value, src, True)


def _study_sigma(src: _Source, curve: str) -> float:
    """σ (deg) of the study's ramp across ``curve`` (inf if it has none)."""
    return next((float(t.sigma_deg) for k, t in src.study.targets.items() if CURVES.get(k) == curve), math.inf)


def _over_cases(term_at, sources: Sequence[_Source], curve: str, sigmas: Sequence[float]) -> BudgetTerm:
    """``term_at(ordered_sources)`` for each of the run's ramp cases with the studies nearest the case's σ
    first, averaged over the cases (the studies measure one ramp each: TL at σ = −90° and, where packaged,
    further σ); one call when every case takes the same studies."""
    groups: dict[tuple[int, ...], list[float]] = {}
    for sg in sigmas:
        order = tuple(sorted(range(len(sources)), key=lambda i: (abs(_study_sigma(sources[i], curve) - sg), i)))
        groups.setdefault(order, []).append(sg)
    if len(groups) <= 1:
        return term_at(sources if not groups else [sources[i] for i in next(iter(groups))])
    terms = [(term_at([sources[i] for i in order]), sgs, order) for order, sgs in groups.items()]
    n = sum(len(sgs) for _, sgs, _ in terms)
    first = terms[0][0]
    values = [t.value for t, _, _ in terms]
    value = None if any(v is None for v in values) else sum(v * len(sgs) for v, (_, sgs, _) in zip(values, terms)) / n
    src = "mean over the cases, each with the studies nearest its σ: " + "; ".join(
        f"{len(sgs)} of {n} cases (σ {min(sgs):.1f}…{max(sgs):.1f}°, study at σ = "
        f"{_study_sigma(sources[order[0]], curve):g}°): {t.value if t.value is None else round(t.value, 4)} — "
        f"{t.source}" for t, sgs, order in terms)
    return BudgetTerm(first.name, value, src, first.part, first.n)


# ------------------------------------------------------------------------------------------------- terms
BEAM = "equivalent beam (formula − identified)"


def _stable_points(r: "Results", engine: str) -> list[StablePoint]:
    return [s for s in r.stable if isinstance(s, StablePoint) and s.engine == engine]


def _cases(r: "Results", curve: Curve, engine: str) -> list[RampCase]:
    return [c for c in r.cases if isinstance(c, RampCase) and c.engine == engine and c.curve is curve]


def _engine_pair_stable(r: "Results", engine: str) -> BudgetTerm:
    others = [e for e in r.engines if e != engine]
    mine = {s.index: s for s in _stable_points(r, engine) if s.converged}
    d = []
    for o in others:
        for s in _stable_points(r, o):
            if s.converged and s.index in mine:
                d.append(1e3 * float(np.linalg.norm(np.subtract(mine[s.index].ee_engine_m, s.ee_engine_m))))
    st = stats(d)
    return BudgetTerm("engine against engine", st.mean,
                      f"mean |p_{engine} − p_other| at the same stable points ({', '.join(others) or 'no other engine'})"
                      + ("" if st.mean is None else f", max {st.max:.3g}"), False, st.n)


def _engine_pair_curve(r: "Results", curve: Curve, engine: str) -> BudgetTerm:
    others = [e for e in r.engines if e != engine]
    mine = {c.index: c for c in _cases(r, curve, engine) if c.event is not None}
    d = []
    for o in others:
        for c in _cases(r, curve, o):
            if c.event is not None and c.index in mine:
                d.append(float(np.linalg.norm(np.subtract(mine[c.index].event.q_critical_deg,
                                                          c.event.q_critical_deg))))
    st = stats(d)
    return BudgetTerm("engine against engine", st.mean,
                      f"mean ‖q_{engine} − q_other‖ of the same ramps' crossings ({', '.join(others) or 'none'})"
                      + ("" if st.mean is None else f", max {st.max:.3g}"), False, st.n)


def _beam_stable(r: "Results", engine: str) -> BudgetTerm:
    d = [1e3 * float(np.linalg.norm(np.subtract(s.ee_reference_m, s.ee_reference_identified_m)))
         for s in _stable_points(r, engine) if s.ee_reference_m is not None and s.ee_reference_identified_m is not None]
    st = stats(d)
    src = ("mean |p_ref(formula) − p_ref(identified K)| at the engine's stable points" if d else
           "not measured: no identified stiffness in this run (it is identified when Exudyn is an engine)")
    return BudgetTerm(BEAM, st.mean, src, False, st.n)


def _beam_curve(r: "Results", curve: Curve, engine: str) -> BudgetTerm:
    ident = r.curves.points("identified", curve)
    d = []
    for c in _cases(r, curve, engine):
        if c.q_t_deg is not None and ident:
            cp = closest_point(ident, c.q_t_deg)
            if cp is not None:
                d.append(cp[2])
    st = stats(d)
    src = ("mean distance of q_t (formula curve) from the curve with the identified stiffness" if d else
           "not measured: no identified-stiffness curve in this run")
    return BudgetTerm(BEAM, st.mean, src, False, st.n)


def _with_beam_note(beam: BudgetTerm, form: BudgetTerm) -> BudgetTerm:
    """The identified-beam term, saying why it is not counted when the converged models agree better."""
    if beam.value is None:
        return beam
    if form.value is not None and form.value < beam.value:
        note = (f"; not counted: the converged limits lie only {form.value:.3g} apart, so the end-moment "
                "identification is not the chains' effective stiffness in the robot (its difference is part of the "
                "model form where it is real)")
    else:
        note = "; context (the model form, from the converged limits, is what is counted)"
    return BudgetTerm(beam.name, beam.value, beam.source + note, False, beam.n)


def _detection(r: "Results", curve: Curve, engine: str) -> BudgetTerm:
    lags = [abs(c.dynamic_lag_deg) for c in _cases(r, curve, engine) if c.dynamic_lag_deg is not None]
    st = stats(lags)
    src = ("mean |lag| of the dynamic observation past the linearised crossing along the ramp"
           + ("" if st.mean is None else f", max {st.max:.3g}") if lags else
           "no dynamic observation beside a linearised crossing on these ramps")
    return BudgetTerm("detection method (dynamic − linearised)", st.mean, src, False, st.n)


def error_budget(r: "Results", convergence: "ConvergenceResult | Sequence[ConvergenceResult] | None" = None,
                 convergence_label: str = "") -> ErrorBudget:
    """The budget of the run ``r``; ``convergence``: one study or several to take the discretisation errors and
    converged limits from, the first that has a quantity (None: the packaged ones matching the run's
    fingerprints, if any)."""
    run_fp = dict(r.manifest.extra.get("model_fingerprints", {})) if r.manifest else {}
    # the run's discretisation levels (a run of an earlier version did not record them: the studies' defaults)
    levels = dict(r.manifest.extra.get("model_levels", {})) if r.manifest else {}
    if convergence is None:
        found, label = find_convergence(run_fp) if run_fp else ((), "the run recorded no model fingerprints")
        sources = [_Source(c, {m: c.fingerprints.get(m) == fp for m, fp in run_fp.items()}) for c in found]
    else:
        studies = (convergence,) if not isinstance(convergence, Sequence) else tuple(convergence)
        label = convergence_label or "the convergence stud" + ("y" if len(studies) == 1 else "ies") + " (" + \
            "; ".join(c.command for c in studies) + ")"
        if run_fp:
            sources = [_Source(c, {m: c.fingerprints.get(m) == fp for m, fp in run_fp.items()}) for c in studies]
        else:   # a run of an earlier version: the studies the user named are taken as given
            label += " (not checked against the run: it recorded no model fingerprints)"
            sources = [_Source(c, dict.fromkeys(DISCRETISATION_PARAMETERS, True)) for c in studies]
    cols = []
    short = "the convergence studies named in the budget's source" if len(sources) > 1 else label
    engines = [e for e in r.engines if e != "reference"]
    for quantity, unit, cq in QUANTITIES:
        for eng in engines:
            if cq == "stable":
                pts = _stable_points(r, eng)
                st = stats([s.error_mm for s in pts])
                beam, pair, detection = _beam_stable(r, eng), _engine_pair_stable(r, eng), None
            else:
                curve = Curve(cq)
                st = stats([c.e_q_deg for c in _cases(r, curve, eng)])
                beam, pair = _beam_curve(r, curve, eng), _engine_pair_curve(r, curve, eng)
                detection = _detection(r, curve, eng)
            if cq != "stable" and sources:
                sigmas = [c.sigma_deg for c in _cases(r, Curve(cq), eng)]
                ref_d = _over_cases(lambda s: _discretisation(s, "reference", cq, short, levels), sources, cq, sigmas)
                eng_d = _over_cases(lambda s: _discretisation(s, eng, cq, short, levels), sources, cq, sigmas)
                form = _over_cases(lambda s: _model_form(s, eng, cq), sources, cq, sigmas)
            else:
                ref_d = _discretisation(sources, "reference", cq, short, levels)
                eng_d = _discretisation(sources, eng, cq, short, levels)
                form = _model_form(sources, eng, cq)
            terms = [ref_d, eng_d, form,
                     _with_beam_note(beam, form), pair] + ([] if detection is None else [detection])
            if st.n == 0 and not any(t.value is not None for t in terms[3:]):
                continue
            cols.append(BudgetColumn(quantity, eng, unit, st.mean, st.max, st.n, tuple(terms)))
    return ErrorBudget(tuple(cols), label)
