"""Frozen settings of the Exudyn backend (discretisation, solvers, imperfection, dynamics).

Nothing here is a physical parameter of the robot (those come from the TOML
file through :class:`cpr_sim.params.RobotParams`); these are numerical
choices. Each field validates itself and names itself in the error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

__all__ = ["ExudynSettings", "ExudynSettingsError"]


class ExudynSettingsError(ValueError):
    """An Exudyn setting is out of range (the message names the field)."""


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
        ``newton_abs_tol`` (Exudyn's default 1e-10 is below round-off with
        EA ~ 1e5 N), ``newton_rel_tol``, ``newton_max_iterations``;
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
        model can leave its plane (0 gives the perfect, symmetric model).
    Dynamics
        ``rayleigh_beta_s``: stiffness-proportional damping of the rods
        (damping matrix = beta * section stiffness); ``time_step_s``,
        ``dynamic_duration_s``, ``sample_interval_s`` of the dynamic run
        through a snap; ``spectral_radius`` of the generalized-alpha integrator;
        ``dynamics_after_limit_point``: run that dynamic jump after a limit
        point (the validation, which needs only the limit point, turns it off).
    """

    elements_per_segment: int = 4
    newton_abs_tol: float = 1e-8
    newton_rel_tol: float = 1e-9
    newton_max_iterations: int = 30
    ramp_min_step_fraction: float = 1.0 / 64.0
    approach_step_deg: float = 5.0
    fd_step: float = 1e-6
    out_of_plane_fraction: float = 0.5
    imperfection_force_n: float = 1e-4
    rayleigh_beta_s: float = 2e-3
    time_step_s: float = 1e-3
    dynamic_duration_s: float = 1.5
    sample_interval_s: float = 5e-3
    spectral_radius: float = 0.8
    motor_increment_dynamic_deg: float = 0.5
    dynamics_after_limit_point: bool = True

    def __post_init__(self) -> None:
        positive = {"newton_abs_tol", "newton_rel_tol", "approach_step_deg", "fd_step", "time_step_s",
                    "dynamic_duration_s", "sample_interval_s"}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "dynamics_after_limit_point":
                if not isinstance(v, bool):
                    raise ExudynSettingsError(f"ExudynSettings.{f.name} must be True or False, got {v!r}")
                continue
            if f.name in ("elements_per_segment", "newton_max_iterations"):
                if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                    raise ExudynSettingsError(f"ExudynSettings.{f.name} must be an integer >= 1, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ExudynSettingsError(f"ExudynSettings.{f.name} must be a finite number, got {v!r}")
            if f.name in positive and v <= 0:
                raise ExudynSettingsError(f"ExudynSettings.{f.name} must be > 0, got {v!r}")
            if v < 0:
                raise ExudynSettingsError(f"ExudynSettings.{f.name} must be >= 0, got {v!r}")
        if not 0 < self.ramp_min_step_fraction < 1:
            raise ExudynSettingsError("ExudynSettings.ramp_min_step_fraction must be in (0, 1), "
                                      f"got {self.ramp_min_step_fraction!r}")
        if not 0 < self.out_of_plane_fraction < 1:
            raise ExudynSettingsError("ExudynSettings.out_of_plane_fraction must be in (0, 1), "
                                      f"got {self.out_of_plane_fraction!r}")
        if not 0 <= self.spectral_radius <= 1:
            raise ExudynSettingsError(f"ExudynSettings.spectral_radius must be in [0, 1], got {self.spectral_radius!r}")
        if self.sample_interval_s < self.time_step_s:
            raise ExudynSettingsError("ExudynSettings.sample_interval_s must be >= time_step_s, got "
                                      f"{self.sample_interval_s!r} < {self.time_step_s!r}")

    def replace(self, **changes: Any) -> "ExudynSettings":
        """A validated copy with fields changed."""
        names = {f.name for f in fields(self)}
        bad = set(changes) - names
        if bad:
            raise ExudynSettingsError(f"unknown ExudynSettings field(s) {sorted(bad)}; known: {sorted(names)}")
        return replace(self, **changes)
