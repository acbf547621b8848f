"""Kinematics and mass matrices of Exudyn's RigidBodyRxyz nodes in closed form, vectorised over many items.

Exudyn's conventions (1.13.6) as measured against ``mbs.ComputeItem``; :mod:`.tangent` uses these only where,
when its plan is built, they equal ComputeItem for every item they replace (its module docstring):

* A = Rx(θ₀) Ry(θ₁) Rz(θ₂); ω = G θ̇ with the global G = [[1, 0, s₁], [0, c₀, -s₀c₁], [0, s₀, c₀c₁]],
  Ḡ = AᵀG (body frame); a rigid marker's rotation Jacobian is the global [0 | G];
* a marker at local position b: position Jacobian [I | -A b̃ Ḡ] (a node marker: b = 0);
* d(Jᵀv)/dq for v = [f, t]: in the rotation block Ḡᵀ b̃ ũ Ḡ + ∂(Ḡᵀw)/∂θ + ∂(Gᵀt)/∂θ at fixed u = Aᵀf,
  w = b × u;
* a RigidBody's mass [[m I, -m A c̃ Ḡ], [sym., Ḡᵀ J Ḡ]]; a BeamGeometricallyExact3D's: 2-point Gauss over
  its linear shape functions with the rotation interpolated on SO(3) (:func:`beam_mass_blocks`).

Products are summed in the order Exudyn sums them (:func:`mul33`), so that the joints' constraint Jacobians
come out bit for bit on the machines we checked.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rxyz", "d_gt_v", "d_glt_v", "rotation_jacobian", "position_jacobian", "jtv_derivative",
           "beam_mass_blocks", "rigid_mass_blocks", "cross", "skew", "BEAM_MAX_RELATIVE_ANGLE"]

#: the beam mass closed form is used while every element's relative rotation is below this angle (rad)
BEAM_MAX_RELATIVE_ANGLE = 0.5 * np.pi
#: 2-point Gauss rule on [0, 1]: position ξ of each point along the element (weights 1/2)
GAUSS_XI = (0.5 - 0.5 / np.sqrt(3.0), 0.5 + 0.5 / np.sqrt(3.0))


def mul33(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for stacks of (3, 3) @ (3, m), summed left to right as Exudyn's small-matrix products."""
    return (a[..., :, 0, None] * b[..., None, 0, :] + a[..., :, 1, None] * b[..., None, 1, :]
            + a[..., :, 2, None] * b[..., None, 2, :])


def skew(v: np.ndarray) -> np.ndarray:
    """ṽ (ṽ w = v × w) of each row of v (K, 3): (K, 3, 3)."""
    z = np.zeros(v.shape[0])
    return np.stack([z, -v[:, 2], v[:, 1], v[:, 2], z, -v[:, 0], -v[:, 1], v[:, 0], z], axis=1).reshape(-1, 3, 3)


def cross(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    return np.stack([u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1], u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2],
                     u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]], axis=1)


def rxyz(theta: np.ndarray) -> tuple[tuple, np.ndarray, np.ndarray, np.ndarray]:
    """Trigonometry, A, G (ω = G θ̇, global) and Ḡ = AᵀG (ω̄ = Ḡ θ̇) of Tait-Bryan xyz angles (K, 3)."""
    c, s = np.cos(theta), np.sin(theta)
    c0, c1, c2, s0, s1, s2 = c[:, 0], c[:, 1], c[:, 2], s[:, 0], s[:, 1], s[:, 2]
    k = theta.shape[0]
    a, g, gl = np.empty((k, 9)), np.zeros((k, 9)), np.zeros((k, 9))
    a[:, 0], a[:, 1], a[:, 2] = c1 * c2, -c1 * s2, s1
    a[:, 3], a[:, 4], a[:, 5] = s0 * s1 * c2 + c0 * s2, -s0 * s1 * s2 + c0 * c2, -s0 * c1
    a[:, 6], a[:, 7], a[:, 8] = -c0 * s1 * c2 + s0 * s2, c0 * s1 * s2 + s0 * c2, c0 * c1
    g[:, 0], g[:, 2], g[:, 4], g[:, 5], g[:, 7], g[:, 8] = 1.0, s1, c0, -c1 * s0, s0, c0 * c1
    gl[:, 0], gl[:, 1], gl[:, 3], gl[:, 4], gl[:, 6], gl[:, 8] = c1 * c2, s2, -c1 * s2, c2, s1, 1.0
    return (c0, s0, c1, s1, c2, s2), a.reshape(k, 3, 3), g.reshape(k, 3, 3), gl.reshape(k, 3, 3)


