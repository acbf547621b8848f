"""Legendre modes: orthogonality, exact integrals, Gram diagonal."""

import numpy as np
import pytest

from cpr_sim.energy import basis


@pytest.mark.parametrize("normalised", [True, False])
def test_orthogonality_and_gram(normalised):
    length, n = 0.56, 7
    x, w = basis.gauss_legendre(12, 0.0, length)  # exact for degree 23 >= 2(n-1)
    phi = basis.mode_values(x, length, n, normalised)
    gram = phi.T @ (w[:, None] * phi)
    np.testing.assert_allclose(gram, np.diag(basis.mode_gram_diagonal(length, n, normalised)),
                               atol=1e-14)


def test_integrals_are_exact_antiderivatives():
    length, n = 1.3, 6
    s = np.linspace(0.0, length, 9)
    psi = basis.mode_integrals(s, length, n)
    # integrate each interval [0, s] with a Gauss rule exact for the polynomial degree
    for i, si in enumerate(s):
        x, w = basis.gauss_legendre(6, 0.0, si)
        np.testing.assert_allclose(w @ basis.mode_values(x, length, n), psi[i], atol=1e-14)
    assert np.all(psi[0] == 0.0)


def test_legendre_values_match_numpy():
    xi = np.linspace(-1, 1, 11)
    ours = basis.legendre_values(xi, 5)
    ref = np.stack([np.polynomial.legendre.Legendre.basis(k)(xi) for k in range(5)], axis=1)
    np.testing.assert_allclose(ours, ref, atol=1e-15)
