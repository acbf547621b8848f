"""Frozen settings of the MuJoCo backend (model discretisation, solver, ramp runner).

Settings are separate from the robot (``RobotParams``, the physics) and are
never mutated: derive a variant with :meth:`MujocoSettings.replace`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["MujocoSettings", "SettingsError"]

_INTEGRATORS = ("discrete", "implicitfast", "implicit", "euler")
_SOLVERS = ("newton", "cg", "pgs")


class SettingsError(ValueError):
    """A MuJoCo backend setting is out of range."""


@dataclass(frozen=True)
class MujocoSettings:
    """How the detailed model is discretised and run.

    Rod discretisation
        ``segments_per_span``: rigid rod segments between two consecutive
        fixed points of a chain (clamp, spacers, tip clamp). Each rod has
        ``segments_per_span * (n_b + 1)`` segments; the joints sit at
        ``(i + 1/2) l`` so that every spacer and both clamps fall on a segment
        centre (midpoint rule, second-order accurate: see ``rod.py``).
        ``twist_armature_kg_m2`` is added to every twist hinge: a rod's own
        polar inertia (~6e-11 kg m^2 per segment) would make twist the
        stiffest mode by far; the armature slows it without changing statics.
        ``rod_twist_stiffness_scale`` (default 1, i.e. G J of the TOML) is a
        *diagnostic* knob for sensitivity studies only: the equivalent beam of
        Eq. 15 ignores the rods' own torsion, and scaling it down shows how
        much of the chains' torsional stiffness (and of TL) comes from it.
        ``rod_damping_time_s`` is the stiffness-proportional (Kelvin-Voigt)
        damping of every rod hinge, ``c = beta k``: it damps the fundamental
        mode at ~``beta omega / 2`` of critical and high modes heavily, so
        slow ramps stay quasi-static while a snap still shows as a burst of
        kinetic energy.

    Solver
        ``integrator = "discrete"`` (MuJoCo 4's integrator implicit in joint
        stiffness and damping) with the Newton solver; the welds that close
        the loops use ``weld_solref`` / ``weld_solimp``.

    Motors
        Position actuators with gain ``motor_kp_nm_per_rad`` and damping
        ``motor_kv_nms_per_rad`` on hinges carrying ``motor_armature_kg_m2``
        (the motor rotor and gearbox reflected inertia): the motor angle
        follows the command to ~``torque / kp`` (1e-4 rad for 1 N m).

    Imperfection
        ``imperfection_force_n``: a constant force along +z on the EE joint
        axis, so that the symmetric model can leave its plane.

    Ramp runner
        ``record_interval_s`` between history rows; ``approach_rate_rad_per_s``
        from the assembly pose to a ramp's start; ``settle_*`` for the rest
        phases; ``max_weld_violation_*`` bound a numerically failed run;
        ``snap_factor``, ``snap_window_s`` (the running level is the median
        kinetic energy over this much simulated time: long enough that the
        slow rise of the energy just before a fold does not drag the level
        up with it) and ``out_of_plane_threshold_m`` are
        passed to the shared detectors of ``cpr_sim.ramps``.
    """

    segments_per_span: int = 2
    twist_armature_kg_m2: float = 1e-7
    rod_twist_stiffness_scale: float = 1.0
    rod_damping_time_s: float = 0.2
    timestep_s: float = 0.01
    integrator: str = "discrete"
    solver: str = "newton"
    solver_iterations: int = 50
    solver_tolerance: float = 1e-10
    weld_solref: tuple[float, float] = (2e-4, 1.0)
    weld_solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.001, 0.5, 2.0)
    motor_kp_nm_per_rad: float = 1e4
    motor_kv_nms_per_rad: float = 200.0
    motor_armature_kg_m2: float = 1.0
    ee_joint_damping_nms_per_rad: float = 1e-3
    outer_tip_mass_kg: float = 0.004
    imperfection_force_n: float = 1e-3
    record_interval_s: float = 0.01
    approach_rate_rad_per_s: float = math.radians(10.0)
    settle_min_s: float = 1.0
    settle_max_s: float = 20.0
    settle_kinetic_energy_j: float = 1e-9
    max_weld_violation_m: float = 1e-3
    max_weld_violation_rad: float = 0.05
    snap_factor: float = 100.0
    snap_window_s: float = 5.0
    out_of_plane_threshold_m: float = 2e-3
    checkpoint_interval_s: float = 30.0

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> SettingsError:
            return SettingsError(f"MujocoSettings.{name} = {getattr(self, name)!r}: {why}")

        if not isinstance(self.segments_per_span, int) or self.segments_per_span < 1:
            raise bad("segments_per_span", "must be an integer >= 1")
        if not isinstance(self.solver_iterations, int) or self.solver_iterations < 1:
            raise bad("solver_iterations", "must be an integer >= 1")
        if self.integrator not in _INTEGRATORS:
            raise bad("integrator", f"expected one of {', '.join(_INTEGRATORS)}")
        if self.solver not in _SOLVERS:
            raise bad("solver", f"expected one of {', '.join(_SOLVERS)}")
        positive = ("twist_armature_kg_m2", "rod_twist_stiffness_scale", "timestep_s", "solver_tolerance", "motor_kp_nm_per_rad",
                    "motor_armature_kg_m2", "outer_tip_mass_kg", "record_interval_s", "approach_rate_rad_per_s",
                    "settle_max_s", "settle_kinetic_energy_j", "max_weld_violation_m", "max_weld_violation_rad",
                    "snap_factor", "snap_window_s", "out_of_plane_threshold_m", "checkpoint_interval_s")
        non_negative = ("rod_damping_time_s", "motor_kv_nms_per_rad", "ee_joint_damping_nms_per_rad",
                        "settle_min_s")
        for name in positive + non_negative:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise bad(name, "must be a finite number")
            if name in positive and v <= 0:
                raise bad(name, "must be > 0")
            if v < 0:
                raise bad(name, "must be >= 0")
        if not math.isfinite(self.imperfection_force_n):
            raise bad("imperfection_force_n", "must be finite")
        if self.record_interval_s < self.timestep_s:
            raise bad("record_interval_s", f"must be >= timestep_s = {self.timestep_s}")
        object.__setattr__(self, "weld_solref", tuple(float(x) for x in self.weld_solref))
        object.__setattr__(self, "weld_solimp", tuple(float(x) for x in self.weld_solimp))
        if len(self.weld_solref) != 2 or len(self.weld_solimp) != 5:
            raise SettingsError("MujocoSettings.weld_solref needs 2 numbers and weld_solimp 5 (MuJoCo's solref/solimp)")

    @property
    def snap_window_rows(self) -> int:
        return max(2, int(round(self.snap_window_s / self.record_interval_s)))

    @property
    def steps_per_record(self) -> int:
        return max(1, int(round(self.record_interval_s / self.timestep_s)))

    def replace(self, **changes: Any) -> "MujocoSettings":
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)
