"""One Cosserat rod (Kirchhoff: no shear, no extension) with assumed strain modes.

Conventions (fixed; the robot assembly depends on them)
--------------------------------------------------------
* World frame: motion plane xy, z normal to it.  A rod is clamped at a base
  frame (p_0, R_0); with R_0 = I its tangent is +x.
* Local section frame: e_1 = tangent, e_2 = in-plane normal, e_3 = normal to
  the motion plane (world x, y, z at a clamp with R_0 = I).  p' = R e_1.
* Strain in the local frame u = (u_1, u_2, u_3) = (twist about e_1,
  out-of-plane bending about e_2, in-plane bending about e_3).
* **Stiffness mapping.** ``stiffness_nm2 = (K_x, K_y, K_z)`` is given in the
  paper's order (in-plane bending, out-of-plane bending, torsion), so
  K_x ↔ u_3, K_y ↔ u_2, K_z ↔ u_1.  The elastic coordinates are ordered the
  same way, in blocks of N_f: q_e = [in-plane (u_3, K_x), out-of-plane
  (u_2, K_y), torsion (u_1, K_z)].  Planar rods have only the first block.
  This is the one place the mapping is defined (:data:`BLOCK_COMPONENT`).
* Clamp (motor) angle q_a rotates the base about world z through the origin:
  R_0 = Rz(q_a) R_clamp, p_0 = Rz(q_a) p_clamp.  Derivatives are taken with
  respect to v = [q_e, q_a] (n = n_e + 1 columns, q_a last).

Energy
------
V = ½ ∫ uᵀ K u ds − ρA gᵀ ∫ p ds − Fᵀ p_tip − M_z ψ_tip.
The paper (Eq. 3) writes the elastic term without the ½; the ½ is the
physical strain energy (with it ∇V = 0 is the usual moment balance
m = K u).  With orthogonal Legendre modes the elastic term is the constant
diagonal form ½ q_eᵀ diag(K_b ∫φ_k²) q_e.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import basis
from .kernels.planar import planar_kernel
from .kernels.spatial import GAUSS_C, spatial_frames, spatial_kernel

__all__ = ["Rod", "RodLoads", "RodKinematics", "RodEnergy", "BLOCK_COMPONENT",
           "evaluate_kinematics", "elastic_energy", "gravity_energy", "tip_load_energy",
           "point_force_energy", "point_moment_energy",
           "rod_energy", "centerline", "max_bending_curvature", "bending_curvature_table", "rot_z",
           "DEFAULT_PLANAR_STEPS", "DEFAULT_SPATIAL_STEPS", "PLANAR_GAUSS_POINTS"]

#: local strain component (0 = u_1 twist, 1 = u_2 out-of-plane, 2 = u_3 in-plane)
#: driven by coordinate block b = 0 (K_x), 1 (K_y), 2 (K_z).
BLOCK_COMPONENT = (2, 1, 0)

#: planar: ``steps`` composite Gauss intervals of this many points each
PLANAR_GAUSS_POINTS = 4


def DEFAULT_PLANAR_STEPS(modes: int) -> int:
    """Default planar quadrature intervals: max(4 + N_f // 4, ceil(N_f² / 32)) (5 at N_f = 4, 6 at 8, 32 at 32).

    The Legendre modes oscillate fastest near the rod ends (their zeros crowd
    there as 1/N_f²), so equal intervals must grow as N_f², not N_f: with
    4 + N_f // 4 intervals the EE of the default robot at q = (-40, -140) deg
    drifted by 0.2 um at N_f = 24 and 0.4 um at 32 and the max strain read
    0.5617 % instead of 0.5527 %; with the N_f² rule both stay at the N_f = 8
    values (EE to 0.1 um, strain to 0.1 %). Unchanged for N_f <= 16.
    """
    return max(4 + modes // 4, -(-modes * modes // 32))


def DEFAULT_SPATIAL_STEPS(modes: int) -> int:
    """Default Magnus steps: max(3 N_f, ceil(3 N_f² / 16)) (12 at N_f = 4, 24 at 8, 48 at 16, 192 at 32).

    Two Gauss points per step must resolve the highest Legendre mode; with
    3 N_f steps the integration error of the N_f = 8, α = 5 cantilever is
    ~1e-7 L (the modal error is ~5e-7 L), see benchmarks/rod_accuracy.md.
    The modes oscillate fastest near the rod ends (zeros crowd there as
    1/N_f²), so above N_f = 16 the steps grow as N_f²: with 3 N_f steps the
    EE of the default robot at q = (-40, -140) deg read y = -528.3058 mm at
    N_f = 24, -528.3104 at 32 and -528.3518 at 48 (-528.3048 at N_f = 8-16),
    max strain 0.569 % at 32 instead of 0.553 %; with 6 N_f steps (= this
    rule at N_f = 32) the EE stays at -528.3048 mm through N_f = 32 (max
    strain 0.550 %).
    """
    return max(3 * modes, -(-3 * modes * modes // 16))


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _positive(name, value, what="a positive finite number"):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"Rod.{name} must be {what}, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"Rod.{name} must be {what}, got {value!r}")
    return v


@dataclass(frozen=True)
class Rod:
    """An initially straight, inextensible rod discretised by Legendre strain modes.

    Parameters
    ----------
    length_m : flexible length L [m].
    stiffness_nm2 : (K_x, K_y, K_z) = (in-plane bending, out-of-plane bending,
        torsion) [N m²], paper order; see the module docstring for the
        mapping onto local strains.  Planar rods use K_x only (the others must
        still be positive).
    modes : N_f, modes per strain component (≥ 1).
    planar : True for the planar model (N_f coordinates), False for the
        spatial model (3 N_f coordinates).
    linear_density_kg_per_m : ρA [kg/m], used by gravity loads.
    steps : integration steps (planar: composite Gauss intervals of
        :data:`PLANAR_GAUSS_POINTS` points; spatial: 4th-order Magnus steps).
        ``None`` picks :func:`DEFAULT_PLANAR_STEPS` / :func:`DEFAULT_SPATIAL_STEPS`
        (integration error well below the modal error: ≤ ~1e-7 L at N_f = 8,
        α = PL²/EI = 5; see benchmarks/rod_accuracy.md).
    normalised_modes : use φ_k = √(2k+1) P_k so that q_k is a curvature [1/m].
    """

    length_m: float
    stiffness_nm2: tuple = (1.0, 1.0, 1.0)
    modes: int = 4
    planar: bool = True
    linear_density_kg_per_m: float = 0.0
    steps: int | None = None
    normalised_modes: bool = True

    def __post_init__(self):
        object.__setattr__(self, "length_m", _positive("length_m", self.length_m))
        k = np.asarray(self.stiffness_nm2, dtype=float).reshape(-1) \
            if not isinstance(self.stiffness_nm2, (int, float)) else None
        if k is None or k.shape != (3,):
            raise ValueError("Rod.stiffness_nm2 must be three values (K_x in-plane bending, "
                             f"K_y out-of-plane bending, K_z torsion) in N m², got {self.stiffness_nm2!r}")
        for name, v in zip(("K_x", "K_y", "K_z"), k):
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"Rod.stiffness_nm2: {name} must be positive and finite (N m²), "
                                 f"got {v!r}; check the units and the equivalent-beam formulas")
        object.__setattr__(self, "stiffness_nm2", tuple(float(v) for v in k))
        if isinstance(self.modes, bool) or not isinstance(self.modes, (int, np.integer)) or self.modes < 1:
            raise ValueError(f"Rod.modes (N_f) must be an integer >= 1, got {self.modes!r}")
        object.__setattr__(self, "modes", int(self.modes))
        if not isinstance(self.planar, (bool, np.bool_)):
            raise ValueError(f"Rod.planar must be True or False, got {self.planar!r}")
        object.__setattr__(self, "planar", bool(self.planar))
        rho = float(self.linear_density_kg_per_m)
        if not (math.isfinite(rho) and rho >= 0.0):
            raise ValueError("Rod.linear_density_kg_per_m must be finite and >= 0 (kg/m), "
                             f"got {self.linear_density_kg_per_m!r}")
        object.__setattr__(self, "linear_density_kg_per_m", rho)
        steps = self.steps
        if steps is None:
            steps = DEFAULT_PLANAR_STEPS(int(self.modes)) if self.planar else DEFAULT_SPATIAL_STEPS(int(self.modes))
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ValueError(f"Rod.steps must be an integer >= 1 or None (default), got {self.steps!r}")
        object.__setattr__(self, "steps", int(steps))

    @property
    def n_elastic(self) -> int:
        """Number of elastic coordinates n_e (N_f planar, 3 N_f spatial)."""
        return self.modes if self.planar else 3 * self.modes

    @property
    def n_variables(self) -> int:
        """n = n_e + 1 (q_e and the clamp angle q_a)."""
        return self.n_elastic + 1

    def elastic_diagonal(self) -> np.ndarray:
        """Diagonal of the elastic Hessian, (n_e,): K_block ∫φ_k² ds."""
        gram = basis.mode_gram_diagonal(self.length_m, self.modes, self.normalised_modes)
        blocks = 1 if self.planar else 3
        return np.concatenate([self.stiffness_nm2[b] * gram for b in range(blocks)])


def _vector3(owner: str, value) -> tuple:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{owner} must be three finite numbers (x, y, z), got {value!r}")
    return tuple(float(v) for v in arr)


def _point_list(name: str, items) -> tuple:
    out = []
    try:
        entries = list(items)
    except TypeError:
        raise ValueError(f"RodLoads.{name} must be a sequence of (arc_length_m, (x, y, z)) pairs, "
                         f"got {items!r}") from None
    for i, item in enumerate(entries):
        try:
            s, vec = item
            s = float(s)
        except (TypeError, ValueError):
            raise ValueError(f"RodLoads.{name}[{i}] must be a pair (arc_length_m, (x, y, z)), got {item!r}") from None
        if not (math.isfinite(s) and s > 0.0):
            raise ValueError(f"RodLoads.{name}[{i}]: arc length must be a positive finite number of metres "
                             f"(0 < s <= L), got {s!r}")
        out.append((s, _vector3(f"RodLoads.{name}[{i}] vector", vec)))
    return tuple(out)


@dataclass(frozen=True)
class RodLoads:
    """Dead loads on one rod (world frame, SI): fixed in magnitude and direction.

    tip_force_n : force at the tip [N] (the same as a point force at s = L).
    point_forces : ((s, (f_x, f_y, f_z)), ...): forces [N] at arc lengths
        s ∈ (0, L] [m], any number, 3-D.  Their potential −Σ F_kᵀ p(s_k) is
        exact, with exact gradient and Hessian (the integration grid ends an
        interval at every s_k, see :func:`evaluate_kinematics`).
    tip_moment_nm, point_moments : moments [N m] at the tip / at arc lengths
        ((s, (m_x, m_y, m_z)), ...).
        *Planar rods* take the z component anywhere: −M_z θ(s_k) is the exact
        potential of an in-plane moment (θ linear in the coordinates).
        *Spatial rods* take only a tip moment about z, with the potential
        −M_z ψ_tip (ψ_tip the in-plane angle of the tip tangent; its gradient
        is the fixed-axis moment M_z e_z to first order about in-plane states).
        A world-fixed 3-D moment has no potential for finite 3-D rotations
        (its virtual work M·δθ is not the variation of any function of the
        pose), so its load stiffness is not symmetric: the equilibrium would
        no longer be a stationary point of an energy, and the reduced-Hessian
        stability test, which this package applies to every equilibrium,
        would not be valid for it.  Spatial rods therefore refuse x/y moment
        components and interior moments with a message, rather than give a
        stability verdict that is not justified; apply such a moment as a
        force couple (two point forces), which is conservative.
    gravity_m_per_s2 : acceleration of gravity acting on ρA.
    Planar rods ignore the out-of-plane parts (f_z, m_x, m_y, g_z).
    """

    tip_force_n: tuple = (0.0, 0.0, 0.0)
    tip_moment_nm: tuple = (0.0, 0.0, 0.0)
    gravity_m_per_s2: tuple = (0.0, 0.0, 0.0)
    point_forces: tuple = ()
    point_moments: tuple = ()

    def __post_init__(self):
        for name in ("tip_force_n", "tip_moment_nm", "gravity_m_per_s2"):
            object.__setattr__(self, name, _vector3(f"RodLoads.{name}", getattr(self, name)))
        for name in ("point_forces", "point_moments"):
            object.__setattr__(self, name, _point_list(name, getattr(self, name)))

    @property
    def force_points(self) -> tuple:
        """Arc lengths of the point forces, in their order."""
        return tuple(s for s, _ in self.point_forces)

    def scaled(self, factor: float) -> "RodLoads":
        f = float(factor)
        return RodLoads(tuple(f * v for v in self.tip_force_n), tuple(f * v for v in self.tip_moment_nm),
                        tuple(f * v for v in self.gravity_m_per_s2),
                        tuple((s, tuple(f * v for v in vec)) for s, vec in self.point_forces),
                        tuple((s, tuple(f * v for v in vec)) for s, vec in self.point_moments))


class RodKinematics(NamedTuple):
    """Tip pose, ∫p ds and their exact derivatives w.r.t. v = [q_e, q_a].

    Shapes (n = n_e + 1): tip_position (3,), tip_rotation (3, 3),
    d_tip_position (3, n), tip_twist (3, n) with ∂R/∂v_k = hat(w_k) R,
    dd_tip_position (3, n, n), dd_tip_rotation (3, 3, n, n),
    position_integral (3,), d_position_integral (3, n),
    dd_position_integral (3, n, n); at the K arc lengths asked for
    (``points``): point_positions (K, 3), d_point_positions (K, 3, n),
    dd_point_positions (K, 3, n, n).  Derivative arrays beyond the requested
    ``order`` are zero.
    """

    tip_position: np.ndarray
    tip_rotation: np.ndarray
    d_tip_position: np.ndarray
    tip_twist: np.ndarray
    dd_tip_position: np.ndarray
    dd_tip_rotation: np.ndarray
    position_integral: np.ndarray
    d_position_integral: np.ndarray
    dd_position_integral: np.ndarray
    point_positions: np.ndarray = np.zeros((0, 3))
    d_point_positions: np.ndarray = np.zeros((0, 3, 0))
    dd_point_positions: np.ndarray = np.zeros((0, 3, 0, 0))


def _intervals(length: float, steps: int, breaks: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integration intervals (start (J,), length (J,)) and, per break, the index of the interval it ends.

    Without breaks: ``steps`` equal intervals. With breaks (interior arc
    lengths, ascending, in (0, L)) each segment between neighbouring breaks
    gets ⌈steps · segment / L⌉ equal intervals, so no interval is longer
    than L / steps and every break is an interval end (where a point load's
    position is a partial sum of the scheme).
    """
    if not breaks:
        h = length / steps
        return np.arange(steps) * h, np.full(steps, h), np.zeros(0, dtype=np.int64)
    edges = (0.0, *breaks, length)
    starts, widths, ends = [], [], []
    for a, b in zip(edges[:-1], edges[1:]):
        count = max(1, math.ceil(steps * (b - a) / length - 1e-9))
        hseg = (b - a) / count
        starts.extend(a + i * hseg for i in range(count))
        widths.extend([hseg] * count)
        ends.append(len(starts) - 1)
    return np.array(starts), np.array(widths), np.array(ends[:-1], dtype=np.int64)


def _check_breaks(length: float, breaks) -> tuple:
    b = tuple(sorted({float(x) for x in breaks}))
    if any(not (0.0 < x < length) for x in b):
        raise ValueError(f"interior breaks must lie in (0, L = {length:g} m), got {b}")
    return b


@functools.lru_cache(maxsize=256)
def planar_tables(length, modes, steps, normalised, breaks=()):
    """Planar quadrature tables (psi (M, N), weights (M,), lever L − s (M,), psi_tip (N,), break nodes (B,)).

    ``breaks``: interior arc lengths (ascending) that must end an interval;
    the last item holds, per break, the index of its interval's last node.
    """
    breaks = _check_breaks(length, breaks)
    nodes, weights = [], []
    x, w = basis.gauss_legendre(PLANAR_GAUSS_POINTS)
    if breaks:
        starts, widths, ends = _intervals(length, steps, breaks)
        for a, h in zip(starts, widths):
            nodes.append(a + h * x)
            weights.append(h * w)
    else:  # equal intervals (kept literally: default results stay bit-identical)
        h = length / steps
        for j in range(steps):
            nodes.append(j * h + h * x)
            weights.append(h * w)
        ends = np.zeros(0, dtype=np.int64)
    s = np.concatenate(nodes)
    wts = np.concatenate(weights)
    psi = np.ascontiguousarray(basis.mode_integrals(s, length, modes, normalised))
    psi_tip = basis.mode_integrals(np.array([length]), length, modes, normalised)[0]
    out = (psi, wts, length - s, np.ascontiguousarray(psi_tip),
           (ends + 1) * PLANAR_GAUSS_POINTS - 1)
    for a in out:
        a.setflags(write=False)
    return out


@functools.lru_cache(maxsize=256)
def spatial_tables(length, modes, steps, normalised, breaks=()):
    """Spatial Magnus tables (phi (J, 3, 2, N), frac (3,), step lengths (J,), step starts (J,), break steps (B,)).

    ``breaks``: interior arc lengths (ascending) that must end a step; the
    last item holds, per break, the index of the step it ends.
    """
    breaks = _check_breaks(length, breaks)
    s0, hs, ends = _intervals(length, steps, breaks)
    c1, c2 = GAUSS_C
    frac = np.array([1.0, c1, c2])
    phi = np.empty((s0.size, 3, 2, modes))
    for j in range(s0.size):
        for xi in range(3):
            hx = frac[xi] * hs[j]
            s = s0[j] + hx * np.array([c1, c2])
            phi[j, xi] = basis.mode_values(s, length, modes, normalised)
    out = (phi, frac, hs, s0, ends)
    for a in out:
        a.setflags(write=False)
    return out


def point_nodes(length: float, points, breaks: tuple, break_nodes: np.ndarray, last: int) -> np.ndarray:
    """Kernel ``snap`` index of each arc length in ``points`` (each in ``breaks`` or equal to L)."""
    out = np.empty(len(points), dtype=np.int64)
    for i, s in enumerate(points):
        out[i] = last if s == length else break_nodes[breaks.index(s)]
    return out


def _clamp(rod, clamp_angle, clamp_position, clamp_rotation):
    rz = rot_z(float(clamp_angle))
    pc = np.asarray(clamp_position, dtype=float).reshape(3)
    Rc = np.eye(3) if clamp_rotation is None else np.asarray(clamp_rotation, dtype=float).reshape(3, 3)
    return rz @ Rc, rz @ pc, Rc


def _planar_clamp_angle(Rc):
    if abs(Rc[2, 2] - 1.0) > 1e-9 or np.any(np.abs(Rc[2, :2]) > 1e-9) or np.any(np.abs(Rc[:2, 2]) > 1e-9):
        raise ValueError("planar rods need clamp_rotation to be a rotation about z (motion-plane normal); "
                         "use a spatial rod (planar=False) for out-of-plane clamps")
    return math.atan2(Rc[1, 0], Rc[0, 0])


def check_q(rod, q_e):
    q = np.ascontiguousarray(q_e, dtype=float).reshape(-1)
    if q.shape != (rod.n_elastic,):
        raise ValueError(f"q_e must have {rod.n_elastic} entries for this rod "
                         f"({'planar' if rod.planar else 'spatial'}, N_f = {rod.modes}), got {q.shape}")
    return q


def check_points(rod: Rod, points) -> tuple:
    """The arc lengths ``points`` as floats, each in (0, L] (ValueError naming the bad one)."""
    out = []
    for s in points:
        try:
            v = float(s)
        except (TypeError, ValueError):
            raise ValueError(f"arc length of a point load must be a number in (0, L], got {s!r}") from None
        if not (math.isfinite(v) and 0.0 < v <= rod.length_m * (1.0 + 1e-12)):
            raise ValueError(f"arc length of a point load must lie in (0, L = {rod.length_m:g} m], got {v!r} m; "
                             "a load at s = 0 acts on the clamp and does no work")
        out.append(min(v, rod.length_m))
    return tuple(out)


def interior_breaks(rod: Rod, points) -> tuple:
    """Sorted distinct arc lengths of ``points`` strictly inside the rod (the integration breaks)."""
    return tuple(sorted({s for s in points if s < rod.length_m}))


def evaluate_kinematics(rod: Rod, q_e, clamp_angle: float = 0.0, clamp_position=(0.0, 0.0, 0.0),
                        clamp_rotation=None, order: int = 2, points=()) -> RodKinematics:
    """Tip pose and ∫p ds of ``rod`` at ``q_e`` with exact derivatives up to ``order``.

    The base frame is R_0 = Rz(clamp_angle) clamp_rotation,
    p_0 = Rz(clamp_angle) clamp_position; derivatives are with respect to
    v = [q_e, clamp_angle].  ``points``: arc lengths s ∈ (0, L] where the
    positions p(s) are wanted too (for point loads); the integration grid then
    ends an interval at each of them, so p(s) is a partial sum of the same
    scheme (and the tip values change at the level of the integration error).
    """
    q = check_q(rod, q_e)
    pts = check_points(rod, points)
    breaks = interior_breaks(rod, pts)
    order_idx = np.argsort(np.asarray(pts, dtype=float), kind="stable")
    sorted_pts = [pts[i] for i in order_idx]
    R0, p0, Rc = _clamp(rod, clamp_angle, clamp_position, clamp_rotation)
    if rod.planar:
        theta0 = float(clamp_angle) + _planar_clamp_angle(Rc)
        psi, wts, lever, psi_tip, ends = planar_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes,
                                                       breaks)
        snap = point_nodes(rod.length_m, sorted_pts, breaks, ends, wts.shape[0] - 1)
        out = planar_kernel(q, theta0, p0, psi, wts, lever, psi_tip, rod.length_m, int(order), snap)
    else:
        phi, frac, hs, s0, ends = spatial_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes, breaks)
        snap = point_nodes(rod.length_m, sorted_pts, breaks, ends, hs.shape[0] - 1)
        out = spatial_kernel(q, phi, frac, hs, s0, np.ascontiguousarray(R0), p0, rod.length_m, int(order), snap)
    out = list(out)
    if len(pts) > 1:
        inverse = np.empty_like(order_idx)
        inverse[order_idx] = np.arange(len(pts))
        out[9:] = [a[inverse] for a in out[9:]]
    return RodKinematics(*out)


