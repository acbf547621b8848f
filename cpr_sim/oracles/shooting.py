"""An independent reference for planar CPRs: Kirchhoff-rod shooting with scipy.

This is the classical alternative to the assumed-strain-mode model (the
paper compares against a shooting-based model too, Section 5.2). Each leg is
integrated from its clamp as a boundary-value ODE in arc length,

    x' = cos θ,  y' = sin θ,  θ' = m / K_x,  n' = −ρA g,  m' = n_x sin θ − n_y cos θ,

with n(s), m(s) the internal force and moment exerted on [0, s] by (s, L];
a leg's point masses m_k (spacers) at s_k make n jump by −m_k g there (the
ODE is integrated segment by segment between them).
The unknowns are each leg's clamp wrench (n_x, n_y, m); the equations are
closure (all attachment points meet), the relative angle of clamped legs,
zero moment at revolute joints, and the platform's force and moment balance.
``scipy.optimize.root`` solves them with ``solve_ivp`` (DOP853) inside.

It shares no code with the energy model beyond the robot description, so
agreement between the two is an independent check of both; it is also the
"plain scipy shooting" the benchmarks compare speed against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from ..energy.robot import CprModel

__all__ = ["ShootingSolution", "solve_fgsp_shooting"]


@dataclass(frozen=True)
class ShootingSolution:
    success: bool
    message: str
    ee_position: np.ndarray      # (2,)
    platform_angle: float
    clamp_wrenches: np.ndarray   # (n_legs, 3): n_x, n_y, m at each clamp
    nfev: int


def _integrate(leg, qa, wrench, g, rtol, atol):
    K = leg.rod.stiffness_nm2[0]
    L = leg.rod.length_m
    f = -leg.rod.linear_density_kg_per_m * np.asarray(g[:2])   # distributed load per length (force on rod)
    c, s = math.cos(qa), math.sin(qa)
    pc = np.asarray(leg.clamp_position_m)
    p0 = np.array([c * pc[0] - s * pc[1], s * pc[0] + c * pc[1]])

    def rhs(_s, y):
        x, yy, th, nx, ny, m = y
        ct, st = math.cos(th), math.sin(th)
        # n' = -f_ext (f_ext = rho A g is the external load; here f holds -rho A g)
        return [ct, st, m / K, f[0], f[1], nx * st - ny * ct]

    y = np.array([p0[0], p0[1], qa, wrench[0], wrench[1], wrench[2]], dtype=float)
    masses = sorted(getattr(leg, "point_masses", ()))
    edges = [0.0] + [s_k for s_k, _ in masses if s_k < L] + [L]
    jumps = {}
    for s_k, m_k in masses:
        jumps[s_k] = jumps.get(s_k, 0.0) + m_k
    for a, b in zip(edges[:-1], edges[1:]):
        if b > a:
            sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol)
            y = sol.y[:, -1].copy()
        if b in jumps:  # the point mass at s_k: n(s_k+) = n(s_k-) - m_k g
            y[3] -= jumps[b] * g[0]
            y[4] -= jumps[b] * g[1]
    x, yy, th, nx, ny, m = y
    d = np.asarray(leg.tip_offset_m)
    ct, st = math.cos(th), math.sin(th)
    arm = np.array([ct * d[0] - st * d[1], st * d[0] + ct * d[1]])
    a = np.array([x, yy]) + arm
    m_att = m - (arm[0] * ny - arm[1] * nx)
    return a, th, np.array([nx, ny]), m_att


def solve_fgsp_shooting(model: CprModel, q_a, *, guess=None, rtol: float = 1e-11, atol: float = 1e-13,
                        xtol: float = 1e-12) -> ShootingSolution:
    """Planar equilibrium at motor angles ``q_a`` (rad) by shooting.

    ``guess``: (n_legs, 3) clamp wrenches to start from (e.g. from the
    energy model's multipliers or a neighbouring solution); zero by default.
    """
    if not model.planar:
        raise ValueError("solve_fgsp_shooting handles planar models only")
    legs = model.legs
    g = np.asarray(model.gravity_m_per_s2, float)
    mass = model.platform.mass_kg
    com = np.asarray(model.platform.com_m, float)[:2]
    clamped = [j for j, l in enumerate(legs) if l.joint == "clamped"]
    if not clamped:
        raise ValueError("solve_fgsp_shooting needs at least one clamped leg (it fixes the platform angle)")
    ref = clamped[0]
    q_a = np.asarray(q_a, float)
    nfev = [0]

    def residual(u):
        nfev[0] += 1
        W = u.reshape(len(legs), 3)
        res = []
        tips = [_integrate(leg, q_a[leg.motor], W[j], g, rtol, atol) for j, leg in enumerate(legs)]
        a0, th0, _, _ = tips[ref]
        force = np.zeros(2)
        moment = 0.0
        for j, (a, th, n, m_att) in enumerate(tips):
            if j != ref:
                res += list(a - a0)
            if legs[j].joint == "clamped":
                if j != ref:
                    res.append(math.remainder(th - th0, 2 * math.pi))
                moment += m_att
            else:
                res.append(m_att)
            force += n
        # platform: sum of rod forces on it (-n) + weight = 0; moments about the attachment point
        cphi, sphi = math.cos(th0), math.sin(th0)
        rc = np.array([cphi * com[0] - sphi * com[1], sphi * com[0] + cphi * com[1]])
        res += list(force - mass * g[:2])
        res.append(moment - (rc[0] * mass * g[1] - rc[1] * mass * g[0]))
        return np.array(res)

    u0 = np.zeros(3 * len(legs)) if guess is None else np.asarray(guess, float).ravel()
    sol = root(residual, u0, method="hybr", options={"xtol": xtol})
    W = sol.x.reshape(len(legs), 3)
    a, th, _, _ = _integrate(legs[ref], q_a[legs[ref].motor], W[ref], g, rtol, atol)
    ok = bool(sol.success) and float(np.max(np.abs(sol.fun))) < 1e-7
    return ShootingSolution(ok, str(sol.message), a, float(th), W, nfev[0])
