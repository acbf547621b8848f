"""Compiled (numba) kernels of :mod:`cpr_sim.energy.assembly`.

The numpy assembly spends most of its time in interpreter overhead (dozens
of small einsum/ix_ calls per evaluation; profile in ``benchmarks/NOTES.md``).
These kernels do the same algebra with loops and scatter straight into the
global arrays. The numpy version
stays as :func:`cpr_sim.energy.assembly.evaluate_reference`; a test checks
that both agree to round-off, and the finite-difference tests check both.

Index conventions: a leg's local variables are w = [q_e (n_e), q_a, pose
(n_pose)], mapped to global ``z`` indices by ``idx`` (nw,).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .cache import invalidate_if_changed
from .planar import planar_kernel
from .spatial import spatial_kernel

invalidate_if_changed()  # before any cached kernel of this module is loaded

__all__ = ["platform_rotation_kernel", "leg_kernel", "platform_kernel"]


@njit(cache=True)
def _axis_rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    R = np.eye(3)
    H = np.zeros((3, 3))
    if axis == 0:
        R[1, 1], R[1, 2], R[2, 1], R[2, 2] = c, -s, s, c
        H[1, 2], H[2, 1] = -1.0, 1.0
    elif axis == 1:
        R[0, 0], R[0, 2], R[2, 0], R[2, 2] = c, s, -s, c
        H[0, 2], H[2, 0] = 1.0, -1.0
    else:
        R[0, 0], R[0, 1], R[1, 0], R[1, 1] = c, -s, s, c
        H[0, 1], H[1, 0] = -1.0, 1.0
    return R, H


@njit(cache=True)
def platform_rotation_kernel(angles, planar):
    """R_p = Rz(φ) [Ry(β) Rx(γ)] with dR (3,3,k) and ddR (3,3,k,k) w.r.t. the k angles."""
    k = angles.shape[0]
    facs = np.empty((k, 3, 3))
    d1 = np.empty((k, 3, 3))
    d2 = np.empty((k, 3, 3))
    axes = (2, 1, 0)
    for i in range(k):
        R, H = _axis_rot(axes[i], angles[i])
        facs[i] = R
        d1[i] = H @ R
        d2[i] = H @ (H @ R)
    R = facs[0].copy()
    for i in range(1, k):
        R = R @ facs[i]
    dR = np.zeros((3, 3, k))
    ddR = np.zeros((3, 3, k, k))
    for a in range(k):
        for b in range(a, k):
            P = np.eye(3)
            for i in range(k):
                if a == b and i == a:
                    P = P @ d2[i]
                elif i == a or i == b:
                    P = P @ d1[i]
                else:
                    P = P @ facs[i]
            ddR[:, :, a, b] = P
            ddR[:, :, b, a] = P
        P = np.eye(3)
        for i in range(k):
            P = P @ (d1[i] if i == a else facs[i])
        dR[:, :, a] = P
    return R, dR, ddR


@njit(cache=True)
def platform_kernel(pose, planar, mass, com, g, fp, pidx, grad, H, Wz, order):
    """Platform rotation/position derivatives and the platform energy (scattered into grad, H, Wz).

    Returns (energy, pp (3,), dpp (3,np), Rp, dRp (3,3,np), ddRp (3,3,np,np)) in pose space.
    """
    n_pose = pose.shape[0]
    n_pos = 2 if planar else 3
    Rp, dRa, ddRa = platform_rotation_kernel(pose[n_pos:], planar)
    dRp = np.zeros((3, 3, n_pose))
    ddRp = np.zeros((3, 3, n_pose, n_pose))
    na = n_pose - n_pos
    for a in range(na):
        dRp[:, :, n_pos + a] = dRa[:, :, a]
        for b in range(na):
            ddRp[:, :, n_pos + a, n_pos + b] = ddRa[:, :, a, b]
    pp = np.zeros(3)
    dpp = np.zeros((3, n_pose))
    for i in range(n_pos):
        pp[i] = pose[i]
        dpp[i, i] = 1.0
    pG = pp + Rp @ com
    energy = 0.0
    for i in range(3):
        energy -= mass * g[i] * pG[i] + fp[i] * pp[i]
    for a in range(n_pose):
        s = 0.0
        for i in range(3):
            dpg = dpp[i, a]
            for j in range(3):
                dpg += dRp[i, j, a] * com[j]
            s -= mass * g[i] * dpg + fp[i] * dpp[i, a]
        grad[pidx[a]] += s
        for i in range(3):
            Wz[pidx[a], i] = -dpp[i, a]
        if order >= 2:
            for b in range(n_pose):
                h = 0.0
                for i in range(3):
                    for j in range(3):
                        h -= mass * g[i] * ddRp[i, j, a, b] * com[j]
                H[pidx[a], pidx[b]] += h
    return energy, pp, dpp, Rp, dRp, ddRp


@njit(cache=True)
def _add_row(row, val, gr, hs, idx, lam, phi, dphi, H, order):
    nw = idx.shape[0]
    phi[row] = val
    for k in range(nw):
        dphi[row, idx[k]] += gr[k]
    if order >= 2 and lam[row] != 0.0:
        lr = lam[row]
        for k in range(nw):
            for l in range(nw):
                H[idx[k], idx[l]] += lr * hs[k, l]


@njit(cache=True)
def _m_entry(i, j, Rp, Rt, dRt, ddRt, dRp, ddRp, nv, n_pose, order):
    """M_ij = (R_pᵀ R_tip)_ij with gradient (nw,) and Hessian (nw, nw) over w = [v, pose]."""
    nw = nv + n_pose
    val = 0.0
    for m in range(3):
        val += Rp[m, i] * Rt[m, j]
    gr = np.zeros(nw)
    hs = np.zeros((nw, nw))
    for k in range(nv):
        s = 0.0
        for m in range(3):
            s += Rp[m, i] * dRt[m, j, k]
        gr[k] = s
    for a in range(n_pose):
        s = 0.0
        for m in range(3):
            s += dRp[m, i, a] * Rt[m, j]
        gr[nv + a] = s
    if order >= 2:
        for k in range(nv):
            for l in range(k, nv):
                s = 0.0
                for m in range(3):
                    s += Rp[m, i] * ddRt[m, j, k, l]
                hs[k, l] = s
                hs[l, k] = s
            for a in range(n_pose):
                s = 0.0
                for m in range(3):
                    s += dRp[m, i, a] * dRt[m, j, k]
                hs[k, nv + a] = s
                hs[nv + a, k] = s
        for a in range(n_pose):
            for b in range(n_pose):
                s = 0.0
                for m in range(3):
                    s += ddRp[m, i, a, b] * Rt[m, j]
                hs[nv + a, nv + b] = s
    return val, gr, hs


@njit(cache=True)
def leg_kernel(planar, order, z, lam, idx, row0, clamped, pc, d, r, kdiag, rho_g,
               ptab0, ptab1, ptab2, ptab3, stab0, stab1, sh, length, snap, snap_f,
               pp, dpp, Rp, dRp, ddRp, grad, H, phi, dphi):
    """One leg: elastic, gravity and point-force energy and its closure rows, scattered into the global arrays.

    ``idx`` = global indices of w = [q_e, q_a, pose]; ``row0`` its first constraint row.
    ``ptab*`` are the planar quadrature tables, ``stab*`` and ``sh`` = [step
    lengths; step starts] (2, steps) the spatial ones (the unused set may be
    dummies). ``snap`` (K,) are the kernel indices of the point forces
    ``snap_f`` (K, 3) (dead loads, energy −Σ F_kᵀ p(s_k)). Returns (energy,
    tip_position, tip_rotation).
    """
    n_pose = dpp.shape[1]
    nw = idx.shape[0]
    nv = nw - n_pose
    ne = nv - 1
    q = np.empty(ne)
    for k in range(ne):
        q[k] = z[idx[k]]
    qa = z[idx[ne]]
    c, s = math.cos(qa), math.sin(qa)
    p0 = np.array([c * pc[0] - s * pc[1], s * pc[0] + c * pc[1], pc[2]])
    if planar:
        p_tip, Rt, dp, tw, ddp, ddRt, pint, dpint, ddpint, ps, dps, ddps = planar_kernel(
            q, qa, p0, ptab0, ptab1, ptab2, ptab3, length, max(order, 1), snap)
    else:
        R0 = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        p_tip, Rt, dp, tw, ddp, ddRt, pint, dpint, ddpint, ps, dps, ddps = spatial_kernel(
            q, stab0, stab1, sh[0], sh[1], R0, p0, length, max(order, 1), snap)
    # -- energy: elastic (diagonal) + distributed gravity over v = [q_e, q_a]
    energy = 0.0
    for k in range(ne):
        energy += 0.5 * kdiag[k] * q[k] * q[k]
        grad[idx[k]] += kdiag[k] * q[k]
        if order >= 2:
            H[idx[k], idx[k]] += kdiag[k]
    for i in range(3):
        energy += rho_g[i] * pint[i]
    for k in range(nv):
        sg = 0.0
        for i in range(3):
            sg += rho_g[i] * dpint[i, k]
        grad[idx[k]] += sg
        if order >= 2:
            for l in range(nv):
                sh2 = 0.0
                for i in range(3):
                    sh2 += rho_g[i] * ddpint[i, k, l]
                H[idx[k], idx[l]] += sh2
    # -- point forces (dead loads): −Σ F_kᵀ p(s_k)
    for m in range(snap.shape[0]):
        for i in range(3):
            f = snap_f[m, i]
            if f == 0.0:
                continue
            energy -= f * ps[m, i]
            for k in range(nv):
                grad[idx[k]] -= f * dps[m, i, k]
                if order >= 2:
                    for l in range(nv):
                        H[idx[k], idx[l]] -= f * ddps[m, i, k, l]
    # -- dR_tip/dv_k = hat(w_k) R_tip
    dRt = np.zeros((3, 3, nv))
    for k in range(nv):
        w0, w1, w2 = tw[0, k], tw[1, k], tw[2, k]
        for j in range(3):
            dRt[0, j, k] = -w2 * Rt[1, j] + w1 * Rt[2, j]
            dRt[1, j, k] = w2 * Rt[0, j] - w0 * Rt[2, j]
            dRt[2, j, k] = -w1 * Rt[0, j] + w0 * Rt[1, j]
    n_pos = 2 if planar else 3
    row = row0
    # -- position rows: a - b, a = p_tip + R_tip d, b = p_p + R_p r
    for i in range(n_pos):
        val = p_tip[i] - pp[i]
        for j in range(3):
            val += Rt[i, j] * d[j] - Rp[i, j] * r[j]
        gr = np.zeros(nw)
        hs = np.zeros((nw, nw))
        for k in range(nv):
            v = dp[i, k]
            for j in range(3):
                v += dRt[i, j, k] * d[j]
            gr[k] = v
        for a in range(n_pose):
            v = dpp[i, a]
            for j in range(3):
                v += dRp[i, j, a] * r[j]
            gr[nv + a] = -v
        if order >= 2:
            for k in range(nv):
                for l in range(nv):
                    v = ddp[i, k, l]
                    for j in range(3):
                        v += ddRt[i, j, k, l] * d[j]
                    hs[k, l] = v
            for a in range(n_pose):
                for b in range(n_pose):
                    v = 0.0
                    for j in range(3):
                        v += ddRp[i, j, a, b] * r[j]
                    hs[nv + a, nv + b] = -v
        _add_row(row, val, gr, hs, idx, lam, phi, dphi, H, order)
        row += 1
    # -- orientation rows
    if planar:
        if clamped:
            m00 = Rp[0, 0] * Rt[0, 0] + Rp[1, 0] * Rt[1, 0] + Rp[2, 0] * Rt[2, 0]
            m10 = Rp[0, 1] * Rt[0, 0] + Rp[1, 1] * Rt[1, 0] + Rp[2, 1] * Rt[2, 0]
            gr = np.zeros(nw)
            for k in range(nv):
                gr[k] = tw[2, k]
            gr[nv + 2] = -1.0
            _add_row(row, math.atan2(m10, m00), gr, np.zeros((nw, nw)), idx, lam, phi, dphi, H, order)
            row += 1
    else:
        if clamped:
            pairs = ((2, 1, 1, 2), (0, 2, 2, 0), (1, 0, 0, 1))
            for t in range(3):
                i1, j1, i2, j2 = pairs[t]
                v1, g1, h1 = _m_entry(i1, j1, Rp, Rt, dRt, ddRt, dRp, ddRp, nv, n_pose, order)
                v2, g2, h2 = _m_entry(i2, j2, Rp, Rt, dRt, ddRt, dRp, ddRp, nv, n_pose, order)
                _add_row(row, 0.5 * (v1 - v2), 0.5 * (g1 - g2), 0.5 * (h1 - h2), idx, lam, phi, dphi, H, order)
                row += 1
        else:
            for t in range(2):
                v1, g1, h1 = _m_entry(t, 2, Rp, Rt, dRt, ddRt, dRp, ddRp, nv, n_pose, order)
                _add_row(row, v1, g1, h1, idx, lam, phi, dphi, H, order)
                row += 1
    return energy, p_tip, Rt