def d_gt_v(trig: tuple, v: np.ndarray) -> np.ndarray:
    """∂(Gᵀv)/∂θ at fixed v (K, 3): (K, 3, 3)."""
    c0, s0, c1, s1, _, _ = trig
    d = np.zeros((c0.size, 9))
    d[:, 3] = -s0 * v[:, 1] + c0 * v[:, 2]
    d[:, 6] = -c1 * c0 * v[:, 1] - s0 * c1 * v[:, 2]
    d[:, 7] = c1 * v[:, 0] + s1 * s0 * v[:, 1] - c0 * s1 * v[:, 2]
    return d.reshape(-1, 3, 3)


def d_glt_v(trig: tuple, v: np.ndarray) -> np.ndarray:
    """∂(Ḡᵀv)/∂θ at fixed v (K, 3): (K, 3, 3)."""
    _, _, c1, s1, c2, s2 = trig
    d = np.zeros((c1.size, 9))
    d[:, 1] = -s1 * c2 * v[:, 0] + s1 * s2 * v[:, 1] + c1 * v[:, 2]
    d[:, 2] = -c1 * s2 * v[:, 0] - c1 * c2 * v[:, 1]
    d[:, 5] = c2 * v[:, 0] - s2 * v[:, 1]
    return d.reshape(-1, 3, 3)


def rotation_jacobian(g: np.ndarray) -> np.ndarray:
    """J_r = [0 | G] (K, 3, 6)."""
    jr = np.zeros((g.shape[0], 3, 6))
    jr[:, :, 3:] = g
    return jr


def position_jacobian(a: np.ndarray, gl: np.ndarray, b: np.ndarray) -> np.ndarray:
    """J_p = [I | -A b̃ Ḡ] (K, 3, 6)."""
    nb = -b
    t = np.stack([-gl[:, 1] * nb[:, 2, None] + gl[:, 2] * nb[:, 1, None],
                  gl[:, 0] * nb[:, 2, None] - gl[:, 2] * nb[:, 0, None],
                  -gl[:, 0] * nb[:, 1, None] + gl[:, 1] * nb[:, 0, None]], axis=1)
    jp = np.zeros((a.shape[0], 3, 6))
    jp[:, :, :3] = np.eye(3)
    jp[:, :, 3:] = mul33(a, t)
    return jp


def jtv_derivative(trig: tuple, a: np.ndarray, gl: np.ndarray, b: np.ndarray, v: np.ndarray) -> np.ndarray:
    """d(J_pᵀf + J_rᵀt)/dq at fixed v = [f, t] (K, 6): (K, 6, 6), nonzero in the rotation block only,
    Ḡᵀ b̃ Aᵀ f̃ G + ∂(Ḡᵀw)/∂θ|_{w = b × u} + ∂(Gᵀt)/∂θ with u = Aᵀf; the first term is
    Ḡᵀ b̃ ũ Ḡ = (Ḡᵀu)(Ḡᵀb)ᵀ - (b·u) ḠᵀḠ (G = A Ḡ)."""
    d = np.zeros((a.shape[0], 6, 6))
    rot = d_gt_v(trig, v[:, 3:])
    if np.any(b):
        u = np.einsum("kji,kj->ki", a, v[:, :3])
        glt = np.swapaxes(gl, 1, 2)
        gu, gb = np.einsum("kij,kj->ki", glt, u), np.einsum("kij,kj->ki", glt, b)
        rot += (gu[:, :, None] * gb[:, None, :] - np.einsum("ki,ki->k", b, u)[:, None, None] * (glt @ gl)
                + d_glt_v(trig, cross(b, u)))
    d[:, 3:, 3:] = rot
    return d


