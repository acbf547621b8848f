"""Convergence of every model, measured: each discretisation refined, the limit extrapolated, the default's error.

The study (:func:`run_convergence`) refines one numerical parameter at a
time, all others at their defaults:

=============  ========================  ==================================  ==================
model          parameter                 levels (full study)                 extrapolation
=============  ========================  ==================================  ==================
reference      ``modes`` (N_f)           2 … 10                              geometric (Aitken)
mujoco         ``segments_per_span``     2 … 6 (nodes per span)              algebraic in 1/n
mujoco         ``segments_per_span``     2 … 5 at dt = 0.0025 s (TL)         algebraic in 1/n
mujoco         ``timestep_s``            0.01, 0.005, 0.0025, 0.00125 s      algebraic in dt
mujoco         ``rate_deg_per_s``        4, 2, 1, 0.5, 0.25 deg/s (ramps)    algebraic in rate
exudyn         ``elements_per_segment``  2, 3, 4, 5, 6, 8                    algebraic in 1/n
=============  ========================  ==================================  ==================

and measures, at every level, the quantities of
:mod:`~cpr_sim.validation.convergence_measures` (a stable point's EE
position, the T2a fold and the TL crossing on ramps across them; MuJoCo's
nodes and time step also on its quasi-static ramps with the linearised test,
``T2a_linearised`` / ``TL_linearised``, the criterion the validation uses; the
rate study only the two dynamic ramps: its limit is MuJoCo's quasi-static
crossing, and the deviation of each rate from it is the *lag* of the dynamic
detection). ``cpr-sim convergence --models/--quantities`` runs a part of it.
The ramps are those of the validation case (offsets, rates, static steps;
centred on the reference crossing at the default N_f, as the validation's).
MuJoCo has no level 1 node per span: its generator needs two nodes between
spacers for the S-shape by which a chain resists torsion.

Each level is an independent task (:class:`~cpr_sim.validation.convergence_measures.LevelTask`),
run over worker processes with :func:`cpr_sim.parallel.map_tasks` and
cached in ``<out>/tasks/<key>.json`` with the fingerprint of its inputs (the
robot, the task and the package's code: a level measured by other code is
measured again), so an interrupted study resumes. Levels shared by two studies (MuJoCo's
default nodes, time step and rate) run once. The results are typed
(:class:`StudyResult`, :class:`ConvergenceResult`) and written as
``convergence.json``, ``convergence_levels.csv``,
``convergence_summary.csv`` and ``convergence.md`` (tables);
:mod:`cpr_sim.plots.convergence` draws them.
"""

from __future__ import annotations

import csv
import json
import io as _stdio
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import ResultFileError, fingerprint, read_json, remove_temporaries, versions, write_json, write_text
from ..params import RobotParams
from .convergence_measures import COMPONENTS, CURVES, MEASURES, LevelTask, Measurement, Target, measure
from .extrapolation import Extrapolation, extrapolate

__all__ = ["model_fingerprints", "model_levels", "LEVEL_SETTINGS", "StudyPlan", "ConvergenceConfig", "StudyResult", "ConvergenceResult", "plan_targets", "plan_tasks",
           "analyse_study", "run_convergence", "write_outputs", "PARAMETERS"]

#: Every refinement parameter: (model, how a level maps to the extrapolation variable, kind, unit of the level).
PARAMETERS: dict[str, tuple[str, str, str]] = {
    "modes": ("reference", "geometric", ""),
    "segments_per_span": ("mujoco", "algebraic", ""),
    "timestep_s": ("mujoco", "algebraic", "s"),
    "rate_deg_per_s": ("mujoco", "algebraic", "deg/s"),
    "elements_per_segment": ("exudyn", "algebraic", ""),
}

#: Below these changes a quantity is not resolved (no extrapolation): mm for positions, deg for angles.
#: Reference: Newton to ~1e-10 of the scaled residual, bisection to 1e-6 rad; MuJoCo: at rest below 1e-9 J
#: (~um), events sampled every record interval (0.01 s x the rate); Exudyn: Newton tolerance 1e-8 N.
_RESOLUTION = {("reference", "stable"): 1e-4, ("reference", "angle"): 1e-4, ("mujoco", "stable"): 1e-3,
               ("exudyn", "stable"): 1e-4, ("exudyn", "angle"): 1e-3,
               # the quasi-static ramp brackets a crossing to 0.02 deg and interpolates the eigenvalue within it
               ("mujoco", "linearised"): 1e-3}