def centerline(rod: Rod, q_e, clamp_angle: float = 0.0, clamp_position=(0.0, 0.0, 0.0),
               clamp_rotation=None, num_points: int = 101):
    """Sampled centreline for plotting: (s (M,), p (M, 3), R (M, 3, 3)).

    Uses the same scheme as :func:`evaluate_kinematics` with ``num_points − 1``
    steps (planar: closed-form θ and 8-point Gauss per interval), no derivatives.
    """
    q = check_q(rod, q_e)
    R0, p0, Rc = _clamp(rod, clamp_angle, clamp_position, clamp_rotation)
    m = max(int(num_points), 2)
    s = np.linspace(0.0, rod.length_m, m)
    if rod.planar:
        theta0 = float(clamp_angle) + _planar_clamp_angle(Rc)
        x, w = basis.gauss_legendre(8)
        h = s[1] - s[0]
        nodes = (s[:-1, None] + h * x[None, :]).ravel()
        th_n = theta0 + basis.mode_integrals(nodes, rod.length_m, rod.modes, rod.normalised_modes) @ q
        inc = np.stack([np.cos(th_n), np.sin(th_n)], axis=1).reshape(m - 1, 8, 2)
        inc = np.einsum("ijk,j->ik", inc, h * w)
        p = np.zeros((m, 3))
        p[:, :2] = p0[:2] + np.vstack([np.zeros((1, 2)), np.cumsum(inc, axis=0)])
        p[:, 2] = p0[2]
        th = theta0 + basis.mode_integrals(s, rod.length_m, rod.modes, rod.normalised_modes) @ q
        R = np.stack([rot_z(t) for t in th])
        return s, p, R
    sub = Rod(rod.length_m, rod.stiffness_nm2, rod.modes, False, rod.linear_density_kg_per_m,
              m - 1, rod.normalised_modes)
    phi, frac, hs, _, _ = spatial_tables(sub.length_m, sub.modes, sub.steps, sub.normalised_modes)
    R, p = spatial_frames(q, phi, frac, hs, np.ascontiguousarray(R0), p0)
    return s, p, R


