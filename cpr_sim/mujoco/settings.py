"""Frozen settings of the MuJoCo backend (model discretisation, solver, ramp runner).

Settings are separate from the robot (``RobotParams``, the physics) and are
never mutated: derive a variant with :meth:`MujocoSettings.replace`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..settings import (SettingsError, choice, finite, integer, interval, non_negative, positive, replace_settings,
                        setting, validate)

__all__ = ["MujocoSettings", "SettingsError", "NODE_LAYOUTS"]

#: Node layouts of a rod span (``rod.node_layout``): the default first.
NODE_LAYOUTS = ("centred", "gauss_legendre")

_INTEGRATORS = ("discrete", "implicitfast", "implicit", "euler")
_SOLVERS = ("newton", "cg", "pgs")


@dataclass(frozen=True)
class MujocoSettings:
    """How the detailed model is discretised and run.

    Rod discretisation
        ``segments_per_span``: rod nodes (hinge triples) between two consecutive
        fixed points of a chain (clamp, spacers, tip clamp). Each rod has
        ``segments_per_span * (n_b + 1)`` nodes, laid out in each span by the
        rule ``node_layout`` (``rod.py``): ``"centred"`` (default) puts every
        rigid piece centred on the boundary between its nodes' cells and the
        piece across a spacer centred on it, with a quadrature exact for the
        S-shape between spacers, for every node count; ``"gauss_legendre"``
        (the earlier layout, for comparison) is the same rule for 2 nodes and
        has its pieces off centre from 3 on.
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

    Quasi-static ramps and linearised stability (``quasistatic.py``, ``stability.py``)
        ``static_settle_kinetic_energy_j``: a step of the in-plane model is at
        rest below this kinetic energy (tighter than ``settle_kinetic_energy_j``:
        near a fold the slowest mode creeps, and its steps are cheap);
        ``stability_fd_step_rad`` and ``stability_rank_tol``: the central
        difference step and the relative singular value below which a weld row
        is redundant; ``crossing_tolerance_deg``: a crossing or fold is
        bisected until its bracket is shorter than this (largest motor);
        ``branch_tolerance_m``: a step whose state does not come back to the
        previous EE position within this distance when the motors go back is a
        jump to another branch (a snap: the branches of a fold are hysteretic).
    """

    segments_per_span: int = setting(2, integer(minimum=1))
    node_layout: str = setting(NODE_LAYOUTS[0], choice(NODE_LAYOUTS))
    twist_armature_kg_m2: float = setting(1e-7, positive())
    rod_twist_stiffness_scale: float = setting(1.0, positive())
    rod_damping_time_s: float = setting(0.2, non_negative())
    timestep_s: float = setting(0.01, positive())
    integrator: str = setting("discrete", choice(_INTEGRATORS))
    solver: str = setting("newton", choice(_SOLVERS))
    solver_iterations: int = setting(50, integer(minimum=1))
    solver_tolerance: float = setting(1e-10, positive())
    weld_solref: tuple[float, float] = (2e-4, 1.0)
    weld_solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.001, 0.5, 2.0)
    motor_kp_nm_per_rad: float = setting(1e4, positive())
    motor_kv_nms_per_rad: float = setting(200.0, non_negative())
    motor_armature_kg_m2: float = setting(1.0, positive())
    ee_joint_damping_nms_per_rad: float = setting(1e-3, non_negative())
    #: None: the robot's outer tip body, :func:`cpr_sim.chains.outer_tip_mass_kg` (two spacers' mass, as
    #: Exudyn and the reference model use); a number overrides it (e.g. to switch it off in a test)
    outer_tip_mass_kg: float | None = setting(None, lambda v: None if v is None else positive()(v))
    imperfection_force_n: float = setting(1e-3, finite())
    record_interval_s: float = setting(0.01, positive())
    approach_rate_rad_per_s: float = setting(math.radians(10.0), positive())
    settle_min_s: float = setting(1.0, non_negative())
    settle_max_s: float = setting(20.0, positive())
    settle_kinetic_energy_j: float = setting(1e-9, positive())
    #: a settle snapped (its path crossed a fold) when, over any 0.25 s, the EE moved more than
    #: ``settle_snap_speed_ratio`` x the motors' rigid-rotation bound (reach x rotation) + ``settle_snap_slack_m``,
    #: or when it travelled farther than ``settle_snap_travel_m`` in the hold. Measured with the smooth approach
    #: (issue 11): without a snap the excess over the bound stayed <= 5 mm and the hold travel <= 10 mm (seven
    #: configurations, the largest at delta = 15 deg near the fold); the two snaps measured 61-72 mm of excess.
    settle_snap_travel_m: float = setting(0.04, positive())
    settle_snap_slack_m: float = setting(0.02, positive())
    settle_snap_speed_ratio: float = setting(2.0, positive())
    max_weld_violation_m: float = setting(1e-3, positive())
    max_weld_violation_rad: float = setting(0.05, positive())
    snap_factor: float = setting(100.0, positive())
    snap_window_s: float = setting(5.0, positive())
    out_of_plane_threshold_m: float = setting(2e-3, positive())
    checkpoint_interval_s: float = setting(30.0, positive())
    static_settle_kinetic_energy_j: float = setting(1e-12, positive())
    stability_fd_step_rad: float = setting(1e-6, positive())
    stability_rank_tol: float = setting(1e-5, interval(0.0, 1.0))
    crossing_tolerance_deg: float = setting(0.02, positive())
    branch_tolerance_m: float = setting(1e-3, positive())

    def __post_init__(self) -> None:
        validate(self)
        if self.record_interval_s < self.timestep_s:
            raise SettingsError(f"MujocoSettings.record_interval_s = {self.record_interval_s!r}: "
                                f"must be >= timestep_s = {self.timestep_s}")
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
        return replace_settings(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)
