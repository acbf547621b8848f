"""Planar rod kinematics with exact first and second derivatives (numba kernel).

The tangent angle is a polynomial in s,

    θ(s) = θ_0 + Σ_k q_k Ψ_k(s),   Ψ_k = ∫_0^s φ_k  (exact, see ``basis``),

with θ_0 = q_a + θ_clamp.  Positions use composite Gauss–Legendre quadrature
of t(s) = (cos θ, sin θ, 0):

    p(L)      = p_0 + Σ_m w_m t(s_m),
    ∫_0^L p ds = L p_0 + Σ_m w_m (L − s_m) t(s_m).

Because θ is linear in v = [q_e, q_a] with gradient G(s) = [Ψ(s), 1], the
derivatives of the discrete sums are closed form: ∂t/∂v_k = G_k n with
n = e_z × t, ∂²t/∂v_k∂v_l = −G_k G_l t.  They are therefore the *exact*
derivatives of the discrete scheme.

Positions at interior arc lengths (for point loads) are partial sums of the
same quadrature: the node tables are built (``rod.planar_tables``) so that
every such arc length s_k ends a quadrature interval, and ``snap[k]`` is the
index of its last node, so p(s_k) = p_0 + Σ_{m ≤ snap[k]} w_m t(s_m) with the
same exact derivatives.

Shapes: q (N,), psi_nodes (M, N), weights (M,), lever (M,) = L − s_m,
psi_tip (N,), snap (K,) ascending node indices; n = N + 1 variables.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["planar_kernel"]


@njit(cache=True)
def planar_kernel(q, theta0, p0, psi_nodes, weights, lever, psi_tip, length, order, snap):
    """Return (p_tip, R_tip, dp, twist, ddp, ddR, pint, dpint, ddpint, ps, dps, ddps).

    ``order`` 0, 1 or 2 selects how many derivative levels are filled (the
    arrays are always allocated; unfilled ones are zero). ``ps`` (K, 3),
    ``dps`` (K, 3, n), ``ddps`` (K, 3, n, n) are the positions p(s_k) after
    the nodes ``snap`` (K,) (ascending) and their derivatives.
    """
    nq = q.shape[0]
    n = nq + 1
    m_nodes = weights.shape[0]
    p_tip = p0.copy()
    pint = length * p0
    dp = np.zeros((3, n))
    ddp = np.zeros((3, n, n))
    dpint = np.zeros((3, n))
    ddpint = np.zeros((3, n, n))
    twist = np.zeros((3, n))
    ddR = np.zeros((3, 3, n, n))
    # q_a rotates the clamp position about z through the origin
    dp0x, dp0y = -p0[1], p0[0]
    if order >= 1:
        dp[0, nq] = dp0x
        dp[1, nq] = dp0y
        dpint[0, nq] = length * dp0x
        dpint[1, nq] = length * dp0y
    if order >= 2:
        ddp[0, nq, nq] = -p0[0]
        ddp[1, nq, nq] = -p0[1]
        ddpint[0, nq, nq] = -length * p0[0]
        ddpint[1, nq, nq] = -length * p0[1]
    n_snap = snap.shape[0]
    ps = np.zeros((n_snap, 3))
    dps = np.zeros((n_snap, 3, n))
    ddps = np.zeros((n_snap, 3, n, n))
    ptr = 0
    g = np.empty(n)
    for m in range(m_nodes):
        th = theta0
        for k in range(nq):
            th += q[k] * psi_nodes[m, k]
        c = np.cos(th)
        s = np.sin(th)
        w = weights[m]
        wl = w * lever[m]
        p_tip[0] += w * c
        p_tip[1] += w * s
        pint[0] += wl * c
        pint[1] += wl * s
        if order >= 1:
            for k in range(nq):
                g[k] = psi_nodes[m, k]
            g[nq] = 1.0
            for k in range(n):
                dp[0, k] += -w * s * g[k]
                dp[1, k] += w * c * g[k]
                dpint[0, k] += -wl * s * g[k]
                dpint[1, k] += wl * c * g[k]
            if order >= 2:
                for k in range(n):
                    for l in range(k, n):
                        gg = g[k] * g[l]
                        ddp[0, k, l] -= w * c * gg
                        ddp[1, k, l] -= w * s * gg
                        ddpint[0, k, l] -= wl * c * gg
                        ddpint[1, k, l] -= wl * s * gg
        while ptr < n_snap and snap[ptr] == m:
            _snapshot(ptr, p_tip, dp, ddp, ps, dps, ddps, order)
            ptr += 1
    if order >= 2:
        for k in range(n):
            for l in range(k + 1, n):
                for i in range(2):
                    ddp[i, l, k] = ddp[i, k, l]
                    ddpint[i, l, k] = ddpint[i, k, l]
    th = theta0
    for k in range(nq):
        th += q[k] * psi_tip[k]
    c = np.cos(th)
    s = np.sin(th)
    R = np.zeros((3, 3))
    R[0, 0] = c
    R[0, 1] = -s
    R[1, 0] = s
    R[1, 1] = c
    R[2, 2] = 1.0
    if order >= 1:
        for k in range(nq):
            twist[2, k] = psi_tip[k]
        twist[2, nq] = 1.0
    if order >= 2:
        for k in range(n):
            gk = twist[2, k]
            for l in range(n):
                gg = gk * twist[2, l]
                # d²Rz/dθ² = hat(e_z)² Rz = −[[c, −s, 0], [s, c, 0], [0, 0, 0]]
                ddR[0, 0, k, l] = -c * gg
                ddR[0, 1, k, l] = s * gg
                ddR[1, 0, k, l] = -s * gg
                ddR[1, 1, k, l] = -c * gg
    return p_tip, R, dp, twist, ddp, ddR, pint, dpint, ddpint, ps, dps, ddps


@njit(cache=True)
def _snapshot(k, p, dp, ddp, ps, dps, ddps, order):
    """ps[k] = p, dps[k] = dp, ddps[k] = ddp mirrored from its upper triangle (l ≥ k)."""
    n = dp.shape[1]
    for i in range(3):
        ps[k, i] = p[i]
    if order >= 1:
        for i in range(3):
            for a in range(n):
                dps[k, i, a] = dp[i, a]
    if order >= 2:
        for i in range(2):
            for a in range(n):
                for b in range(a, n):
                    v = ddp[i, a, b]
                    ddps[k, i, a, b] = v
                    ddps[k, i, b, a] = v
