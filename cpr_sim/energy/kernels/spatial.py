"""Spatial rod kinematics with exact first and second derivatives (numba kernel).

Scheme
------
R' = R û, p' = R e_1 on ``steps`` equal steps of length h.  Each step is one
fourth-order Magnus exponential built from the two Gauss points
s_a = s_j + c_1 h, s_b = s_j + c_2 h (c_{1,2} = ½ ∓ √3/6):

    R_{j+1} = R_j exp(Ω_j),   Ω_j = h/2 (u_a + u_b) + (√3 h²/12) (u_a × u_b).

(For the right-multiplied equation R' = R û the commutator term is
+(√3/12) h² u_a × u_b; the left-multiplied textbook form has the opposite
sign.  ``tests/energy/test_kinematics.py`` checks the fourth order against
an RK reference.)  The tangent is evaluated at the two Gauss points of the
step, t_i = R_j exp(Ω_{j,i}) e_1, where Ω_{j,i} is the same Magnus
construction on the sub-interval [s_j, s_j + c_i h]; then

    p_{j+1} = p_j + h/2 (t_1 + t_2),
    ∫_0^L p ds = L p_0 + Σ h/2 (L − s_{j,i}) t_{j,i}.

So the whole scheme is a product of exponentials whose exponents are linear
plus bilinear in q_e, and it is differentiated exactly:

* first order: with ∂R/∂v_k = hat(η_k) R (spatial twist),
  η_k ← η_k + R_j J_l(Ω) ∂_kΩ, J_l the SO(3) left Jacobian;
  ∂t/∂v_k = η_k × t;
* second order: with D_kl = ∂η_k/∂v_l,
  D_kl ← D_kl + η_l × (R_j J_l ∂_kΩ) + R_j (DJ_l(Ω)[∂_lΩ] ∂_kΩ + J_l ∂²_klΩ),
  ∂²t/∂v_k∂v_l = D_kl × t + η_k × (η_l × t),
  ∂²R/∂v_k∂v_l = (hat(D_kl) + hat(η_k) hat(η_l)) R.

The clamp angle q_a is variable number n_e (last): η_qa = e_z, and
p_0 = Rz(q_a) p_clamp contributes ∂p_0/∂q_a = e_z × p_0.

Strain ordering (paper order): q = [in-plane block → u_3 (K_x),
out-of-plane block → u_2 (K_y), torsion block → u_1 (K_z)].

Steps need not be equal: step j starts at s0[j] and has length hs[j]
(``rod.spatial_tables`` makes them equal unless point loads need step
boundaries at their arc lengths). The positions p(s_k) at the ends of the
steps ``snap`` (for point loads) are copied out with their derivatives.

Shapes: q (3N,), phi (steps, 3, 2, N) = φ_m at the 2 Gauss points of the
3 Magnus intervals (full step, sub-interval 1, sub-interval 2) of each step,
frac (3,) = (1, c_1, c_2), hs (steps,), s0 (steps,), snap (K,) ascending step
indices; n = 3N + 1 variables.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["spatial_kernel", "spatial_frames", "MAGNUS_COEFF", "GAUSS_C"]

MAGNUS_COEFF = math.sqrt(3.0) / 12.0
GAUSS_C = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)

# strain component driven by each block: in-plane -> u3 (2), out-of-plane -> u2 (1), torsion -> u1 (0)
_BLOCK_COMPONENT = np.array([2, 1, 0])


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _so3_coeffs(th2):
    """sinθ/θ, α=(1−cosθ)/θ², β=(θ−sinθ)/θ³, α'/θ, β'/θ as functions of θ²."""
    if th2 < 0.04:  # θ < 0.2: series (closed forms lose digits as 1/θ⁴)
        t2 = th2
        a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)))
        al = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0)))
        be = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)))
        da = -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0 + t2 ** 3 / 453600.0 - t2 ** 4 / 47900160.0
        db = -1.0 / 60.0 + t2 / 1260.0 - t2 * t2 / 60480.0 + t2 ** 3 / 4989600.0 - t2 ** 4 / 622702080.0
    else:
        th = math.sqrt(th2)
        s = math.sin(th)
        c = math.cos(th)
        a = s / th
        al = (1.0 - c) / th2
        be = (th - s) / (th2 * th)
        da = (th * s - 2.0 + 2.0 * c) / (th2 * th2)
        db = (1.0 - c) / (th2 * th2) - 3.0 * (th - s) / (th2 * th2 * th)
    return a, al, be, da, db


@njit(cache=True)
def _exp_and_jac(o0, o1, o2, E, J):
    """E = exp(hat Ω), J = J_l(Ω) = I + α hat Ω + β hat Ω²; returns (α, β, α'/θ, β'/θ)."""
    th2 = o0 * o0 + o1 * o1 + o2 * o2
    a, al, be, da, db = _so3_coeffs(th2)
    # hat Ω entries and hat Ω² = Ω Ωᵀ − θ² I
    E[0, 0] = 1.0 + al * (o0 * o0 - th2)
    E[1, 1] = 1.0 + al * (o1 * o1 - th2)
    E[2, 2] = 1.0 + al * (o2 * o2 - th2)
    J[0, 0] = 1.0 + be * (o0 * o0 - th2)
    J[1, 1] = 1.0 + be * (o1 * o1 - th2)
    J[2, 2] = 1.0 + be * (o2 * o2 - th2)
    E[0, 1] = -a * o2 + al * o0 * o1
    E[1, 0] = a * o2 + al * o0 * o1
    E[0, 2] = a * o1 + al * o0 * o2
    E[2, 0] = -a * o1 + al * o0 * o2
    E[1, 2] = -a * o0 + al * o1 * o2
    E[2, 1] = a * o0 + al * o1 * o2
    J[0, 1] = -al * o2 + be * o0 * o1
    J[1, 0] = al * o2 + be * o0 * o1
    J[0, 2] = al * o1 + be * o0 * o2
    J[2, 0] = -al * o1 + be * o0 * o2
    J[1, 2] = -al * o0 + be * o1 * o2
    J[2, 1] = al * o0 + be * o1 * o2
    return al, be, da, db


@njit(cache=True)
def _magnus_node(q, nb, phi, j, xi, hx, comp, om, basis_vec):
    """Ω (into ``om``) and the vectors (A_c, B_c) with ∂Ω/∂q_k = fa_k A_c + fb_k B_c.

    fa_k, fb_k = phi[j, xi, 0 / 1, k mod nb] are the mode values at the two
    Gauss points of Magnus interval ``xi`` of step ``j``.

    ``basis_vec`` (6, 3): row 2c is A_c = h/2 e_c + κh² e_c × u_b, row 2c+1 is
    B_c = h/2 e_c + κh² u_a × e_c, c the local strain component.
    """
    ua0 = 0.0
    ua1 = 0.0
    ua2 = 0.0
    ub0 = 0.0
    ub1 = 0.0
    ub2 = 0.0
    for b in range(3):
        sa = 0.0
        sb = 0.0
        for m in range(nb):
            sa += q[b * nb + m] * phi[j, xi, 0, m]
            sb += q[b * nb + m] * phi[j, xi, 1, m]
        c = comp[b]
        if c == 0:
            ua0 = sa
            ub0 = sb
        elif c == 1:
            ua1 = sa
            ub1 = sb
        else:
            ua2 = sa
            ub2 = sb
    kap = MAGNUS_COEFF * hx * hx
    x0, x1, x2 = _cross(ua0, ua1, ua2, ub0, ub1, ub2)
    om[0] = 0.5 * hx * (ua0 + ub0) + kap * x0
    om[1] = 0.5 * hx * (ua1 + ub1) + kap * x1
    om[2] = 0.5 * hx * (ua2 + ub2) + kap * x2
    # e_c × u_b and u_a × e_c for c = 0, 1, 2
    basis_vec[0, 0] = 0.5 * hx
    basis_vec[0, 1] = -kap * ub2
    basis_vec[0, 2] = kap * ub1
    basis_vec[1, 0] = 0.5 * hx
    basis_vec[1, 1] = kap * ua2
    basis_vec[1, 2] = -kap * ua1
    basis_vec[2, 0] = kap * ub2
    basis_vec[2, 1] = 0.5 * hx
    basis_vec[2, 2] = -kap * ub0
    basis_vec[3, 0] = -kap * ua2
    basis_vec[3, 1] = 0.5 * hx
    basis_vec[3, 2] = kap * ua0
    basis_vec[4, 0] = -kap * ub1
    basis_vec[4, 1] = kap * ub0
    basis_vec[4, 2] = 0.5 * hx
    basis_vec[5, 0] = kap * ua1
    basis_vec[5, 1] = -kap * ua0
    basis_vec[5, 2] = 0.5 * hx
    return kap


@njit(cache=True)
def _dj_tensor(R, om, al, be, da, db, bv, G, M, RM):
    """G[i, jj] = R_j DJ_l(Ω)[bv_i] bv_jj for the 6 local basis vectors of ∂Ω.

    DJ[δ]w = α δ×w + β(δ×(Ω×w) + Ω×(δ×w)) + (α'/θ)(Ω·δ) Ω×w + (β'/θ)(Ω·δ) Ω×(Ω×w)
    is linear in δ: with Ω×(δ×w) = (Ω·w) δ − (Ω·δ) w it is M δ with

        M = −hat(α w + β Ω×w) + (s_w − β w) Ωᵀ + β (Ω·w) I,
        s_w = (α'/θ) Ω×w + (β'/θ) Ω×(Ω×w),

    built once per w = bv_jj, then G[i, jj] = (R M) bv_i.  Only the entries
    used by the kernel are filled: jj // 2 ≤ i // 2 (the component of ∂_kΩ,
    k ≥ l, is at most that of ∂_lΩ in the block order).  ``M`` and ``RM``
    are (3, 3) scratch arrays.
    """
    o0, o1, o2 = om[0], om[1], om[2]
    for jj in range(6):
        w0, w1, w2 = bv[jj, 0], bv[jj, 1], bv[jj, 2]
        ow0, ow1, ow2 = _cross(o0, o1, o2, w0, w1, w2)
        oow0, oow1, oow2 = _cross(o0, o1, o2, ow0, ow1, ow2)
        u0 = al * w0 + be * ow0
        u1 = al * w1 + be * ow1
        u2 = al * w2 + be * ow2
        r0 = da * ow0 + db * oow0 - be * w0
        r1 = da * ow1 + db * oow1 - be * w1
        r2 = da * ow2 + db * oow2 - be * w2
        gam = be * (o0 * w0 + o1 * w1 + o2 * w2)
        M[0, 0] = r0 * o0 + gam
        M[0, 1] = r0 * o1 + u2
        M[0, 2] = r0 * o2 - u1
        M[1, 0] = r1 * o0 - u2
        M[1, 1] = r1 * o1 + gam
        M[1, 2] = r1 * o2 + u0
        M[2, 0] = r2 * o0 + u1
        M[2, 1] = r2 * o1 - u0
        M[2, 2] = r2 * o2 + gam
        for a in range(3):
            for b in range(3):
                RM[a, b] = R[a, 0] * M[0, b] + R[a, 1] * M[1, b] + R[a, 2] * M[2, b]
        for i in range(2 * (jj // 2), 6):
            d0, d1, d2 = bv[i, 0], bv[i, 1], bv[i, 2]
            for a in range(3):
                G[i, jj, a] = RM[a, 0] * d0 + RM[a, 1] * d1 + RM[a, 2] * d2


@njit(cache=True, inline="always")
def _add_second(WL, WIL, l, k, wl, rj, d0, d1, d2, a0, a1, a2, e0, e1, e2, t0, t1, t2):
    """WL[l, k] += rj z, WIL[l, k] += wl z with z = d × t + a × e (∂²t = DX_kl × t + η_k × (η_l × t)).

    rj = h_j / h_0 is the step's weight relative to the first step (1 on equal steps)."""
    x0, x1, x2 = _cross(d0, d1, d2, t0, t1, t2)
    y0, y1, y2 = _cross(a0, a1, a2, e0, e1, e2)
    x0 += y0
    x1 += y1
    x2 += y2
    WL[l, k, 0] += rj * x0
    WL[l, k, 1] += rj * x1
    WL[l, k, 2] += rj * x2
    WIL[l, k, 0] += wl * x0
    WIL[l, k, 1] += wl * x1
    WIL[l, k, 2] += wl * x2


