"""Planar large-deflection cantilever (the elastica), solved independently.

This module is a *reference*: it shares no code with ``cpr_sim`` and is used by
the reference-model, MuJoCo and Exudyn tests alike.

Problem
-------
An inextensible, unshearable, initially straight rod of length ``L`` and
bending stiffness ``EI`` is clamped at the origin with its tangent along +x
and moves in the xy plane.  It carries dead (fixed-direction) loads:

* a tip force ``F = (fx, fy)`` [N],
* a tip moment ``M`` about +z [N m],
* a uniform distributed force ``w = (wx, wy)`` [N/m] (e.g. self weight
  ``w = (0, -rho*A*g)``).

With θ(s) the tangent angle, the internal force transmitted across the section
at s (exerted by the distal part on the proximal part) is known in closed form,
``n(s) = F + w (L - s)``, and moment balance gives the first-order system

    θ' = m / EI,            m' = -(cos θ n_y(s) - sin θ n_x(s)),
    x' = cos θ,             y' = sin θ,

with θ(0) = 0, x(0) = y(0) = 0 and the natural boundary condition m(L) = M.
It is solved by single shooting on the root moment m(0): DOP853 at
rtol = 1e-12 and a secant/Newton iteration, with load continuation from the
linear (Euler–Bernoulli) guess so that large loads (α = PL²/EI = 10 and more)
converge onto the primary (fundamental) branch.

Accuracy: ~1e-11 L on the tip position (checked against the elliptic-integral
tables below and against refinement of the tolerances).

Classical check values (vertical tip load P, α = PL²/EI), from the elliptic
integral solution: K. E. Bisshopp and D. C. Drucker, "Large deflection of
cantilever beams", Quarterly of Applied Mathematics 3 (1945) 272–275, and
K. Mattiasson, "Numerical results from large deflection beam and frame
problems analysed by means of elliptic integrals", Int. J. Numer. Meth. Engng
17 (1981) 145–153 (Table I):

    α      δ_v/L     (L - x_tip)/L   x_tip/L    θ_tip [rad]
    1      0.30172   0.05643         0.94357    0.46135
    2      0.49346   0.16064         0.83936    0.78175
    5      0.71379   0.38763         0.61237    1.21537
    10     0.81061   0.55500         0.44500    1.43029

A second, independent evaluation of the same values is
:func:`tip_load_elliptic` (the first-integral / elliptic-integral form
evaluated by adaptive quadrature); the shooting solver and it agree to ~1e-13.

(The x_tip/L column sometimes quoted as 0.8820 / 0.7068 / 0.4370 / 0.2811 for
these α does not satisfy the elastica; the tests of this module check the
values above, which this solver reproduces to 5 digits.)
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

__all__ = ["ElasticaSolution", "cantilever", "cantilever_tip", "tip_load_elliptic",
           "MATTIASSON_TIP_LOAD_TABLE"]

#: α = PL²/EI -> (x_tip/L, δ_v/L, θ_tip) for a vertical (−y or +y) tip load.
MATTIASSON_TIP_LOAD_TABLE = {
    1.0: (0.94357, 0.30172, 0.46135),
    2.0: (0.83936, 0.49346, 0.78175),
    5.0: (0.61237, 0.71379, 1.21537),
    10.0: (0.44500, 0.81061, 1.43029),
}


class ElasticaSolution(NamedTuple):
    """Centreline of the solved cantilever (SI units)."""

    s: np.ndarray  # (M,) arc length samples
    x: np.ndarray  # (M,)
    y: np.ndarray  # (M,)
    theta: np.ndarray  # (M,) tangent angle
    moment: np.ndarray  # (M,) internal bending moment m(s)


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _pair(name: str, value: Sequence[float]) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite pair (x, y), got {value!r}")
    return arr


def _shoot(m0, length, ei, force, moment, dist, dense=False):
    fx, fy = force
    wx, wy = dist

    def rhs(s, z):
        theta, m = z[0], z[1]
        nx = fx + wx * (length - s)
        ny = fy + wy * (length - s)
        c, sn = math.cos(theta), math.sin(theta)
        return [m / ei, -(c * ny - sn * nx), c, sn]

    sol = solve_ivp(rhs, (0.0, length), [0.0, m0, 0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-14 * max(1.0, abs(m0), length), dense_output=dense)
    if not sol.success:  # pragma: no cover - DOP853 on a smooth problem
        raise RuntimeError(f"elastica integration failed: {sol.message}")
    return sol


def _solve_root_moment(length, ei, force, moment, dist, steps):
    """Root moment m(0) on the primary branch by continuation + secant."""
    # Linear guess: m(0) = M + Fy L + wy L^2/2 (straight-rod statics).
    m0 = 0.0
    for k in range(1, steps + 1):
        lam = k / steps
        f_k, m_k, w_k = lam * force, lam * moment, lam * dist
        if k == 1:
            m0 = m_k + f_k[1] * length + 0.5 * w_k[1] * length**2

        def resid(m_root):
            return _shoot(m_root, length, ei, f_k, m_k, w_k).y[1, -1] - m_k

        scale = max(abs(m0), ei / length, 1e-300)
        r0 = resid(m0)
        m1 = m0 + 1e-4 * scale
        r1 = resid(m1)
        for _ in range(60):
            if r1 == r0:
                break
            m2 = m1 - r1 * (m1 - m0) / (r1 - r0)
            # limit the step to keep the continuation on its branch
            lim = 0.5 * scale
            m2 = min(max(m2, m1 - lim), m1 + lim)
            m0, r0 = m1, r1
            m1, r1 = m2, resid(m2)
            if abs(r1) <= 1e-12 * scale:
                break
        else:  # pragma: no cover
            raise RuntimeError("elastica shooting did not converge; try more continuation steps")
        if abs(r1) > 1e-9 * scale:
            raise RuntimeError(
                f"elastica shooting did not converge (|m(L)-M| = {abs(r1):.3e}); "
                "increase continuation_steps")
        m0 = m1
    return m0


def cantilever(length_m: float, bending_stiffness_nm2: float,
               tip_force_n: Sequence[float] = (0.0, 0.0), tip_moment_nm: float = 0.0,
               distributed_force_n_per_m: Sequence[float] = (0.0, 0.0), *,
               num_points: int = 201, continuation_steps: int | None = None) -> ElasticaSolution:
    """Solve the planar clamped-free elastica; return the sampled centreline.

    Rod clamped at the origin along +x, dead loads as in the module docstring.
    ``continuation_steps`` (default: grows with the load parameter) is the
    number of load increments used to stay on the primary branch.
    """
    length = _check_positive("length_m", length_m)
    ei = _check_positive("bending_stiffness_nm2", bending_stiffness_nm2)
    force = _pair("tip_force_n", tip_force_n)
    dist = _pair("distributed_force_n_per_m", distributed_force_n_per_m)
    moment = float(tip_moment_nm)
    if not math.isfinite(moment):
        raise ValueError(f"tip_moment_nm must be finite, got {tip_moment_nm!r}")
    if continuation_steps is None:
        load = (np.linalg.norm(force) * length**2 + abs(moment) * length
                + np.linalg.norm(dist) * length**3) / ei
        continuation_steps = 1 + int(math.ceil(load))
    m0 = _solve_root_moment(length, ei, force, moment, dist, int(continuation_steps))
    sol = _shoot(m0, length, ei, force, moment, dist, dense=True)
    s = np.linspace(0.0, length, int(num_points))
    z = sol.sol(s)
    return ElasticaSolution(s=s, x=z[2], y=z[3], theta=z[0], moment=z[1])


def cantilever_tip(length_m: float, bending_stiffness_nm2: float,
                   tip_force_n: Sequence[float] = (0.0, 0.0), tip_moment_nm: float = 0.0,
                   distributed_force_n_per_m: Sequence[float] = (0.0, 0.0)) -> tuple[float, float, float]:
    """Tip pose ``(x_tip, y_tip, theta_tip)`` of the planar clamped-free elastica.

    Parameters
    ----------
    length_m : rod length L [m].
    bending_stiffness_nm2 : EI [N m²].
    tip_force_n : dead tip force (fx, fy) [N], any direction.
    tip_moment_nm : dead tip moment about +z [N m].
    distributed_force_n_per_m : uniform dead load (wx, wy) [N/m].

    The rod is clamped at the origin with its tangent along +x; the solution is
    the primary (fundamental) branch reached by load continuation from the
    unloaded rod.  Example: ``cantilever_tip(1, 1, (0, -5))`` gives
    ``(0.61237, -0.71379, -1.18830)`` (Mattiasson 1981, α = 5).
    """
    sol = cantilever(length_m, bending_stiffness_nm2, tip_force_n, tip_moment_nm,
                     distributed_force_n_per_m, num_points=2)
    return float(sol.x[-1]), float(sol.y[-1]), float(sol.theta[-1])


def tip_load_elliptic(alpha: float) -> tuple[float, float, float]:
    """``(x_tip/L, δ_v/L, θ_tip)`` for a tip load perpendicular to the clamp, α = PL²/EI.

    Independent of the shooting solver: the first integral of the elastica,
    θ'² = 2 (P/EI)(sin θ_L − sin θ), gives L√(P/EI)·√2 = ∫_0^θL dθ/√(sin θ_L − sin θ)
    (Bisshopp & Drucker 1945).  The integrals are evaluated with the
    substitution θ = θ_L − t², which removes the end-point singularity, and θ_L
    is found by Brent's method.  Valid for 0 < α (θ_L < π/2).
    """
    alpha = _check_positive("alpha", alpha)

    def integral(theta_l, f):
        def g(t):
            d = math.sin(theta_l) - math.sin(theta_l - t * t)
            if d <= 0.0:
                return f(theta_l) * 2.0 / math.sqrt(2.0 * math.cos(theta_l))
            return f(theta_l - t * t) * 2.0 * t / math.sqrt(2.0 * d)
        return quad(g, 0.0, math.sqrt(theta_l), epsabs=1e-14, epsrel=1e-13, limit=400)[0]

    root = math.sqrt(alpha)
    theta_l = brentq(lambda th: integral(th, lambda _: 1.0) - root, 1e-9, math.pi / 2 - 1e-12,
                     xtol=1e-15)
    x = math.sqrt(2.0 * math.sin(theta_l) / alpha)  # closed form of ∫cos θ ds / L
    y = integral(theta_l, math.sin) / root
    return x, y, theta_l
