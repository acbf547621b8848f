"""One measurement of the convergence study: a model, a quantity, one discretisation level.

A :class:`LevelTask` says what to measure (model, quantity, the
configuration or ramp of the quantity as a :class:`Target`, and the
discretisation as ``settings``, e.g. ``{"segments_per_span": 3,
"timestep_s": 0.01, "rate_deg_per_s": 0.5}``); :func:`measure` runs it
in this process and returns a :class:`Measurement` (the values, the wall
and CPU time, whether it succeeded and why not). The functions that
measure each (model, quantity) pair are registered in :data:`MEASURES`.
A new detection method is one more quantity: its function in
:data:`MEASURES` (e.g. ``("mujoco", "TL_linearised")``), its components in
:data:`COMPONENTS` (``("delta_deg",)``), the curve whose ramp it runs in
:data:`CURVES` (``"TL"``), and its name in a study plan's quantities
(:class:`cpr_sim.validation.convergence.StudyPlan`).

Quantities and how each model measures them:

``stable``
    The EE position (x, y, z in mm) at the target motor angles, reached
    along :func:`cpr_sim.paths.approach_waypoints`: reference FGSP, MuJoCo
    settled at rest, Exudyn static equilibrium.
``T2a`` (a ramp closing δ at fixed σ across the in-plane fold)
    reference: the fold traced by :func:`cpr_sim.energy.curves.trace_curves`
    (bisection to 1e-6 rad); Exudyn: the static ramp's limit point, refined
    by the fold law of the lowest in-plane eigenvalue (ω² ∝ √(q_c − q), so
    (ω²)² of the last two accepted states extrapolated linearly to zero);
    MuJoCo: the dynamic snap (kinetic energy, ``q_exp`` before the jump).
``TL`` (a ramp opening δ at fixed σ across the out-of-plane buckling)
    reference: traced like T2a (loss of stability of H_r); Exudyn: the zero
    of the lowest out-of-plane eigenvalue, interpolated quadratically through
    the three static states around its sign change; MuJoCo: the
    out-of-plane displacement of the imperfect model exceeding the
    settings' threshold (2 mm by default).

``T2a_linearised``, ``TL_linearised`` (MuJoCo only)
    The same ramps run quasi-statically on the in-plane path with the
    linearised stability test (:func:`cpr_sim.mujoco.quasistatic.run_quasistatic_ramp`):
    the limit point and the out-of-plane eigenvalue crossing, interpolated
    between the bracketing settled states -- the criterion the validation's
    e_q uses for MuJoCo, so the error budget takes MuJoCo's discretisation
    error from these, and the dynamic ``T2a``/``TL`` above are its detection lag.

Ramp quantities are the half-opening δ (deg) at the detected crossing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..params import RobotParams
from ..paths import approach_waypoints, sd_to_q
from ..ramps import EventKind, History, Mode, Ramp

__all__ = ["Target", "LevelTask", "Measurement", "MEASURES", "QUANTITIES", "COMPONENTS", "CURVES", "measure",
           "fold_fraction", "zero_crossing"]

#: The quantities of the study and the components extrapolated for each.
QUANTITIES = ("stable", "T2a", "TL", "T2a_linearised", "TL_linearised")
COMPONENTS: dict[str, tuple[str, ...]] = {"stable": ("x_mm", "y_mm"), "T2a": ("delta_deg",), "TL": ("delta_deg",),
                                          "T2a_linearised": ("delta_deg",), "TL_linearised": ("delta_deg",)}
#: The predicted curve whose ramp each ramp quantity runs across (the stable point runs none).
CURVES: dict[str, str] = {"T2a": "T2a", "TL": "TL", "T2a_linearised": "T2a", "TL_linearised": "TL"}


@dataclass(frozen=True)
class Target:
    """Where a quantity is measured.

    ``stable``: the configuration (σ, δ) in degrees. A ramp quantity (``T2a``, ``TL``): the σ
    of the ramp and its start/end half-openings δ (deg), its static
    ``steps`` and its ``hold_s``/``dwell_s``; the rate is a discretisation
    setting of the task (MuJoCo) or ``rate_deg_per_s`` here.
    """

    quantity: str
    sigma_deg: float
    delta_deg: float
    start_delta_deg: float = math.nan
    end_delta_deg: float = math.nan
    steps: int = 0
    rate_deg_per_s: float = math.nan
    hold_s: float = 1.0
    dwell_s: float = 2.0
    variant: str = "spatial"

    def ramp(self, rate_deg_per_s: float | None = None) -> Ramp:
        rate = self.rate_deg_per_s if rate_deg_per_s is None else rate_deg_per_s
        return Ramp.from_degrees(sd_to_q(self.sigma_deg, self.start_delta_deg),
                                 sd_to_q(self.sigma_deg, self.end_delta_deg), rate, steps=self.steps,
                                 hold_s=self.hold_s, dwell_s=self.dwell_s)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class LevelTask:
    """One model, one quantity, one discretisation (``settings``: refinement parameter -> value)."""

    model: str
    target: Target
    settings: Mapping[str, float] = field(default_factory=dict)

    @property
    def quantity(self) -> str:
        return self.target.quantity

    @property
    def key(self) -> str:
        """A file-name-safe identifier, unique per model, quantity and settings."""
        parts = "_".join(f"{k}={v:g}" for k, v in sorted(self.settings.items()))
        return f"{self.model}_{self.quantity}_{parts}"

    def to_json(self) -> dict[str, Any]:
        return {"model": self.model, "target": self.target.to_json(), "settings": dict(sorted(self.settings.items()))}


@dataclass(frozen=True)
class Measurement:
    """The result of one :class:`LevelTask`: ``values`` (see :data:`COMPONENTS`; extra keys are kept)."""

    key: str
    model: str
    quantity: str
    settings: Mapping[str, float]
    ok: bool
    values: Mapping[str, float]
    message: str
    wall_s: float
    cpu_s: float
    raised: bool = False    # the model raised an exception (not cached: a rerun tries again)

    def to_json(self) -> dict[str, Any]:
        return {"key": self.key, "model": self.model, "quantity": self.quantity, "settings": dict(self.settings),
                "ok": self.ok, "values": dict(self.values), "message": self.message, "wall_s": self.wall_s,
                "cpu_s": self.cpu_s, "raised": self.raised}

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "Measurement":
        return cls(str(d["key"]), str(d["model"]), str(d["quantity"]), {k: float(v) for k, v in d["settings"].items()},
                   bool(d["ok"]), {k: float(v) for k, v in d["values"].items()}, str(d["message"]),
                   float(d["wall_s"]), float(d["cpu_s"]), bool(d.get("raised", False)))


# ------------------------------------------------------------------------------------------------ helpers
def _position(p_m) -> dict[str, float]:
    p = np.asarray(p_m, float) * 1e3
    return {"x_mm": float(p[0]), "y_mm": float(p[1]), "z_mm": float(p[2])}


def _delta(q_deg) -> float:
    return 0.5 * (float(q_deg[0]) - float(q_deg[1]))


def _event_values(history: History, kinds: tuple[EventKind, ...], out_of_plane: bool | None):
    """(values, message) of the first event of ``kinds`` (out-of-plane ones only if ``out_of_plane``)."""
    evs = [e for e in history.events if e.kind in kinds and (out_of_plane is None or e.out_of_plane == out_of_plane)]
    if not evs:
        return None, f"no {'/'.join(k.value for k in kinds)} event on the ramp ({history.status}: {history.message})"
    ev = min(evs, key=lambda e: e.time_s)
    q, q_row = ev.q_critical_deg, ev.q_exp_deg   # the interpolated crossing where the engine has one
    return {"delta_deg": _delta(q), "delta_event_deg": _delta(q_row), "sigma_event_deg": 0.5 * (q[0] + q[1])}, ev.detail


# ------------------------------------------------------------------------------------------------ reference
def _reference_model(robot: RobotParams, task: LevelTask):
    from ..energy import build_model

    return build_model(robot, variant=task.target.variant, modes=int(task.settings["modes"]))


def _reference_stable(robot: RobotParams, task: LevelTask):
    from ..energy import solve_fgsp

    t = task.target
    eq = solve_fgsp(_reference_model(robot, task), np.radians(sd_to_q(t.sigma_deg, t.delta_deg)),
                    waypoints=approach_waypoints(t.sigma_deg))
    return (_position(eq.ee_position), eq.message) if eq.success else (None, eq.message)


def _reference_curve(robot: RobotParams, task: LevelTask):
    from ..energy.curves import trace_curves

    pts = trace_curves(robot, task.target.variant, [task.target.sigma_deg], model=_reference_model(robot, task))
    pts = pts[CURVES[task.quantity]]
    if not pts:
        return None, (f"the reference model with these settings has no {task.quantity} at "
                      f"sigma = {task.target.sigma_deg}")
    return {"delta_deg": float(pts[0].delta_deg)}, f"{pts[0].kind} traced by bisection to 1e-6 rad"


# ------------------------------------------------------------------------------------------------ MuJoCo
def _mujoco_settings(task: LevelTask):
    from ..mujoco.settings import MujocoSettings

    kw = {k: task.settings[k] for k in ("segments_per_span", "timestep_s") if k in task.settings}
    if "segments_per_span" in kw:
        kw["segments_per_span"] = int(kw["segments_per_span"])
    return MujocoSettings(**kw)


def _mujoco_stable(robot: RobotParams, task: LevelTask):
    from ..mujoco import settle

    t = task.target
    st = settle(robot, np.radians(sd_to_q(t.sigma_deg, t.delta_deg)), approach=approach_waypoints(t.sigma_deg),
                settings=_mujoco_settings(task))
    return (_position(st.ee_position_m), st.message) if st.converged else (None, st.message)


def _mujoco_ramp(robot: RobotParams, task: LevelTask):
    from ..mujoco import run_ramp

    t = task.target
    h = run_ramp(robot, t.ramp(task.settings.get("rate_deg_per_s")), approach=approach_waypoints(t.sigma_deg),
                 settings=_mujoco_settings(task), progress=False, record_state=False)
    if CURVES[task.quantity] == "T2a":
        return _event_values(h, (EventKind.SNAP,), None)
    return _event_values(h, (EventKind.OUT_OF_PLANE,), True)


def _mujoco_linearised(robot: RobotParams, task: LevelTask):
    from ..mujoco.quasistatic import run_quasistatic_ramp

    t = task.target
    h = run_quasistatic_ramp(robot, t.ramp(1.0), approach=approach_waypoints(t.sigma_deg),
                             settings=_mujoco_settings(task), record_state=False)
    if CURVES[task.quantity] == "T2a":
        return _event_values(h, (EventKind.LIMIT_POINT,), None)
    return _event_values(h, (EventKind.BIFURCATION,), True)


# ------------------------------------------------------------------------------------------------ Exudyn
def _exudyn_settings(task: LevelTask):
    from ..exudyn.settings import ExudynSettings

    kw = {"newton_abs_tol": task.settings["newton_abs_tol"]} if "newton_abs_tol" in task.settings else {}
    return ExudynSettings(elements_per_segment=int(task.settings["elements_per_segment"]),
                          dynamics_after_limit_point=False, **kw)


def _exudyn_stable(robot: RobotParams, task: LevelTask):
    from ..exudyn import settle

    t = task.target
    st = settle(robot, np.radians(sd_to_q(t.sigma_deg, t.delta_deg)), approach=approach_waypoints(t.sigma_deg),
                settings=_exudyn_settings(task))
    return (_position(st.ee_position_m), st.message) if st.converged else (None, st.message)


def fold_fraction(fraction: np.ndarray, eigenvalue: np.ndarray, nominal_step: float) -> float | None:
    """Ramp fraction of the fold from the last two accepted states: (ω²)² extrapolated linearly to zero.

    Near a fold ω² ∝ √(f_c − f), so (ω²)² is linear in f. None if the two
    states do not show a falling positive eigenvalue or the zero lies more
    than one nominal step beyond the last state (then the extrapolation is
    not trusted).
    """
    f1, f2 = (float(v) for v in fraction[-2:])
    l1, l2 = (float(v) for v in eigenvalue[-2:])
    if not (f2 > f1 and l1 > l2 > 0 and all(map(math.isfinite, (f1, f2, l1, l2)))):
        return None
    s1, s2 = l1 * l1, l2 * l2
    f0 = f2 + s2 * (f2 - f1) / (s1 - s2)
    return f0 if f0 - f2 <= nominal_step else None


def zero_crossing(fraction: np.ndarray, values: np.ndarray) -> float | None:
    """Ramp fraction where ``values`` first goes from > 0 to <= 0: quadratic through three rows, else linear."""
    idx = np.nonzero((values[:-1] > 0) & (values[1:] <= 0))[0]
    if idx.size == 0:
        return None
    i = int(idx[0])
    f_lo, f_hi = float(fraction[i]), float(fraction[i + 1])
    rows = [i - 1, i, i + 1] if i >= 1 else ([i, i + 1, i + 2] if i + 2 < len(values) else [i, i + 1])
    if len(rows) == 3:
        c = np.polyfit(fraction[rows], values[rows], 2)
        roots = [r.real for r in np.roots(c) if abs(r.imag) < 1e-12 and f_lo - 1e-12 <= r.real <= f_hi + 1e-12]
        if roots:
            return float(roots[0])
    a, b = float(values[i]), float(values[i + 1])
    return f_lo + a / (a - b) * (f_hi - f_lo)


def _exudyn_ramp(robot: RobotParams, task: LevelTask):
    from ..exudyn import run_ramp

    t = task.target
    ramp = t.ramp(1.0)   # a static ramp: the rate only sets the pseudo-time of the rows
    h = run_ramp(robot, ramp, approach=approach_waypoints(t.sigma_deg), settings=_exudyn_settings(task),
                 progress=False, record_state=False)
    static = h["phase"] == 0 if len(h) else np.zeros(0, bool)
    frac = h["load_step"][static] if len(h) else np.zeros(0)
    if CURVES[task.quantity] == "T2a":
        vals, msg = _event_values(h, (EventKind.LIMIT_POINT,), None)
        f0 = fold_fraction(frac, h["lowest_in_plane_eigenvalue"][static], 1.0 / ramp.steps) if vals else None
    else:
        vals, msg = _event_values(h, (EventKind.BIFURCATION,), True)
        f0 = zero_crossing(frac, h["lowest_out_of_plane_eigenvalue"][static]) if vals else None
    if vals is None:
        return None, msg
    if f0 is not None:
        vals["delta_deg"] = t.start_delta_deg + f0 * (t.end_delta_deg - t.start_delta_deg)
        msg += f"; crossing refined from the eigenvalues at ramp fraction {f0:.5f}"
    else:
        msg += "; crossing at the last state before the event (eigenvalue refinement not applicable)"
    return vals, msg


#: The function that measures each (model, quantity): ``fn(robot, task) -> (values or None, message)``.
MEASURES: dict[tuple[str, str], Callable[[RobotParams, LevelTask], tuple[dict | None, str]]] = {
    ("reference", "stable"): _reference_stable,
    ("reference", "T2a"): _reference_curve,
    ("reference", "TL"): _reference_curve,
    ("mujoco", "stable"): _mujoco_stable,
    ("mujoco", "T2a"): _mujoco_ramp,
    ("mujoco", "TL"): _mujoco_ramp,
    ("mujoco", "T2a_linearised"): _mujoco_linearised,
    ("mujoco", "TL_linearised"): _mujoco_linearised,
    ("exudyn", "stable"): _exudyn_stable,
    ("exudyn", "T2a"): _exudyn_ramp,
    ("exudyn", "TL"): _exudyn_ramp,
}


def measure(robot: RobotParams, task: LevelTask) -> Measurement:
    """Run ``task`` in this process (one BLAS thread); a model that raises is recorded as a failed measurement."""
    from ..parallel import one_blas_thread

    fn = MEASURES.get((task.model, task.quantity))
    if fn is None:
        raise ValueError(f"no measurement of {task.quantity!r} in model {task.model!r}; registered: "
                         + ", ".join(f"{m}/{q}" for m, q in MEASURES))
    t0, c0 = time.perf_counter(), time.process_time()
    raised = False
    try:
        with one_blas_thread():
            values, message = fn(robot, task)
    except Exception as exc:  # noqa: BLE001 - a model failing at one level is a result of the study
        values, message, raised = None, f"{type(exc).__name__}: {exc}", True
    return Measurement(task.key, task.model, task.quantity, dict(task.settings), values is not None,
                       dict(values or {}), " ".join(str(message).split()), time.perf_counter() - t0,
                       time.process_time() - c0, raised)
