"""The rows of a history that a video shows, and the robot's state between two of them.

A :class:`HistoryClip` holds the rows of a :class:`~cpr_sim.ramps.History` in
time order: for a MuJoCo history the ramp and dwell phases (the approach and
hold too unless ``from_ramp_start``; never the quasi-static rows a validation
history appends), for the other engines every row. :meth:`HistoryClip.sample`
gives the state at any time of the clip: between two rows the motor angles,
the EE position, the rod centre-lines and (for MuJoCo, whose joints are all
hinges) the engine state are interpolated linearly; across a gap wider than
:data:`INTERPOLATE_GAP` times the median row spacing (a static engine's
jump, a fold the continuation bracketed) the earlier row is held instead, so
that no motion is invented.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..ramps import Event, EventKind, History

__all__ = ["HistoryClip", "Sample", "INTERPOLATE_GAP", "VIDEO_EVENT_KINDS"]

#: Rows further apart than this multiple of the median spacing are not interpolated (the earlier one is held).
INTERPOLATE_GAP = 2.5

#: Events a video marks (a banner and slow motion around each): the detectors' and the linearised ones.
VIDEO_EVENT_KINDS = (EventKind.SNAP, EventKind.OUT_OF_PLANE, EventKind.LIMIT_POINT, EventKind.BIFURCATION)

# MuJoCo phases before the ramp, and the quasi-static rows a validation history appends after the dynamic ones
_BEFORE_RAMP = ("approach", "hold")
_APPENDED = ("static",)


@dataclass(frozen=True)
class Sample:
    """The clip at ``time_s``: the clip row at or before it, the weight toward the next row, the state there."""

    time_s: float
    index: int                  # clip row at or before time_s
    weight: float               # 0 (exactly row ``index``) .. 1 (the next row); 0 across a gap not interpolated
    q_a_rad: np.ndarray         # (2,)
    ee_position_m: np.ndarray   # (3,)


class HistoryClip:
    """The shown rows of ``history`` (time-ordered) with interpolation between them (module docstring)."""

    def __init__(self, history: History, *, from_ramp_start: bool = True) -> None:
        if not len(history):
            raise ValueError(f"the {history.engine} history has no rows: nothing to show")
        self.history = history
        t = history["time_s"]
        keep = np.ones(len(t), bool)
        names = history.phase_names
        if "phase" in history.columns and "ramp" in names:
            phase = history["phase"]
            drop = [names.index(n) for n in names if n in _APPENDED or (from_ramp_start and n in _BEFORE_RAMP)]
            keep &= ~np.isin(phase, drop)
            if not keep.any():  # a run that stopped before its ramp: show what there is
                keep = ~np.isin(phase, [names.index(n) for n in names if n in _APPENDED])
        rows = np.nonzero(keep & np.isfinite(t))[0]
        rows = rows[np.argsort(t[rows], kind="stable")]
        # one row per time (a static engine may record a bracketed fold twice)
        _, first = np.unique(t[rows], return_index=True)
        self.rows = rows[np.sort(first)]
        if self.rows.size == 0:
            raise ValueError(f"the {history.engine} history has no rows with a finite time: nothing to show")
        self.time_s = t[self.rows]
        self.q_a_rad = history["q_a_rad"][self.rows]
        self.ee_position_m = history["ee_position_m"][self.rows]
        gaps = np.diff(self.time_s)
        med = float(np.median(gaps)) if gaps.size else 0.0
        self._joinable = gaps <= INTERPOLATE_GAP * med if gaps.size else np.zeros(0, bool)

    def __len__(self) -> int:
        return int(self.rows.size)

    @property
    def start_s(self) -> float:
        return float(self.time_s[0])

    @property
    def end_s(self) -> float:
        return float(self.time_s[-1])

    @property
    def engine(self) -> str:
        return self.history.engine

    @cached_property
    def lines(self) -> np.ndarray | None:
        """Rod centre-lines of the clip rows, (rows, rods, points, 3), or None if the history has none."""
        if "rod_centrelines_m" not in self.history.columns:
            return None
        return self.history["rod_centrelines_m"][self.rows]

    @cached_property
    def states(self) -> np.ndarray | None:
        """Engine states of the clip rows (rows, n), or None if the history has none."""
        if "engine_state" not in self.history.columns:
            return None
        return self.history["engine_state"][self.rows]

    @property
    def rod_names(self) -> tuple[str, ...]:
        """Names of the rods of :attr:`lines` (the history's ``metadata["rods"]``, else rod0, rod1, ...)."""
        names = self.history.metadata.get("rods")
        n = 0 if self.lines is None else self.lines.shape[1]
        if names is None or len(names) != n:
            return tuple(f"rod{k}" for k in range(n))
        return tuple(str(x) for x in names)

    @cached_property
    def events(self) -> tuple[Event, ...]:
        """The history's events of :data:`VIDEO_EVENT_KINDS` within the clip's time span, in time order."""
        evs = [e for e in self.history.events if e.kind in VIDEO_EVENT_KINDS
               and self.start_s - 1e-9 <= e.time_s <= self.end_s + 1e-9]
        return tuple(sorted(evs, key=lambda e: e.time_s))

    def column(self, name: str) -> np.ndarray:
        """Column ``name`` of the history on the clip rows."""
        return self.history[name][self.rows]

    @cached_property
    def ee_speed_m_per_s(self) -> np.ndarray:
        """EE speed at each clip row (backward difference; the first row gets the second's)."""
        if len(self) < 2:
            return np.zeros(len(self))
        v = np.linalg.norm(np.diff(self.ee_position_m, axis=0), axis=1) / np.maximum(np.diff(self.time_s), 1e-12)
        return np.concatenate([v[:1], v])

    def extent_points(self) -> np.ndarray:
        """Every point the robot occupies over the clip (rod centre-lines, EE, the motor axis), (N, 3)."""
        pts = [self.ee_position_m, np.zeros((1, 3))]
        if self.lines is not None:
            pts.append(self.lines.reshape(-1, 3))
        p = np.concatenate(pts)
        return p[np.all(np.isfinite(p), axis=1)]

    def sample(self, t: float) -> Sample:
        """The state at time ``t`` (clamped to the clip)."""
        t = float(np.clip(t, self.start_s, self.end_s))
        i = int(np.searchsorted(self.time_s, t + 1e-12, side="right") - 1)
        i = min(max(i, 0), len(self) - 1)
        w = 0.0
        if i + 1 < len(self) and self._joinable[i]:
            w = float((t - self.time_s[i]) / (self.time_s[i + 1] - self.time_s[i]))
        return Sample(t, i, w, self._lerp(self.q_a_rad, i, w), self._lerp(self.ee_position_m, i, w))

    def lines_at(self, s: Sample) -> np.ndarray:
        """Rod centre-lines at ``s`` (rods, points, 3); raises if the history has none."""
        if self.lines is None:
            raise ValueError(f"the {self.engine} history has no rod centre-lines (rod_centrelines_m)")
        return self._lerp(self.lines, s.index, s.weight)

    def state_at(self, s: Sample, *, interpolate: bool = True) -> np.ndarray:
        """Engine state at ``s``: interpolated if ``interpolate`` (valid for hinge-only models), else the row's."""
        if self.states is None:
            raise ValueError(f"the {self.engine} history has no engine states (engine_state)")
        return self._lerp(self.states, s.index, s.weight if interpolate else 0.0)

    @staticmethod
    def _lerp(a: np.ndarray, i: int, w: float) -> np.ndarray:
        if w <= 0.0 or i + 1 >= len(a):
            return np.array(a[i], dtype=float)
        return (1.0 - w) * a[i] + w * a[i + 1]
