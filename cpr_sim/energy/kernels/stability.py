"""Compiled per-node linearisation measures (the part of :func:`~cpr_sim.energy.stability.analyse` a flood needs).

:func:`measures_kernel` computes, from one evaluation at an equilibrium,
exactly the quantities :func:`~cpr_sim.energy.stability.analyse` defines
(same scaling, same null-space basis Z from the SVD of Φ_x, same matrices
T1 = [A U], T2 = [P U]) in one numba call: the H_r eigenvalues, the inverse
condition numbers of T1, T2 and U, the oriented signs of det T1 and det T2,
and the out-of-plane share of the lowest H_r mode. It skips what floods
never use (J, C, T2's null vector and the matrices themselves) and the ~40
small NumPy calls of the reference.

Inverse condition numbers come from the eigenvalues of MᵀM (σ² of M)
instead of an SVD: 31 µs instead of 97 µs for 30 × 30 in numba. The price is
an absolute error of ~√(n ε) ≈ 5e-8 in σ_min/σ_max, i.e. a relative error
below 1e-6 for every value above 1e-5 (the paper's threshold); a Type-1
crossing located by regula falsi on sign·(1/cond) then moves by < 1e-4 of a
grid step. Agreement with ``analyse`` is tested.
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
def measures_kernel(hessian, constraint_jacobian, zs, con_rows, energy_scale, x0, x1, a0, a1, d0, d1, p0, p1,
                    oop_mask):
    """Returns (eigenvalues of H_r ascending, ic_T1, ic_T2, ic_U, sign_T1, sign_T2, oop).

    ``hessian`` (n_z, n_z) and ``constraint_jacobian`` (n_c, n_z) are SI
    (:class:`~cpr_sim.energy.assembly.Evaluation`); ``zs``, ``con_rows`` the
    solver scales; ``oop_mask`` (n_x,) marks out-of-plane coordinates of x
    (all False for a planar model, then ``oop`` is 0).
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
    Hx_all = np.ascontiguousarray(Hs[x0:x1, :])
    top = Z.T @ Hx_all                                   # (n_x - rank, n_z)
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
    ic1 = _inverse_condition(T1)
    ic2 = _inverse_condition(T2)
    icu = _inverse_condition(U)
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
