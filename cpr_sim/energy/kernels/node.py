"""One flood node in one compiled call: Newton, the tangent of the solution, the stability and singularity measures.

A flooded map solves tens of thousands of nodes, each a warm-started Newton
solve followed by the per-node linearisation. Done as separate calls from
Python (the solver, an :class:`~cpr_sim.energy.statics.Equilibrium`, then
:func:`~cpr_sim.energy.stability.measures` with its own argument checks and
strain loop) the glue cost ~0.1–0.2 ms per node against ~0.5 ms of compiled
work. :func:`measured_newton_kernel` runs

* :func:`~cpr_sim.energy.kernels.newton.newton_core` (the same iterates as
  :func:`~cpr_sim.energy.kernels.newton.newton_kernel`),
* on success, :func:`~cpr_sim.energy.kernels.newton.parameter_tangent` from
  the Jacobian Newton has just assembled at the solution (one more solve of
  that matrix, no new evaluation): the flood's predictor for the next nodes,
* :func:`~cpr_sim.energy.kernels.stability.measures_kernel` and
  :func:`~cpr_sim.energy.kernels.stability.leg_strains_kernel` on the
  solver's last evaluation (the same numbers as
  :func:`~cpr_sim.energy.stability.measures` of the returned equilibrium).

A linearisation that fails (a LAPACK error, non-finite values) is reported
as ``analysis_ok = False``, as :func:`~cpr_sim.maps.flood.node_values` does.
:func:`flood_node_kernel` adds what the flood stores of a node (its row of
:data:`~cpr_sim.maps.flood.VALUE_FIELDS`, its stop reason) and the shape
change from the neighbour it started from (the branch guard).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .newton import newton_core, parameter_tangent
from .stability import leg_strains_kernel, measures_kernel

__all__ = ["measured_newton_kernel", "flood_node_kernel", "N_VALUES"]

_SUCCESS = 0
#: length of the value row of :func:`flood_node_kernel` (the order of cpr_sim.maps.flood.VALUE_FIELDS)
N_VALUES = 14
_EXPANDED, _STRAIN_LIMIT, _ANALYSIS_FAILED = 1, 4, 5     # cpr_sim.maps.flood.StopReason


@njit(cache=True)
def _linearise(H, dphi, z, sz, con_rows, energy_scale, x0, x1, a0, a1, d0, d1, p0, p1, oop_mask, material, e1,
               curvature_tables, leg_starts, planar, radii):
    """(ok, eigenvalues, ic1, ic2, icu, s1, s2, oop, max_strain); ok=False where the linearisation fails."""
    empty = np.zeros(0)
    try:
        w, ic1, ic2, icu, s1, s2, oop = measures_kernel(H, dphi, sz, con_rows, energy_scale, x0, x1, a0, a1, d0, d1,
                                                        p0, p1, oop_mask, material, e1)
    except Exception:  # noqa: BLE001 - numba raises LinAlgError
        return False, empty, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ok = np.isfinite(ic1) and np.isfinite(ic2)
    for v in w:
        ok = ok and np.isfinite(v)
    strains = leg_strains_kernel(z, curvature_tables, leg_starts, planar, radii)
    max_strain = 0.0
    for v in strains:
        max_strain = max(max_strain, v)
    return ok, w, ic1, ic2, icu, s1, s2, oop, max_strain


@njit(cache=True)
def measured_newton_kernel(planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh,
                           length, snap, snap_f, pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows,
                           con_rows, x0, x1, tol, max_iterations, line_search, param, energy_scale, a0, a1, d0, d1,
                           p0, p1, oop_mask, material, e1, curvature_tables, leg_starts, radii):
    """Newton from (z0, λ0), then (on success) the tangent and the measures at the solution.

    Returns (z, λ, status, iterations, tangent (n_z + n_c, n_p), tangent_ok, analysis_ok, eigenvalues of H_r
    (ascending), ic_T1, ic_T2, ic_U, sign_T1, sign_T2, oop, max_strain). After a failed solve the tangent
    is zero and the measures are empty (analysis_ok False).
    """
    (z, lam, st, it, hist, nh, energy, grad, H, phi, dphi, Wz, J) = newton_core(
        planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length, snap, snap_f,
        pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1, tol, max_iterations,
        line_search)
    n_p = param.shape[0]
    if st != _SUCCESS:
        return (z, lam, st, it, np.zeros((z.shape[0] + lam.shape[0], n_p)), False, False, np.zeros(0), 0.0, 0.0,
                0.0, 0.0, 0.0, 0.0, 0.0)
    tangent, tangent_ok = parameter_tangent(H, dphi, J, unknown_z, param, sz, slam, grad_rows, con_rows, x0, x1)
    ok, w, ic1, ic2, icu, s1, s2, oop, max_strain = _linearise(
        H, dphi, z, sz, con_rows, energy_scale, x0, x1, a0, a1, d0, d1, p0, p1, oop_mask, material, e1,
        curvature_tables, leg_starts, planar, radii)
    return z, lam, st, it, tangent, tangent_ok, ok, w, ic1, ic2, icu, s1, s2, oop, max_strain


@njit(cache=True)
def flood_node_kernel(planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length,
                      snap, snap_f, pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1,
                      tol, max_iterations, line_search, param, energy_scale, a0, a1, d0, d1, p0, p1, oop_mask,
                      material, e1, curvature_tables, leg_starts, radii, strain_limit, js, z_ref, inv_scale):
    """:func:`measured_newton_kernel`, then the flood's record of the node.

    Returns (z, λ, status, tangent (n_z + n_c, n_p), tangent_ok, row (N_VALUES,), reason, jump, plain).
    ``row`` holds, in the order of :data:`cpr_sim.maps.flood.VALUE_FIELDS`: stable, lowest eigenvalue, number
    of negative eigenvalues, 1/cond T1, T2, U, sign T1, T2, max strain, out-of-plane share, the other space's
    coordinates (``js``: EE x, y; else the motor angles), EE z, iterations; NaN / −1 / 0 (the fields' fill
    values) for what a failed linearisation does not give. ``reason``: expanded (1), strain limit (4) or
    analysis failed (5). ``jump``: max |Δz_d| · inv_scale_d from ``z_ref`` (the shape change of the branch
    guard); ``plain`` False when the motors moved by more than π, where the caller must compare the unwound
    configurations instead (:func:`cpr_sim.maps.flood_state._jump`).
    """
    (z, lam, st, it, tangent, tangent_ok, ok, w, ic1, ic2, icu, s1, s2, oop, max_strain) = measured_newton_kernel(
        planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length, snap, snap_f,
        pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1, tol, max_iterations,
        line_search, param, energy_scale, a0, a1, d0, d1, p0, p1, oop_mask, material, e1, curvature_tables,
        leg_starts, radii)
    row = np.empty(N_VALUES)
    row[0] = 0.0
    row[1] = np.nan
    row[2] = -1.0
    row[3] = np.nan
    row[4] = np.nan
    row[5] = np.nan
    row[6] = 0.0
    row[7] = 0.0
    row[8] = np.nan
    row[9] = np.nan
    if js:
        row[10] = z[pidx[0]]
        row[11] = z[pidx[1]]
    else:
        row[10] = z[0]
        row[11] = z[1]
    row[12] = 0.0 if planar else z[pidx[2]]
    row[13] = it
    reason = _ANALYSIS_FAILED
    if st == _SUCCESS and ok:
        n_neg = 0
        for v in w:
            if v < 0.0:
                n_neg += 1
        row[0] = 1.0 if (w.shape[0] == 0 or w[0] > 0.0) else 0.0
        row[1] = w[0] if w.shape[0] else np.nan
        row[2] = n_neg
        row[3] = ic1
        row[4] = ic2
        row[5] = icu
        row[6] = s1
        row[7] = s2
        row[8] = max_strain
        row[9] = oop
        reason = _EXPANDED if max_strain <= strain_limit else _STRAIN_LIMIT
    jump = 0.0
    n_a = a1 - a0
    plain = abs(z[0] - z_ref[0]) <= np.pi and abs(z[n_a - 1] - z_ref[n_a - 1]) <= np.pi
    for i in range(d0, d1):
        jump = max(jump, abs((z[i] - z_ref[i]) * inv_scale[i]))
    return z, lam, st, tangent, tangent_ok, row, reason, jump, plain
