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

Shapes: q (3N,), phi (steps, 3, 2, N) = φ_m at the 2 Gauss points of the
3 Magnus intervals (full step, sub-interval 1, sub-interval 2) of each step,
frac (3,) = (1, c_1, c_2), h scalar; n = 3N + 1 variables.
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
def _magnus_node(q, nb, phi_a, phi_b, hx, comp, om, basis_vec):
    """Ω (into ``om``) and the vectors (A_c, B_c) with ∂Ω/∂q_k = fa_k A_c + fb_k B_c.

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
            sa += q[b * nb + m] * phi_a[m]
            sb += q[b * nb + m] * phi_b[m]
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
def spatial_kernel(q, phi, frac, h, R0, p0, length, order):
    """Return (p_tip, R_tip, dp, twist, ddp, ddR, pint, dpint, ddpint).

    ``order`` 0, 1 or 2 selects how many derivative levels are filled.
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
    D = np.zeros((3, n, n))
    dp = np.zeros((3, n))
    ddp = np.zeros((3, n, n))
    dpint = np.zeros((3, n))
    ddpint = np.zeros((3, n, n))
    if order >= 1:
        eta[2, ne] = 1.0
        dp[0, ne] = -p0[1]
        dp[1, ne] = p0[0]
        dpint[0, ne] = -length * p0[1]
        dpint[1, ne] = length * p0[0]
    if order >= 2:
        ddp[0, ne, ne] = -p0[0]
        ddp[1, ne, ne] = -p0[1]
        ddpint[0, ne, ne] = -length * p0[0]
        ddpint[1, ne, ne] = -length * p0[1]
    E = np.empty((3, 3))
    J = np.empty((3, 3))
    RJ = np.empty((3, 3))
    om = np.empty(3)
    bv = np.empty((6, 3))  # local basis vectors of ∂Ω
    rbv = np.empty((6, 3))  # R_j J bv
    G = np.empty((6, 6, 3))  # R_j DJ[bv_i] bv_j
    comp_of = np.empty(ne, dtype=np.int64)
    for k in range(ne):
        comp_of[k] = comp[k // nb]
    fa = np.empty(ne)
    fb = np.empty(ne)
    A = np.zeros((3, n))  # R_j J ∂_kΩ
    etaX = np.zeros((3, n))
    DX = np.zeros((3, n, n))
    RX = np.empty((3, 3))
    tmp = np.empty(3)
    for j in range(steps):
        s_j = j * h
        for xi in (1, 2, 0):  # sub-interval nodes first (they use the step-start state)
            hx = frac[xi] * h
            kap = _magnus_node(q, nb, phi[j, xi, 0], phi[j, xi, 1], hx, comp, om, bv)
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
                # G[i, jj] = R_j DJ[bv_i] bv_jj,  DJ[δ]w = α δ×w + β(δ×(Ω×w) + Ω×(δ×w))
                #                                 + (α'/θ)(Ω·δ) Ω×w + (β'/θ)(Ω·δ) Ω×(Ω×w)
                for jj in range(6):
                    w0, w1, w2 = bv[jj, 0], bv[jj, 1], bv[jj, 2]
                    ow0, ow1, ow2 = _cross(om[0], om[1], om[2], w0, w1, w2)
                    oow0, oow1, oow2 = _cross(om[0], om[1], om[2], ow0, ow1, ow2)
                    for i in range(6):
                        d0, d1, d2 = bv[i, 0], bv[i, 1], bv[i, 2]
                        sd = om[0] * d0 + om[1] * d1 + om[2] * d2
                        y0, y1, y2 = _cross(d0, d1, d2, w0, w1, w2)
                        z0, z1, z2 = _cross(d0, d1, d2, ow0, ow1, ow2)
                        v0, v1, v2 = _cross(om[0], om[1], om[2], y0, y1, y2)
                        tmp[0] = al * y0 + be * (z0 + v0) + sd * (da * ow0 + db * oow0)
                        tmp[1] = al * y1 + be * (z1 + v1) + sd * (da * ow1 + db * oow1)
                        tmp[2] = al * y2 + be * (z2 + v2) + sd * (da * ow2 + db * oow2)
                        for a in range(3):
                            G[i, jj, a] = R[a, 0] * tmp[0] + R[a, 1] * tmp[1] + R[a, 2] * tmp[2]
                for k in range(n):
                    ak0, ak1, ak2 = A[0, k], A[1, k], A[2, k]
                    for l in range(n):
                        x0, x1, x2 = _cross(eta[0, l], eta[1, l], eta[2, l], ak0, ak1, ak2)
                        if k < ne and l < ne:
                            ck = comp_of[k]
                            cl = comp_of[l]
                            # R_j DJ[∂_lΩ] ∂_kΩ, ∂Ω = fa A_c + fb B_c
                            faa = fa[l] * fa[k]
                            fab = fa[l] * fb[k]
                            fba = fb[l] * fa[k]
                            fbb = fb[l] * fb[k]
                            il = 2 * cl
                            ik = 2 * ck
                            for a in range(3):
                                tmp[a] = (faa * G[il, ik, a] + fab * G[il, ik + 1, a]
                                          + fba * G[il + 1, ik, a] + fbb * G[il + 1, ik + 1, a])
                            if ck != cl:
                                # R_j J ∂²Ω, ∂²Ω = κ h² (fa_k fb_l − fa_l fb_k) e_ck × e_cl
                                g = kap * (fa[k] * fb[l] - fa[l] * fb[k])
                                if (cl - ck) % 3 != 1:
                                    g = -g
                                cc = 3 - ck - cl
                                tmp[0] += g * RJ[0, cc]
                                tmp[1] += g * RJ[1, cc]
                                tmp[2] += g * RJ[2, cc]
                            x0 += tmp[0]
                            x1 += tmp[1]
                            x2 += tmp[2]
                        DX[0, k, l] = D[0, k, l] + x0
                        DX[1, k, l] = D[1, k, l] + x1
                        DX[2, k, l] = D[2, k, l] + x2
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
                    for l in range(n):
                        # η_l × t
                        e0, e1, e2 = _cross(etaX[0, l], etaX[1, l], etaX[2, l], t0, t1, t2)
                        for k in range(l, n):
                            x0, x1, x2 = _cross(DX[0, k, l], DX[1, k, l], DX[2, k, l], t0, t1, t2)
                            y0, y1, y2 = _cross(etaX[0, k], etaX[1, k], etaX[2, k], e0, e1, e2)
                            ddp[0, k, l] += w * (x0 + y0)
                            ddp[1, k, l] += w * (x1 + y1)
                            ddp[2, k, l] += w * (x2 + y2)
                            ddpint[0, k, l] += wl * (x0 + y0)
                            ddpint[1, k, l] += wl * (x1 + y1)
                            ddpint[2, k, l] += wl * (x2 + y2)
            else:
                R[:, :] = RX
                if order >= 1:
                    eta[:, :] = etaX
                if order >= 2:
                    D[:, :, :] = DX
    ddR = np.zeros((3, 3, n, n))
    if order >= 2:
        for l in range(n):
            for k in range(l + 1, n):
                for a in range(3):
                    ddp[a, l, k] = ddp[a, k, l]
                    ddpint[a, l, k] = ddpint[a, k, l]
        M = np.empty((3, 3))
        for k in range(n):
            for l in range(k, n):
                d0, d1, d2 = D[0, k, l], D[1, k, l], D[2, k, l]
                a0, a1, a2 = eta[0, k], eta[1, k], eta[2, k]
                b0, b1, b2 = eta[0, l], eta[1, l], eta[2, l]
                # hat(d) + hat(a) hat(b);  hat(a)hat(b) = b a^T − (a·b) I
                ab = a0 * b0 + a1 * b1 + a2 * b2
                av = (a0, a1, a2)
                bv = (b0, b1, b2)
                for r in range(3):
                    for c in range(3):
                        M[r, c] = bv[r] * av[c] - (ab if r == c else 0.0)
                M[0, 1] -= d2
                M[0, 2] += d1
                M[1, 0] += d2
                M[1, 2] -= d0
                M[2, 0] -= d1
                M[2, 1] += d0
                for r in range(3):
                    for c in range(3):
                        v = M[r, 0] * R[0, c] + M[r, 1] * R[1, c] + M[r, 2] * R[2, c]
                        ddR[r, c, k, l] = v
        # symmetrise (exact in exact arithmetic; removes round-off asymmetry)
        for k in range(n):
            for l in range(k + 1, n):
                for r in range(3):
                    for c in range(3):
                        ddR[r, c, l, k] = ddR[r, c, k, l]
    return p, R, dp, eta, ddp, ddR, pint, dpint, ddpint


@njit(cache=True)
def spatial_frames(q, phi, frac, h, R0, p0):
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
        for xi in (1, 2, 0):
            _magnus_node(q, nb, phi[j, xi, 0], phi[j, xi, 1], frac[xi] * h, comp, om, bv)
            _exp_and_jac(om[0], om[1], om[2], E, J)
            RX = R @ E
            if xi != 0:
                pn += 0.5 * h * RX[:, 0]
            else:
                Rs[j + 1] = RX
        ps[j + 1] = pn
    return Rs, ps
