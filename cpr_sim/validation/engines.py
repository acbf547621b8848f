"""The :class:`Engine` protocol the validation drives, and its three implementations.

An engine runs a motor ramp (:meth:`Engine.run_ramp` → :class:`~cpr_sim.ramps.History`
with events), brings the robot to rest at fixed motor angles
(:meth:`Engine.settle` → :class:`~cpr_sim.ramps.SettledState`) and says
whether a perturbed in-plane equilibrium stays there
(:meth:`Engine.stability` → :class:`StabilityVerdict`). The adapters are
thin: each forwards to its backend's own functions, imported when first
used so that a validation without Exudyn never imports it.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..params import RobotParams
from ..ramps import History, Ramp, SettledState

__all__ = ["Engine", "StabilityVerdict", "ReferenceEngine", "DetailedEngine", "MujocoEngine", "ExudynEngine", "engine",
           "ENGINE_NAMES"]

Waypoints = Sequence[Sequence[float]]


@dataclass(frozen=True)
class StabilityVerdict:
    """Is the engine's in-plane equilibrium at given motor angles stable (and does its robot stay in the plane)?

    ``stable`` is None when the engine reached no equilibrium; ``delta_pz_m`` is |p_z| of the EE
    (NaN then). ``observed_stable``: an engine whose ``stable`` comes from a linearised test (MuJoCo)
    also reports what its dynamic observation saw (the imperfect robot settled and checked against the
    out-of-plane threshold); None when it has no second verdict.
    """

    stable: bool | None
    delta_pz_m: float
    message: str
    observed_stable: bool | None = None


@runtime_checkable
class Engine(Protocol):
    """What the validation asks of a simulator (angles in radians)."""

    name: str

    def run_ramp(self, robot: RobotParams, ramp: Ramp, *, approach: Waypoints | None = None,
                 checkpoint: str | Path | None = None) -> History:
        """Run ``ramp`` from the assembly pose via ``approach``; the history carries the detected events."""
        ...

    def settle(self, robot: RobotParams, q_a_rad: Sequence[float], *,
               approach: Waypoints | None = None) -> SettledState:
        """The robot at rest at ``q_a_rad``, reached from the assembly pose via ``approach``."""
        ...

    def stability(self, robot: RobotParams, q_a_rad: Sequence[float], *, approach: Waypoints | None = None,
                  threshold_m: float = 2e-3) -> StabilityVerdict:
        """Stable when the equilibrium at ``q_a_rad`` is (by the engine's linearised test, where it has one)
        and the EE stays within ``threshold_m`` of the plane."""
        ...


@dataclass(frozen=True)
class ReferenceEngine:
    """The energy-based reference model as an engine (static continuation; stability from the reduced Hessian)."""

    variant: str = "spatial"
    name: str = "reference"

    def run_ramp(self, robot: RobotParams, ramp: Ramp, *, approach: Waypoints | None = None,
                 checkpoint: str | Path | None = None) -> History:
        from ..energy.ramp import ReferenceRampSettings, run_ramp

        return run_ramp(robot, ramp, approach=approach, settings=ReferenceRampSettings(variant=self.variant),
                        progress=False, checkpoint=checkpoint)

    def _equilibrium(self, robot: RobotParams, q_a_rad: Sequence[float], approach: Waypoints | None):
        from ..energy import build_model, solve_fgsp

        return solve_fgsp(build_model(robot, variant=self.variant), np.asarray(q_a_rad, float), approach=approach)

    def settle(self, robot: RobotParams, q_a_rad: Sequence[float], *,
               approach: Waypoints | None = None) -> SettledState:
        from ..energy.stability import measures

        eq = self._equilibrium(robot, q_a_rad, approach)
        p = eq.ee_position
        return SettledState(self.name, (float(q_a_rad[0]), float(q_a_rad[1])), (float(p[0]), float(p[1]), float(p[2])),
                            tuple(tuple(float(x) for x in row) for row in eq.ee_rotation), bool(eq.success),
                            eq.message, float(eq.residual_norm), bool(measures(eq).stable) if eq.success else None)

    def stability(self, robot: RobotParams, q_a_rad: Sequence[float], *, approach: Waypoints | None = None,
                  threshold_m: float = 2e-3) -> StabilityVerdict:
        from ..energy import analyse

        eq = self._equilibrium(robot, q_a_rad, approach)
        if not eq.success:
            return StabilityVerdict(None, math.nan, f"no reference equilibrium: {eq.message}")
        dz = abs(float(eq.ee_position[2]))
        a = analyse(eq)
        return StabilityVerdict(bool(a.stable and dz < threshold_m), dz, f"reference stable: {a.stable}")


@dataclass(frozen=True)
class DetailedEngine:
    """A generated detailed model (``cpr_sim.<name>``): its own ``run_ramp`` and ``settle`` with ``settings``."""

    settings: Any = None   # the backend's settings dataclass (None: its defaults)
    name: str = ""

    @property
    def backend(self):
        return importlib.import_module(f"cpr_sim.{self.name}")

    def run_ramp(self, robot: RobotParams, ramp: Ramp, *, approach: Waypoints | None = None,
                 checkpoint: str | Path | None = None) -> History:
        # no per-row engine states: the report never replays a case, and they would grow a full run by gigabytes
        return self.backend.run_ramp(robot, ramp, approach=approach, settings=self.settings, progress=False,
                                     checkpoint=checkpoint, record_state=False)

    def settle(self, robot: RobotParams, q_a_rad: Sequence[float], *,
               approach: Waypoints | None = None) -> SettledState:
        return self.backend.settle(robot, q_a_rad, approach=approach, settings=self.settings)


@dataclass(frozen=True)
class MujocoEngine(DetailedEngine):
    """The detailed MuJoCo model: stability and the T2a/TL crossings from the linearised constrained test on
    the quasi-static in-plane path (:mod:`cpr_sim.mujoco.quasistatic`); the dynamic ramp and the settled
    imperfect robot are kept as the dynamic observation."""

    name: str = "mujoco"

    def run_ramp(self, robot: RobotParams, ramp: Ramp, *, approach: Waypoints | None = None,
                 checkpoint: str | Path | None = None) -> History:
        """The dynamic ramp (snap / out-of-plane departure: the observation) with the quasi-static ramp's
        rows and linearised events (limit point, bifurcation) appended in the phase ``static``."""
        from ..mujoco.quasistatic import run_quasistatic_ramp, with_linearised_crossings

        dynamic = super().run_ramp(robot, ramp, approach=approach, checkpoint=checkpoint)
        static = run_quasistatic_ramp(robot, ramp, approach=approach, settings=self.settings, record_state=False)
        return with_linearised_crossings(dynamic, static)

    def stability(self, robot: RobotParams, q_a_rad: Sequence[float], *, approach: Waypoints | None = None,
                  threshold_m: float = 2e-3) -> StabilityVerdict:
        from ..mujoco.quasistatic import in_plane_stability

        res, _, msg = in_plane_stability(robot, q_a_rad, approach=approach, settings=self.settings)
        st = self.settle(robot, q_a_rad, approach=approach)
        dz = abs(st.ee_position_m[2])
        observed = bool(st.converged and dz < threshold_m)
        return StabilityVerdict(None if res is None else res.stable, dz,
                                f"linearised: {msg}; dynamic observation: {st.message}, |dp_z| {dz * 1e3:.3f} mm "
                                f"({'stays in' if observed else 'leaves'} the plane)", observed)


@dataclass(frozen=True)
class ExudynEngine(DetailedEngine):
    """The detailed Exudyn model: static ramps; stability from the constrained eigenvalue problem."""

    name: str = "exudyn"

    def stability(self, robot: RobotParams, q_a_rad: Sequence[float], *, approach: Waypoints | None = None,
                  threshold_m: float = 2e-3) -> StabilityVerdict:
        from ..exudyn import build_model, reach
        from ..exudyn.stability import stability_eigenvalues

        model = build_model(robot, self.settings)
        _, ok, msg = reach(model, q_a_rad, approach)
        if not ok:
            return StabilityVerdict(None, math.nan, f"no static equilibrium reached: {msg}")
        dz = abs(float(model.ee_position()[2]))
        ev = stability_eigenvalues(model.mbs, out_of_plane_mask=model.out_of_plane_mask())
        return StabilityVerdict(bool(ev.stable and dz < threshold_m), dz,
                                f"lowest omega^2 {ev.lowest:.4g}, |dp_z| {dz * 1e3:.3f} mm")


ENGINE_NAMES = ("reference", "mujoco", "exudyn")


def engine(name: str, *, for_validation: bool = True) -> Engine:
    """The engine called ``name`` (one of :data:`ENGINE_NAMES`).

    ``for_validation``: Exudyn's static ramps stop at the limit point instead of running the dynamic
    jump after it (the validation needs the limit point).
    """
    if name == "reference":
        return ReferenceEngine()
    if name == "mujoco":
        return MujocoEngine()
    if name == "exudyn":
        if not for_validation:
            return ExudynEngine()
        from ..exudyn import ExudynSettings

        return ExudynEngine(ExudynSettings(dynamics_after_limit_point=False))
    raise ValueError(f"unknown engine {name!r}; choose one of {', '.join(ENGINE_NAMES)}")
