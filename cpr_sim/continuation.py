"""Path following shared by every engine: a step-halving march and a bisection for the end of a branch.

:func:`march` — one step-halving march along a path parameter f ∈ [0, 1]
(the static continuations of the reference model and of Exudyn).
:func:`last_good` — bisection for the last good state along a segment (the
reference ramps and traced curves: stability lost or no FGSP solution beyond
a fold; the flooded maps' folds and sheet seams).

March
-----

The caller supplies ``attempt(f, h)``: try to advance from the accepted
state at ``f`` to ``f + h`` and return True if the new state is accepted.
:func:`march` grows the step by ``grow`` after a success (up to
``max_step``), halves it after a failure, and stops when the halved step
falls below ``min_step`` (the path is lost there: a fold, a singularity, no
solution on this branch).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

__all__ = ["MarchResult", "march", "last_good"]

S = TypeVar("S")


@dataclass(frozen=True)
class MarchResult:
    """``reached``: f = 1 was reached; ``fraction``: the last accepted f; ``step``: the step size when the
    march ended (after the last halving when it stalled)."""

    reached: bool
    fraction: float
    step: float


def march(attempt: Callable[[float, float], bool], *, first_step: float, max_step: float, min_step: float,
          grow: float = 2.0, end_tol: float = 1e-12) -> MarchResult:
    """Advance f from 0 to 1 with ``attempt`` (see the module docstring); steps are fractions of the path."""
    f, h = 0.0, first_step
    while f < 1.0 - end_tol:
        h = min(h, 1.0 - f)
        if attempt(f, h):
            f += h
            h = min(grow * h, max_step)
        else:
            h *= 0.5
            if h < min_step:
                return MarchResult(False, f, h)
    return MarchResult(True, f, h)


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
