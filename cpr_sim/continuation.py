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

Branch jumps
------------

A converged step is not always a step along the branch: close to a fold,
Newton can converge to another equilibrium branch. :class:`JumpGuard` tells
the two apart by the EE displacement of each accepted step per unit of motor
rotation, r = |Δp| / (|Δq|∞ · link length): near a fold r grows like
1/√(distance), gradually as the steps halve, while a jump moves the EE by
centimetres for a tiny increment, more than ``factor`` times the running
median of r. The caller treats a jump like a failed step (halve and retry),
so a march that can only jump stalls at the fold — the target lies past a
fold on that path.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

__all__ = ["MarchResult", "march", "last_good", "JumpGuard"]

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


@dataclass
class JumpGuard:
    """Rejects a converged step that landed on another equilibrium branch (module docstring).

    ``link_m``: the length that turns a motor rotation into an EE displacement (the leg length);
    ``factor``: how far above the running median of the ratio a jump lies (25: a branch jump moved the EE
    ~40x the median; the steepest approach to a fold, ~8x, measured on the Exudyn T2a ramps);
    ``min_jump_m``: EE displacements below this are never jumps; ``warmup``: accepted steps before the guard
    judges (the median needs a few).
    """

    link_m: float
    factor: float = 25.0
    min_jump_m: float = 1e-3
    warmup: int = 3
    ratios: list[float] = field(default_factory=list)

    def accept(self, dp_m: float, dq_rad: float) -> bool:
        """True if a step that moved the EE by ``dp_m`` for a motor increment ``dq_rad`` (∞-norm) is along the
        branch (its ratio is then recorded); False for a jump."""
        arc = abs(float(dq_rad)) * self.link_m
        if arc <= 0.0:
            return True
        r = float(dp_m) / arc
        if len(self.ratios) >= self.warmup and dp_m > self.min_jump_m and r > self.factor * float(
                np.median(self.ratios)):
            return False
        self.ratios.append(r)
        return True