@functools.lru_cache(maxsize=64)
def _curvature_table(length, modes, normalised, samples):
    s = np.linspace(0.0, length, samples)
    phi = np.ascontiguousarray(basis.mode_values(s, length, modes, normalised))
    phi.setflags(write=False)
    return phi


def bending_curvature_table(rod: Rod, samples: int = 201) -> np.ndarray:
    """The mode values φ_k(s) at ``samples`` equally spaced points of the rod, (samples, N_f), read only:
    the curvature components there are φ @ (a block of q_e) (:func:`max_bending_curvature`)."""
    return _curvature_table(rod.length_m, rod.modes, rod.normalised_modes, int(samples))


def max_bending_curvature(rod: Rod, q_e, samples: int = 201) -> float:
    """max_s |bending curvature| = max √(u_2² + u_3²) (strain check ε = r κ)."""
    q = check_q(rod, q_e)
    phi = _curvature_table(rod.length_m, rod.modes, rod.normalised_modes, int(samples))
    n = rod.modes
    u3 = phi @ q[:n]
    u2 = np.zeros_like(u3) if rod.planar else phi @ q[n:2 * n]
    return float(np.max(np.hypot(u2, u3)))


# ----------------------------------------------------------------------------- energies
class RodEnergy(NamedTuple):
    """Energy value with gradient (n,) and Hessian (n, n) w.r.t. v = [q_e, q_a]."""

    value: float
    gradient: np.ndarray
    hessian: np.ndarray


