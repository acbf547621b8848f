"""The reference model runs a motor ramp: FGSP continuation with stability monitoring.

The same :class:`~cpr_sim.ramps.Ramp` the engines run dynamically is followed
here quasi-statically: the FGSP is continued from the assembly pose (through
``approach`` waypoints) to ``ramp.start``, then along the ramp in
``ramp.steps`` increments, each warm-started from the last. After every step
the equilibrium is analysed (H_r eigenvalues, T1/T2/U inverse condition
numbers, strain) and recorded in a :class:`~cpr_sim.ramps.History`.

Events (``q_exp``/``p_exp`` at the last state before them, like the engines):

* ``"bifurcation"``: the lowest H_r eigenvalue changes sign while the FGSP
  still converges — located by bisection to ``angle_tol_rad``; its detail
  says ``TL`` (U singular: the null vector of T2 has no q_p part, an
  out-of-plane, leg singularity) or ``T2`` (a Type-2 singularity crossed on a
  continuing branch).
* ``"limit_point"``: the continuation cannot go on (a fold of the FGSP, T2
  singular with a vanishing H_r eigenvalue: the in-plane snap at T2a/T2b).
  The fold is bracketed by step halving to ``angle_tol_rad``; beyond it the
  real robot jumps to another branch, which a quasi-static reference cannot
  follow, so the ramp stops there with status ``"limit_point"``.

Columns: ``lowest_eigenvalue`` (units EI_ref/L), ``inverse_condition_T1``,
``inverse_condition_T2``, ``inverse_condition_U``, ``max_strain``, ``ramp_fraction``, and
``rod_centrelines_m`` (every leg's centre-line, motor axis to attachment point, legs in
``metadata["rods"]``; :data:`CENTRELINE_POINTS` points each, 0.4 ms a row) so that a saved
history can be drawn (``cpr-sim render --history``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..progress import progress_bar
from ..params import RobotParams
from ..paths import resolve_approach
from ..ramps import History, Mode, Ramp
from .robot import CprModel, build_model
from ..settings import choice, integer, optional, positive, setting, validate
from .assembly import evaluate
from ..continuation import last_good
from .stability import analyse, measures
from .statics import Equilibrium, SolverSettings, Status, leg_centerlines, solve_fgsp

__all__ = ["ReferenceRampSettings", "run_ramp", "locate_stability_loss"]


@dataclass(frozen=True)
class ReferenceRampSettings:
    """How :func:`run_ramp` builds and solves the reference model when it is given a robot's parameters:
    ``variant``, ``modes`` (N_f; None: the robot file's) and ``outer_legs`` (None: the file's) as
    :func:`~cpr_sim.energy.robot.build_model` takes them; ``angle_tol_rad``: how closely a fold or a stability
    change is bracketed; ``solver``: the Newton and continuation settings."""

    variant: str = setting("spatial", choice(("planar", "spatial")))
    modes: int | None = setting(None, optional(integer(minimum=1)))
    outer_legs: str | None = setting(None, optional(choice(("lumped", "separate"))))
    angle_tol_rad: float = setting(1e-6, positive())
    solver: SolverSettings = SolverSettings()

    def __post_init__(self) -> None:
        validate(self)


#: Points of each leg's centre-line in a history row (the flexible part sampled at CENTRELINE_POINTS - 2).
CENTRELINE_POINTS = 23


def _record(h: History, eq: Equilibrium, t: float, frac: float) -> None:
    a = analyse(eq)
    lines = leg_centerlines(eq, CENTRELINE_POINTS - 2)
    h.metadata.setdefault("rods", list(lines))
    h.append(time_s=t, q_a_rad=eq.q_a, ee_position_m=eq.ee_position, ee_rotation=eq.ee_rotation,
             kinetic_energy_j=0.0, constraint_violation_m=float(np.max(np.abs(_closure(eq)))),
             constraint_violation_rad=0.0, lowest_eigenvalue=a.lowest_eigenvalue,
             inverse_condition_T1=a.inverse_condition_T1, inverse_condition_T2=a.inverse_condition_T2,
             inverse_condition_U=a.inverse_condition_U, max_strain=a.max_strain, ramp_fraction=frac,
             t2_null_qp_fraction=a.t2_null_qp_fraction, lowest_mode_out_of_plane=a.lowest_mode_out_of_plane,
             rod_centrelines_m=np.stack(list(lines.values())))


def _closure(eq: Equilibrium) -> np.ndarray:
    return evaluate(eq.model, eq.z, eq.lam, order=1).constraints


def locate_stability_loss(model: CprModel, lo: Equilibrium, q_hi: np.ndarray, *, tol_rad: float = 1e-7,
                    settings: SolverSettings = SolverSettings(),
                    criterion: str = "stable") -> tuple[Equilibrium, np.ndarray]:
    """Bisect the segment lo.q_a -> q_hi for the last state that meets ``criterion``.

    ``criterion="stable"``: the last stable equilibrium before stability is
    lost (a failed solve also counts as "beyond"); ``"solvable"``: the last
    equilibrium before the FGSP has no solution on this branch (a fold),
    whatever its stability. Returns (last good equilibrium, first bad motor
    angles).
    """
    if criterion not in ("stable", "solvable"):
        raise ValueError(f"criterion must be 'stable' or 'solvable', got {criterion!r}")
    q_lo = lo.q_a
    dq = np.asarray(q_hi, float) - q_lo
    span = float(np.max(np.abs(dq)))
    if span <= tol_rad:
        return lo, np.asarray(q_hi, float)

    def solve(t: float, start: Equilibrium) -> Equilibrium | None:
        e = solve_fgsp(model, q_lo + t * dq, initial=start, settings=settings, continuation=False)
        return e if e.success and (criterion == "solvable" or measures(e).stable) else None

    _, eq_lo, t_bad = last_good(solve, lo, t_tol=tol_rad / span)
    return eq_lo, q_lo + t_bad * dq


def run_ramp(robot: RobotParams | CprModel, ramp: Ramp, *, approach: Sequence[Sequence[float]] | None = None,
             settings: ReferenceRampSettings | None = None, progress: bool = True,
             checkpoint: str | Path | None = None) -> History:
    """Follow ``ramp`` with the reference model; returns a :class:`History` with its events.

    ``approach``: waypoints (rad) from the assembly pose to ``ramp.start``; None takes
    :func:`cpr_sim.paths.default_approach` (the path the engines take), ``()`` the straight path.
    """
    if not isinstance(ramp, Ramp):
        raise TypeError(f"run_ramp takes a Ramp (cpr_sim.ramps.Ramp.from_degrees(start, end)), got "
                        f"{type(ramp).__name__} {ramp!r:.60}")
    settings = settings or ReferenceRampSettings()
    approach = resolve_approach(ramp.start_rad, approach)
    model = robot if isinstance(robot, CprModel) else build_model(
        robot, variant=settings.variant, modes=settings.modes, outer_legs=settings.outer_legs)
    h = History(f"reference-{model.variant}", ramp, plane_z_m=0.0, metadata={
        "model": model.name, "eigenvalue_units": "EI_ref / L (scaled variables)",
        "approach_deg": [[math.degrees(v) for v in w] for w in approach],
        "angle_tol_rad": settings.angle_tol_rad})

    def save():
        if checkpoint is not None:
            h.save(checkpoint)

    eq = solve_fgsp(model, ramp.start_rad, approach=approach, settings=settings.solver)
    if not eq.success:
        h.status, h.message = "failed", f"could not reach the ramp start: {eq.message}"
        save()
        return h
    travel = ramp.travel_s
    _record(h, eq, ramp.hold_s, 0.0)
    stable = bool(h["lowest_eigenvalue"][-1] > 0)
    path = ramp.static_path()
    bar = progress_bar(ramp.steps, f"reference ({model.variant}) ramp", "step", enabled=progress)
    try:
        for k in range(1, len(path)):
            frac = k / ramp.steps
            e = solve_fgsp(model, path[k], initial=eq, settings=settings.solver)
            if e.status == Status.BAD_INPUT:     # not a fold: the step itself was refused
                h.status, h.message = "failed", f"ramp step {k} refused: {e.message}"
                save()
                return h
            if not e.success:
                # a fold between path[k-1] and path[k]: bracket it
                last, _ = locate_stability_loss(model, eq, path[k], tol_rad=settings.angle_tol_rad,
                                          settings=settings.solver, criterion="solvable")
                f_last = _fraction(ramp, last.q_a)
                _record(h, last, ramp.hold_s + f_last * travel, f_last)
                h.add_event("limit_point", len(h) - 1,
                            f"FGSP fold (T2 singular, lowest H_r eigenvalue {h['lowest_eigenvalue'][-1]:.3g}): "
                            "no equilibrium on this branch beyond; the robot snaps")
                h.status, h.message = "limit_point", f"limit point at q = {np.degrees(last.q_a).round(4)} deg"
                save()
                return h
            now_stable = analyse(e).stable
            if stable and not now_stable:
                last, _ = locate_stability_loss(model, eq, path[k], tol_rad=settings.angle_tol_rad,
                                          settings=settings.solver)
                f_last = _fraction(ramp, last.q_a)
                _record(h, last, ramp.hold_s + f_last * travel, f_last)
                kind = "TL" if h["t2_null_qp_fraction"][-1] < 1e-3 else "T2"
                h.add_event("bifurcation", len(h) - 1,
                            f"{kind}: lowest H_r eigenvalue crosses zero "
                            f"({'U singular, out-of-plane mode' if kind == 'TL' else 'Type-2 singularity'}; "
                            f"out-of-plane share of the mode {h['lowest_mode_out_of_plane'][-1]:.2f})",
                            Mode.OUT_OF_PLANE if kind == "TL" else Mode.IN_PLANE)
            stable = now_stable
            eq = e
            _record(h, eq, ramp.hold_s + frac * travel, frac)
            save()
            bar.update(1)
    finally:
        bar.close()
    h.status, h.message = "completed", "ramp completed"
    save()
    return h


def _fraction(ramp: Ramp, q: np.ndarray) -> float:
    d = ramp.delta_rad
    k = int(np.argmax(np.abs(d)))
    return float((q[k] - ramp.start_rad[k]) / d[k]) if d[k] != 0 else 0.0
