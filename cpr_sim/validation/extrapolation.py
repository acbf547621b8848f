"""Extrapolation of a quantity to its converged limit from a refinement sequence.

Two models of the error, each fitted exactly through the **last three
levels** (the finest ones):

* ``"algebraic"`` (a mesh size or step ``h`` → 0: nodes or elements per span
  as ``h = 1/n``, a time step, a ramp rate): ``Q(h) = Q∞ + C h^p``. The
  observed order ``p`` solves ``(Q1 − Q2)/(Q2 − Q3) = (h1^p − h2^p)/(h2^p − h3^p)``
  (any ratios ``h1/h2``, ``h2/h3``, not only a constant one), then
  ``Q∞ = Q3 − (Q2 − Q3) h3^p / (h2^p − h3^p)`` (Richardson extrapolation
  with the observed order).
* ``"geometric"`` (the reference model's assumed modes, ``N`` per strain,
  equally spaced: spectral convergence): ``Q(N) = Q∞ + C ρ^N``, whose
  three-point fit is Aitken's Δ², ``Q∞ = Q3 − (Q3 − Q2)² / (Q3 − 2 Q2 + Q1)``,
  with ``ρ = (Q3 − Q2)/(Q2 − Q1)``.

Error estimate of the limit: the larger of the correction applied
(``|Q∞ − Q3|``, the usual conservative Richardson estimate) and, when a
fourth level exists, the change of the limit when the fit moves one level
coarser (``|Q∞ − Q∞'|`` from levels 2–4 from the finest): together they
say how far the finest level is from the limit and how stable the fit is.

When the last two levels differ by less than ``resolution`` (what the
solver or detector can resolve), or the three points fit no such model
(not monotone, changes that do not shrink, an order outside [0.05, 12]),
no extrapolation is made: the limit is the finest value and its error the
last change (at least ``resolution``); the method string says which case
applied. A limit from such a sequence is only its finest value, not a
converged one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = ["Extrapolation", "extrapolate", "richardson", "aitken", "KINDS"]

KINDS = ("algebraic", "geometric")
_P_MIN, _P_MAX = 0.05, 12.0


@dataclass(frozen=True)
class Extrapolation:
    """The limit of a refinement sequence and how it was obtained.

    ``order``: the observed order ``p`` (algebraic) or the observed ratio
    ``ρ`` per level (geometric); None when no fit was made. ``method``:
    ``"richardson"``, ``"aitken"`` or ``"finest: <why>"``.
    """

    limit: float
    error: float
    order: float | None
    method: str

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> "Extrapolation":
        return cls(float(d["limit"]), float(d["error"]), None if d["order"] is None else float(d["order"]),
                   str(d["method"]))


def _ratio(p: float, h1: float, h2: float, h3: float) -> float:
    return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p)


def richardson(h: Sequence[float], q: Sequence[float]) -> tuple[float, float] | None:
    """(Q∞, p) of ``Q = Q∞ + C h^p`` through three points with ``h1 > h2 > h3 > 0``; None if none fits.

    A fit needs monotone convergence (``Q1 − Q2`` and ``Q2 − Q3`` of one sign)
    with an order in [0.05, 12].
    """
    h1, h2, h3 = (float(v) for v in h)
    q1, q2, q3 = (float(v) for v in q)
    if not (h1 > h2 > h3 > 0):
        raise ValueError(f"richardson: need h1 > h2 > h3 > 0, got {h1}, {h2}, {h3}")
    d12, d23 = q1 - q2, q2 - q3
    if d23 == 0 or d12 * d23 <= 0:
        return None
    r = d12 / d23
    lo, hi = _ratio(_P_MIN, h1, h2, h3), _ratio(_P_MAX, h1, h2, h3)
    if not lo <= r <= hi:
        return None
    a, b = _P_MIN, _P_MAX            # _ratio increases with p: bisect in log space for a well-scaled root
    for _ in range(200):
        m = 0.5 * (a + b)
        if _ratio(m, h1, h2, h3) < r:
            a = m
        else:
            b = m
        if b - a < 1e-12:
            break
    p = 0.5 * (a + b)
    return q3 - d23 * h3 ** p / (h2 ** p - h3 ** p), p


def aitken(q: Sequence[float]) -> tuple[float, float] | None:
    """(Q∞, ρ) of ``Q(N) = Q∞ + C ρ^N`` through three equally spaced levels; None unless 0 < ρ < 1."""
    q1, q2, q3 = (float(v) for v in q)
    d12, d23 = q2 - q1, q3 - q2
    if d12 == 0:
        return None
    rho = d23 / d12
    if not 0 < rho < 1:
        return None
    return q3 + d23 * rho / (1 - rho), rho


def _fit(kind: str, h: Sequence[float], q: Sequence[float]) -> tuple[float, float] | None:
    return richardson(h, q) if kind == "algebraic" else aitken(q)


def _why_no_fit(q: np.ndarray) -> str:
    d12, d23 = q[1] - q[0], q[2] - q[1]
    if d12 * d23 <= 0:
        return "the last three levels are not monotone"
    if abs(d23) >= abs(d12):
        return "the changes do not shrink (not converging over these levels)"
    return f"the observed order lies outside [{_P_MIN}, {_P_MAX}]"


def extrapolate(h: Sequence[float], q: Sequence[float], *, kind: str = "algebraic",
                resolution: float = 0.0) -> Extrapolation:
    """The limit of ``q`` over refinement levels ``h`` (coarse to fine), per the module docstring.

    ``h``: the mesh-size-like variable, decreasing (algebraic) or the level
    numbers, equally spaced and increasing (geometric). Levels with a NaN
    value are dropped first. ``resolution``: changes below it are not
    resolved (no extrapolation).
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    pairs = [(float(a), float(b)) for a, b in zip(h, q) if math.isfinite(b)]
    if not pairs:
        return Extrapolation(math.nan, math.nan, None, "finest: no level succeeded")
    hs, qs = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    if len(qs) < 3:
        err = abs(qs[-1] - qs[-2]) if len(qs) == 2 else math.nan
        return Extrapolation(float(qs[-1]), max(err, resolution), None, "finest: fewer than three levels")
    if kind == "geometric" and not np.allclose(np.diff(hs[-3:]), hs[-1] - hs[-2]):
        raise ValueError("geometric extrapolation needs equally spaced levels")
    last = abs(qs[-1] - qs[-2])
    if last <= resolution * (1 + 1e-6):     # one quantum of a sampled quantity counts as unresolved
        return Extrapolation(float(qs[-1]), max(last, resolution), None, "finest: last change below the resolution")
    fit = _fit(kind, hs[-3:], qs[-3:])
    if fit is None:
        return Extrapolation(float(qs[-1]), max(last, resolution), None, "finest: " + _why_no_fit(qs[-3:]))
    limit, order = fit
    err = abs(limit - qs[-1])
    if len(qs) >= 4:
        prev = _fit(kind, hs[-4:-1], qs[-4:-1])
        if prev is not None:
            err = max(err, abs(limit - prev[0]))
    return Extrapolation(float(limit), float(max(err, resolution)), float(order),
                         "richardson" if kind == "algebraic" else "aitken")