def elastic_energy(rod: Rod, q_e) -> RodEnergy:
    """½ ∫ uᵀ K u ds = ½ q_eᵀ diag(d) q_e (paper Eq. 3 without its missing ½)."""
    q = check_q(rod, q_e)
    d = rod.elastic_diagonal()
    n = rod.n_variables
    g = np.zeros(n)
    g[:-1] = d * q
    H = np.zeros((n, n))
    H[np.arange(n - 1), np.arange(n - 1)] = d
    return RodEnergy(0.5 * float(np.dot(d * q, q)), g, H)


def gravity_energy(rod: Rod, kin: RodKinematics, gravity_m_per_s2) -> RodEnergy:
    """−ρA gᵀ ∫p ds."""
    g = -rod.linear_density_kg_per_m * np.asarray(gravity_m_per_s2, dtype=float)
    if rod.planar:
        g = g * np.array([1.0, 1.0, 0.0])
    return RodEnergy(float(g @ kin.position_integral), g @ kin.d_position_integral,
                     np.einsum("i,ikl->kl", g, kin.dd_position_integral))


def _in_plane_tip_angle(rod, q, kin, clamp_angle, clamp_rotation):
    """ψ = angle of the tip tangent projected on xy, its gradient and Hessian."""
    R = kin.tip_rotation
    n = rod.n_variables
    if rod.planar:
        th0 = float(clamp_angle) + _planar_clamp_angle(_clamp(rod, 0.0, (0, 0, 0), clamp_rotation)[2])
        psi_tip = basis.mode_integrals(np.array([rod.length_m]), rod.length_m, rod.modes,
                                       rod.normalised_modes)[0]
        return th0 + float(psi_tip @ q), kin.tip_twist[2].copy(), np.zeros((n, n))
    t = R[:, 0]
    w = kin.tip_twist
    dt = np.cross(w.T, t).T  # (3, n)
    ddt = kin.dd_tip_rotation[:, 0]  # (3, n, n)
    x, y = t[0], t[1]
    r2 = x * x + y * y
    if r2 < 1e-12:
        raise ValueError("tip tangent is normal to the motion plane: the in-plane tip angle of the "
                         "z-moment potential is undefined")
    # ψ = atan2(y, x): ψ_x = −y/r², ψ_y = x/r², second derivatives of atan2
    gx, gy = -y / r2, x / r2
    hxx, hyy, hxy = 2 * x * y / r2**2, -2 * x * y / r2**2, (y * y - x * x) / r2**2
    grad = gx * dt[0] + gy * dt[1]
    hess = (gx * ddt[0] + gy * ddt[1] + hxx * np.outer(dt[0], dt[0]) + hyy * np.outer(dt[1], dt[1])
            + hxy * (np.outer(dt[0], dt[1]) + np.outer(dt[1], dt[0])))
    # branch: closest to the in-plane angle the in-plane block alone would give
    Rc = _clamp(rod, 0.0, (0, 0, 0), clamp_rotation)[2]
    psi_tip = basis.mode_integrals(np.array([rod.length_m]), rod.length_m, rod.modes, rod.normalised_modes)[0]
    guess = float(clamp_angle) + math.atan2(Rc[1, 0], Rc[0, 0]) + float(psi_tip @ q[:rod.modes])
    psi = math.atan2(y, x)
    psi = guess + (psi - guess + math.pi) % (2 * math.pi) - math.pi
    return psi, grad, 0.5 * (hess + hess.T)


