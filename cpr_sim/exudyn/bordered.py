"""The matrices of the constrained shift-invert, assembled into patterns fixed per system.

The sparse stability path (:mod:`.stability`) needs at every evaluation

* the symmetric parts K_s = (K_t + K_tᵀ)/2 and M_s = (M + Mᵀ)/2 (for the
  Rayleigh-Ritz step and the operator), and
* the LU factors of the bordered matrix

      B(σ) = [[K_s - σ M_s, s C_qᵀ], [s C_q, 0]]

  (s: the constraint-row scale, the largest diagonal entry of K_s).

Along a ramp the sparsity of K_t, M and C_q does not change (it is fixed by
the items' coordinate lists), only the values do. :class:`BorderedPattern`
therefore computes once per pattern where each stored entry of K_t, M and C_q
lands in K_s, M_s and B, and a fill-reducing ordering of B; an evaluation then
fills three data arrays (``numpy.bincount``) and factorises B in that ordering
(``permc_spec="NATURAL"``), instead of building, symmetrising and reordering
scipy matrices each time (``sps.bmat``, ``tocsc``, SuperLU's COLAMD).

The ordering is a symmetric reverse Cuthill-McKee ordering of B, computed
once (the rods make B banded), unless its L + U on the first matrix hold more
than :data:`RCM_MAX_FILL_RATIO` times the nonzeros of SuperLU's own COLAMD
ordering (a deterministic choice, not a timing): then COLAMD, recomputed by
every factorisation as before. Row pivoting stays on
(``diag_pivot_thresh=1``): B is indefinite.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

__all__ = ["BorderedPattern", "BorderedFactor", "RCM_MAX_FILL_RATIO"]

#: RCM is taken unless its L + U hold more than this many times COLAMD's nonzeros: on the default robot it
#: holds 1.05 times as many and factorises in 0.65 of the time (COLAMD's ordering is recomputed by every
#: SuperLU call; scripts in benchmarks/NOTES.md)
RCM_MAX_FILL_RATIO = 1.5


def _entries(a: sps.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of every stored entry of CSR ``a``, in its storage order."""
    rows = np.repeat(np.arange(a.shape[0]), np.diff(a.indptr))
    return rows, a.indices.astype(np.int64)


class _Scatter:
    """Sums of weighted values at given (row, column) positions into one fixed compressed pattern."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int], *, csc: bool) -> None:
        major, minor = (cols, rows) if csc else (rows, cols)
        n_major, n_minor = (shape[1], shape[0]) if csc else shape
        key = major.astype(np.int64) * n_minor + minor
        uniq, self.position = np.unique(key, return_inverse=True)
        self.indices = (uniq % n_minor).astype(np.int32)
        counts = np.bincount((uniq // n_minor).astype(np.int64), minlength=n_major)
        self.indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        self.nnz, self.shape, self.csc = int(uniq.size), shape, csc

    def matrix(self, values: np.ndarray):
        data = np.bincount(self.position, weights=values, minlength=self.nnz)
        cls = sps.csc_matrix if self.csc else sps.csr_matrix
        return cls((data, self.indices, self.indptr), shape=self.shape)


def _key(*mats: sps.csr_matrix) -> tuple:
    return tuple((a.shape, a.indptr.tobytes(), a.indices.tobytes()) for a in mats)


class BorderedFactor:
    """LU factors of B(σ) in the pattern's ordering; :meth:`solve` takes and returns the natural order."""

    def __init__(self, lu: spla.SuperLU, perm: np.ndarray | None) -> None:
        self.lu, self.perm = lu, perm

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        if self.perm is None:
            return self.lu.solve(rhs)
        out = np.empty_like(rhs)
        out[self.perm] = self.lu.solve(rhs[self.perm])
        return out


class BorderedPattern:
    """Where the stored entries of K_t, M and C_q (CSR, fixed patterns) go in K_s, M_s and B(σ)."""

    def __init__(self, k: sps.csr_matrix, mass: sps.csr_matrix, c: sps.csr_matrix) -> None:
        n, m = k.shape[0], c.shape[0]
        self.n, self.m = n, m
        self.key = _key(k, mass, c)
        kr, kc = _entries(k)
        mr, mc = _entries(mass)
        cr, cc = _entries(c)
        self._ks = _Scatter(np.concatenate([kr, kc]), np.concatenate([kc, kr]), (n, n), csc=True)
        self._ms = _Scatter(np.concatenate([mr, mc]), np.concatenate([mc, mr]), (n, n), csc=True)
        self._b_rows = np.concatenate([kr, kc, mr, mc, n + cr, cc])
        self._b_cols = np.concatenate([kc, kr, mc, mr, cc, n + cr])
        self._b: _Scatter | None = None       # in the chosen ordering (set by the first factorisation)
        self.perm: np.ndarray | None = None   # None: SuperLU's COLAMD on the natural order
        self.ordering = ""

    def matches(self, k: sps.csr_matrix, mass: sps.csr_matrix, c: sps.csr_matrix) -> bool:
        """Whether the three matrices have the patterns this was built for."""
        return _key(k, mass, c) == self.key

    def symmetric_parts(self, k: sps.csr_matrix, mass: sps.csr_matrix) -> tuple[sps.csc_matrix, sps.csc_matrix]:
        """(K_s, M_s), CSC."""
        return (self._ks.matrix(0.5 * np.concatenate([k.data, k.data])),
                self._ms.matrix(0.5 * np.concatenate([mass.data, mass.data])))

    def _values(self, k, mass, c, sigma: float, scale: float) -> np.ndarray:
        hk, hm, sc = 0.5 * k.data, -0.5 * sigma * mass.data, scale * c.data
        return np.concatenate([hk, hk, hm, hm, sc, sc])

    def factor(self, k: sps.csr_matrix, mass: sps.csr_matrix, c: sps.csr_matrix, sigma: float,
               scale: float) -> BorderedFactor:
        """LU of B(σ) (RuntimeError from SuperLU if it is exactly singular)."""
        values = self._values(k, mass, c, sigma, scale)
        size = (self.n + self.m, self.n + self.m)
        if self._b is None:
            self._choose_ordering(values, size)
        b = self._b.matrix(values)
        if self.perm is None:
            return BorderedFactor(spla.splu(b), None)
        return BorderedFactor(spla.splu(b, permc_spec="NATURAL"), self.perm)

    def _choose_ordering(self, values: np.ndarray, size: tuple[int, int]) -> None:
        natural = _Scatter(self._b_rows, self._b_cols, size, csc=True)
        b = natural.matrix(values)
        fill_colamd = _fill(lambda: spla.splu(b))
        perm = reverse_cuthill_mckee(b.tocsr(), symmetric_mode=True).astype(np.int64)
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.size)
        permuted = _Scatter(inv[self._b_rows], inv[self._b_cols], size, csc=True)
        fill_rcm = _fill(lambda: spla.splu(permuted.matrix(values), permc_spec="NATURAL"))
        if fill_rcm <= RCM_MAX_FILL_RATIO * fill_colamd:
            self._b, self.perm, self.ordering = permuted, perm, f"RCM (L+U {fill_rcm} against COLAMD {fill_colamd})"
        else:
            self._b, self.perm, self.ordering = natural, None, f"COLAMD (L+U {fill_colamd} against RCM {fill_rcm})"


def _fill(factorise) -> float:
    """nnz(L) + nnz(U) of a factorisation (inf if it fails)."""
    try:
        lu = factorise()
    except RuntimeError:
        return float("inf")
    return float(lu.L.nnz + lu.U.nnz)
