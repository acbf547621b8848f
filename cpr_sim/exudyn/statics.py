"""Static solves, settling and load-stepped motor ramps of the Exudyn model.

A static solve sets the motor-constraint offsets and calls ``SolveStatic``
from the last accepted state (warm start: current state copied to the initial
state), with the full loads applied (``useLoadFactor = False``: Exudyn's
default would re-ramp the loads from zero inside every call) and no internal
step adaptation, so that the ramp -- not the solver -- owns the step size.
A failed solve restores the last accepted state exactly.

Newton's absolute tolerance is :func:`newton_absolute_tolerance`: the
``newton_abs_tol`` setting, raised to a multiple of the round-off floor of the
residual (:func:`residual_roundoff_n`). That floor grows with the number of
elements (stiffer, shorter elements and more coordinates): with a fixed 1e-8 N
the default robot (n_b = 8, floor 0.7-1.1e-8 N) converged only by luck and
every robot with n_b >= 12 (floor >= 1.3e-8 N) failed at the assembly pose
(Newton stagnating at the floor for 30 iterations: "SolverError").

Speed (benchmarks/bench_exudyn.py, same results to Newton's tolerance):

* Newton starts from a polynomial extrapolation of the last accepted states on
  the same straight motor path (up to :data:`PREDICTOR_ORDER`, Lagrange in the
  arc length) instead of the last state: on the default robot a 1 deg step
  then takes 1-2 Newton iterations instead of 4 (Exudyn restarts λ from zero
  in every solve, so the first iteration rebuilds the constraint forces and
  the error left in q decides how many follow). A start is trusted only if
  Newton converges within :data:`PREDICTED_MAX_ITERATIONS` and lands within
  half the predicted increment of it; otherwise the step is solved again from
  the last accepted state, exactly as before, so a poor extrapolation (near
  a fold) costs time, never a different branch.
* ``computeLoadsJacobian`` is off when every load is constant (mass-proportional
  loads on rigid bodies and beams, force vectors on node markers): Exudyn
  would otherwise differentiate all 315 loads numerically in every Jacobian,
  for an exact zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..continuation import JumpGuard, march
from .lib import exudyn_module
from ._quiet import hide_statistics, no_solution_file, quiet
from .tangent import loads_are_constant

__all__ = ["StaticResult", "StaticSolver", "solve_static", "residual_roundoff_n", "newton_absolute_tolerance",
           "ROUNDOFF_MARGIN", "PREDICTOR_ORDER", "PREDICTED_MAX_ITERATIONS"]

#: Newton's absolute tolerance is at least this multiple of :func:`residual_roundoff_n`. The estimate is
#: already 4-6x the floor measured (0.17-0.26 of it over n_b = 4..64, 2..8 elements per segment, at the
#: assembly pose and at (30, -150), (-50, -130), (40, -40) deg), so the tolerance is 8-12x the floor.
ROUNDOFF_MARGIN = 2.0

#: Highest polynomial order of the Newton start predicted from the accepted states on the current straight
#: motor path (0: start from the last accepted state). Measured on the default robot from (-60, -120) deg,
#: Newton iterations per 1 deg step with order 0/1/2/3: 4/3/2/1; per 0.5 deg step: 4/3/1/1.
PREDICTOR_ORDER = 3

#: Newton iterations allowed from a predicted start before the step is solved again from the last accepted
#: state (a good prediction converges in 1-3).
PREDICTED_MAX_ITERATIONS = 6

#: A predicted start is trusted if Newton converges within this fraction of the predicted increment of it
#: (max-norm over the coordinates); a solution farther away is solved again from the last accepted state.
PREDICTION_TRUST = 0.5


def residual_roundoff_n(robot: Any, settings: Any, n_coordinates: int) -> float:
    """Estimated round-off floor (N) of the 2-norm of the static residual of a robot model.

    A nodal coordinate x (|x| up to the link length R) carries a rounding error
    eps |x|; the axial force of an element of length l_e = L / n_el then has
    an error EA eps R / l_e, and n_coordinates such errors add up in the
    2-norm: eps EA (R / l_e) sqrt(n_coordinates). Shear (GA < EA) and bending
    (EI / l_e^2, far smaller) add less.
    """
    n_el = (robot.chains.connecting_constraints + 1) * settings.elements_per_segment
    element_length = robot.geometry.flexible_length_m / n_el
    ea = robot.rods.youngs_modulus_pa * robot.rods.area_m2
    return float(np.finfo(float).eps * ea * robot.geometry.link_length_m / element_length
                 * math.sqrt(n_coordinates))


def newton_absolute_tolerance(robot: Any, settings: Any, n_coordinates: int) -> float:
    """Newton's absolute tolerance (N) for a model of ``n_coordinates`` ODE2 coordinates: the
    ``newton_abs_tol`` setting, or :data:`ROUNDOFF_MARGIN` x :func:`residual_roundoff_n` if larger."""
    return max(float(settings.newton_abs_tol), ROUNDOFF_MARGIN * residual_roundoff_n(robot, settings, n_coordinates))


@dataclass(frozen=True)
class StaticResult:
    success: bool
    q_a_rad: tuple[float, float]
    message: str = ""
    newton_iterations: int = -1
    #: |r| of the static equations at the solution (Exudyn's last Newton residual; NaN if not solved)
    residual_norm: float = float("nan")




class StaticSolver:
    """Warm-started static solves of one :class:`~cpr_sim.exudyn.builder.ExudynModel`."""

    def __init__(self, model: Any) -> None:
        exu = exudyn_module()
        self.model = model
        s = model.settings
        ss = exu.SimulationSettings()
        st = ss.staticSolver
        st.useLoadFactor = False
        st.numberOfLoadSteps = 1
        st.adaptiveStep = False
        st.verboseMode = 0
        self.absolute_tolerance = newton_absolute_tolerance(model.robot, s, model.n_ode2)
        st.newton.absoluteTolerance = self.absolute_tolerance
        st.newton.relativeTolerance = s.newton_rel_tol
        st.newton.maxIterations = s.newton_max_iterations
        st.newton.useModifiedNewton = False
        st.computeLoadsJacobian = 0 if loads_are_constant(model.mbs) else 1
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        no_solution_file(ss)
        hide_statistics(ss)
        self.simulation_settings = ss
        #: polynomial order of the predicted Newton start (0: from the last accepted state, as before)
        self.predictor_order = PREDICTOR_ORDER
        self._accepted = self._state()
        self._accepted_q = model.motor_angles()
        #: |r| of the static equations at the accepted state (NaN before the first solve)
        self.accepted_residual_norm = float("nan")
        # accepted states, most recent last: (motor angles (2,), ODE2 coordinates (n,)), for the predictor
        self._history: list[tuple[np.ndarray, np.ndarray]] = []

    def _state(self):
        exu = exudyn_module()
        return self.model.mbs.systemData.GetSystemState(exu.ConfigurationType.Current)

    def snapshot(self) -> tuple[Any, Any, list, float]:
        """The last accepted state, motor angles, predictor history and residual, for :meth:`rollback`."""
        return self._accepted, self._accepted_q, list(self._history), self.accepted_residual_norm

    def rollback(self, snapshot: tuple[Any, Any, list, float]) -> None:
        """Make ``snapshot`` (from :meth:`snapshot`) the accepted state again and restore it."""
        self._accepted, self._accepted_q, history, self.accepted_residual_norm = snapshot
        self._history = list(history)
        self.restore()

    def restore(self) -> None:
        """Back to the last accepted state (coordinates, λ, motor offsets)."""
        exu = exudyn_module()
        self.model.set_motor_angles(self._accepted_q)
        self.model.mbs.systemData.SetSystemState(self._accepted, exu.ConfigurationType.Current)

    def solve(self, q_a_rad: Sequence[float]) -> StaticResult:
        """Solve at motor angles ``q_a_rad`` from the last accepted state; restore it on failure.

        Newton starts from the predicted state (module docstring) when there is one and it is trusted,
        else from the last accepted state."""
        q = (float(q_a_rad[0]), float(q_a_rad[1]))
        start = self._predict(np.asarray(q))
        if start is not None:
            newton = self.simulation_settings.staticSolver.newton
            max_iterations = newton.maxIterations
            newton.maxIterations = min(PREDICTED_MAX_ITERATIONS, max_iterations)
            try:
                res = self._newton(q, start)
            finally:
                newton.maxIterations = max_iterations
            if res.success:
                x = np.asarray(self.model.mbs.systemData.GetODE2Coordinates(), dtype=float)
                increment = float(np.max(np.abs(start - self._history[-1][1])))
                if float(np.max(np.abs(x - start))) <= PREDICTION_TRUST * increment:
                    return self._accept(q, res)
                self.restore()
        res = self._newton(q, None)
        return self._accept(q, res) if res.success else res

    def _newton(self, q: tuple[float, float], start: np.ndarray | None) -> StaticResult:
        """One Exudyn static solve at motor angles ``q`` from the accepted state, or from its coordinates
        replaced by ``start``; the state is restored on failure."""
        exu = exudyn_module()
        mbs = self.model.mbs
        self.model.set_motor_angles(q)
        sd = mbs.systemData
        sd.SetSystemState(self._accepted, exu.ConfigurationType.Current)
        sd.SetSystemState(self._accepted, exu.ConfigurationType.Initial)
        if start is not None:
            sd.SetODE2Coordinates(start, exu.ConfigurationType.Initial)
        msg = ""
        try:
            with quiet():       # a failure is handled here (step halving); Exudyn's banner only adds noise
                ok = bool(mbs.SolveStatic(self.simulation_settings))
        except Exception as exc:  # Exudyn raises SolverError (and RuntimeError on singular systems)
            ok, msg = False, f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}"
        its = -1
        try:
            its = int(mbs.sys["staticSolver"].it.newtonStepsCount)
        except (KeyError, AttributeError, TypeError, RuntimeError):  # pragma: no cover - bookkeeping only
            pass      # an Exudyn without this counter: the row says -1 iterations
        if ok:
            x = np.asarray(sd.GetODE2Coordinates(), dtype=float)
            if not np.all(np.isfinite(x)):
                ok, msg = False, "non-finite coordinates"
        if not ok:
            self.restore()
            return StaticResult(False, q, msg or "Newton did not converge", its)
        try:    # the residual Newton evaluated at the solution (its convergence test): the same |r| as
            # stability._residual_norm computes there (tests/exudyn/test_statics.py)
            r = float(np.linalg.norm(np.asarray(mbs.sys["staticSolver"].GetSystemResidual(), dtype=float)))
        except (KeyError, AttributeError, TypeError, RuntimeError):  # pragma: no cover - bookkeeping only
            r = float("nan")      # an Exudyn without this call: the row's residual is NaN, not a made-up number
        return StaticResult(True, q, "converged", its, r)

    def _accept(self, q: tuple[float, float], res: StaticResult) -> StaticResult:
        """Make the converged current state the accepted one."""
        self._accepted = self._state()
        self._accepted_q = q
        self.accepted_residual_norm = res.residual_norm
        x = np.asarray(self.model.mbs.systemData.GetODE2Coordinates(), dtype=float)
        self._history = (self._history + [(np.asarray(q, dtype=float), x)])[-(max(self.predictor_order, 1) + 1):]
        return res

    def _predict(self, q_new: np.ndarray) -> np.ndarray | None:
        """Lagrange extrapolation, in the arc length along the motor path, of the accepted states that lie
        on the straight line from the last one to ``q_new`` (behind it); None if there is no such state."""
        if self.predictor_order < 1 or len(self._history) < 2:
            return None
        q_last, x_last = self._history[-1]
        d = q_new - q_last
        dist = float(np.linalg.norm(d))
        if dist == 0.0 or not np.allclose(q_last, np.asarray(self._accepted_q, dtype=float), rtol=0.0, atol=1e-15):
            return None
        u = d / dist
        s_pts, x_pts = [0.0], [x_last]
        for q_i, x_i in reversed(self._history[:-1]):
            v = q_i - q_last
            s_i = float(v @ u)
            # on the line (perpendicular offset: round-off only) and behind the points taken so far
            if s_i >= s_pts[-1] - 1e-12 or float(np.linalg.norm(v - s_i * u)) > 1e-9 * max(1.0, abs(s_i)):
                break
            s_pts.append(s_i)
            x_pts.append(x_i)
            if len(s_pts) > self.predictor_order:
                break
        if len(s_pts) < 2:
            return None
        s = np.asarray(s_pts)
        weights = np.array([np.prod([(dist - s[m]) / (s[j] - s[m]) for m in range(s.size) if m != j])
                            for j in range(s.size)])
        return np.einsum("j,jk->k", weights, np.asarray(x_pts))

    def march(self, q_from: Sequence[float], q_to: Sequence[float], max_step_rad: float,
              min_step_rad: float) -> StaticResult:
        """Reach ``q_to`` from the accepted state at ``q_from`` in straight steps <= ``max_step_rad``,
        halving on failure, or on a step that converged onto another branch (:class:`JumpGuard`), down to
        ``min_step_rad``."""
        a, b = np.asarray(q_from, float), np.asarray(q_to, float)
        dist = float(np.max(np.abs(b - a)))
        if dist == 0:
            return self.solve(tuple(b))
        last = [StaticResult(True, tuple(a))]
        guard = JumpGuard(self.model.robot.geometry.link_length_m)

        def attempt(f: float, h: float) -> bool:
            before, p0 = self.snapshot(), np.asarray(self.model.ee_position(), float)
            last[0] = self.solve(tuple(a + (f + h) * (b - a)))
            if last[0].success and not guard.accept(
                    float(np.linalg.norm(np.asarray(self.model.ee_position(), float) - p0)), h * dist):
                self.rollback(before)   # converged, but to another branch: undo and halve like a failure
                last[0] = StaticResult(False, last[0].q_a_rad, "Newton converged to another branch (EE jump)", -1)
            return last[0].success

        run = march(attempt, first_step=min(1.0, max_step_rad / dist), max_step=max_step_rad / dist,
                    min_step=min_step_rad / dist)
        if not run.reached:
            q = a + run.fraction * (b - a)
            return StaticResult(False, (float(q[0]), float(q[1])),
                                f"static solution lost at q = ({math.degrees(q[0]):.3f}, "
                                f"{math.degrees(q[1]):.3f}) deg on the way to ({math.degrees(b[0]):.2f}, "
                                f"{math.degrees(b[1]):.2f}) deg: {last[0].message}")
        return last[0]


def solve_static(mbs: Any, *, load_steps: int = 1, warm_start: bool = True, abs_tol: float = 1e-8,
                 max_iterations: int = 30) -> bool:
    """Plain static solve of any system (tests, single rods): loads ramped over ``load_steps``
    inside Exudyn when > 1, started from the current state if ``warm_start``. Raises on failure."""
    exu = exudyn_module()
    ss = exu.SimulationSettings()
    st = ss.staticSolver
    st.useLoadFactor = load_steps > 1
    st.numberOfLoadSteps = int(load_steps)
    st.verboseMode = 0
    st.newton.absoluteTolerance = abs_tol
    st.newton.maxIterations = max_iterations
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    no_solution_file(ss)
    sd = mbs.systemData
    if warm_start:
        sd.SetSystemState(sd.GetSystemState(exu.ConfigurationType.Current), exu.ConfigurationType.Initial)
    with quiet():    # the caller gets the failure as an exception; Exudyn's banner would only repeat it
        ok = mbs.SolveStatic(ss)
    if not ok:
        raise RuntimeError("solve_static: Exudyn's SolveStatic did not converge")
    return True
