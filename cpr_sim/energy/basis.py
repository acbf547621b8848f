"""Legendre assumed-strain modes on [0, L].

Each strain component is expanded as u(s) = Σ_k q_k φ_k(s), k = 0..N_f-1, with

    φ_k(s) = c_k P_k(ξ),   ξ = 2 s / L − 1,

P_k the Legendre polynomials and c_k = √(2k+1) when ``normalised`` (default)
or c_k = 1.  With the normalised modes (1/L) ∫_0^L φ_k φ_l ds = δ_kl, so each
coordinate q_k has the units of a curvature [1/m] (q_0 is the mean curvature)
and the strain energy of one component with stiffness K is ½ K L Σ q_k².

Array shapes: ``s`` is any 1-D array of arc lengths (M,), outputs are (M, N_f).
"""

from __future__ import annotations

import numpy as np

__all__ = ["legendre_values", "mode_values", "mode_integrals", "mode_gram_diagonal",
           "gauss_legendre"]


def legendre_values(xi: np.ndarray, count: int) -> np.ndarray:
    """P_0..P_{count-1} at ``xi`` (M,) by the Bonnet recurrence; returns (M, count)."""
    xi = np.asarray(xi, dtype=float).reshape(-1)
    out = np.empty((xi.size, max(count, 1)))
    out[:, 0] = 1.0
    if count > 1:
        out[:, 1] = xi
    for k in range(1, count - 1):
        out[:, k + 1] = ((2 * k + 1) * xi * out[:, k] - k * out[:, k - 1]) / (k + 1)
    return out[:, :count]


def _scale(count: int, normalised: bool) -> np.ndarray:
    k = np.arange(count)
    return np.sqrt(2.0 * k + 1.0) if normalised else np.ones(count)


def mode_values(s: np.ndarray, length: float, count: int, normalised: bool = True) -> np.ndarray:
    """φ_k(s), shape (M, count)."""
    xi = 2.0 * np.asarray(s, dtype=float).reshape(-1) / length - 1.0
    return legendre_values(xi, count) * _scale(count, normalised)


def mode_integrals(s: np.ndarray, length: float, count: int, normalised: bool = True) -> np.ndarray:
    """Ψ_k(s) = ∫_0^s φ_k(σ) dσ exactly, shape (M, count).

    Uses ∫_{-1}^ξ P_k = (P_{k+1}(ξ) − P_{k−1}(ξ)) / (2k+1) for k ≥ 1 and ξ + 1
    for k = 0, times the Jacobian L/2.
    """
    xi = 2.0 * np.asarray(s, dtype=float).reshape(-1) / length - 1.0
    p = legendre_values(xi, count + 1)
    out = np.empty((xi.size, count))
    out[:, 0] = xi + 1.0
    for k in range(1, count):
        out[:, k] = (p[:, k + 1] - p[:, k - 1]) / (2 * k + 1)
    return 0.5 * length * out * _scale(count, normalised)


def mode_gram_diagonal(length: float, count: int, normalised: bool = True) -> np.ndarray:
    """∫_0^L φ_k² ds (the Gram matrix is diagonal): L (normalised) or L/(2k+1)."""
    k = np.arange(count)
    return np.full(count, float(length)) if normalised else length / (2.0 * k + 1.0)


def gauss_legendre(points: int, a: float = 0.0, b: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [a, b]."""
    x, w = np.polynomial.legendre.leggauss(points)
    return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w
