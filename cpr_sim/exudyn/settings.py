"""Frozen settings of the Exudyn backend (discretisation, solvers, imperfection, dynamics).

Nothing here is a physical parameter of the robot (those come from the TOML
file through :class:`cpr_sim.params.RobotParams`); these are numerical
choices. Each field validates itself and names itself in the error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..settings import (SettingsError, flag, integer, interval, non_negative, positive, replace_settings, setting,
                        validate)

__all__ = ["ExudynSettings", "SettingsError"]


@dataclass(frozen=True)
class ExudynSettings:
    """Numerical settings of the Exudyn model and its solvers.

    Discretisation
        ``elements_per_segment``: beam elements between two consecutive
        spacers/clamps. A chain has ``n_b + 1`` segments, so the default 4 gives
        36 elements per rod at n_b = 8 (nodes coincide with every spacer).
        The chain's torsion is carried by the S-shaped bending of each rod
        between spacers, which N_e elements over-stiffen by ~1/(N_e^2 - 1):
        +33 % at 2, +6.4 % at 4, +1.4 % at 8 (cpr_sim.exudyn.identify); a single
        rod's elastica error at 18 elements is already < 0.1 %
        (tests/exudyn/test_rod.py), so 4 is chosen for the chain torsion (TL).
    Statics
        ``newton_abs_tol`` (N; Exudyn's default 1e-10 is below round-off with
        EA ~ 1e5 N; the solvers raise it to a multiple of the model's own
        round-off floor, :func:`cpr_sim.exudyn.statics.newton_absolute_tolerance`,
        which grows with the element count), ``newton_rel_tol``,
        ``newton_max_iterations``;
        ``ramp_min_step_fraction``: step halving stops below this fraction
        of the nominal ramp step and the point is declared a limit point;
        ``approach_step_deg``: largest motor increment on the way from the
        assembly pose to a ramp's start.
    Stability
        ``fd_step``: central-difference step (rad or m) of the constrained
        tangent stiffness; ``out_of_plane_fraction``: a mode whose mass-weighted
        out-of-plane share (z, rot_x, rot_y) exceeds it counts as out of plane.
    Imperfection
        ``imperfection_force_n``: constant z force on the EE, so that a symmetric
        model can leave its plane (0 gives the perfect, symmetric model). Used
        by ``settle`` and by a ramp's dynamic run after a limit point; a ramp's
        static continuation runs the perfect model, so that TL is the crossing
        of the out-of-plane eigenvalue (cpr_sim.exudyn.ramp).
    Dynamics
        ``rayleigh_beta_s``: stiffness-proportional damping of the rods
        (damping matrix = beta * section stiffness); ``time_step_s``,
        ``dynamic_duration_s``, ``sample_interval_s`` of the dynamic run
        through a snap; ``spectral_radius`` of the generalized-alpha integrator;
        ``dynamics_after_limit_point``: run that dynamic jump after a limit
        point (the validation, which needs only the limit point, turns it off).
    """

    elements_per_segment: int = setting(4, integer(minimum=1))
    newton_abs_tol: float = setting(1e-8, positive())
    newton_rel_tol: float = setting(1e-9, positive())
    newton_max_iterations: int = setting(30, integer(minimum=1))
    ramp_min_step_fraction: float = setting(1.0 / 64.0, interval(0.0, 1.0))
    approach_step_deg: float = setting(5.0, positive())
    fd_step: float = setting(1e-6, positive())
    out_of_plane_fraction: float = setting(0.5, interval(0.0, 1.0))
    imperfection_force_n: float = setting(1e-4, non_negative())
    rayleigh_beta_s: float = setting(2e-3, non_negative())
    time_step_s: float = setting(1e-3, positive())
    dynamic_duration_s: float = setting(1.5, positive())
    sample_interval_s: float = setting(5e-3, positive())
    spectral_radius: float = setting(0.8, interval(0.0, 1.0, closed=True))
    motor_increment_dynamic_deg: float = setting(0.5, non_negative())
    dynamics_after_limit_point: bool = setting(True, flag())

    def __post_init__(self) -> None:
        validate(self)
        if self.sample_interval_s < self.time_step_s:
            raise SettingsError(f"ExudynSettings.sample_interval_s = {self.sample_interval_s!r}: "
                                f"must be >= time_step_s = {self.time_step_s!r}")

    def replace(self, **changes: Any) -> "ExudynSettings":
        """A validated copy with fields changed."""
        return replace_settings(self, **changes)