def tip_load_energy(rod: Rod, q_e, kin: RodKinematics, tip_force_n, tip_moment_nm=(0.0, 0.0, 0.0),
                    clamp_angle: float = 0.0, clamp_rotation=None) -> RodEnergy:
    """−Fᵀ p_tip − M_z ψ_tip (see :class:`RodLoads` for the moment potential)."""
    q = check_q(rod, q_e)
    f = np.asarray(tip_force_n, dtype=float).reshape(3)
    m = np.asarray(tip_moment_nm, dtype=float).reshape(3)
    if rod.planar:
        f = f * np.array([1.0, 1.0, 0.0])
    elif abs(m[0]) > 0.0 or abs(m[1]) > 0.0:
        raise ValueError("tip_moment_nm: only the z component (normal to the motion plane) is supported "
                         "for spatial rods; a fixed-axis 3-D moment is not conservative for large rotations. "
                         "Apply out-of-plane moments as a force couple on a platform instead.")
    value = -float(f @ kin.tip_position)
    grad = -(f @ kin.d_tip_position)
    hess = -np.einsum("i,ikl->kl", f, kin.dd_tip_position)
    if m[2] != 0.0:
        psi, dpsi, ddpsi = _in_plane_tip_angle(rod, q, kin, clamp_angle, clamp_rotation)
        value -= m[2] * psi
        grad = grad - m[2] * dpsi
        hess = hess - m[2] * ddpsi
    return RodEnergy(value, grad, hess)