def h_of(parameter: str, level: float) -> float:
    """The extrapolation variable of a level: N (modes), 1/n (nodes, elements), dt, rate."""
    if parameter in ("segments_per_span", "elements_per_segment"):
        return 1.0 / level
    return float(level)


@dataclass(frozen=True)
class StudyPlan:
    """One refinement study: ``parameter`` over ``levels`` for each of ``quantities``.

    ``fixed``: other settings of the same model held at a non-default value in this study, as
    ``((name, value), ...)`` (e.g. MuJoCo's nodes per span refined at a smaller time step).
    """

    parameter: str
    levels: tuple[float, ...]
    quantities: tuple[str, ...]
    fixed: tuple[tuple[str, float], ...] = ()

    @property
    def model(self) -> str:
        return PARAMETERS[self.parameter][0]

    def to_json(self) -> dict[str, Any]:
        return {"parameter": self.parameter, "levels": list(self.levels), "quantities": list(self.quantities),
                "fixed": dict(self.fixed)}


def _full_plans() -> tuple[StudyPlan, ...]:
    q3 = ("stable", "T2a", "TL")
    # MuJoCo's ramps twice: dynamic (the observation, T2a/TL) and quasi-static with the linearised test
    # (the validation's criterion, *_linearised)
    mj = q3 + ("T2a_linearised", "TL_linearised")
    return (StudyPlan("modes", tuple(range(2, 11)), q3),
            StudyPlan("segments_per_span", (2, 3, 4, 5, 6), mj),
            # TL at a 4x smaller time step: the welds' stiffness depends on the time step and the pieces' masses
            StudyPlan("segments_per_span", (2, 3, 4, 5), ("TL",), fixed=(("timestep_s", 0.0025),)),
            StudyPlan("timestep_s", (0.01, 0.005, 0.0025, 0.00125), mj),
            StudyPlan("rate_deg_per_s", (4.0, 2.0, 1.0, 0.5, 0.25), ("T2a", "TL")),
            StudyPlan("elements_per_segment", (2, 3, 4, 5, 6, 8), q3))


@dataclass(frozen=True)
class ConvergenceConfig:
    """What the study measures: the configurations, the validation case whose ramps it uses, the studies."""

    case: str = "full"
    stable_sigma_deg: float = 0.0          # q = (40, -40) deg
    stable_delta_deg: float = 40.0
    t2a_sigma_deg: float = -30.0
    tl_sigma_deg: float = -90.0            # the symmetric opening
    plans: tuple[StudyPlan, ...] = field(default_factory=_full_plans)

    @classmethod
    def quick(cls) -> "ConvergenceConfig":
        """Reference N_f 2..10 on all quantities; MuJoCo nodes 2, 3 and Exudyn elements 2, 3 (and the defaults)
        on the stable point."""
        return cls(plans=(StudyPlan("modes", tuple(range(2, 11)), ("stable", "T2a", "TL")),
                          StudyPlan("segments_per_span", (2, 3), ("stable",)),
                          StudyPlan("elements_per_segment", (2, 3), ("stable",))))

    def __post_init__(self) -> None:
        for p in self.plans:
            if p.parameter not in PARAMETERS:
                raise ValueError(f"unknown refinement parameter {p.parameter!r}; choose from {', '.join(PARAMETERS)}")
            bad = [q for q in p.quantities if (p.model, q) not in MEASURES]
            if bad:
                raise ValueError(f"no measurement of {bad} in {p.model} (the {p.parameter} study); {p.model} "
                                 f"measures {', '.join(q for m, q in MEASURES if m == p.model)}")
            if p.parameter == "rate_deg_per_s" and set(p.quantities) - {"T2a", "TL"}:
                raise ValueError("the ramp-rate study measures the dynamic ramps only (T2a, TL), not the stable "
                                 "point or the quasi-static (linearised) ramps")
            for name, _ in p.fixed:
                if name == p.parameter or PARAMETERS.get(name, ("",))[0] != p.model:
                    own = ", ".join(k for k, v in PARAMETERS.items() if v[0] == p.model)
                    raise ValueError(f"the {p.parameter} study can hold fixed only other settings of {p.model} "
                                     f"({own}), got {name!r}")

    def restricted(self, models: Sequence[str] | None = None,
                   quantities: Sequence[str] | None = None) -> "ConvergenceConfig":
        """The same study limited to ``models`` and ``quantities`` (None: all); ValueError if nothing is left."""
        plans = []
        for p in self.plans:
            if models is not None and p.model not in models:
                continue
            qs = tuple(q for q in p.quantities if quantities is None or q in quantities)
            if qs:
                plans.append(StudyPlan(p.parameter, p.levels, qs, p.fixed))
        if not plans:
            raise ValueError(f"the study has no level of models {list(models or [])} and quantities "
                             f"{list(quantities or [])}; it measures "
                             + "; ".join(f"{p.model}: {', '.join(p.quantities)}" for p in self.plans))
        return ConvergenceConfig(self.case, self.stable_sigma_deg, self.stable_delta_deg, self.t2a_sigma_deg,
                                 self.tl_sigma_deg, tuple(plans))

    def to_json(self) -> dict[str, Any]:
        return {"case": self.case, "stable_sigma_deg": self.stable_sigma_deg,
                "stable_delta_deg": self.stable_delta_deg, "t2a_sigma_deg": self.t2a_sigma_deg,
                "tl_sigma_deg": self.tl_sigma_deg, "plans": [p.to_json() for p in self.plans]}


