"""Compiled (numba) Newton iteration of :func:`cpr_sim.energy.statics.newton`.

Per Newton iteration the Python path spent ~15–40 µs of interpreter overhead
(array allocation and per-leg dispatch in ``evaluate``, the scaling in
``_system``, the line search, ``np.linalg.solve``, norms and the flush of
tiny values), comparable to the compiled kernels themselves on the planar
model. :func:`newton_kernel` runs the whole iteration in one compiled call:
assembly through the same :func:`~cpr_sim.energy.kernels.assembly.leg_kernel`
and :func:`~cpr_sim.energy.kernels.assembly.platform_kernel` (same order of
accumulation), the same scaling, dense solve, backtracking line search on
½‖F̃‖² with the same constants, the same stall rule, flush of |v| < 1e-100
and convergence test. It needs homogeneous per-leg data (every leg's index
vector and tables of the same shapes), stacked along a leading leg axis; see
:attr:`cpr_sim.energy.robot.CprModel.stacked_assembly_data`.

Backtracked trial points of the line search are evaluated to first order
only (gradient, constraints and their Jacobian, bitwise the same as at
second order, about a third of the cost), and so is the full step after an
iteration that had to backtrack; the Hessian is assembled at the full step
otherwise and at the point finally accepted. The iterates are the same as
with a second-order evaluation everywhere: only the failing solves beyond a
fold, which backtrack at almost every iteration, get cheaper.

:func:`newton_core` also returns the scaled Jacobian J̃ at the returned
state, which the loop has just assembled: :func:`parameter_tangent` turns it
into the tangent of the solution with respect to the imposed parameters
(motor angles for the FGSP, EE x, y for the IGSP), J̃ X = −∂F̃/∂p, with one
more solve of that matrix and no new evaluation (the flood's predictor,
:mod:`.node`). :func:`tangent_kernel` computes the same matrix from a stored
state (same assembly, same solve: bitwise the same numbers).

Status codes returned are the values of :class:`cpr_sim.energy.statics.Status`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .assembly import leg_kernel, platform_kernel

__all__ = ["assemble_kernel", "newton_kernel", "newton_core", "tangent_kernel", "parameter_tangent"]

_SUCCESS, _MAX_ITERATIONS, _SINGULAR_JACOBIAN, _NON_FINITE = 0, 1, 2, 3
_TINY = 1e-100


@njit(cache=True)
def assemble_order(order, planar, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1,
                   sh, length, snap, snap_f, pidx, mass, com, g, fp, grad, H, phi, dphi, Wz):
    """:func:`assemble_kernel` to ``order`` 1 (H left at zero) or 2; the order-1 gradient, constraints and
    constraint Jacobian are bitwise those of order 2 (the kernels add the second-order terms to H only)."""
    grad[:] = 0.0
    H[:, :] = 0.0
    phi[:] = 0.0
    dphi[:, :] = 0.0
    Wz[:, :] = 0.0
    n_pose = pidx.shape[0]
    pose = np.empty(n_pose)
    for a in range(n_pose):
        pose[a] = z[pidx[a]]
    energy, pp, dpp, Rp, dRp, ddRp = platform_kernel(pose, planar, mass, com, g, fp, pidx, grad, H, Wz, order)
    for j in range(idx.shape[0]):
        e, _, _ = leg_kernel(planar, order, z, lam, idx[j], row0[j], clamped[j], pc[j], d[j], r[j], kdiag[j],
                             rho_g[j], pt0[j], pt1[j], pt2[j], pt3[j], st0[j], st1[j], sh[j], length[j], snap[j],
                             snap_f[j], pp, dpp, Rp, dRp, ddRp, grad, H, phi, dphi)
        energy += e
    if order >= 2:
        n = H.shape[0]
        for i in range(n):
            for k in range(i + 1, n):
                v = 0.5 * (H[i, k] + H[k, i])
                H[i, k] = v
                H[k, i] = v
    return energy


@njit(cache=True)
def assemble_kernel(planar, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh,
                    length, snap, snap_f, pidx, mass, com, g, fp, grad, H, phi, dphi, Wz):
    """Order-2 :func:`~cpr_sim.energy.assembly.evaluate` into the given (overwritten) arrays; returns the energy.

    H is symmetrised in place (½(H + Hᵀ), bitwise the same as the numpy expression).
    """
    return assemble_order(2, planar, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0,
                          st1, sh, length, snap, snap_f, pidx, mass, com, g, fp, grad, H, phi, dphi, Wz)


@njit(cache=True)
def _scaled_system(grad, H, phi, dphi, lam, x0, x1, unknown_z, sz, slam, grad_rows, con_rows, F, J):
    """F̃ and J̃ of :func:`cpr_sim.energy.statics._system` (order 2) into F and J."""
    nx = x1 - x0
    nc = phi.shape[0]
    nu = unknown_z.shape[0]
    gl = grad + dphi.T @ lam
    for i in range(nx):
        F[i] = gl[x0 + i] * grad_rows[x0 + i]
    for i in range(nc):
        F[nx + i] = phi[i] * con_rows[i]
    J[:, :] = 0.0
    for i in range(nx):
        gi = grad_rows[x0 + i]
        for k in range(nu):
            J[i, k] = H[x0 + i, unknown_z[k]] * gi * sz[unknown_z[k]]
        for c in range(nc):
            J[i, nu + c] = dphi[c, x0 + i] * gi * slam[c]
    for c in range(nc):
        cr = con_rows[c]
        for k in range(nu):
            J[nx + c, k] = dphi[c, unknown_z[k]] * cr * sz[unknown_z[k]]


@njit(cache=True)
def _scaled_residual(grad, phi, dphi, lam, x0, x1, grad_rows, con_rows, F):
    """F̃ of :func:`_scaled_system` alone (the same operations: bitwise the same values)."""
    nx = x1 - x0
    nc = phi.shape[0]
    gl = grad + dphi.T @ lam
    for i in range(nx):
        F[i] = gl[x0 + i] * grad_rows[x0 + i]
    for i in range(nc):
        F[nx + i] = phi[i] * con_rows[i]


@njit(cache=True)
def parameter_tangent(H, dphi, J, unknown_z, param, sz, slam, grad_rows, con_rows, x0, x1):
    """d[z; λ]/dp, (n_z + n_c, n_p) in SI, at a solution: J̃ X = −∂F̃/∂p̃ with J̃ the scaled Jacobian there.

    ``param`` are the z indices of the imposed parameters p (their rows are the identity); rows of z that are
    neither unknown nor parameters are zero. ok=False if J̃ is singular.
    """
    n_z = H.shape[0]
    nc = dphi.shape[0]
    nx = x1 - x0
    nu = unknown_z.shape[0]
    n_p = param.shape[0]
    rhs = np.empty((nx + nc, n_p))
    for j in range(n_p):
        pj = param[j]
        for i in range(nx):
            rhs[i, j] = -H[x0 + i, pj] * grad_rows[x0 + i] * sz[pj]
        for c in range(nc):
            rhs[nx + c, j] = -dphi[c, pj] * con_rows[c] * sz[pj]
    out = np.zeros((n_z + nc, n_p))
    try:
        X = np.linalg.solve(J, rhs)
    except Exception:  # noqa: BLE001 - numba raises LinAlgError
        return out, False
    for j in range(n_p):
        pj = param[j]
        out[pj, j] = 1.0
        for k in range(nu):
            out[unknown_z[k], j] = X[k, j] * sz[unknown_z[k]] / sz[pj]
        for c in range(nc):
            out[n_z + c, j] = X[nu + c, j] * slam[c] / sz[pj]
    for i in range(out.shape[0]):
        for j in range(n_p):
            if not np.isfinite(out[i, j]):
                return np.zeros((n_z + nc, n_p)), False
    return out, True


@njit(cache=True)
def _all_finite(v):
    for i in range(v.shape[0]):
        if not np.isfinite(v[i]):
            return False
    return True


@njit(cache=True)
def _max_abs(v):
    m = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i])
        if a > m or a != a:
            m = a
            if a != a:
                return a
    return m


@njit(cache=True)
def _solve(J, rhs):
    """np.linalg.solve(J, rhs); ok=False when LAPACK reports a singular (or non-finite) matrix."""
    try:
        x = np.linalg.solve(J, rhs)
        return x, True
    except Exception:  # noqa: BLE001 - numba raises LinAlgError
        return np.zeros_like(rhs), False


@njit(cache=True)
def newton_core(planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length,
                snap, snap_f, pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1,
                tol, max_iterations, line_search):
    """The Newton iteration (module docstring). Returns (z, λ, status, iterations, history
    (max_iterations + 1,), n_history, energy, grad, H, Φ, ∂Φ/∂z, W_z, J̃); the evaluation and J̃ are those at
    the returned (z, λ) (J̃ is not assembled, and stays zero, for a non-finite starting residual).
    """
    n_z = z0.shape[0]
    nc = lam0.shape[0]
    nx = x1 - x0
    nu = unknown_z.shape[0]
    n_f = nx + nc
    z = z0.copy()
    lam = lam0.copy()
    hist = np.zeros(max_iterations + 1)
    grad = np.zeros(n_z)
    H = np.zeros((n_z, n_z))
    phi = np.zeros(nc)
    dphi = np.zeros((nc, n_z))
    Wz = np.zeros((n_z, 3))
    F = np.zeros(n_f)
    J = np.zeros((n_f, nu + nc))
    grad_t = np.zeros(n_z)
    H_t = np.zeros((n_z, n_z))
    phi_t = np.zeros(nc)
    dphi_t = np.zeros((nc, n_z))
    Wz_t = np.zeros((n_z, 3))
    F_t = np.zeros(n_f)
    J_t = np.zeros((n_f, nu + nc))
    energy = assemble_order(2, planar, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0,
                            st1, sh, length, snap, snap_f, pidx, mass, com, g, fp, grad, H, phi, dphi, Wz)
    _scaled_system(grad, H, phi, dphi, lam, x0, x1, unknown_z, sz, slam, grad_rows, con_rows, F, J)
    r_norm = _max_abs(F)
    nh = 0
    hist[nh] = r_norm
    nh += 1
    if not np.isfinite(r_norm):
        return z, lam, _NON_FINITE, 0, hist, nh, energy, grad, H, phi, dphi, Wz, J
    dz = np.zeros(nu)
    dl = np.zeros(nc)
    backtracked = False
    for it in range(1, max_iterations + 1):
        if r_norm < tol:
            return z, lam, _SUCCESS, it - 1, hist, nh, energy, grad, H, phi, dphi, Wz, J
        step, solved = _solve(J, -F)
        if not solved or not _all_finite(step):
            return z, lam, _SINGULAR_JACOBIAN, it, hist, nh, energy, grad, H, phi, dphi, Wz, J
        for k in range(nu):
            dz[k] = step[k] * sz[unknown_z[k]]
        for c in range(nc):
            dl[c] = step[nu + c] * slam[c]
        t = 1.0
        merit0 = 0.5 * (F @ F)
        while True:
            zt = z.copy()
            for k in range(nu):
                zt[unknown_z[k]] += t * dz[k]
            lt = lam + t * dl
            for i in range(n_z):
                if abs(zt[i]) < _TINY:
                    zt[i] = 0.0
            for c in range(nc):
                if abs(lt[c]) < _TINY:
                    lt[c] = 0.0
            # the full step at second order (it is accepted almost always), unless the last iteration had to
            # backtrack (then this one probably does too: a failing solve); backtracked points at first order
            order = 2 if (t == 1.0 and not backtracked) else 1
            energy_t = assemble_order(order, planar, zt, lt, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1,
                                      pt2, pt3, st0, st1, sh, length, snap, snap_f, pidx, mass, com, g, fp, grad_t,
                                      H_t, phi_t, dphi_t, Wz_t)
            if order == 2:
                _scaled_system(grad_t, H_t, phi_t, dphi_t, lt, x0, x1, unknown_z, sz, slam, grad_rows, con_rows,
                               F_t, J_t)
            else:
                _scaled_residual(grad_t, phi_t, dphi_t, lt, x0, x1, grad_rows, con_rows, F_t)
            ok = _all_finite(F_t)
            if ok and ((not line_search) or 0.5 * (F_t @ F_t) <= (1.0 - 1e-4 * t) * merit0
                       or _max_abs(F_t) < tol):
                break
            t *= 0.5
            if t < 1.0 / 64:
                if not ok:
                    return z, lam, _NON_FINITE, it, hist, nh, energy, grad, H, phi, dphi, Wz, J
                break  # accept a small step; the iteration limit guards the loop
        if t != 1.0 or backtracked:   # the accepted point was evaluated to first order: its Hessian and Jacobian
            energy_t = assemble_order(2, planar, zt, lt, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2,
                                      pt3, st0, st1, sh, length, snap, snap_f, pidx, mass, com, g, fp, grad_t, H_t,
                                      phi_t, dphi_t, Wz_t)
            _scaled_system(grad_t, H_t, phi_t, dphi_t, lt, x0, x1, unknown_z, sz, slam, grad_rows, con_rows, F_t,
                           J_t)
        backtracked = t != 1.0
        z, lam, energy = zt, lt, energy_t
        grad, grad_t = grad_t, grad
        H, H_t = H_t, H
        phi, phi_t = phi_t, phi
        dphi, dphi_t = dphi_t, dphi
        Wz, Wz_t = Wz_t, Wz
        F, F_t = F_t, F
        J, J_t = J_t, J
        r_norm = _max_abs(F)
        hist[nh] = r_norm
        nh += 1
        if nh > 6 and r_norm > 0.5 * hist[nh - 7] and r_norm > tol:
            return z, lam, _MAX_ITERATIONS, it, hist, nh, energy, grad, H, phi, dphi, Wz, J
    if r_norm < tol:
        return z, lam, _SUCCESS, max_iterations, hist, nh, energy, grad, H, phi, dphi, Wz, J
    return z, lam, _MAX_ITERATIONS, max_iterations, hist, nh, energy, grad, H, phi, dphi, Wz, J


@njit(cache=True)
def newton_kernel(planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length,
                  snap, snap_f, pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1,
                  tol, max_iterations, line_search):
    """The Newton iteration of :func:`cpr_sim.energy.statics.newton` in one compiled call.

    Returns (z, λ, status, iterations, history (max_iterations + 1,), n_history,
    energy, grad, H, Φ, ∂Φ/∂z, W_z); the last six are the evaluation at the returned (z, λ).
    """
    (z, lam, st, it, hist, nh, energy, grad, H, phi, dphi, Wz, _) = newton_core(
        planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length, snap, snap_f,
        pidx, mass, com, g, fp, z0, lam0, unknown_z, sz, slam, grad_rows, con_rows, x0, x1, tol, max_iterations,
        line_search)
    return z, lam, st, it, hist, nh, energy, grad, H, phi, dphi, Wz


@njit(cache=True)
def tangent_kernel(planar, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh, length,
                   snap, snap_f, pidx, mass, com, g, fp, z, lam, unknown_z, sz, slam, grad_rows, con_rows, x0, x1,
                   param):
    """:func:`parameter_tangent` at a stored solution (z, λ): the same assembly and solve as at the end of
    :func:`newton_kernel`, so the same numbers. Returns (tangent, ok)."""
    n_z = z.shape[0]
    nc = lam.shape[0]
    nx = x1 - x0
    nu = unknown_z.shape[0]
    grad = np.zeros(n_z)
    H = np.zeros((n_z, n_z))
    phi = np.zeros(nc)
    dphi = np.zeros((nc, n_z))
    Wz = np.zeros((n_z, 3))
    F = np.zeros(nx + nc)
    J = np.zeros((nx + nc, nu + nc))
    assemble_order(2, planar, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g, pt0, pt1, pt2, pt3, st0, st1, sh,
                   length, snap, snap_f, pidx, mass, com, g, fp, grad, H, phi, dphi, Wz)
    _scaled_system(grad, H, phi, dphi, lam, x0, x1, unknown_z, sz, slam, grad_rows, con_rows, F, J)
    return parameter_tangent(H, dphi, J, unknown_z, param, sz, slam, grad_rows, con_rows, x0, x1)
