"""The bordered matrix of the constrained shift-invert in a fixed pattern (cpr_sim.exudyn.bordered): the same
matrices and solves as assembling them with scipy each time, in either ordering."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from cpr_sim.exudyn import bordered
from cpr_sim.exudyn.bordered import BorderedPattern


def _system(seed: int = 0, n: int = 60, m: int = 12):
    """A banded unsymmetric 'K' (a chain), a diagonal-plus-band 'M' and a sparse full-rank 'C'."""
    rng = np.random.default_rng(seed)
    k = sps.diags([rng.uniform(5, 10, n), rng.uniform(-1, 1, n - 1), rng.uniform(-1, 1, n - 1)], [0, 1, -1])
    mass = sps.diags([rng.uniform(1, 2, n), np.full(n - 1, 0.1), np.full(n - 1, 0.1)], [0, 1, -1])
    rows = np.repeat(np.arange(m), 3)
    cols = (np.arange(m)[:, None] * (n // m) + np.arange(3)[None, :]).ravel()
    c = sps.csr_matrix((rng.uniform(0.5, 1.5, rows.size), (rows, cols)), shape=(m, n))
    return k.tocsr(), mass.tocsr(), c


def _reference(k, mass, c, sigma, scale):
    ks, ms = 0.5 * (k + k.T), 0.5 * (mass + mass.T)
    return sps.bmat([[ks - sigma * ms, scale * c.T], [scale * c, None]], format="csc"), ks, ms


@pytest.mark.parametrize("rcm", [True, False])
def test_the_pattern_gives_the_matrices_and_solves_of_a_fresh_assembly(monkeypatch, rcm):
    """Symmetric parts equal to scipy's to round-off; B(sigma) x = b solved to 1e-12 in the RCM ordering and in
    COLAMD's (forced by a fill ratio of 0); the values change from call to call, the pattern not."""
    if not rcm:
        monkeypatch.setattr(bordered, "RCM_MAX_FILL_RATIO", 0.0)
    k, mass, c = _system()
    pat = BorderedPattern(k, mass, c)
    rng = np.random.default_rng(1)
    for sigma in (0.0, 3.5, -2.0):
        k2 = k.copy()
        k2.data = k.data * rng.uniform(0.9, 1.1, k.data.size)     # same pattern, other values
        assert pat.matches(k2, mass, c)
        ks, ms = pat.symmetric_parts(k2, mass)
        b_ref, ks_ref, ms_ref = _reference(k2, mass, c, sigma, 7.0)
        assert abs(ks - ks_ref).max() < 1e-14 and abs(ms - ms_ref).max() < 1e-14
        lu = pat.factor(k2, mass, c, sigma, 7.0)
        rhs = rng.standard_normal((b_ref.shape[0], 3))
        x = lu.solve(rhs)
        np.testing.assert_allclose(x, spla.splu(b_ref).solve(rhs), rtol=1e-10, atol=1e-12)
        assert np.abs(b_ref @ x - rhs).max() < 1e-10
    assert pat.ordering.startswith("RCM" if rcm else "COLAMD")
    assert (pat.perm is not None) == rcm


def test_another_pattern_is_recognised():
    k, mass, c = _system()
    pat = BorderedPattern(k, mass, c)
    c2 = c.copy().tolil()
    c2[0, 5] = 1.0                                                 # one more structural entry
    assert not pat.matches(k, mass, c2.tocsr())
    assert not pat.matches(k, mass, c[1:])
