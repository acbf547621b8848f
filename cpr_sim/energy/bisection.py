"""Bisection for the end of a branch or of a stable stretch along a segment.

One routine for every "last good state before ..." search of the package:
the reference ramps and the traced curves (:func:`cpr_sim.energy.ramp.locate_crossing`:
stability lost, or no FGSP solution beyond a fold) and the flooded maps'
folds and sheet seams (:mod:`cpr_sim.maps.boundaries`). The caller maps the
segment onto t ∈ [0, 1] and says, through ``solve``, whether a state at t
is good.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

__all__ = ["last_good"]

S = TypeVar("S")


def last_good(solve: Callable[[float, S], S | None], good: S, *, t_tol: float,
              max_evaluations: int | None = None) -> tuple[float, S, float]:
    """Bisect t ∈ [0, 1] for the last good state; t = 0 is good (state ``good``), t = 1 is not.

    ``solve(t, last_good_state)`` returns the state at t if it is good, else
    None (it may warm-start from the state it is given). Stops when the
    bracket is shorter than ``t_tol`` or after ``max_evaluations`` calls.
    Returns (t_good, state at t_good, t_bad).
    """
    lo, hi, state = 0.0, 1.0, good
    n = 0
    while hi - lo > t_tol and (max_evaluations is None or n < max_evaluations):
        t = 0.5 * (lo + hi)
        s = solve(t, state)
        n += 1
        if s is None:
            hi = t
        else:
            lo, state = t, s
    return lo, state, hi
