"""An independent reference for one spatial rod under dead loads: Kirchhoff-rod shooting with scipy.

A clamped, initially straight, inextensible and unshearable rod (Kirchhoff)
carries dead (world-fixed) point forces F_k at arc lengths s_k ∈ (0, L], a
tip force and its weight ρA g. The equilibrium equations in arc length, with
n(s), m(s) the force and moment that the part (s, L] exerts on [0, s]
(world frame), are

    p' = R e_1,   R' = R û,   u = C⁻¹ Rᵀ m,   m' = −p' × n,
    n(s) = F_tip + Σ_{s_k > s} F_k + ρA g (L − s),

and the tip condition m(L) = 0 (no tip moment). Because every force is
dead, n(s) is known in closed form; the unknown is the clamp moment m(0)
(3 numbers), found by ``scipy.optimize.root`` on m(L) = 0 with
``solve_ivp`` (DOP853) integrating each segment between load points
separately (n jumps by F_k at s_k, everything else is continuous). The loads
are applied in increments (each solution starts the next) so that the
shooting follows the branch that grows from the straight rod.

The section stiffness C = diag(C_1, C_2, C_3) acts on the local strains
(u_1 twist about the tangent e_1, u_2 bending about e_2, u_3 bending about
e_3). This module shares no code with :mod:`cpr_sim.energy` (no assumed
modes, no Magnus steps, no energy): agreement is an independent check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

__all__ = ["KirchhoffSolution", "solve_cantilever"]


@dataclass(frozen=True)
class KirchhoffSolution:
    """Result of :func:`solve_cantilever`: tip pose, clamp moment and the residual ‖m(L)‖."""

    success: bool
    message: str
    tip_position: np.ndarray     # (3,)
    tip_rotation: np.ndarray     # (3, 3)
    clamp_moment: np.ndarray     # (3,) world frame, m(0)
    residual_nm: float


def _hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _internal_force(s, length, forces, tip_force, weight_per_m):
    n = np.array(tip_force, dtype=float) + weight_per_m * (length - s)
    for sk, fk in forces:
        if sk > s:
            n = n + fk
    return n


def _shoot(m0, length, section, R0, forces, tip_force, weight_per_m, rtol, atol):
    """Integrate from the clamp with m(0) = m0; returns (p(L), R(L), m(L))."""
    cinv = 1.0 / np.asarray(section, dtype=float)
    edges = sorted({0.0, length, *[s for s, _ in forces if s < length]})
    y = np.concatenate([np.zeros(3), np.asarray(R0, dtype=float).ravel(), np.asarray(m0, dtype=float)])
    for a, b in zip(edges[:-1], edges[1:]):
        n = _internal_force(0.5 * (a + b), length, forces, tip_force, weight_per_m)  # constant on (a, b)

        def rhs(_s, yy, n=n):
            R = yy[3:12].reshape(3, 3)
            m = yy[12:]
            u = cinv * (R.T @ m)
            t = R[:, 0]
            return np.concatenate([t, (R @ _hat(u)).ravel(), -np.cross(t, n)])

        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{a:g}, {b:g}]: {sol.message}")
        y = sol.y[:, -1]
    return y[:3], y[3:12].reshape(3, 3), y[12:]


def solve_cantilever(length_m: float, section_stiffness_nm2, point_forces=(), *, tip_force_n=(0.0, 0.0, 0.0),
                     weight_n_per_m=(0.0, 0.0, 0.0), clamp_rotation=None, increments: int = 8,
                     rtol: float = 1e-12, atol: float = 1e-14) -> KirchhoffSolution:
    """Equilibrium of a rod clamped at the origin under dead point forces, by shooting.

    ``section_stiffness_nm2`` = (C_1 torsion, C_2 bending about e_2, C_3
    bending about e_3) [N m²] in the section frame; ``point_forces`` =
    ((s, (f_x, f_y, f_z)), ...) with s ∈ (0, L] [m]; ``weight_n_per_m`` =
    ρA g [N/m]; ``clamp_rotation`` the section frame at s = 0 (identity:
    tangent along world x). The clamp moment is continued over
    ``increments`` load steps from the unloaded rod.
    """
    L = float(length_m)
    forces = [(float(s), np.asarray(f, dtype=float)) for s, f in point_forces]
    for s, _ in forces:
        if not (0.0 < s <= L):
            raise ValueError(f"point force at s = {s:g} m is outside (0, L = {L:g} m]")
    R0 = np.eye(3) if clamp_rotation is None else np.asarray(clamp_rotation, dtype=float)
    tip = np.asarray(tip_force_n, dtype=float)
    w = np.asarray(weight_n_per_m, dtype=float)
    m0 = np.zeros(3)
    fun = None
    sol = None
    for k in range(1, int(increments) + 1):
        lam = k / int(increments)
        fk = [(s, lam * f) for s, f in forces]

        def fun(m, fk=fk, lam=lam):
            return _shoot(m, L, section_stiffness_nm2, R0, fk, lam * tip, lam * w, rtol, atol)[2]

        sol = root(fun, m0, method="hybr", options={"xtol": 1e-13})
        m0 = sol.x
    p, R, mL = _shoot(m0, L, section_stiffness_nm2, R0, forces, tip, w, rtol, atol)
    res = float(np.max(np.abs(mL)))
    scale = max(1.0, float(np.max(np.abs(m0))))
    ok = bool(sol.success) and res < 1e-9 * scale and math.isfinite(res)
    return KirchhoffSolution(ok, str(sol.message), p, R, m0.copy(), res)
