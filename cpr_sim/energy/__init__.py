"""Energy-based reference model: assumed-strain-mode rods, statics and stability.

Single-rod core (this package's foundation):

* :mod:`.basis` — Legendre strain modes and their exact integrals;
* :mod:`.rod` — :class:`Rod`, :class:`RodLoads`, :func:`evaluate_kinematics`
  (tip pose, ∫p ds, exact first and second derivatives w.r.t. [q_e, q_a]),
  energies with gradients and Hessians;
* :mod:`.kernels` — the numba kernels (:mod:`.kernels.planar`, :mod:`.kernels.spatial` for the rods, the
  assembly, Newton, stability and flood kernels);
* :mod:`.rod_statics` — :func:`solve_rod` (Newton, exact Hessian, tip
  constraints, reduced-Hessian stability).

Robot model (continuum parallel robots):

* :mod:`.robot` — :class:`CprModel` (legs, platform, joints, variable layout)
  and :func:`build_model` (the prototype from its TOML file);
* :mod:`.assembly` — total energy, closure constraints, exact derivatives;
* :mod:`.statics` — :func:`solve_fgsp`, :func:`solve_igsp` (Newton on the
  full square system, continuation cold starts);
* :mod:`.stability` — :func:`analyse`: T1, T2, U, H_r, J, C, strains; :func:`measures` (a flood node's);
* :mod:`.ramp` — :func:`~cpr_sim.energy.ramp.run_ramp`: the reference model along a motor ramp.
"""

from . import kernels  # noqa: F401  (first: sets the kernels' on-disk cache while they are imported)
from .basis import gauss_legendre, legendre_values, mode_gram_diagonal, mode_integrals, mode_values
from .rod import (BLOCK_COMPONENT, Rod, RodEnergy, RodKinematics, RodLoads, centerline, elastic_energy,
                  evaluate_kinematics, gravity_energy, max_bending_curvature, rod_energy, rot_z,
                  tip_load_energy)
from .rod_statics import (RodEquilibrium, RodSolveError, RodSolveSettings, RodSolveStatus, TipConstraint,
                          rod_residual, solve_rod)

from .robot import CprModel, Layout, Leg, Platform, build_model
from .assembly import assembly_state, evaluate
from .statics import Equilibrium, SolveError, SolverSettings, Status, solve_fgsp, solve_igsp
from .stability import Analysis, analyse

__all__ = [
    "CprModel", "Layout", "Leg", "Platform", "build_model", "assembly_state", "evaluate",
    "Equilibrium", "SolveError", "SolverSettings", "Status", "solve_fgsp", "solve_igsp",
    "Analysis", "analyse",
    "BLOCK_COMPONENT", "Rod", "RodEnergy", "RodKinematics", "RodLoads", "centerline", "elastic_energy",
    "evaluate_kinematics", "gravity_energy", "max_bending_curvature", "rod_energy", "rot_z",
    "tip_load_energy", "RodEquilibrium", "RodSolveError", "RodSolveSettings", "RodSolveStatus",
    "TipConstraint", "rod_residual", "solve_rod", "gauss_legendre", "legendre_values",
    "mode_gram_diagonal", "mode_integrals", "mode_values",
]