@njit(cache=True)
def spatial_kernel(q, phi, frac, hs, s0, R0, p0, length, order, snap):
    """Return (p_tip, R_tip, dp, twist, ddp, ddR, pint, dpint, ddpint, ps, dps, ddps).

    ``order`` 0, 1 or 2 selects how many derivative levels are filled.
    ``ps`` (K, 3), ``dps`` (K, 3, n), ``ddps`` (K, 3, n, n) are the positions at
    the ends of the steps ``snap`` (K,) (ascending) and their derivatives.

    Second order works on the lower triangle k ≥ l only.  D_kl is not
    symmetric (D_kl − D_lk = η_l × η_k), but every output is: ∂²p, ∂²∫p and
    ∂²R use D_kl for k ≥ l and are mirrored at the end.  The per-node update
    of D is bilinear in (∂_kΩ, ∂_lΩ) with ∂_kΩ = fa_k A_c + fb_k B_c, so it is
    split as  ΔD_kl = fa_k Q_l[2c_k] + fb_k Q_l[2c_k + 1]  with the vectors

        Q_l[i] = η_l × R_j J bv_i + R_j DJ[∂_lΩ] bv_i + (∂²Ω term of bv_i, ∂_lΩ),

    computed once per (l, i) and node (at most 6n vectors instead of n²
    products; only the i of the blocks k ≥ l are formed, none for l = n_e,
    since ∂_{q_a}Ω = 0).  Inner loops over k run block by block (one strain
    component, hence one pair of Q_l vectors, per block).  The triangles are
    stored as [l, k, component], contiguous in k; the ∂²p triangle is
    accumulated without the common weight h_0/2 (steps of other lengths add
    with the factor h_j/h_0), which is applied at the end.
    """
    steps = phi.shape[0]
    nb = phi.shape[3]
    ne = 3 * nb
    n = ne + 1
    comp = _BLOCK_COMPONENT
    R = R0.copy()
    p = p0.copy()
    pint = length * p0
    eta = np.zeros((3, n))
    dp = np.zeros((3, n))
    dpint = np.zeros((3, n))
    # lower triangles, DL[l, k, :] = D_kl, WL = ∂²p / (h/2), WIL = ∂²∫p at (k, l), k ≥ l
    nt = n if order >= 2 else 1
    DL = np.zeros((nt, nt, 3))
    WL = np.zeros((nt, nt, 3))
    WIL = np.zeros((nt, nt, 3))
    if order >= 1:
        eta[2, ne] = 1.0
        dp[0, ne] = -p0[1]
        dp[1, ne] = p0[0]
        dpint[0, ne] = -length * p0[1]
        dpint[1, ne] = length * p0[0]
    if order >= 2:
        WIL[ne, ne, 0] = -length * p0[0]
        WIL[ne, ne, 1] = -length * p0[1]
    E = np.empty((3, 3))
    J = np.empty((3, 3))
    RJ = np.empty((3, 3))
    om = np.empty(3)
    bv = np.empty((6, 3))  # local basis vectors of ∂Ω
    rbv = np.empty((6, 3))  # R_j J bv
    G = np.empty((6, 6, 3))  # R_j DJ[bv_i] bv_j
    Q = np.empty((n, 6, 3))
    XY = np.empty((3, 2, 6, 3))  # Q_l[i] = η_l × rbv_i + fa_l XY[c_l, 0, i] + fb_l XY[c_l, 1, i]
    M = np.empty((3, 3))
    RM = np.empty((3, 3))
    comp_of = np.empty(ne, dtype=np.int64)
    for k in range(ne):
        comp_of[k] = comp[k // nb]
    fa = np.empty(ne)
    fb = np.empty(ne)
    A = np.zeros((3, n))  # R_j J ∂_kΩ
    etaX = np.zeros((3, n))
    RX = np.empty((3, 3))
    h0 = hs[0]
    n_snap = snap.shape[0]
    ps = np.zeros((n_snap, 3))
    dps = np.zeros((n_snap, 3, n))
    ddps = np.zeros((n_snap, 3, n, n))
    ptr = 0
    for j in range(steps):
        h = hs[j]
        s_j = s0[j]
        rj = h / h0
        for xi in (1, 2, 0):  # sub-interval nodes first (they use the step-start state)
            hx = frac[xi] * h
            kap = _magnus_node(q, nb, phi, j, xi, hx, comp, om, bv)
            al, be, da, db = _exp_and_jac(om[0], om[1], om[2], E, J)
            for a in range(3):
                for b in range(3):
                    RX[a, b] = R[a, 0] * E[0, b] + R[a, 1] * E[1, b] + R[a, 2] * E[2, b]
            if order >= 1:
                for a in range(3):
                    for b in range(3):
                        RJ[a, b] = R[a, 0] * J[0, b] + R[a, 1] * J[1, b] + R[a, 2] * J[2, b]
                for i in range(6):
                    for a in range(3):
                        rbv[i, a] = RJ[a, 0] * bv[i, 0] + RJ[a, 1] * bv[i, 1] + RJ[a, 2] * bv[i, 2]
                for k in range(ne):
                    m = k % nb
                    fa[k] = phi[j, xi, 0, m]
                    fb[k] = phi[j, xi, 1, m]
                    c = comp_of[k]
                    for a in range(3):
                        A[a, k] = fa[k] * rbv[2 * c, a] + fb[k] * rbv[2 * c + 1, a]
                for k in range(n):
                    for a in range(3):
                        etaX[a, k] = eta[a, k] + A[a, k]
            if order >= 2:
                _dj_tensor(R, om, al, be, da, db, bv, G, M, RM)
                # the parts of Q_l that depend on l only through (c_l, fa_l, fb_l):
                # R_j DJ[∂_lΩ] bv_i and R_j J ∂²Ω, ∂²Ω = κ h² (fa_k fb_l − fa_l fb_k) e_ck × e_cl
                # (only the vectors i = 2c, 2c + 1 with c ≤ c_l are used, see the Q_l loop below)
                for cl in range(3):
                    il = 2 * cl
                    for i in range(2 * cl + 2):
                        for a in range(3):
                            XY[cl, 0, i, a] = G[il, i, a]
                            XY[cl, 1, i, a] = G[il + 1, i, a]
                    for c in range(cl):
                        g = kap
                        if (cl - c) % 3 != 1:
                            g = -g
                        cc = 3 - c - cl
                        for a in range(3):
                            XY[cl, 1, 2 * c, a] += g * RJ[a, cc]
                            XY[cl, 0, 2 * c + 1, a] -= g * RJ[a, cc]
                # Q_l[i] is only used for k ≥ l < n_e, i.e. for the basis vectors i = 2c, 2c + 1
                # of the components c = comp[bk] of the blocks bk ≥ block(l) = l // nb
                for l in range(ne):
                    e0, e1, e2 = eta[0, l], eta[1, l], eta[2, l]
                    cl = comp_of[l]
                    fal = fa[l]
                    fbl = fb[l]
                    for bk in range(l // nb, 3):
                        i0 = 2 * comp[bk]
                        for i in range(i0, i0 + 2):
                            # η_l × (R_j J bv_i) + fa_l XY[c_l, 0, i] + fb_l XY[c_l, 1, i]
                            x0, x1, x2 = _cross(e0, e1, e2, rbv[i, 0], rbv[i, 1], rbv[i, 2])
                            Q[l, i, 0] = x0 + (fal * XY[cl, 0, i, 0] + fbl * XY[cl, 1, i, 0])
                            Q[l, i, 1] = x1 + (fal * XY[cl, 0, i, 1] + fbl * XY[cl, 1, i, 1])
                            Q[l, i, 2] = x2 + (fal * XY[cl, 0, i, 2] + fbl * XY[cl, 1, i, 2])
            if xi != 0:
                w = 0.5 * h
                wl = w * (length - (s_j + frac[xi] * h))
                t0, t1, t2 = RX[0, 0], RX[1, 0], RX[2, 0]
                p[0] += w * t0
                p[1] += w * t1
                p[2] += w * t2
                pint[0] += wl * t0
                pint[1] += wl * t1
                pint[2] += wl * t2
                if order >= 1:
                    for k in range(n):
                        x0, x1, x2 = _cross(etaX[0, k], etaX[1, k], etaX[2, k], t0, t1, t2)
                        dp[0, k] += w * x0
                        dp[1, k] += w * x1
                        dp[2, k] += w * x2
                        dpint[0, k] += wl * x0
                        dpint[1, k] += wl * x1
                        dpint[2, k] += wl * x2
                if order >= 2:
                    # ∂²t = DX_kl × t + η_k × (η_l × t), DX_kl = D_kl + ΔD_kl at this node
                    for l in range(n):
                        e0, e1, e2 = _cross(etaX[0, l], etaX[1, l], etaX[2, l], t0, t1, t2)
                        for bk in range(3):  # k in block bk: one strain component, one pair of Q_l vectors
                            ik = 2 * comp[bk]
                            qa0, qa1, qa2 = Q[l, ik, 0], Q[l, ik, 1], Q[l, ik, 2]
                            qb0, qb1, qb2 = Q[l, ik + 1, 0], Q[l, ik + 1, 1], Q[l, ik + 1, 2]
                            for k in range(max(l, bk * nb), (bk + 1) * nb):
                                fak = fa[k]
                                fbk = fb[k]
                                _add_second(WL, WIL, l, k, wl, rj,
                                            DL[l, k, 0] + fak * qa0 + fbk * qb0,
                                            DL[l, k, 1] + fak * qa1 + fbk * qb1,
                                            DL[l, k, 2] + fak * qa2 + fbk * qb2,
                                            etaX[0, k], etaX[1, k], etaX[2, k], e0, e1, e2, t0, t1, t2)
                        # k = n_e (clamp angle): ∂_{q_a}Ω = 0, so DX = D
                        _add_second(WL, WIL, l, ne, wl, rj, DL[l, ne, 0], DL[l, ne, 1], DL[l, ne, 2],
                                    etaX[0, ne], etaX[1, ne], etaX[2, ne], e0, e1, e2, t0, t1, t2)
            else:
                R[:, :] = RX
                if order >= 2:
                    # D_kl += ΔD_kl (uses the step-start η through Q); D_{n_e, l} is unchanged
                    for l in range(n):
                        for bk in range(3):
                            ik = 2 * comp[bk]
                            for k in range(max(l, bk * nb), (bk + 1) * nb):
                                fak = fa[k]
                                fbk = fb[k]
                                for a in range(3):
                                    DL[l, k, a] += fak * Q[l, ik, a] + fbk * Q[l, ik + 1, a]
                if order >= 1:
                    eta[:, :] = etaX
        while ptr < n_snap and snap[ptr] == j:
            _snapshot(ptr, p, dp, WL, 0.5 * h0, p0, ps, dps, ddps, order)
            ptr += 1
    if order >= 2:  # every entry is written below
        ddp = np.empty((3, n, n))
        ddpint = np.empty((3, n, n))
        ddR = np.empty((3, 3, n, n))
    else:
        ddp = np.zeros((3, n, n))
        ddpint = np.zeros((3, n, n))
        ddR = np.zeros((3, 3, n, n))
    if order >= 2:
        hw = 0.5 * h0  # WL holds Σ (h_j/h_0) ∂²t over the sub-interval nodes, each of weight h_j/2
        WL[ne, ne, 0] -= p0[0] / hw
        WL[ne, ne, 1] -= p0[1] / hw
        for l in range(n):
            for k in range(l, n):
                for a in range(3):
                    v = hw * WL[l, k, a]
                    ddp[a, k, l] = v
                    ddp[a, l, k] = v
                    ddpint[a, k, l] = WIL[l, k, a]
                    ddpint[a, l, k] = WIL[l, k, a]
        M = np.empty((3, 3))
        for l in range(n):
            for k in range(l, n):
                d0, d1, d2 = DL[l, k, 0], DL[l, k, 1], DL[l, k, 2]
                a0, a1, a2 = eta[0, k], eta[1, k], eta[2, k]
                b0, b1, b2 = eta[0, l], eta[1, l], eta[2, l]
                # ∂²R/∂v_k∂v_l = (hat(D_kl) + hat(η_k) hat(η_l)) R;  hat(a)hat(b) = b a^T − (a·b) I
                ab = a0 * b0 + a1 * b1 + a2 * b2
                av = (a0, a1, a2)
                bw = (b0, b1, b2)
                for r in range(3):
                    for c in range(3):
                        M[r, c] = bw[r] * av[c] - (ab if r == c else 0.0)
                M[0, 1] -= d2
                M[0, 2] += d1
                M[1, 0] += d2
                M[1, 2] -= d0
                M[2, 0] -= d1
                M[2, 1] += d0
                # symmetric in exact arithmetic: one triangle computed, mirrored
                for r in range(3):
                    for c in range(3):
                        v = M[r, 0] * R[0, c] + M[r, 1] * R[1, c] + M[r, 2] * R[2, c]
                        ddR[r, c, k, l] = v
                        ddR[r, c, l, k] = v
    return p, R, dp, eta, ddp, ddR, pint, dpint, ddpint, ps, dps, ddps


@njit(cache=True)
def _snapshot(k, p, dp, WL, hw, p0, ps, dps, ddps, order):
    """Copy the running p, ∂p and ∂²p (= hw WL on the lower triangle, plus the clamp term) into slot k."""
    n = dp.shape[1]
    ne = n - 1
    for a in range(3):
        ps[k, a] = p[a]
    if order >= 1:
        for a in range(3):
            for c in range(n):
                dps[k, a, c] = dp[a, c]
    if order >= 2:
        for l in range(n):
            for c in range(l, n):
                for a in range(3):
                    v = hw * WL[l, c, a]
                    ddps[k, a, c, l] = v
                    ddps[k, a, l, c] = v
        ddps[k, 0, ne, ne] -= p0[0]
        ddps[k, 1, ne, ne] -= p0[1]


@njit(cache=True)
def spatial_frames(q, phi, frac, hs, R0, p0):
    """Frames at the step boundaries (no derivatives): R (steps+1, 3, 3), p (steps+1, 3)."""
    steps = phi.shape[0]
    nb = phi.shape[3]
    comp = _BLOCK_COMPONENT
    Rs = np.empty((steps + 1, 3, 3))
    ps = np.empty((steps + 1, 3))
    Rs[0] = R0
    ps[0] = p0
    E = np.empty((3, 3))
    J = np.empty((3, 3))
    om = np.empty(3)
    bv = np.empty((6, 3))
    for j in range(steps):
        R = Rs[j]
        pn = ps[j].copy()
        h = hs[j]
        for xi in (1, 2, 0):
            _magnus_node(q, nb, phi, j, xi, frac[xi] * h, comp, om, bv)
            _exp_and_jac(om[0], om[1], om[2], E, J)
            RX = R @ E
            if xi != 0:
                pn += 0.5 * h * RX[:, 0]
            else:
                Rs[j + 1] = RX
        ps[j + 1] = pn
    return Rs, ps