# ------------------------------------------------------------------------------------------------ plan
def plan_targets(config: ConvergenceConfig, robot: RobotParams) -> dict[str, Target]:
    """The stable configuration and the two ramps, centred like the validation's on the reference crossings."""
    from ..energy.curves import trace_curves
    from .cases import load_case

    case = load_case(config.case)
    targets = {"stable": Target("stable", config.stable_sigma_deg, config.stable_delta_deg, variant=case.variant)}
    ramps = {"T2a": (config.t2a_sigma_deg, case.t2a, -1.0), "TL": (config.tl_sigma_deg, case.tl, 1.0)}
    crossing: dict[str, float] = {}
    for q in dict.fromkeys(q for p in config.plans for q in p.quantities if q != "stable"):
        curve = CURVES[q]
        sigma, spec, sign = ramps[curve]
        if curve not in crossing:
            pts = trace_curves(robot, case.variant, [sigma])[curve]
            if not pts:
                raise ValueError(f"the reference model at the default N_f has no {curve} at sigma = {sigma} deg: "
                                 "choose another sigma for that ramp")
            crossing[curve] = float(pts[0].delta_deg)
        dc = crossing[curve]
        d0 = dc - sign * spec.start_offset_deg
        d1 = dc + sign * spec.end_offset_deg
        d0, d1 = min(max(d0, 0.5), 179.5), min(max(d1, 0.5), 179.5)   # the clamps meet at 0 and 180 deg
        steps = max(4, math.ceil(abs(d1 - d0) * spec.steps_per_deg))
        targets[q] = Target(q, sigma, dc, d0, d1, steps, spec.rate_deg_per_s, variant=case.variant)
    return targets


#: Exudyn's Newton tolerance (N) in the study. The default 1e-8 lies below the round-off floor of the residual
#: from 6 elements per span on: the assembly pose then fails to solve (measured: 5 elements reach 1e-8 in 22
#: iterations, 6 never within 30; with 1e-7 both converge in 2). At the default 4 elements the settled EE at
#: q = (40, -40) deg is the same to every digit with 1e-7 and 1e-8 (residual 8.2e-9 N either way).
EXUDYN_NEWTON_ABS_TOL = 1e-7


def default_settings(robot: RobotParams, target: Target) -> dict[str, dict[str, float]]:
    """The default discretisation of each model (the rate: the validation case's, for ramps; Exudyn's Newton
    tolerance: :data:`EXUDYN_NEWTON_ABS_TOL` at every level)."""
    from ..exudyn.settings import ExudynSettings
    from ..mujoco.settings import MujocoSettings

    mj, ex = MujocoSettings(), ExudynSettings()
    mujoco = {"segments_per_span": mj.segments_per_span, "timestep_s": mj.timestep_s}
    if target.quantity in ("T2a", "TL"):           # the dynamic ramps (the linearised ones are quasi-static)
        mujoco["rate_deg_per_s"] = target.rate_deg_per_s
    return {"reference": {"modes": robot.model.modes_per_strain}, "mujoco": mujoco,
            "exudyn": {"elements_per_segment": ex.elements_per_segment, "newton_abs_tol": EXUDYN_NEWTON_ABS_TOL}}


