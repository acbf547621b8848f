"""Energy-based reference model: assumed-strain-mode rods, statics and stability.

Single-rod core (this package's foundation):

* :mod:`.basis` — Legendre strain modes and their exact integrals;
* :mod:`.rod` — :class:`Rod`, :class:`RodLoads`, :func:`evaluate_kinematics`
  (tip pose, ∫p ds, exact first and second derivatives w.r.t. [q_e, q_a]),
  energies with gradients and Hessians;
* :mod:`.kinematics_planar`, :mod:`.kinematics_spatial` — the numba kernels;
* :mod:`.rod_statics` — :func:`solve_rod` (Newton, exact Hessian, tip
  constraints, reduced-Hessian stability).

Robot model (continuum parallel robots):

* :mod:`.robot` — :class:`CprModel` (legs, platform, joints, variable layout)
  and :func:`build_rfrfr` (the prototype from its TOML file);
* :mod:`.assembly` — total energy, closure constraints, exact derivatives;
* :mod:`.statics` — :func:`solve_fgsp`, :func:`solve_igsp` (Newton on the
  full square system, continuation cold starts);
* :mod:`.stability` — :func:`analyse`: T1, T2, U, H_r, J, C, strains.
"""

from ._numba_cache import install_compile_notice as _install_compile_notice, kernel_cache_dir as _kernel_cache_dir

# The compiled kernels cache outside the package tree (see _numba_cache): the directory is set while the
# modules that define them are imported, and only then.
with _kernel_cache_dir():
    from .basis import gauss_legendre, legendre_values, mode_gram_diagonal, mode_integrals, mode_values
    from .rod import (BLOCK_COMPONENT, Rod, RodEnergy, RodKinematics, RodLoads, centerline, elastic_energy,
                      evaluate_kinematics, gravity_energy, max_bending_curvature, rod_energy, rot_z,
                      tip_load_energy)
    from .rod_statics import (RodEquilibrium, RodSolveError, RodSolveSettings, RodSolveStatus, TipConstraint,
                              rod_residual, solve_rod)

    from .robot import CprModel, Layout, Leg, Platform, build_rfrfr
    from .assembly import assembly_state, evaluate
    from .statics import Equilibrium, SolveError, SolverSettings, Status, solve_fgsp, solve_igsp
    from .stability import Analysis, analyse
    from . import assembly_kernels, kinematics_planar, kinematics_spatial, newton_kernel, stability_kernel  # noqa: F401
_install_compile_notice()   # one line on stderr if a kernel must be compiled (a cache miss)

__all__ = [
    "CprModel", "Layout", "Leg", "Platform", "build_rfrfr", "assembly_state", "evaluate",
    "Equilibrium", "SolveError", "SolverSettings", "Status", "solve_fgsp", "solve_igsp",
    "Analysis", "analyse",
    "BLOCK_COMPONENT", "Rod", "RodEnergy", "RodKinematics", "RodLoads", "centerline", "elastic_energy",
    "evaluate_kinematics", "gravity_energy", "max_bending_curvature", "rod_energy", "rot_z",
    "tip_load_energy", "RodEquilibrium", "RodSolveError", "RodSolveSettings", "RodSolveStatus",
    "TipConstraint", "rod_residual", "solve_rod", "gauss_legendre", "legendre_values",
    "mode_gram_diagonal", "mode_integrals", "mode_values",
]