def point_force_energy(rod: Rod, kin: RodKinematics, point_forces) -> RodEnergy:
    """−Σ F_kᵀ p(s_k) for ``point_forces`` ((s_k, F_k), ...), from ``kin`` evaluated at ``points`` = (s_k, ...)."""
    n = rod.n_variables
    forces = np.array([f for _, f in point_forces], dtype=float).reshape(-1, 3)
    if kin.point_positions.shape[0] != forces.shape[0]:
        raise ValueError(f"kinematics carry {kin.point_positions.shape[0]} point positions for "
                         f"{forces.shape[0]} point forces: evaluate them with points=loads.force_points")
    if forces.shape[0] == 0:
        return RodEnergy(0.0, np.zeros(n), np.zeros((n, n)))
    if rod.planar:
        forces = forces * np.array([1.0, 1.0, 0.0])
    return RodEnergy(-float(np.einsum("ki,ki->", forces, kin.point_positions)),
                     -np.einsum("ki,kil->l", forces, kin.d_point_positions),
                     -np.einsum("ki,kilm->lm", forces, kin.dd_point_positions))


def point_moment_energy(rod: Rod, q_e, point_moments, clamp_angle: float = 0.0, clamp_rotation=None) -> RodEnergy:
    """−Σ M_z,k θ(s_k) for a planar rod (exact: θ is linear in v, the Hessian is zero).

    Spatial rods refuse point moments (see :class:`RodLoads` for why).
    """
    q = check_q(rod, q_e)
    n = rod.n_variables
    if not point_moments:
        return RodEnergy(0.0, np.zeros(n), np.zeros((n, n)))
    if not rod.planar:
        raise ValueError("RodLoads.point_moments: spatial rods take no point moments (a world-fixed 3-D moment "
                         "has no potential for finite rotations, so the energy-based statics and stability test "
                         "do not apply to it); use tip_moment_nm = (0, 0, M_z), or apply the moment as a force "
                         "couple with two point_forces")
    pts = check_points(rod, [s for s, _ in point_moments])
    th0 = float(clamp_angle) + _planar_clamp_angle(_clamp(rod, 0.0, (0, 0, 0), clamp_rotation)[2])
    psi = basis.mode_integrals(np.asarray(pts), rod.length_m, rod.modes, rod.normalised_modes)  # (K, N)
    mz = np.array([m[2] for _, m in point_moments])
    grad = np.zeros(n)
    grad[:-1] = -(mz @ psi)
    grad[-1] = -float(mz.sum())
    return RodEnergy(-float(mz @ (th0 + psi @ q)), grad, np.zeros((n, n)))