def _levels(plan: StudyPlan, default: float) -> tuple[float, ...]:
    """The plan's levels plus the default, coarse to fine."""
    levels = set(float(v) for v in plan.levels) | {float(default)}
    reverse = plan.parameter == "modes"
    return tuple(sorted(levels, key=lambda v: h_of(plan.parameter, v), reverse=not reverse))


StudyKey = tuple[str, str, tuple[tuple[str, float], ...]]   # (parameter, quantity, fixed)


def plan_tasks(config: ConvergenceConfig, robot: RobotParams,
               targets: Mapping[str, Target]) -> tuple[list[LevelTask], dict[StudyKey, list[LevelTask]]]:
    """(unique tasks, the tasks of each (parameter, quantity, fixed) study in level order)."""
    unique: dict[str, LevelTask] = {}
    studies: dict[StudyKey, list[LevelTask]] = {}
    for plan in config.plans:
        for q in plan.quantities:
            target = targets[q]
            base = {**default_settings(robot, target)[plan.model], **dict(plan.fixed)}
            row = []
            for level in _levels(plan, base[plan.parameter]):
                task = LevelTask(plan.model, target, {**base, plan.parameter: level})
                row.append(unique.setdefault(task.key, task))
            studies[(plan.parameter, q, tuple(plan.fixed))] = row
    return list(unique.values()), studies


