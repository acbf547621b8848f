"""Compiled per-node linearisation measures (the part of :func:`~cpr_sim.energy.stability.analyse` a flood needs).

:func:`measures_kernel` computes, from one evaluation at an equilibrium,
exactly the quantities :func:`~cpr_sim.energy.stability.analyse` defines
(same scaling, same null-space basis Z from the SVD of Φ_x, same matrices
T1 = [A U], T2 = [P U]) in one numba call: the H_r eigenvalues, the
singularity measures (inverse condition numbers of T1, T2 and U in the
stiffness-scaled coordinates of :func:`~cpr_sim.energy.stability.measure_scales`:
the congruence by the ratio of the two scales, Z mapped and
re-orthonormalised, by a Cholesky factor here and a QR factorisation in the
numpy twin: the same matrix), the oriented
signs of det T1 and det T2 (solver scaling) and the out-of-plane share of
the lowest H_r mode. It skips what floods never use (J, C, T2's null vector
and the matrices themselves) and the ~40 small NumPy calls of the reference.

Inverse condition numbers come from the eigenvalues of MᵀM (σ² of M)
instead of an SVD: 31 µs instead of 97 µs for 30 × 30 in numba. The price is
the accuracy of a small σ² next to a large one: measured against the SVD of
``analyse`` on ~1500 states across T1a, TL and the stretched line, the
absolute difference stays below 1.2e-9 (relative below 1e-6 for every value
above the paper's threshold 1e-5); values below ~1e-8 carry no digits and
may come out as exactly 0, which the regula falsi of the maps takes as the
root it is (:mod:`cpr_sim.maps.boundaries`). Agreement with ``analyse`` is
tested.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _inverse_condition(M):
    """σ_min/σ_max of M (rows >= columns) from the eigenvalues of MᵀM (module docstring for the accuracy)."""
    if M.shape[0] < M.shape[1] or M.shape[1] == 0:
        return 0.0
    lam = np.linalg.eigvalsh(M.T @ M)
    if lam[-1] <= 0.0:
        return 0.0
    return np.sqrt(max(lam[0], 0.0) / lam[-1])


@njit(cache=True)
def _sign_det(M):
    sign, _ = np.linalg.slogdet(M)
    return sign


@njit(cache=True)
def _t_matrices(top, Gs, nzb, a0, a1, d0, d1, p0, p1):
    """T1 = [A U], T2 = [P U], U from the projected x-rows ``top`` (nzb, n_z) and the closure rows ``Gs``."""
    nc = Gs.shape[0]
    n_a, n_d, n_p = a1 - a0, d1 - d0, p1 - p0
    rows = nzb + nc
    T1 = np.empty((rows, n_a + n_d))
    T2 = np.empty((rows, n_p + n_d))
    U = np.empty((rows, n_d))
    for r in range(rows):
        src = top[r] if r < nzb else Gs[r - nzb]
        for c in range(n_a):
            T1[r, c] = src[a0 + c]
        for c in range(n_p):
            T2[r, c] = src[p0 + c]
        for c in range(n_d):
            v = src[d0 + c]
            T1[r, n_a + c] = v
            T2[r, n_p + c] = v
            U[r, c] = v
    return T1, T2, U


@njit(cache=True)
def _measure_ratio(hessian, zs, energy_scale, material, e0, e1):
    """Ratio of the measure scales to the solver scales, (n_z,) (:func:`~cpr_sim.energy.stability.measure_scales`)."""
    r = np.ones(hessian.shape[0])
    for i in range(e0, e1):
        k = max(material[i - e0], abs(hessian[i, i]))
        r[i] = np.sqrt(energy_scale / k) / zs[i]
    return r


@njit(cache=True)
def _measures(top, Gs, Z, r, x0, x1, a0, a1, d0, d1, p0, p1):
    """(ic_T1, ic_T2, ic_U) of T1, T2, U in the stiffness-scaled coordinates (congruence by ``r``).

    ``top`` = Zᵀ Hs[x, :] in the solver scaling. In the scaled coordinates the null space of Φ_x is spanned
    by Zm = diag(1/r_x) Z; with Zmᵀ Zm = L Lᵀ (Cholesky) its orthonormal basis is Zm L⁻ᵀ, whose projection
    of the scaled x-rows is L⁻¹ · top · diag(r) (the same matrix as the numpy twin's QR route, without
    forming the scaled Hessian).
    """
    n_z = top.shape[1]
    nc = Gs.shape[0]
    nx, nzb = x1 - x0, Z.shape[1]
    Gm = np.empty((nc, n_z))
    for i in range(nc):
        for j in range(n_z):
            Gm[i, j] = Gs[i, j] * r[j]
    tm = np.empty((nzb, n_z))
    for i in range(nzb):
        for j in range(n_z):
            tm[i, j] = top[i, j] * r[j]
    if nzb > 0:
        Zm = np.empty((nx, nzb))
        for i in range(nx):
            for c in range(nzb):
                Zm[i, c] = Z[i, c] / r[x0 + i]
        L = np.linalg.cholesky(Zm.T @ Zm)
        for i in range(nzb):                 # forward substitution: tm <- L⁻¹ tm
            for k in range(i):
                for j in range(n_z):
                    tm[i, j] -= L[i, k] * tm[k, j]
            for j in range(n_z):
                tm[i, j] /= L[i, i]
    T1, T2, U = _t_matrices(tm, Gm, nzb, a0, a1, d0, d1, p0, p1)
    return _inverse_condition(T1), _inverse_condition(T2), _inverse_condition(U)


@njit(cache=True)
def leg_strains_kernel(z, curvature_tables, leg_starts, planar, radii):
    """r · max_s |bending curvature| of every leg, (n_legs,) (:func:`~cpr_sim.energy.rod.max_bending_curvature`).

    ``curvature_tables`` (n_legs, samples, N_f): the mode values at the sample points; leg j's q_e starts at
    z[leg_starts[j]] (in-plane block, then for a spatial rod the second block u_2). The same products
    (φ @ q, a BLAS matrix-vector product) and ``hypot`` as the numpy function: the same numbers.
    """
    n_legs, _, n = curvature_tables.shape
    out = np.empty(n_legs)
    for j in range(n_legs):
        s0 = leg_starts[j]
        phi = curvature_tables[j]
        u3 = phi @ np.ascontiguousarray(z[s0:s0 + n])
        if planar:
            u2 = np.zeros_like(u3)
        else:
            u2 = phi @ np.ascontiguousarray(z[s0 + n:s0 + 2 * n])
        out[j] = radii[j] * np.max(np.hypot(u2, u3))
    return out


@njit(cache=True)
def measures_kernel(hessian, constraint_jacobian, zs, con_rows, energy_scale, x0, x1, a0, a1, d0, d1, p0, p1,
                    oop_mask, material, e1):
    """Returns (eigenvalues of H_r ascending, ic_T1, ic_T2, ic_U, sign_T1, sign_T2, oop).

    ``hessian`` (n_z, n_z) and ``constraint_jacobian`` (n_c, n_z) are SI
    (:class:`~cpr_sim.energy.assembly.Evaluation`); ``zs``, ``con_rows`` the
    solver scales; ``oop_mask`` (n_x,) marks out-of-plane coordinates of x
    (all False for a planar model, then ``oop`` is 0); ``material`` (n_e,)
    the material stiffness of the strain coordinates z[d0:e1].
    """
    n_z = hessian.shape[0]
    nc = constraint_jacobian.shape[0]
    nx = x1 - x0
    Hs = np.empty((n_z, n_z))
    for i in range(n_z):
        for j in range(n_z):
            Hs[i, j] = hessian[i, j] * zs[i] * zs[j] / energy_scale
    Gs = np.empty((nc, n_z))
    for i in range(nc):
        for j in range(n_z):
            Gs[i, j] = constraint_jacobian[i, j] * con_rows[i] * zs[j]
    Phi_x = np.ascontiguousarray(Gs[:, x0:x1])
    _, s, Vt = np.linalg.svd(Phi_x, full_matrices=True)
    rank = 0
    for v in s:
        if v > s[0] * 1e-12:
            rank += 1
    nzb = nx - rank
    Z = np.ascontiguousarray(Vt[rank:, :].T)            # (n_x, n_x - rank)
    Hxx = np.ascontiguousarray(Hs[x0:x1, x0:x1])
    H_r = Z.T @ Hxx @ Z
    H_r = 0.5 * (H_r + H_r.T)
    spatial = False
    for i in range(nx):
        spatial = spatial or oop_mask[i]
    if spatial:
        w, V = np.linalg.eigh(H_r)
    else:
        w = np.linalg.eigvalsh(H_r)
        V = np.zeros((0, 0))
    top = Z.T @ np.ascontiguousarray(Hs[x0:x1, :])      # (n_x - rank, n_z)
    T1, T2, _ = _t_matrices(top, Gs, nzb, a0, a1, d0, d1, p0, p1)
    r = _measure_ratio(hessian, zs, energy_scale, material, d0, e1)
    ic1, ic2, icu = _measures(top, Gs, Z, r, x0, x1, a0, a1, d0, d1, p0, p1)
    ZL = np.empty((nx, nzb + nc))
    for i in range(nx):
        for c in range(nzb):
            ZL[i, c] = Z[i, c]
        for c in range(nc):
            ZL[i, nzb + c] = Phi_x[c, i]
    sZL = _sign_det(ZL) if ZL.shape[0] == ZL.shape[1] else 0.0
    sT1 = _sign_det(T1) * sZL if T1.shape[0] == T1.shape[1] else 0.0
    sT2 = _sign_det(T2) * sZL if T2.shape[0] == T2.shape[1] else 0.0
    oop = 0.0
    if spatial and w.size > 0:
        mode = Z @ np.ascontiguousarray(V[:, 0])
        num = 0.0
        den = 0.0
        for i in range(nx):
            den += mode[i] ** 2
            if oop_mask[i]:
                num += mode[i] ** 2
        oop = np.sqrt(num) / max(np.sqrt(den), 1e-300)
    return w, ic1, ic2, icu, sT1, sT2, oop