def beam_mass_blocks(angles: np.ndarray, mass: np.ndarray, inertia: np.ndarray) -> np.ndarray | None:
    """Mass matrices (E, 12, 12) of BeamGeometricallyExact3D elements, as Exudyn integrates them (2-point Gauss,
    linear shape functions N₀, N₁, the rotation interpolated on SO(3)): translations ρA L [[1/3, 1/6], [1/6, 1/3]],
    rotations Σ_g (L/2) N_a N_b G_aᵀ A_g J A_gᵀ G_b with A_g = A₀ E_g, E_g = exp(N₁ Ω̃), Ω = log(A₀ᵀA₁);
    with G_a = A_a Ḡ_a these are Ḡ₀ᵀ (Σ_g N₀² P_g) Ḡ₀, (RḠ₁)ᵀ (Σ_g N₁² P_g) RḠ₁ and Ḡ₀ᵀ (Σ_g N₀N₁ P_g) RḠ₁,
    P_g = E_g (L/2) J E_gᵀ, R = A₀ᵀA₁. ``angles`` (E, 2, 3): both nodes' angles; ``mass`` (E,): ρA L;
    ``inertia`` (E, 3, 3): J L / 2 (one Gauss point's weight). None if an element's relative rotation exceeds
    ``BEAM_MAX_RELATIVE_ANGLE``."""
    n_e = angles.shape[0]
    _, a, _, gl = rxyz(angles.reshape(-1, 3))
    a, gl = a.reshape(n_e, 2, 3, 3), gl.reshape(n_e, 2, 3, 3)
    r = np.swapaxes(a[:, 0], 1, 2) @ a[:, 1]
    w = 0.5 * np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=1)
    s = np.sqrt(np.einsum("ki,ki->k", w, w))
    phi = np.arctan2(s, 0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1.0))
    if n_e and phi.max() > BEAM_MAX_RELATIVE_ANGLE:
        return None
    small = phi < 1e-8
    safe = np.where(small, 1.0, phi)
    k = skew(w * np.where(small, 1.0, phi / np.where(s > 0, s, 1.0))[:, None])     # Ω̃
    k2 = k @ k
    d = np.arange(3)
    p = []
    for xi in GAUSS_XI:            # E_g = I + sin(ξφ)/φ Ω̃ + (1 - cos(ξφ))/φ² Ω̃²
        c1 = np.where(small, xi, np.sin(xi * phi) / safe)
        c2 = np.where(small, 0.5 * xi * xi, 2.0 * np.sin(0.5 * xi * phi) ** 2 / safe ** 2)
        e = c1[:, None, None] * k + c2[:, None, None] * k2
        e[:, d, d] += 1.0
        p.append(e @ inertia @ np.swapaxes(e, 1, 2))
    na, nb = 1.0 - GAUSS_XI[0], GAUSS_XI[0]       # N₀ at the first point = N₁ at the second, and vice versa
    gl0, h1 = gl[:, 0], r @ gl[:, 1]
    gl0t, h1t = np.swapaxes(gl0, 1, 2), np.swapaxes(h1, 1, 2)
    out = np.zeros((n_e, 12, 12))
    for i, j, f in ((0, 0, 1.0 / 3.0), (6, 6, 1.0 / 3.0), (0, 6, 1.0 / 6.0), (6, 0, 1.0 / 6.0)):
        out[:, i + d, j + d] = mass[:, None] * f
    out[:, 3:6, 3:6] = gl0t @ (na * na * p[0] + nb * nb * p[1]) @ gl0
    out[:, 9:12, 9:12] = h1t @ (nb * nb * p[0] + na * na * p[1]) @ h1
    out[:, 3:6, 9:12] = gl0t @ (na * nb * (p[0] + p[1])) @ h1
    out[:, 9:12, 3:6] = np.swapaxes(out[:, 3:6, 9:12], 1, 2)
    return out


def rigid_mass_blocks(angles: np.ndarray, mass: np.ndarray, inertia: np.ndarray, com: np.ndarray) -> np.ndarray:
    """Mass matrices (B, 6, 6) of RigidBody objects on Rxyz nodes at ``angles`` (B, 3):
    [[m I, -m A c̃ Ḡ], [sym, Ḡᵀ J Ḡ]] (``com``: the centre of mass c, (B, 3); ``inertia`` J (B, 3, 3))."""
    _, a, _, gl = rxyz(angles)
    out = np.zeros((a.shape[0], 6, 6))
    out[:, :3, :3] = mass[:, None, None] * np.eye(3)
    out[:, 3:, 3:] = np.swapaxes(gl, 1, 2) @ inertia @ gl
    off = a @ skew(-mass[:, None] * com) @ gl
    out[:, :3, 3:] = off
    out[:, 3:, :3] = np.swapaxes(off, 1, 2)
    return out
