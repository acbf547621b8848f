"""Keep Exudyn quiet where cpr_sim handles the outcome itself.

A failed static solve is an expected event of a ramp's step halving; Exudyn
prints a "STATIC SOLVER FAILED" banner for each, which drowned the progress
output. ``exudyn.config.printToConsole = False`` silences it (and the
dense-solver size hint ``suppressWarnings`` covers); :func:`quiet` sets both
for a block and restores them. :func:`hide_statistics` is the current
spelling of the deprecated ``displayStatistics``/``displayComputationTime``,
:func:`no_solution_file` of ``solutionSettings.writeSolutionToFile``.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any

__all__ = ["quiet", "hide_statistics", "no_solution_file"]


@contextmanager
def quiet():
    import exudyn as exu

    cfg = exu.config
    old = (cfg.printToConsole, cfg.suppressWarnings)
    cfg.printToConsole, cfg.suppressWarnings = False, True
    try:
        yield
    finally:
        cfg.printToConsole, cfg.suppressWarnings = old


def hide_statistics(ss: Any) -> None:
    """No statistics or timing printout after a solve (Exudyn >= 1.13 spelling, older as fallback)."""
    if hasattr(ss, "show"):
        ss.show.statistics = False
        ss.show.computationTime = False
    else:  # Exudyn < 1.13
        ss.displayStatistics = False
        ss.displayComputationTime = False


def no_solution_file(ss: Any) -> None:
    """Do not write Exudyn's solution file (cpr_sim records its own histories)."""
    if hasattr(ss, "solution"):
        ss.solution.file.write = False
        ss.solution.file.writeInitialValues = False
    else:  # Exudyn < 1.13
        ss.solutionSettings.writeSolutionToFile = False
