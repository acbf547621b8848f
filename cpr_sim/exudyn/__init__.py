"""Exudyn backend: detailed multibody model of the RFRFR robot, static ramps with stability
eigenvalues, and dynamics through the snap.

Never imports another backend. Exudyn is imported inside the functions, so
``import cpr_sim.exudyn`` is cheap.
"""

from .builder import ExudynModel, RodModel, beam_section_matrices, build_cantilever, build_model, build_rod
from .identify import ChainIdentification, identified_robot_stiffness_table, identify_chain_stiffness
from .ramp import reach, run_dynamic, run_ramp, settle
from .settings import ExudynSettings, SettingsError
from .stability import (SparseTangent, StabilityResult, TangentMatrices, analytic_tangent, builtin_eigenvalues,
                        constrained_tangent, sparse_tangent, stability_eigenvalues)

__all__ = [
    "run_ramp", "settle", "run_dynamic", "reach",
    "ExudynSettings", "SettingsError",
    "ExudynModel", "RodModel", "build_model", "build_rod", "build_cantilever", "beam_section_matrices",
    "StabilityResult", "TangentMatrices", "SparseTangent", "constrained_tangent", "sparse_tangent", "analytic_tangent",
    "stability_eigenvalues", "builtin_eigenvalues",
    "ChainIdentification", "identify_chain_stiffness", "identified_robot_stiffness_table",
]