def rod_energy(rod: Rod, loads: RodLoads, q_e, clamp_angle: float = 0.0,
               clamp_position=(0.0, 0.0, 0.0), clamp_rotation=None, kin: RodKinematics | None = None) -> RodEnergy:
    """Total potential energy of one loaded rod, with gradient and Hessian over v = [q_e, q_a].

    ``kin``, if given, must be evaluated with ``points=loads.force_points``.
    """
    q = check_q(rod, q_e)
    if kin is None:
        kin = evaluate_kinematics(rod, q, clamp_angle, clamp_position, clamp_rotation, order=2,
                                  points=loads.force_points)
    e = elastic_energy(rod, q)
    t = tip_load_energy(rod, q, kin, loads.tip_force_n, loads.tip_moment_nm, clamp_angle, clamp_rotation)
    value, grad, hess = e.value + t.value, e.gradient + t.gradient, e.hessian + t.hessian
    if rod.linear_density_kg_per_m > 0.0 and any(loads.gravity_m_per_s2):
        gr = gravity_energy(rod, kin, loads.gravity_m_per_s2)
        value, grad, hess = value + gr.value, grad + gr.gradient, hess + gr.hessian
    if loads.point_forces:
        pf = point_force_energy(rod, kin, loads.point_forces)
        value, grad, hess = value + pf.value, grad + pf.gradient, hess + pf.hessian
    if loads.point_moments:
        pm = point_moment_energy(rod, q, loads.point_moments, clamp_angle, clamp_rotation)
        value, grad, hess = value + pm.value, grad + pm.gradient, hess + pm.hessian
    return RodEnergy(value, grad, hess)