# ------------------------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class StudyResult:
    """One refinement study of one quantity: the measurements, the limit per component, the default's error.

    ``errors[i]``: |Q_i − Q∞| (mm or deg; the Euclidean norm over x, y for
    the stable point); ``deviations[i]``: Q_i − Q∞ for a scalar quantity
    (the signed lag of a ramp's detection), None for the stable point.
    ``limit_error``: the error estimate of the limit (norm over components).
    """

    model: str
    quantity: str
    parameter: str
    kind: str
    unit: str
    levels: tuple[float, ...]
    default_level: float
    measurements: tuple[Measurement, ...]
    extrapolations: Mapping[str, Extrapolation]
    errors: tuple[float | None, ...]
    deviations: tuple[float | None, ...] | None
    limit_error: float
    default_error: float | None
    fixed: Mapping[str, float] = field(default_factory=dict)

    @property
    def components(self) -> tuple[str, ...]:
        return COMPONENTS[self.quantity]

    def error_at(self, level: float) -> float | None:
        """|Q(level) − Q∞| for a studied ``level`` (None if it was not studied or did not succeed)."""
        lv = float(level)
        return self.errors[self.levels.index(lv)] if lv in self.levels else None

    @property
    def default_measurement(self) -> Measurement:
        return self.measurements[self.levels.index(self.default_level)]

    def to_json(self) -> dict[str, Any]:
        return {"model": self.model, "quantity": self.quantity, "parameter": self.parameter, "kind": self.kind,
                "unit": self.unit, "levels": list(self.levels), "default_level": self.default_level,
                "measurements": [m.to_json() for m in self.measurements],
                "extrapolations": {k: e.to_json() for k, e in self.extrapolations.items()},
                "errors": list(self.errors), "deviations": None if self.deviations is None else list(self.deviations),
                "limit_error": self.limit_error, "default_error": self.default_error, "fixed": dict(self.fixed)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "StudyResult":
        dev = d["deviations"]
        return cls(d["model"], d["quantity"], d["parameter"], d["kind"], d["unit"], tuple(d["levels"]),
                   float(d["default_level"]), tuple(Measurement.from_json(m) for m in d["measurements"]),
                   {k: Extrapolation.from_json(e) for k, e in d["extrapolations"].items()},
                   tuple(d["errors"]), None if dev is None else tuple(dev), float(d["limit_error"]),
                   None if d["default_error"] is None else float(d["default_error"]),
                   {k: float(v) for k, v in d.get("fixed", {}).items()})


def _resolution(model: str, quantity: str, m: Measurement) -> float:
    if quantity == "stable":
        return _RESOLUTION[(model, "stable")]
    if model == "mujoco" and quantity.endswith("_linearised"):
        return _RESOLUTION[("mujoco", "linearised")]
    if model == "mujoco":        # events are read at recorded rows: 0.01 s apart
        return 0.01 * m.settings.get("rate_deg_per_s", 1.0)
    return _RESOLUTION[(model, "angle")]


def analyse_study(parameter: str, quantity: str, measurements: Sequence[Measurement],
                  default_level: float, fixed: Mapping[str, float] | None = None) -> StudyResult:
    """Extrapolate each component of ``measurements`` (coarse to fine) and measure every level against the limit."""
    model, kind, unit = PARAMETERS[parameter]
    levels = tuple(float(m.settings[parameter]) for m in measurements)
    hs = [float(lv) if kind == "geometric" else h_of(parameter, lv) for lv in levels]
    comps = COMPONENTS[quantity]
    res = max(_resolution(model, quantity, m) for m in measurements[-2:])   # of the last change
    ex = {c: extrapolate(hs, [m.values.get(c, math.nan) if m.ok else math.nan for m in measurements], kind=kind,
                         resolution=res) for c in comps}
    limit = np.array([ex[c].limit for c in comps])
    errors, devs = [], []
    for m in measurements:
        if not m.ok or not np.all(np.isfinite(limit)):
            errors.append(None)
            devs.append(None)
            continue
        d = np.array([m.values[c] for c in comps]) - limit
        errors.append(float(np.linalg.norm(d)))
        devs.append(float(d[0]))
    limit_error = float(np.linalg.norm([ex[c].error for c in comps]))
    default_error = errors[levels.index(float(default_level))]
    return StudyResult(model, quantity, parameter, kind, unit, levels, float(default_level), tuple(measurements), ex,
                       tuple(errors), tuple(devs) if len(comps) == 1 else None, limit_error, default_error,
                       dict(fixed or {}))


@dataclass(frozen=True)
class ConvergenceResult:
    """The whole study: its configuration, the targets, one :class:`StudyResult` per (parameter, quantity).

    ``fingerprints``: per model, the digest of what its default-discretisation errors depend on (the robot's
    parameters and the model's default settings, :func:`model_fingerprints`), so that a validation's error
    budget uses them only for the same robot and settings.
    """

    config: Mapping[str, Any]
    robot: Mapping[str, Any]
    targets: Mapping[str, Target]
    studies: tuple[StudyResult, ...]
    versions: Mapping[str, str]
    command: str
    wall_s: float
    fingerprints: Mapping[str, str] = field(default_factory=dict)

    def study(self, parameter: str, quantity: str, fixed: Mapping[str, float] | None = None) -> StudyResult | None:
        """The study of ``quantity`` refining ``parameter`` with ``fixed`` other settings (None: all defaults)."""
        want = dict(fixed or {})
        return next((s for s in self.studies if s.parameter == parameter and s.quantity == quantity
                     and dict(s.fixed) == want), None)

    def to_json(self) -> dict[str, Any]:
        return {"config": dict(self.config), "robot": dict(self.robot),
                "targets": {k: t.to_json() for k, t in self.targets.items()},
                "studies": [s.to_json() for s in self.studies], "versions": dict(self.versions),
                "command": self.command, "wall_s": self.wall_s, "fingerprints": dict(self.fingerprints)}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "ConvergenceResult":
        return cls(d["config"], d["robot"], {k: Target(**t) for k, t in d["targets"].items()},
                   tuple(StudyResult.from_json(s) for s in d["studies"]), d["versions"], d["command"],
                   float(d["wall_s"]), dict(d.get("fingerprints", {})))


#: The discretisation settings of each model: the levels its studies refine. They are not part of
#: :func:`model_fingerprints`; a run records its own (:func:`model_levels`) and the error budget reads the
#: study's error at that level.
LEVEL_SETTINGS: dict[str, tuple[str, ...]] = {"reference": ("modes",), "mujoco": ("segments_per_span", "timestep_s"),
                                              "exudyn": ("elements_per_segment",)}


def model_levels(robot: RobotParams) -> dict[str, dict[str, float]]:
    """Per model, its discretisation levels (:data:`LEVEL_SETTINGS`) at the defaults for ``robot``."""
    from dataclasses import asdict

    from ..exudyn.settings import ExudynSettings
    from ..mujoco.settings import MujocoSettings

    every = {"reference": {"modes": robot.model.modes_per_strain}, "mujoco": MujocoSettings().to_dict(),
             "exudyn": asdict(ExudynSettings())}
    return {m: {k: float(every[m][k]) for k in keys} for m, keys in LEVEL_SETTINGS.items()}


def model_fingerprints(robot: RobotParams) -> dict[str, str]:
    """Per model, the digest of what a convergence study's results depend on besides the levels it refines:
    the robot's parameters (without N_f) and the model's other default settings."""
    from dataclasses import asdict

    from ..exudyn.settings import ExudynSettings
    from ..mujoco.settings import MujocoSettings

    params = robot.as_dict()
    params["model"] = {k: v for k, v in params["model"].items() if k != "modes_per_strain"}
    settings = {"reference": {}, "mujoco": MujocoSettings().to_dict(), "exudyn": asdict(ExudynSettings())}
    # the inputs alone (code=False): a study stays usable across code changes that leave these settings alone;
    # the study records the code it was measured with (versions, command) for the report to show
    out = {}
    for m, v in settings.items():
        v = {k: x for k, x in v.items() if k not in LEVEL_SETTINGS[m]}
        out[m] = fingerprint(robot_parameters=params, settings=json.loads(json.dumps(v, default=str)),
                             code=False)["digest"]
    return out


# ------------------------------------------------------------------------------------------------ run
def warm_up() -> None:
    """Import the backends and load the reference model's compiled kernels, so level timings exclude them."""
    import mujoco  # noqa: F401

    from ..energy import build_model, solve_fgsp
    from ..exudyn.lib import exudyn_module
    from ..params import load_robot

    exudyn_module()
    robot = load_robot()
    for variant in ("planar", "spatial"):
        solve_fgsp(build_model(robot, variant=variant), np.radians([-80.0, -100.0]))


def _cached(path: Path, digest: str) -> Measurement | None:
    if not path.is_file():
        return None
    try:
        d = read_json(path, expect=dict)
    except ResultFileError:
        return None
    if d.get("fingerprint") != digest:
        return None
    return Measurement.from_json(d["measurement"])


def run_task(robot: RobotParams, task: LevelTask, out: str | None, digest: str) -> Measurement:
    """Measure ``task`` and, with ``out``, write it to ``<out>/tasks/<key>.json`` (fingerprint ``digest``)."""
    m = measure(robot, task)
    if out is not None and not m.raised:
        write_json(Path(out) / "tasks" / f"{task.key}.json", {"measurement": m.to_json(), "fingerprint": digest})
    return m


def _cost(task: LevelTask) -> float:
    """A rough relative cost of a task (to start the slowest first), from the measured default timings."""
    s = task.settings
    ramp = task.quantity != "stable"
    if task.model == "mujoco":
        base = (60.0 if ramp else 15.0) * s["segments_per_span"] / 2 * 0.01 / s["timestep_s"]
        if "rate_deg_per_s" not in s:               # quasi-static: ~5 s at 2 nodes, growing ~n^2 (measured)
            return 10.0 * (s["segments_per_span"] / 2) ** 2 * 0.01 / s["timestep_s"] if ramp else base
        return base * (0.5 / s["rate_deg_per_s"]) ** 0.7 if ramp else base
    if task.model == "exudyn":
        return (100.0 if ramp else 3.0) * (s["elements_per_segment"] / 4) ** 1.5
    return 1.0


def _execute(robot: RobotParams, tasks: list[LevelTask], out: Path | None, jobs: int | None,
             progress: bool) -> dict[str, Measurement]:
    from ..parallel import map_tasks, worker_count
    from ..progress import progress_bar

    digests = {t.key: fingerprint(robot=robot, task=t.to_json())["digest"] for t in tasks}
    done: dict[str, Measurement] = {}
    if out is not None:
        for t in tasks:
            m = _cached(out / "tasks" / f"{t.key}.json", digests[t.key])
            if m is not None:
                done[t.key] = m
    todo = [t for t in tasks if t.key not in done]
    # the slowest first (engines, fine levels), so that two workers finish together
    todo.sort(key=_cost, reverse=True)
    n = min(worker_count(jobs), max(1, len(todo)))
    bar = progress_bar(len(tasks), "convergence", "level", enabled=progress, initial=len(done))
    items = [(robot, t, None if out is None else str(out), digests[t.key]) for t in todo]
    try:
        results = map_tasks(run_task, items, n, star=True, initializer=warm_up,
                            on_result=lambda i, r: bar.update(1))
    finally:
        bar.close()
    done.update({t.key: m for t, m in zip(todo, results)})
    return done


def run_convergence(out_dir: str | Path | None = None, *, config: ConvergenceConfig | None = None,
                    robot: RobotParams | None = None, jobs: int | None = None, progress: bool = True,
                    command: str | None = None) -> ConvergenceResult:
    """Run (or resume) the study; with ``out_dir`` write its files there (see the module docstring).

    ``robot``: default the validation case's robot with the case's torsion
    reading (``with_rod_torsion`` in the packaged cases). ``jobs``: worker
    processes (None: all cores; 1: this process).
    """
    from .cases import load_case

    config = config or ConvergenceConfig()
    robot = robot if robot is not None else load_case(config.case).robot()
    out = None if out_dir is None else Path(out_dir).absolute()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for folder in (out, out / "tasks"):
            if folder.is_dir():
                remove_temporaries(folder)   # left by workers killed mid-write
    t0 = time.perf_counter()
    targets = plan_targets(config, robot)
    tasks, studies = plan_tasks(config, robot, targets)
    done = _execute(robot, tasks, out, jobs, progress)
    results = []
    for (parameter, q, fixed), row in studies.items():
        default = default_settings(robot, targets[q])[PARAMETERS[parameter][0]][parameter]
        results.append(analyse_study(parameter, q, [done[t.key] for t in row], default, dict(fixed)))
    result = ConvergenceResult(config.to_json(), {"name": robot.name, "path": str(robot.path),
                                                  "torsion_reading": robot.chains.torsion_reading,
                                                  "changes": dict(robot.changes)},
                               targets, tuple(results), versions(), command or " ".join(sys.argv),
                               time.perf_counter() - t0, model_fingerprints(robot))
    if out is not None:
        write_outputs(result, out)
    return result


# ------------------------------------------------------------------------------------------------ outputs
def _fixed(s: StudyResult) -> str:
    return " ".join(f"{k}={v:g}" for k, v in s.fixed.items())


def _level_rows(result: ConvergenceResult) -> list[dict[str, Any]]:
    rows = []
    for s in result.studies:
        for m, err, lv in zip(s.measurements, s.errors, s.levels):
            row = {"model": s.model, "quantity": s.quantity, "parameter": s.parameter, "fixed": _fixed(s), "level": lv,
                   "default": lv == s.default_level, "ok": m.ok}
            for c in ("x_mm", "y_mm", "z_mm", "delta_deg", "delta_event_deg"):
                row[c] = m.values.get(c, "")
            row.update(error_vs_limit=err if err is not None else "", wall_s=round(m.wall_s, 3),
                       cpu_s=round(m.cpu_s, 3), message=m.message)
            rows.append(row)
    return rows


def _summary_rows(result: ConvergenceResult) -> list[dict[str, Any]]:
    rows = []
    for s in result.studies:
        dm = s.default_measurement
        row = {"model": s.model, "quantity": s.quantity, "parameter": s.parameter, "fixed": _fixed(s),
               "levels": len(s.levels),
               "finest": s.levels[-1], "default": s.default_level}
        for c in s.components:
            e = s.extrapolations[c]
            row.update({f"limit_{c}": e.limit, f"limit_error_{c}": e.error, f"order_{c}": e.order,
                        f"method_{c}": e.method})
        row.update(limit_error=s.limit_error, default_error=s.default_error, default_wall_s=round(dm.wall_s, 2),
                   default_cpu_s=round(dm.cpu_s, 2), finest_wall_s=round(s.measurements[-1].wall_s, 2),
                   finest_cpu_s=round(s.measurements[-1].cpu_s, 2))
        rows.append(row)
    return rows


def _csv(rows: list[dict[str, Any]]) -> str:
    if not rows:
        return ""
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    buf = _stdio.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def write_outputs(result: ConvergenceResult, out: str | Path) -> list[Path]:
    """Write convergence.json, convergence_levels.csv, convergence_summary.csv, convergence.md and the figures."""
    from ..plots import save_figure
    from ..plots.convergence import figure_convergence
    from .convergence_report import markdown

    out = Path(out)
    paths = [write_json(out / "convergence.json", result.to_json()),
             write_text(out / "convergence_levels.csv", _csv(_level_rows(result))),
             write_text(out / "convergence_summary.csv", _csv(_summary_rows(result))),
             write_text(out / "convergence.md", markdown(result))]
    for kind in ("values", "errors"):
        fig = figure_convergence(result, kind)
        if fig is not None:
            paths.append(save_figure(fig, out / f"convergence_{kind}.png", tight=True))
    return paths
