"""Flooding of the joint space (JS) and the Cartesian workspace (WS), paper Section 4.2.

A :class:`Grid` discretises either the motor angles (``space="js"``, nodes
solved by the FGSP) or the end-effector position (``space="ws"``, nodes
solved by the IGSP). :func:`flood` explores it breadth-first from a seed:
each node is warm-started from a solved grid neighbour; if that fails it is
retried from every other solved neighbour before it is given up. The
exploration

* continues through unstable nodes (the paper's unstable regions (3), (4)),
* stops at nodes without a solution (no convergence from any solved
  neighbour, or a jump to another branch, see :class:`FloodSettings`; in
  the JS also a step past an in-plane fold, see :func:`fold_sheet_jump`),
  at strain violations and at the grid edge.

It runs level by level (all nodes one grid step further from the seed
at once, in a fixed order), which makes the map independent of how many
processes solve a level; on a worker pool the next level's nodes start
while a level ends wherever their inputs are final, and are kept only if
they are what the level-synchronous flood computes. Where the solution set is multi-valued over the
grid (the JS near q_a1 = q_a2, see :func:`mark_seams`), each node holds the
state the breadth-first front reached first; the seams between sheets are
marked afterwards.

Every node's result is kept in a :class:`FloodState` (grid-shaped arrays,
documented in :data:`NODE_FIELDS`), including the full state ``z``/``λ`` of
solved nodes so that an interrupted flood resumes (:func:`flood` continues
from any partially filled state: its frontier is every solved node with a
neighbour not yet tried from it).

Node (i, j) is ``grid.point(i, j) = (axis0[i], axis1[j])``: (q_a1, q_a2) in
rad for the JS, (x, y) in m for the WS.

Defaults (see :func:`default_grid`): JS q_a1, q_a2 ∈ [−330°, 150°], i.e. ±240°
about the hanging assembly pose (−90°, −90°). The configuration depends on
the difference q_a1 − q_a2 without periodicity (the chains wind up) and on
the mean angle with period 2π; gravity breaks the rotation invariance, so
the mean angle matters too. ±240° covers every distinct mean angle at small
differences and the differences up to the T2b folds that end the JS. WS: the
square |x|, |y| ≤ 0.6 m about the motor axis (the link is 0.564 m long).
"""

from __future__ import annotations

import bisect
import contextlib
import enum
import math
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field, replace

import numpy as np

from typing import NamedTuple

from ..progress import progress_bar
from ..energy.robot import CprModel
from ..parallel import WorkerDied, WorkerPool, shared, task_result
from ..settings import integer, positive, setting, validate
from ..energy.stability import measures
from ..energy.statics import (Equilibrium, SolverSettings, Status, newton, problem_indices, solve_fgsp, solve_igsp,
                              state_tangent)

__all__ = ["Grid", "default_grid", "FloodSettings", "FloodState", "StopReason", "NODE_FIELDS", "VALUE_FIELDS",
           "flood", "solve_node", "node_values", "seed_equilibrium", "FloodError", "NEIGHBOURS",
           "same_branch", "fold_sheet_jump", "mark_seams", "flood_pool", "warm_worker"]

NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1))   # bit k of ``tried`` = neighbour k of a node
_BACK = np.array([NEIGHBOURS.index((-di, -dj)) for di, dj in NEIGHBOURS])   # the direction back


class FloodError(ValueError):
    """Bad flood input (grid, seed), raised before any node is solved."""


class StopReason(enum.IntEnum):
    """Why the exploration did or did not go on past a node (stored per node as ``reason``)."""

    NOT_REACHED = 0    # never attempted (outside the explored region)
    EXPANDED = 1       # solved, strain ok: its neighbours were explored
    NO_SOLUTION = 2    # no converged solution from any solved neighbour
    BRANCH_JUMP = 3    # Newton converged, but to a distant state (another branch): treated as no solution
    STRAIN_LIMIT = 4   # solved, but a rod exceeds the strain limit: not expanded
    ANALYSIS_FAILED = 5  # solved, but the linearisation failed (degenerate constraint Jacobian)

    @classmethod
    def legend(cls) -> dict[int, str]:
        return {int(m): m.name.lower() for m in cls}


# name -> (dtype, fill value, description); every array has the grid's shape
NODE_FIELDS: dict[str, tuple[str, float, str]] = {
    "solved": ("bool", False, "an equilibrium was found at this node"),
    "stable": ("bool", False, "H_r positive definite"),
    "reason": ("int8", 0, "StopReason code (see reason_legend)"),
    "tried": ("uint8", 0, "bit k set: this node was already used to warm-start neighbour k (NEIGHBOURS)"),
    "failed": ("uint8", 0, "bit k set: solving neighbour k from this node failed (no solution, branch jump, fold)"),
    "seam": ("uint8", 0, "bit k set: neighbour k is solved on another branch (a sheet seam, see mark_seams)"),
    "depth": ("int32", -1, "breadth-first level: grid steps from the seed along the flood (0 at the seed)"),
    "lowest_eigenvalue": ("float64", np.nan, "lowest eigenvalue of H_r (units EI_ref/L)"),
    "negative_eigenvalues": ("int16", -1, "number of negative H_r eigenvalues"),
    "inverse_condition_T1": ("float64", np.nan, "sigma_min/sigma_max of T1 = [A U] (stiffness-scaled: measure_scales)"),
    "inverse_condition_T2": ("float64", np.nan, "sigma_min/sigma_max of T2 = [P U] (stiffness-scaled: measure_scales)"),
    "inverse_condition_U": ("float64", np.nan, "sigma_min/sigma_max of U (stiffness-scaled: measure_scales)"),
    "sign_T1": ("int8", 0, "oriented sign of det T1 (det T1 * det[Z Lambda])"),
    "sign_T2": ("int8", 0, "oriented sign of det T2 (det T2 * det[Z Lambda])"),
    "max_strain": ("float64", np.nan, "largest rod strain r*|kappa|"),
    "lowest_mode_out_of_plane": ("float64", np.nan, "out-of-plane share of the lowest H_r mode"),
    "other_0": ("float64", np.nan, "JS: EE x [m]; WS: q_a1 [rad]"),
    "other_1": ("float64", np.nan, "JS: EE y [m]; WS: q_a2 [rad]"),
    "ee_z": ("float64", np.nan, "EE z [m] (0 on the in-plane branch)"),
    "iterations": ("int16", -1, "Newton iterations of the successful solve"),
}


# --------------------------------------------------------------------------- #
# Grid
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class Grid:
    """A rectangular grid over the JS (rad) or the WS (m): node (i, j) = (axis0[i], axis1[j])."""

    space: str
    axis0: np.ndarray
    axis1: np.ndarray

    def __post_init__(self) -> None:
        if self.space not in ("js", "ws"):
            raise FloodError(f"Grid.space must be 'js' (motor angles) or 'ws' (EE position), got {self.space!r}")
        for name in ("axis0", "axis1"):
            a = np.asarray(getattr(self, name), float).reshape(-1)
            if a.size < 2:
                raise FloodError(f"Grid.{name} needs at least 2 nodes, got {a.size}; use --grid N with N >= 2")
            if not np.all(np.isfinite(a)) or not np.all(np.diff(a) > 0):
                raise FloodError(f"Grid.{name} must be finite and strictly increasing")
            object.__setattr__(self, name, a)

    @classmethod
    def uniform(cls, space: str, lower: Sequence[float], upper: Sequence[float], n: int | Sequence[int]) -> "Grid":
        """``n`` (or (n0, n1)) equally spaced nodes from ``lower`` to ``upper`` (both included), SI units."""
        n0, n1 = (n, n) if np.isscalar(n) else tuple(n)
        if int(n0) < 2 or int(n1) < 2:
            raise FloodError(f"a grid needs at least 2 nodes per axis, got {n0} x {n1}")
        lo, hi = np.asarray(lower, float), np.asarray(upper, float)
        if lo.shape != (2,) or hi.shape != (2,) or not np.all(hi > lo):
            raise FloodError(f"grid bounds must be two (lower < upper) pairs, got {lower!r}, {upper!r}")
        return cls(space, np.linspace(lo[0], hi[0], int(n0)), np.linspace(lo[1], hi[1], int(n1)))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.axis0.size, self.axis1.size)

    @property
    def step(self) -> np.ndarray:
        """Mean node spacing along each axis (SI)."""
        return np.array([np.mean(np.diff(self.axis0)), np.mean(np.diff(self.axis1))])

    @property
    def cell_area(self) -> float:
        return float(np.prod(self.step))

    @property
    def units(self) -> str:
        return "rad" if self.space == "js" else "m"

    def point(self, i: int, j: int) -> np.ndarray:
        return np.array([self.axis0[i], self.axis1[j]])

    def contains(self, p: Sequence[float]) -> bool:
        p = np.asarray(p, float)
        return bool(self.axis0[0] <= p[0] <= self.axis0[-1] and self.axis1[0] <= p[1] <= self.axis1[-1])

    def nearest(self, p: Sequence[float]) -> tuple[int, int]:
        """Index of the node nearest ``p``; :class:`FloodError` if ``p`` is outside the grid."""
        p = np.asarray(p, float).reshape(-1)
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise FloodError(f"a grid point needs 2 finite coordinates, got {p!r}")
        if not self.contains(p):
            raise FloodError(
                f"seed {self._fmt(p)} is outside the {self.space.upper()} grid "
                f"[{self._fmt((self.axis0[0], self.axis1[0]))} .. {self._fmt((self.axis0[-1], self.axis1[-1]))}]; "
                "pick a seed inside the grid or widen the grid")
        return int(np.argmin(np.abs(self.axis0 - p[0]))), int(np.argmin(np.abs(self.axis1 - p[1])))

    def _fmt(self, p) -> str:
        if self.space == "js":
            return "(" + ", ".join(f"{math.degrees(v):.2f}" for v in p) + ") deg"
        return "(" + ", ".join(f"{v:.4f}" for v in p) + ") m"

    def as_dict(self) -> dict:
        return {"space": self.space, "units": self.units, "axis0": self.axis0.tolist(), "axis1": self.axis1.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Grid":
        return cls(d["space"], np.asarray(d["axis0"]), np.asarray(d["axis1"]))


JS_DEFAULT_RANGE_DEG = (-330.0, 150.0)
WS_DEFAULT_HALF_SIZE_M = 0.6
JS_DEFAULT_SEED_DEG = (-70.0, -110.0)     # opened 20 deg each way from hanging (q_a1 > q_a2 branch)
WS_DEFAULT_SEED_M = (0.0, -0.45)


def default_grid(space: str, n: int, *, half_size_m: float = WS_DEFAULT_HALF_SIZE_M,
                 js_range_deg: tuple[float, float] = JS_DEFAULT_RANGE_DEG) -> Grid:
    """The documented default grid (module docstring) with ``n`` × ``n`` nodes."""
    if space == "js":
        lo, hi = np.radians(js_range_deg)
        return Grid.uniform("js", (lo, lo), (hi, hi), n)
    if space == "ws":
        return Grid.uniform("ws", (-half_size_m, -half_size_m), (half_size_m, half_size_m), n)
    raise FloodError(f"space must be 'js' or 'ws', got {space!r}")


def default_seed(space: str) -> np.ndarray:
    return np.radians(JS_DEFAULT_SEED_DEG) if space == "js" else np.asarray(WS_DEFAULT_SEED_M, float)


# --------------------------------------------------------------------------- #
# Settings and state
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class FloodSettings:
    """Flood settings (frozen).

    Branch guard: a node's scaled shape (q_e × L and q_u: curvatures,
    out-of-plane offset / L, platform angles; ∞-norm) is compared with that
    of the neighbour it was started from. If the change exceeds ``max_jump``
    × the median change of the recently accepted steps (``first_jump``
    before 8 steps are known), Newton may have converged onto another
    branch: the node is solved back at the neighbour's point, and accepted
    only if that returns the neighbour's state (same branch); otherwise it
    counts as no solution (``BRANCH_JUMP``).
    ``solver`` is used for the node solves, with its continuation step set
    to one grid step (the neighbour is one step away: Newton first, then
    step halving down to ``min_step_fraction``), which keeps failed nodes
    cheap: on the 200 x 200 and 60 x 60 spatial JS maps the continuation
    reached its node 2 (1) times in 716 (199) tries, never with a step
    below 1/4 of a grid step, and the failing tries were a quarter of the
    flood's time with the former 1/16 (``benchmarks/NOTES.md``). ``predictor``: start Newton (``solver`` without its continuation)
    from an extrapolation along the grid line with the tangents of the
    solution set (d[z; λ]/dp, from the Jacobian each node's Newton solve
    ends with): the cubic Hermite extrapolation from the neighbour and the
    node behind it (their states and tangents) where that node is solved on
    the same branch, else the neighbour's first-order tangent step; if that
    fails, the continuation from the neighbour's own state. Most nodes then
    converge in one Newton iteration (``benchmarks/NOTES.md``). ``None``
    (default): on for the JS, off for the WS, where near the motor axis an
    extrapolation (measured with the former secant predictor) can land on
    another IGSP solution.
    """

    solver: SolverSettings = field(default_factory=lambda: SolverSettings(max_iterations=20,
                                                                          min_step_fraction=1.0 / 4))
    max_jump: float = setting(4.0, positive())
    first_jump: float = setting(1.0, positive())
    save_every: int = setting(5000, integer(minimum=1))
    progress: bool = True
    predictor: bool | None = None

    def __post_init__(self) -> None:
        validate(self)


@dataclass
class FloodState:
    """Grid-shaped node arrays (see :data:`NODE_FIELDS`) plus ``z`` (n0, n1, n_z) and ``lam`` (n0, n1, n_c).

    Mutable on purpose: :func:`flood` fills it in place, so an interrupted
    run keeps what it solved. ``tangent`` (n0, n1, n_z + n_c, 2), NaN where
    not known: d[z; λ]/dp of the solved nodes (p = the grid coordinates;
    :func:`~cpr_sim.energy.statics.state_tangent`), kept in memory for the
    flood's predictor and not saved (a resumed flood recomputes the few it
    needs from ``z`` and ``lam``: the same numbers).
    """

    grid: Grid
    arrays: dict[str, np.ndarray]
    z: np.ndarray
    lam: np.ndarray
    seed_index: tuple[int, int]
    meta: dict = field(default_factory=dict)
    tangent: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def empty(cls, grid: Grid, model: CprModel, seed_index: tuple[int, int]) -> "FloodState":
        arrays = {k: np.full(grid.shape, fill, dtype=dt) for k, (dt, fill, _) in NODE_FIELDS.items()}
        lay = model.layout
        return cls(grid, arrays, np.full(grid.shape + (lay.n_z,), np.nan),
                   np.full(grid.shape + (lay.n_constraints,), np.nan), tuple(int(v) for v in seed_index))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def equilibrium(self, model: CprModel, i: int, j: int, problem: str) -> Equilibrium:
        return Equilibrium(model, self.z[i, j].copy(), self.lam[i, j].copy(), True, Status.SUCCESS,
                           "stored flood node", 0, 0.0, (), problem)

    @property
    def n_solved(self) -> int:
        return int(self.arrays["solved"].sum())

    @property
    def n_attempted(self) -> int:
        return int((self.arrays["reason"] != StopReason.NOT_REACHED).sum())

    def frontier(self) -> list[tuple[int, int]]:
        """Expanded nodes with at least one unsolved in-grid neighbour not yet tried from them."""
        a = self.arrays
        n0, n1 = self.grid.shape
        solved, tried = a["solved"], a["tried"]
        base = (a["reason"] == StopReason.EXPANDED) & solved
        free = ~solved
        open_ = np.zeros((n0, n1), bool)
        for k, (di, dj) in enumerate(NEIGHBOURS):
            src = (slice(max(0, -di), n0 - max(0, di)), slice(max(0, -dj), n1 - max(0, dj)))
            dst = (slice(max(0, di), n0 - max(0, -di)), slice(max(0, dj), n1 - max(0, -dj)))
            open_[src] |= free[dst] & ((tried[src] >> k) & 1 == 0)
        return [(int(i), int(j)) for i, j in zip(*np.nonzero(base & open_))]


# --------------------------------------------------------------------------- #
# One node
# --------------------------------------------------------------------------- #
def solve_node(model: CprModel, space: str, point: np.ndarray, initial: Equilibrium | None,
               settings: SolverSettings, *, warm_newton: bool = True) -> Equilibrium:
    """FGSP (JS: ``point`` = motor angles, rad) or IGSP (WS: ``point`` = EE x, y in m).

    ``warm_newton=False``: Newton from ``initial`` was already tried; continue from it at once
    (:func:`~cpr_sim.energy.statics.solve_fgsp`).
    """
    if space == "js":
        return solve_fgsp(model, point, initial=initial, settings=settings, warm_newton=warm_newton)
    return solve_igsp(model, point, initial=initial, settings=settings, warm_newton=warm_newton)


def node_values(eq: Equilibrium, space: str) -> dict:
    """The stored per-node scalars (keys of :data:`NODE_FIELDS` except solved/reason/tried/failed/seam)."""
    ee = eq.ee_position
    out = {"other_0": ee[0] if space == "js" else eq.z[0], "other_1": ee[1] if space == "js" else eq.z[1],
           "ee_z": ee[2], "iterations": eq.iterations}
    try:
        a = measures(eq)
        out.update(
            stable=a.stable, lowest_eigenvalue=a.lowest_eigenvalue, negative_eigenvalues=a.negative_eigenvalues,
            inverse_condition_T1=a.inverse_condition_T1, inverse_condition_T2=a.inverse_condition_T2,
            inverse_condition_U=a.inverse_condition_U, sign_T1=a.sign_T1, sign_T2=a.sign_T2,
            max_strain=a.max_strain, lowest_mode_out_of_plane=a.lowest_mode_out_of_plane,
            strain_ok=a.strain_ok, analysis_ok=True)
    except (np.linalg.LinAlgError, ValueError):
        out.update(analysis_ok=False, strain_ok=True, stable=False)
    return out


def _jump(model: CprModel, z_new: np.ndarray, z_old: np.ndarray, inv_scale: np.ndarray) -> float:
    d = model.layout.d
    n_a = model.n_motors
    if abs(z_new[0] - z_old[0]) > math.pi or abs(z_new[n_a - 1] - z_old[n_a - 1]) > math.pi:
        z_new = _unwound(model, z_new, z_old)      # (rare) a whole turn apart: compare the same configuration
    return float(np.max(np.abs((z_new[d] - z_old[d]) * inv_scale[d])))


def _turns(model: CprModel, z: np.ndarray, z_ref: np.ndarray) -> np.ndarray:
    """Whole turns k (..., ) by which all motors of ``z`` differ from ``z_ref`` alike (0 where they do not)."""
    n_a = model.n_motors
    k = np.round((z[..., :n_a] - z_ref[..., :n_a]) / (2.0 * math.pi))
    same = np.all(k == k[..., :1], axis=-1) & np.all(np.isfinite(k), axis=-1)
    return np.where(same, k[..., 0], 0.0)


def _unwound(model: CprModel, z: np.ndarray, z_ref: np.ndarray) -> np.ndarray:
    """``z`` with a common whole turn of the motors relative to ``z_ref`` removed from the motor angles and the
    in-plane platform angle: the same physical configuration, reached around the motor axis the other way
    (two WS flood fronts meet like this above the axis). Works on stacks of states (leading axes)."""
    k = _turns(model, z, z_ref)
    if not np.any(k):
        return z
    out = np.array(z, dtype=float, copy=True)
    shift = 2.0 * math.pi * k
    out[..., : model.n_motors] -= shift[..., None]
    phi = model.layout.pose_index[2 if model.planar else 3]
    out[..., phi] -= shift
    return out


def fold_sheet_jump(vals: dict, n_neg_parent: int) -> bool:
    """JS only: did this step cross an in-plane Type-2 singularity (a fold of the FGSP)?

    At an in-plane T2 the FGSP has no solution beyond (paper: T2a, T2b are JS
    limits); if the stability index changes between neighbours while the new
    lowest mode is in-plane, the step slipped past the fold onto the other
    (unstable) sheet, which lies close to the stable one near the fold. Only
    an out-of-plane mode (TL, a bifurcation where the in-plane branch goes
    on) may change the index inside the JS.
    """
    if not vals.get("analysis_ok", True) or n_neg_parent < 0:
        return False
    return int(vals["negative_eigenvalues"]) != int(n_neg_parent) and not vals["lowest_mode_out_of_plane"] > 0.5


def same_branch(model: CprModel, space: str, point: np.ndarray, eq: Equilibrium, ref: Equilibrium,
                settings: SolverSettings, inv_scale: np.ndarray, tol: float = 1e-6) -> bool:
    """Does Newton from ``eq`` at ``point`` return to ``ref`` (solved at ``point``)? Then both lie on one branch."""
    back = solve_node(model, space, point, eq, replace(settings, min_step_fraction=1.0))
    return bool(back.success and _jump(model, back.z, ref.z, inv_scale) < tol)


def seed_equilibrium(model: CprModel, grid: Grid, seed: "Sequence[float] | Equilibrium | None" = None,
                     settings: SolverSettings | None = None) -> tuple[tuple[int, int], Equilibrium]:
    """Snap the seed to the nearest node and solve it; :class:`FloodError` if that fails.

    JS seeds are motor angles (rad), WS seeds EE positions (m), solved cold
    (continuation from the assembly pose). An :class:`Equilibrium` seed
    picks the branch: the node nearest its motor angles (JS) or EE (WS) is
    solved warm from it. Default seed: :func:`default_seed`.
    """
    settings = replace(settings or SolverSettings(), throw=False)
    initial = None
    if isinstance(seed, Equilibrium):
        initial = seed
        p = seed.q_a if grid.space == "js" else seed.ee_position[:2]
    else:
        p = default_seed(grid.space) if seed is None else np.asarray(seed, float)
    ij = grid.nearest(p)
    eq = solve_node(model, grid.space, grid.point(*ij), initial, settings)
    if not eq.success:
        raise FloodError(f"the seed node {grid._fmt(grid.point(*ij))} does not converge ({eq.message}); "
                         "choose a seed inside the workspace (e.g. the default "
                         f"{grid._fmt(default_seed(grid.space))})")
    return ij, eq


# --------------------------------------------------------------------------- #
# Breadth-first flood
# --------------------------------------------------------------------------- #
class _RecentJumps:
    """The last ``maxlen`` accepted jumps (a deque) with a sorted copy, so the median is O(1) per node.

    ``median()`` equals ``float(np.median(list(self)))`` (middle value, or the mean of the two middle values).
    """

    def __init__(self, values, maxlen: int) -> None:
        self._q: deque[float] = deque((float(v) for v in values), maxlen=maxlen)
        self._sorted = sorted(self._q)
        self._maxlen = maxlen

    def __len__(self) -> int:
        return len(self._q)

    def __iter__(self):
        return iter(self._q)

    def append(self, v: float) -> None:
        v = float(v)
        if len(self._q) == self._maxlen:
            old = self._q[0]
            del self._sorted[bisect.bisect_left(self._sorted, old)]
        self._q.append(v)
        bisect.insort(self._sorted, v)

    def median(self) -> float:
        s, n = self._sorted, len(self._sorted)
        if n % 2:
            return s[n // 2]
        return (s[n // 2 - 1] + s[n // 2]) / 2.0


#: per-node scalars a solve produces, in the order of the value rows of :class:`_Results` (keys of NODE_FIELDS)
VALUE_FIELDS = ("stable", "lowest_eigenvalue", "negative_eigenvalues", "inverse_condition_T1",
                "inverse_condition_T2", "inverse_condition_U", "sign_T1", "sign_T2", "max_strain",
                "lowest_mode_out_of_plane", "other_0", "other_1", "ee_z", "iterations")
_FILL_ROW = np.array([float(NODE_FIELDS[k][1]) for k in VALUE_FIELDS])
_V = {k: n for n, k in enumerate(VALUE_FIELDS)}


def _values_row(vals: dict) -> tuple[np.ndarray, int]:
    """(the :data:`VALUE_FIELDS` row of a :func:`node_values` dict (fill values where it has none), stop reason)."""
    row = _FILL_ROW.copy()
    for k, n in _V.items():
        if k in vals:
            row[n] = float(vals[k])
    if not vals.get("analysis_ok", True):
        reason = StopReason.ANALYSIS_FAILED
    elif not vals["strain_ok"]:
        reason = StopReason.STRAIN_LIMIT
    else:
        reason = StopReason.EXPANDED
    return row, int(reason)


def _store(state: FloodState, i: int, j: int, eq: Equilibrium, vals: dict) -> None:
    a = state.arrays
    row, reason = _values_row(vals)
    for k, n in _V.items():
        a[k][i, j] = row[n]
    state.z[i, j] = eq.z
    state.lam[i, j] = eq.lam
    a["reason"][i, j] = reason
    a["solved"][i, j] = True       # last: an interrupted store leaves the node unsolved


@dataclass(frozen=True)
class _LevelRules:
    space: str
    problem: str
    solver: SolverSettings
    predictor_solver: SolverSettings
    use_predictor: bool
    limit: float


class _Tasks(NamedTuple):
    """The targets of one chunk of a level and their candidate neighbours, as arrays (cheap to pickle).

    Target t has the candidates ``start[t]:start[t + 1]`` (in claim order); a candidate's ``pred_z`` row is
    NaN where it has no predictor.
    """

    points: np.ndarray          # (T, 2) target grid points
    start: np.ndarray           # (T + 1,) candidate offsets
    cand_points: np.ndarray     # (C, 2)
    cand_z: np.ndarray          # (C, n_z)
    cand_lam: np.ndarray        # (C, n_c)
    pred_z: np.ndarray          # (C, n_z)
    pred_lam: np.ndarray        # (C, n_c)
    cand_n_neg: np.ndarray      # (C,) the candidates' numbers of negative H_r eigenvalues


class _Results(NamedTuple):
    """What a chunk's targets came to (arrays in target order) and the seconds the chunk took to solve."""

    used: np.ndarray            # (T,) position of the candidate a target was solved from, -1 if none
    reason: np.ndarray          # (T,) StopReason of the target (solved: expanded / strain / analysis failed)
    failed: np.ndarray          # (C,) the candidate's attempt failed
    z: np.ndarray               # (T, n_z)
    lam: np.ndarray             # (T, n_c)
    tangent: np.ndarray         # (T, n_z + n_c, 2), NaN if not known
    values: np.ndarray          # (T, len(VALUE_FIELDS))
    jump: np.ndarray            # (T,) shape change if it joins the running median, else NaN
    pred_jump: np.ndarray       # (C,) the jump of the candidate's predictor solve compared with 2 x limit, else NaN
    cand_jump: np.ndarray       # (C,) the jump of the candidate's solve compared with the limit, else NaN
    seconds: float
    node_seconds: np.ndarray    # (T,) the time each target took


class _Solved(NamedTuple):
    z: np.ndarray
    lam: np.ndarray
    tangent: np.ndarray | None
    row: np.ndarray             # VALUE_FIELDS
    reason: int                 # expanded / strain limit / analysis failed
    jump: float                 # shape change from the neighbour it was started from (_jump)


class _NodeKernel:
    """The constant arguments of :func:`~cpr_sim.energy.kernels.node.flood_node_kernel` for one model and problem
    (built once per chunk of a level), and the call."""

    def __init__(self, model: CprModel, space: str, problem: str) -> None:
        self.model, self.space, self.problem = model, space, problem
        self.param, self.unknown = problem_indices(model, problem)
        stacked = model.stacked_assembly_data
        md = model.measure_data
        self.compiled = stacked is not None and md.curvature_tables is not None
        if not self.compiled:
            return
        lay, sc = model.layout, model.scales
        self.head = (model.planar, *stacked, np.zeros(3))
        self.mid = (self.unknown, sc.z, sc.lam, sc.grad_rows, sc.con_rows, lay.x.start, lay.x.stop)
        self.tail = (self.param, md.energy_scale, lay.a.start, lay.a.stop, lay.d.start, lay.d.stop, lay.p.start,
                     lay.p.stop, model.out_of_plane_mask, md.material, lay.e.stop, md.curvature_tables,
                     md.leg_starts, md.radii, float(model.strain_limit), space == "js")
        self.inv_scale = 1.0 / sc.z

    def attempt(self, point: np.ndarray, z0: np.ndarray, lam0: np.ndarray, z_ref: np.ndarray,
                settings: SolverSettings) -> "_Solved | None":
        """One Newton solve at ``point`` from (z0, λ0), measured, with its tangent and its jump from ``z_ref``;
        None if it fails."""
        z0 = z0.copy()
        z0[self.param] = point
        model = self.model
        if not self.compiled:                  # legs of different shapes: the Python path
            z, lam, st, it, hist, ev = newton(model, z0, lam0, self.unknown, settings)
            if st != Status.SUCCESS:
                return None
            eq = Equilibrium(model, z, lam, True, st, "flood node", it, hist[-1], tuple(hist), self.problem, ev)
            return _solved_from_equilibrium(model, self.space, self.problem, eq, z_ref)
        from ..energy.kernels.node import flood_node_kernel

        z, lam, st, tangent, tangent_ok, row, reason, jump, plain = flood_node_kernel(
            *self.head, z0, np.ascontiguousarray(lam0), *self.mid, float(settings.tol), int(settings.max_iterations),
            bool(settings.line_search), *self.tail, np.ascontiguousarray(z_ref), self.inv_scale)
        if st != Status.SUCCESS:
            return None
        if not plain:
            jump = _jump(model, z, z_ref, self.inv_scale)
        return _Solved(z, lam, tangent if tangent_ok else None, row, int(reason), float(jump))


def _solved_from_equilibrium(model: CprModel, space: str, problem: str, eq: Equilibrium,
                             z_ref: np.ndarray) -> _Solved:
    """A :class:`_Solved` from an :class:`Equilibrium` of the Python path (continuation, no compiled kernel)."""
    row, reason = _values_row(node_values(eq, space))
    return _Solved(eq.z, eq.lam, state_tangent(model, problem, eq.z, eq.lam), row, reason,
                   _jump(model, eq.z, z_ref, 1.0 / model.scales.z))


def _solve_target(kern: _NodeKernel, point: np.ndarray, tasks: _Tasks, t: int, rules: _LevelRules,
                  pred_jump: np.ndarray, cand_jump: np.ndarray) -> tuple[int, int, list[int], _Solved | None, float]:
    """Solve target ``t`` of ``tasks`` from its candidates in order (module docstring: the node rules).

    Returns (position of the candidate used or -1, stop reason, failed positions, the solution, its jump).
    ``pred_jump``/``cand_jump`` (the target's candidate rows) receive every jump compared with the level's
    limit (the only input of the outcome that is not in ``tasks``: a result computed with another limit
    holds if each of these lies on the same side of both).
    Per candidate: Newton from the predictor (if any; accepted within twice the jump limit), else Newton
    from the candidate's own state, then the continuation from that state (half steps first: the full
    step was just tried); a converged jump beyond the limit must pass :func:`same_branch`, and a JS step
    must not cross an in-plane fold (:func:`fold_sheet_jump`).
    """
    failed: list[int] = []
    reason = int(StopReason.NO_SOLUTION)
    model, space, problem = kern.model, rules.space, rules.problem
    inv_scale = 1.0 / model.scales.z
    c0, c1 = int(tasks.start[t]), int(tasks.start[t + 1])
    for pos in range(c1 - c0):
        c = c0 + pos
        z_c, lam_c = tasks.cand_z[c], tasks.cand_lam[c]
        sol = None
        if rules.use_predictor and np.isfinite(tasks.pred_z[c, 0]):
            sol = kern.attempt(point, tasks.pred_z[c], tasks.pred_lam[c], z_c, rules.predictor_solver)
            if sol is not None:
                pred_jump[pos] = sol.jump
            if sol is not None and sol.jump > 2.0 * rules.limit:
                sol = None
        if sol is None:
            # (the full step from the neighbour's own state also after a failed predictor: on the stretched
            # line q_a1 = q_a2 it converges where the continuation's half steps fail)
            sol = kern.attempt(point, z_c, lam_c, z_c, rules.solver)
        start = None
        if sol is None:
            start = Equilibrium(model, z_c.copy(), lam_c.copy(), True, Status.SUCCESS, "flood neighbour", 0, 0.0,
                                (), problem)
            eq = solve_node(model, space, point, start, rules.solver, warm_newton=False)
            if eq.success:
                sol = _solved_from_equilibrium(model, space, problem, eq, z_c)
        if sol is None:
            failed.append(pos)
            reason = int(StopReason.NO_SOLUTION)
            continue
        jump = sol.jump
        cand_jump[pos] = jump
        if jump > rules.limit:
            if start is None:
                start = Equilibrium(model, z_c.copy(), lam_c.copy(), True, Status.SUCCESS, "flood neighbour", 0,
                                    0.0, (), problem)
            eq = Equilibrium(model, sol.z, sol.lam, True, Status.SUCCESS, "flood node", 0, 0.0, (), problem)
            if not same_branch(model, space, tasks.cand_points[c], eq, start, rules.solver, inv_scale):
                failed.append(pos)
                reason = int(StopReason.BRANCH_JUMP)
                continue
        if space == "js" and _row_crosses_fold(sol, int(tasks.cand_n_neg[c])):
            failed.append(pos)
            reason = int(StopReason.BRANCH_JUMP)
            continue
        return pos, sol.reason, failed, sol, (jump if jump <= rules.limit else math.nan)
    return -1, reason, failed, None, math.nan


def _row_crosses_fold(sol: _Solved, n_neg_parent: int) -> bool:
    """:func:`fold_sheet_jump` on a solution's value row."""
    if sol.reason == StopReason.ANALYSIS_FAILED:
        return False
    row = sol.row
    return fold_sheet_jump({"negative_eigenvalues": row[_V["negative_eigenvalues"]],
                            "lowest_mode_out_of_plane": row[_V["lowest_mode_out_of_plane"]]}, n_neg_parent)


def _solve_tasks(model: CprModel, rules: _LevelRules, tasks: _Tasks) -> _Results:
    """Solve every target of ``tasks`` (in this process or a worker): a :class:`_Results`."""
    t0 = time.perf_counter()
    kern = _NodeKernel(model, rules.space, rules.problem)
    n_t = tasks.points.shape[0]
    n_z, n_c = tasks.cand_z.shape[1], tasks.cand_lam.shape[1]
    used = np.full(n_t, -1, np.int32)
    reason = np.zeros(n_t, np.int8)
    failed = np.zeros(tasks.cand_z.shape[0], bool)
    z = np.full((n_t, n_z), np.nan)
    lam = np.full((n_t, n_c), np.nan)
    tangent = np.full((n_t, n_z + n_c, 2), np.nan)
    values = np.tile(_FILL_ROW, (n_t, 1))
    jump = np.full(n_t, np.nan)
    pred_jump = np.full(failed.size, np.nan)
    cand_jump = np.full(failed.size, np.nan)
    node_seconds = np.zeros(n_t)
    for t in range(n_t):
        ts = time.perf_counter()
        c0, c1 = int(tasks.start[t]), int(tasks.start[t + 1])
        pos, why, bad, sol, jv = _solve_target(kern, tasks.points[t], tasks, t, rules, pred_jump[c0:c1],
                                               cand_jump[c0:c1])
        node_seconds[t] = time.perf_counter() - ts
        used[t], reason[t] = pos, why
        failed[int(tasks.start[t]) + np.asarray(bad, dtype=np.int64)] = True
        if sol is not None:
            z[t], lam[t], values[t], jump[t] = sol.z, sol.lam, sol.row, jv
            if sol.tangent is not None:
                tangent[t] = sol.tangent
    return _Results(used, reason, failed, z, lam, tangent, values, jump, pred_jump, cand_jump,
                    time.perf_counter() - t0, node_seconds)


def _solve_chunk(model_ref, rules: _LevelRules, tasks: _Tasks) -> _Results:
    """A worker's chunk of a level (the model is shared once per worker: :func:`cpr_sim.parallel.shared`)."""
    return _solve_tasks(shared(model_ref), rules, tasks)


def _chunks(n: int, n_procs: int, salt: int, dask: bool, *, div: float = 2.0,
            smallest: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """How a level's n tasks go to ``n_procs`` processes: (an order of the task indices, chunk boundaries in it).

    Shuffled (a fixed permutation per level, so that the costly nodes next to a fold do not share a chunk), in
    chunks that shrink as the level proceeds (guided scheduling: size = remaining / (``div`` n_procs), at least
    ``smallest``; the defaults are the flood's, other values are for benchmarks/replay_flood_levels.py),
    so the processes finish together; on a Dask cluster (milliseconds of scheduling and round trips per task)
    one interleaved chunk per worker.

    Simulated from the node times of a 1-process 200 x 200 spatial JS flood (``benchmarks/sim_flood_schedule.py``)
    with the measured 0.33 ms per local chunk: guided chunks of shuffled nodes keep 2 processes 96 % busy in
    the levels they solve (slowest first: 90 %, one interleaved chunk per process: 94 %); with 7 ms per chunk
    (Dask) one interleaved chunk per worker does best (88 %; guided: 67 %)."""
    if dask:
        parts = [np.arange(k, n, n_procs) for k in range(min(n_procs, n))]
        return np.concatenate(parts), np.r_[0, np.cumsum([p.size for p in parts])]
    bounds, pos = [0], 0
    while pos < n:
        pos += min(n - pos, max(smallest, math.ceil((n - pos) / (div * n_procs))))
        bounds.append(pos)
    return np.random.default_rng(salt).permutation(n), np.array(bounds)


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM back in the main thread: their handlers run when the block ends."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[tuple[int, object]] = []
    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        old[sig] = signal.signal(sig, lambda signum, frame: pending.append((signum, frame)))
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        for signum, frame in pending[:1]:
            handler = old[signum]
            if callable(handler):
                handler(signum, frame)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(signum)


def warm_worker() -> None:
    """Load the compiled kernels a flood node needs (a :class:`~cpr_sim.parallel.WorkerPool` ``warm`` function:
    new worker processes do it while the seed and the flood's first, small levels are solved in the parent).

    numba loads a cached kernel on its first call, so this solves one node of the default robot (the
    kernels' argument types do not depend on the robot or the variant).
    """
    from ..energy import build_model
    from ..params import load_robot

    model = build_model(load_robot(), variant="spatial")
    eq = solve_fgsp(model, np.radians([-80.0, -100.0]), waypoints=())
    _NodeKernel(model, "js", "fgsp").attempt(eq.q_a, eq.z, eq.lam, eq.z, SolverSettings())
    state_tangent(model, "igsp", eq.z, eq.lam)
    measures(eq)


def flood_pool(workers: int, *, client=None) -> WorkerPool:
    """Workers for :func:`flood` (``pool=``) and the boundaries: a :class:`~cpr_sim.parallel.WorkerPool` of
    ``workers`` processes (or a Dask ``client``'s workers) that start with the kernels loaded: forked from a
    fork server that imported :mod:`cpr_sim.maps.warm_kernels` (or, without fork servers, each running
    :func:`warm_worker`)."""
    return WorkerPool(workers, client=client, warm=warm_worker, warm_module="cpr_sim.maps.warm_kernels")


def _start(model: CprModel, grid: Grid, seed, state: FloodState | None, settings: FloodSettings) -> FloodState:
    """A new flood state solved at ``seed`` (checked before any other work), or the given one checked."""
    if state is None:
        ij, eq = seed_equilibrium(model, grid, seed, settings.solver)
        state = FloodState.empty(grid, model, ij)
        _store(state, *ij, eq, node_values(eq, grid.space))
        state.arrays["depth"][ij] = 0
        if state.arrays["reason"][ij] != StopReason.EXPANDED:
            raise FloodError(f"the seed node {grid._fmt(grid.point(*ij))} converged but cannot be expanded "
                             f"({StopReason(state.arrays['reason'][ij]).name.lower()}); choose another seed")
    elif state.grid.shape != grid.shape:
        raise FloodError(f"the saved flood has grid shape {state.grid.shape}, not {grid.shape}")
    lay = model.layout
    shape = grid.shape + (lay.n_z + lay.n_constraints, 2)
    if state.tangent is None or state.tangent.shape != shape:
        state.tangent = np.full(shape, np.nan)
    return state


class _Claims(NamedTuple):
    """A level's claims: candidate (i, j, k) rows grouped by target, targets in the order of their first claim."""

    cands: np.ndarray           # (C, 3) claimant i, j and the direction k (NEIGHBOURS) to its target
    start: np.ndarray           # (T + 1,) target t has the candidates start[t]:start[t + 1], in claim order
    tij: np.ndarray             # (T, 2) the targets


def _claim(state: FloodState, frontier: np.ndarray) -> _Claims:
    """Every frontier node (rows of ``frontier``, in order) claims its untried unsolved neighbours (in the
    order of NEIGHBOURS); each target's candidates are its claimants in that order, the targets ordered by
    their first claim.

    The claims are marked ``tried`` on the claimants, so an interrupt can undo them (:func:`_undo_claims`).
    """
    a = state.arrays
    n0, n1 = state.grid.shape
    tried, solved = a["tried"], a["solved"]
    fi, fj = frontier[:, 0], frontier[:, 1]
    rows = []
    for k, (di, dj) in enumerate(NEIGHBOURS):
        ti, tj = fi + di, fj + dj
        ok = (ti >= 0) & (ti < n0) & (tj >= 0) & (tj < n1) & ((tried[fi, fj] >> k) & 1 == 0)
        ok[ok] = ~solved[ti[ok], tj[ok]]
        rows.append(np.c_[np.flatnonzero(ok) * 4 + k, fi[ok], fj[ok], np.full(int(ok.sum()), k), ti[ok], tj[ok]])
    c = np.concatenate(rows).astype(np.int64) if rows else np.zeros((0, 6), np.int64)
    c = c[np.argsort(c[:, 0], kind="stable")]                  # claim order: frontier position, then k
    lin = c[:, 4] * n1 + c[:, 5]
    uniq, first, inverse = np.unique(lin, return_index=True, return_inverse=True)
    rank = np.empty(uniq.size, np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(uniq.size)   # targets in the order of their first claim
    order = np.argsort(rank[inverse], kind="stable")
    c = c[order]
    counts = np.bincount(rank[inverse], minlength=uniq.size)
    np.bitwise_or.at(tried, (c[:, 1], c[:, 2]), (1 << c[:, 3]).astype(np.uint8))
    tij = c[np.r_[0, np.cumsum(counts)[:-1]], 4:6] if c.shape[0] else np.zeros((0, 2), np.int64)
    return _Claims(np.ascontiguousarray(c[:, 1:4]), np.r_[0, np.cumsum(counts)].astype(np.int64),
                   np.ascontiguousarray(tij))


def _ensure_tangents(model: CprModel, state: FloodState, problem: str, ni: np.ndarray, nj: np.ndarray,
                     failed: set) -> None:
    """Compute the missing tangents of the solved nodes (ni, nj) (a resumed flood's, the seed's): the same
    numbers the node's own solve gave (:func:`~cpr_sim.energy.statics.state_tangent`)."""
    missing = state.arrays["solved"][ni, nj] & np.isnan(state.tangent[ni, nj, 0, 0])
    for i, j in set(zip(ni[missing].tolist(), nj[missing].tolist())):
        if (i, j) in failed:
            continue
        tan = state_tangent(model, problem, state.z[i, j], state.lam[i, j])
        if tan is None:
            failed.add((i, j))
        else:
            state.tangent[i, j] = tan


def _predictions(model: CprModel, state: FloodState, ci, cj, ck, ti, tj, limit: float, inv_scale: np.ndarray,
                 problem: str, tangent_failed: set) -> tuple[np.ndarray, np.ndarray]:
    """Predicted [z; λ] at the targets (ti, tj) from the candidates (ci, cj) (claim direction ``ck``), vectorised.

    With the line coordinate s (the candidate at 0, the target at h, the node behind at −h_b) and the
    tangents T along the line: the cubic Hermite extrapolation from the candidate and the node behind it
    (where that is solved, its shape within ``limit`` of the candidate's — the same branch — and both tangents
    are known), else the quadratic one (tangent at the candidate only), else the candidate's tangent step
    y + h T; NaN rows where the candidate's tangent is unknown (then no predictor).
    """
    grid = state.grid
    n0, n1 = grid.shape
    nb = np.asarray(NEIGHBOURS)
    di, dj = nb[ck, 0], nb[ck, 1]
    axis = np.where(di != 0, 0, 1)
    coord = np.where(axis[:, None] == 0, grid.axis0[np.c_[ci, ti, np.clip(ci - di, 0, n0 - 1)]],
                     grid.axis1[np.c_[cj, tj, np.clip(cj - dj, 0, n1 - 1)]])
    h = coord[:, 1] - coord[:, 0]
    hb = coord[:, 0] - coord[:, 2]
    bi, bj = ci - di, cj - dj
    inside = (bi >= 0) & (bi < n0) & (bj >= 0) & (bj < n1)
    bi, bj = np.where(inside, bi, ci), np.where(inside, bj, cj)
    back = inside & state.arrays["solved"][bi, bj]
    _ensure_tangents(model, state, problem, np.r_[ci, bi[back]], np.r_[cj, bj[back]], tangent_failed)
    y_c = np.concatenate([state.z[ci, cj], state.lam[ci, cj]], axis=1)
    y_b = np.concatenate([state.z[bi, bj], state.lam[bi, bj]], axis=1)
    m_c = state.tangent[ci, cj, :, axis]          # d[z; λ]/d(the line's grid coordinate), (C, n_z + n_c)
    m_b = state.tangent[bi, bj, :, axis]
    d = model.layout.d
    n_a = model.n_motors
    z_c, z_b = state.z[ci, cj], state.z[bi, bj]
    with np.errstate(invalid="ignore"):
        same = (np.max(np.abs((z_b[:, d] - z_c[:, d]) * inv_scale[d]), axis=1, initial=0.0) <= limit) & \
            np.all(np.abs(z_b[:, :n_a] - z_c[:, :n_a]) <= math.pi, axis=1)
    back &= same
    has_c = np.all(np.isfinite(m_c), axis=1)
    has_b = back & np.all(np.isfinite(m_b), axis=1)
    hh, hbb = h[:, None], np.where(back, hb, 1.0)[:, None]
    with np.errstate(invalid="ignore"):
        d1 = (y_b - y_c + m_c * hbb) / hbb ** 2
        d2 = (m_b - m_c) / hbb
        cubic = y_c + m_c * hh + (3.0 * d1 + d2) * hh ** 2 + (d2 + 2.0 * d1) / hbb * hh ** 3
        quad = y_c + m_c * hh + d1 * hh ** 2
        first = y_c + m_c * hh
    pred = np.where(has_b[:, None], cubic, np.where((back & ~has_b)[:, None], quad, first))
    pred[~has_c] = np.nan
    n_z = model.layout.n_z
    return pred[:, :n_z], pred[:, n_z:]


def _build_tasks(model: CprModel, state: FloodState, claims: _Claims, rules: _LevelRules, inv_scale: np.ndarray,
                 tangent_failed: set) -> _Tasks:
    """The level's :class:`_Tasks` (all targets of ``claims``)."""
    grid = state.grid
    cands, start, tij = claims
    ci, cj, ck = cands[:, 0], cands[:, 1], cands[:, 2]
    owner = np.repeat(np.arange(tij.shape[0]), np.diff(start))
    ti, tj = tij[owner, 0], tij[owner, 1]
    lay = model.layout
    if rules.use_predictor and cands.shape[0]:
        pred_z, pred_lam = _predictions(model, state, ci, cj, ck, ti, tj, rules.limit, inv_scale, rules.problem,
                                        tangent_failed)
    else:
        pred_z = np.full((cands.shape[0], lay.n_z), np.nan)
        pred_lam = np.full((cands.shape[0], lay.n_constraints), np.nan)
    points = np.c_[grid.axis0[tij[:, 0]], grid.axis1[tij[:, 1]]]
    cand_points = np.c_[grid.axis0[ci], grid.axis1[cj]]
    return _Tasks(points, start, cand_points, state.z[ci, cj], state.lam[ci, cj], pred_z, pred_lam,
                  state.arrays["negative_eigenvalues"][ci, cj].astype(np.int64))


def _ranges(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)]), vectorised."""
    n = hi - lo
    if n.size == 0 or n.sum() == 0:
        return np.zeros(0, np.int64)
    return np.repeat(lo - np.r_[0, np.cumsum(n)[:-1]], n) + np.arange(int(n.sum()))


def _subset(tasks: _Tasks, idx: np.ndarray) -> _Tasks:
    """The targets ``idx`` of ``tasks`` (and their candidates), as a :class:`_Tasks` of their own."""
    lo, hi = tasks.start[idx], tasks.start[idx + 1]
    sel = _ranges(lo, hi)
    return _Tasks(tasks.points[idx], np.r_[0, np.cumsum(hi - lo)], tasks.cand_points[sel], tasks.cand_z[sel],
                  tasks.cand_lam[sel], tasks.pred_z[sel], tasks.pred_lam[sel], tasks.cand_n_neg[sel])


def _slice(tasks: _Tasks, a: int, b: int) -> _Tasks:
    """The targets a..b-1 of ``tasks`` (views: a chunk pickles only its own rows)."""
    c0, c1 = int(tasks.start[a]), int(tasks.start[b])
    return _Tasks(tasks.points[a:b], tasks.start[a:b + 1] - c0, tasks.cand_points[c0:c1], tasks.cand_z[c0:c1],
                  tasks.cand_lam[c0:c1], tasks.pred_z[c0:c1], tasks.pred_lam[c0:c1], tasks.cand_n_neg[c0:c1])


def _joined(results: list[_Results]) -> _Results:
    """The chunks' results of a level as one :class:`_Results` (in chunk order)."""
    if len(results) == 1:
        return results[0]
    return _Results(*(np.concatenate([getattr(r, f) for r in results]) for f in _Results._fields[:-2]),
                    sum(r.seconds for r in results), np.concatenate([r.node_seconds for r in results]))


def _merge(state: FloodState, claims: _Claims, idx: np.ndarray, res: _Results, merged: np.ndarray,
           jumps: list, nxt: list) -> None:
    """Store the results ``res`` of the targets ``idx`` of a level: solved nodes, failed claims, stop reasons.

    Every target of a level is a different node, so merging in any order gives the same state (the
    running-median jumps are appended in target order after the level). ``merged`` (T,) marks the targets
    stored.
    """
    a = state.arrays
    if idx.size == 0:
        return
    cands, start, tij = claims
    lo = start[idx]
    bad = _ranges(lo, start[idx + 1])[res.failed]
    if bad.size:
        np.bitwise_or.at(a["failed"], (cands[bad, 0], cands[bad, 1]), (1 << cands[bad, 2]).astype(np.uint8))
    ii, jj = tij[idx, 0], tij[idx, 1]
    ok = res.used >= 0
    a["reason"][ii[~ok], jj[~ok]] = res.reason[~ok]
    merged[idx] = True
    if not np.any(ok):
        return
    ii, jj = ii[ok], jj[ok]
    used = lo[ok] + res.used[ok]
    a["depth"][ii, jj] = a["depth"][cands[used, 0], cands[used, 1]] + 1
    a["tried"][ii, jj] |= (1 << _BACK[cands[used, 2]]).astype(np.uint8)          # not back where it came from
    for k, n in _V.items():
        a[k][ii, jj] = res.values[ok, n]
    state.z[ii, jj] = res.z[ok]
    state.lam[ii, jj] = res.lam[ok]
    state.tangent[ii, jj] = res.tangent[ok]
    reason = res.reason[ok]
    a["reason"][ii, jj] = reason
    a["solved"][ii, jj] = True
    jv = res.jump[ok]
    has = np.isfinite(jv)
    jumps.append((idx[ok][has], jv[has]))
    exp = reason == StopReason.EXPANDED
    nxt.append(np.c_[ii[exp], jj[exp]])


#: the smallest level sent to the workers: local ones (a chunk's round trip ~0.12 ms, a node ~1 ms) and a Dask
#: cluster's (milliseconds per task and round trip); measured in benchmarks/NOTES.md
MIN_PARALLEL_LEVEL = {"local": 4, "dask": 16}


def _min_parallel(pool: WorkerPool) -> int:
    return MIN_PARALLEL_LEVEL["dask" if pool.client is not None else "local"]


def _solve_level(model: CprModel, tasks: _Tasks, rules: _LevelRules, profile: dict) -> list[tuple[np.ndarray,
                                                                                                  _Results]]:
    """Solve every target of a level in this process (without a pool, small levels, and levels while the
    workers start; on a pool: :class:`_Pipeline`); returns [(target indices, their results)], for :func:`_merge`."""
    res = _solve_tasks(model, rules, tasks)
    profile["busy_s"] += res.seconds
    profile["levels_in_process"] += 1
    return [(np.arange(tasks.points.shape[0]), res)]


def _undo_claims(state: FloodState, claims: _Claims | None, merged: np.ndarray | None) -> None:
    """Mark the claims of an unfinished level untried again, so that a resumed flood repeats the level."""
    if claims is None:
        return
    a = state.arrays
    cands, start, _ = claims
    owner = np.repeat(np.arange(start.size - 1), np.diff(start))
    undo = cands[~merged[owner]]
    np.bitwise_and.at(a["tried"], (undo[:, 0], undo[:, 1]), (~(1 << undo[:, 2]) & 0xFF).astype(np.uint8))


# --------------------------------------------------------------------------- #
# Levels on a pool: the next level's nodes start while a level ends
# --------------------------------------------------------------------------- #
#: the nodes whose level-L outcome a level-(L+1) target's task depends on: itself, its claimants (one step),
#: the nodes behind them (two steps; the Hermite predictor's second point)
_STENCIL = np.array([(0, 0), *NEIGHBOURS, *((2 * di, 2 * dj) for di, dj in NEIGHBOURS)], dtype=np.int64)
#: targets per chunk of the next level's early starts: local workers (a chunk's round trip ~0.12 ms, this
#: process's merge and search for early targets ~1 ms per chunk back) and a Dask cluster's (milliseconds per
#: task); measured in benchmarks/NOTES.md
EARLY_CHUNK = {"local": 24, "dask": 64}


def _bits(x: np.ndarray) -> np.ndarray:
    """The float64 rows of ``x`` as int64 (bitwise comparison: NaN equals NaN, −0 differs from +0)."""
    return np.ascontiguousarray(x, dtype=np.float64).view(np.int64)


def _same_rows(a: _Tasks, ta: np.ndarray, b: _Tasks, tb: np.ndarray) -> np.ndarray:
    """For each pair k: is target ``ta[k]`` of ``a`` bitwise the same task as target ``tb[k]`` of ``b`` (point,
    candidates in order, their states, predictors and negative-eigenvalue counts)?"""
    na, nb = a.start[ta + 1] - a.start[ta], b.start[tb + 1] - b.start[tb]
    ok = (na == nb) & np.all(_bits(a.points[ta]) == _bits(b.points[tb]), axis=1)
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return ok
    ca, cb = _ranges(a.start[ta[idx]], a.start[ta[idx] + 1]), _ranges(b.start[tb[idx]], b.start[tb[idx] + 1])
    row = a.cand_n_neg[ca] == b.cand_n_neg[cb]
    for f in ("cand_points", "cand_z", "cand_lam", "pred_z", "pred_lam"):
        row &= np.all(_bits(getattr(a, f)[ca]) == _bits(getattr(b, f)[cb]), axis=1)
    owner = np.repeat(np.arange(idx.size), na[idx])
    ok[idx[np.unique(owner[~row])]] = False
    return ok


def _limits_agree(res: _Results, start: np.ndarray, rows: np.ndarray, used: float, limit: float) -> np.ndarray:
    """For each target ``rows`` of a chunk solved with the jump limit ``used``: would ``limit`` have given the
    same outcome (every jump compared with the limit on the same side of both, :func:`_solve_target`)?"""
    cs = _ranges(start[rows], start[rows + 1])
    pj, cj = res.pred_jump[cs], res.cand_jump[cs]
    with np.errstate(invalid="ignore"):
        bad = (np.isfinite(pj) & ((pj > 2.0 * used) != (pj > 2.0 * limit))) | \
              (np.isfinite(cj) & ((cj > used) != (cj > limit)))
    owner = np.repeat(np.arange(rows.size), start[rows + 1] - start[rows])
    ok = np.ones(rows.size, bool)
    ok[np.unique(owner[bad])] = False
    return ok


def _take(res: _Results, start: np.ndarray, rows: np.ndarray) -> _Results:
    """The targets ``rows`` of a chunk's results (``start``: the chunk's candidate offsets), in that order."""
    cs = _ranges(start[rows], start[rows + 1])
    return _Results(res.used[rows], res.reason[rows], res.failed[cs], res.z[rows], res.lam[rows], res.tangent[rows],
                    res.values[rows], res.jump[rows], res.pred_jump[cs], res.cand_jump[cs], 0.0,
                    res.node_seconds[rows])


class _Chunk:
    """Targets in the pool: the level they belong to, their tasks and rules, and (once back) their results.
    ``use``: for a chunk of the current level, each target's index in the level."""

    __slots__ = ("level", "tasks", "rules", "use", "results")

    def __init__(self, level: int, tasks: _Tasks, rules: _LevelRules, use: np.ndarray | None) -> None:
        self.level, self.tasks, self.rules, self.use, self.results = level, tasks, rules, use, None


class _Pipeline:
    """The flood's levels on a :class:`~cpr_sim.parallel.WorkerPool`, without idle workers at the level barrier.

    A level is merged into the state part by part as its chunks come back. Once the level-L outcomes of the
    nodes a level-(L+1) target depends on (:data:`_STENCIL`) are merged, the target's task is already what
    level L+1 will build, except for the jump limit (the running median after level L): the target starts
    early, with the current limit. When level L+1 is built, an early result is used only if its task is
    bitwise the one built and every jump it compared with the limit lies on the same side of both limits;
    otherwise the target is solved again. So the map is the level-synchronous one, whatever the timing, and
    the workers have the next level's nodes while this process merges, claims and builds.

    Early targets are sent in chunks of :data:`EARLY_CHUNK` (or fewer when the workers would otherwise run
    out of work, and all at the end of a level). A level merged in part when an interrupt (or a dead worker)
    stops the flood is rolled back (:meth:`rollback`), so a resumed flood repeats it.
    """

    def __init__(self, model: CprModel, state: FloodState, pool: WorkerPool, model_ref, inv_scale: np.ndarray,
                 tangent_failed: set, profile: dict) -> None:
        self.model, self.state, self.pool, self.model_ref = model, state, pool, model_ref
        self.inv_scale, self.tangent_failed, self.profile = inv_scale, tangent_failed, profile
        self.dask = pool.client is not None
        self.chunk_size = EARLY_CHUNK["dask" if self.dask else "local"]
        shape = state.grid.shape
        self.pending = np.zeros(shape, bool)                # targets of the current level not merged yet
        self.level_of = np.full(shape, -1, np.int64)        # the last level a node was a target of
        self.seen = np.zeros(shape, bool)                   # looked at for an early start in the next level
        self.in_pool: dict = {}                             # future -> _Chunk
        self.early: dict[tuple[int, int], tuple[_Chunk, int]] = {}   # next level's early targets -> (chunk, row)
        self.buffer: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []   # early claims not sent yet
        self.buffered = 0
        self.snapshot = None
        self.number = 0
        profile.setdefault("early_targets", 0)
        profile.setdefault("early_used", 0)

    def takes(self, n_targets: int) -> bool:
        """Should the pool solve a level of ``n_targets`` (else this process does)?"""
        return self.pool.ready() and (n_targets >= _min_parallel(self.pool) or bool(self.early))

    # -- the pool -- #
    def _submit(self, chunk: _Chunk) -> None:
        fut = self.pool.submit(_solve_chunk, self.model_ref, chunk.rules, chunk.tasks)
        self.in_pool[fut] = chunk
        self.profile["chunks"] += 1

    def _back(self) -> list[_Chunk]:
        """The chunks that came back (waits for at least one; in slices of 0.5 s, so signals are handled)."""
        if not self.in_pool:
            raise RuntimeError("flood pipeline: a level waits for chunks that were never sent")
        while True:
            done, _ = wait(list(self.in_pool), timeout=0.5, return_when=FIRST_COMPLETED)
            if done:
                break
        out = []
        for fut in done:
            chunk = self.in_pool.pop(fut)
            chunk.results = task_result(fut)
            self.profile["busy_s"] += chunk.results.seconds
            self.profile["parallel_busy_s"] += chunk.results.seconds
            out.append(chunk)
        return out

    def _send_level(self, idx: np.ndarray) -> list[int]:
        """Send the current level's targets ``idx`` (guided chunks of shuffled targets, :func:`_chunks`)."""
        if idx.size == 0:
            return []
        order, bounds = _chunks(idx.size, self.pool.size, self.number, self.dask)
        idx = idx[order]
        sub = _subset(self.tasks, idx)
        for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
            self._submit(_Chunk(self.number, _slice(sub, a, b), self.rules, idx[a:b]))
        return np.diff(bounds).tolist()

    # -- one level -- #
    def solve_level(self, number: int, claims: _Claims, tasks: _Tasks, rules: _LevelRules, merged: np.ndarray,
                    jumps: list, nxt: list) -> tuple[list[tuple[np.ndarray, _Results]], list[int]]:
        """Solve and merge level ``number`` (its early-started targets reused where they hold); returns its
        [(target indices, results)] (already merged) and the sizes of the chunks it used."""
        tij = claims.tij
        self.snapshot = _snapshot(self.state, claims)
        self.number, self.claims, self.tasks, self.rules = number, claims, tasks, rules
        self.pending[tij[:, 0], tij[:, 1]] = True
        self.level_of[tij[:, 0], tij[:, 1]] = number
        self.seen[:] = False
        parts: list[tuple[np.ndarray, _Results]] = []
        sizes: list[int] = []
        waiting: dict[int, tuple[np.ndarray, np.ndarray]] = {}      # id(early chunk) -> (its rows, level indices)
        covered = np.zeros(tij.shape[0], bool)
        early, self.early = self.early, {}
        by_chunk: dict[int, tuple[_Chunk, list, list]] = {}
        for r, key in enumerate(zip(tij[:, 0].tolist(), tij[:, 1].tolist())):
            hit = early.get(key)
            if hit is not None:
                entry = by_chunk.setdefault(id(hit[0]), (hit[0], [], []))
                entry[1].append(hit[1])
                entry[2].append(r)
        arrived = []
        for chunk, rows, idx in by_chunk.values():
            rows, idx = np.array(rows, np.int64), np.array(idx, np.int64)
            same = _same_rows(tasks, idx, chunk.tasks, rows)
            rows, idx = rows[same], idx[same]
            covered[idx] = True
            sizes.append(int(idx.size))
            if chunk.results is None:
                waiting[id(chunk)] = (rows, idx)
            else:
                arrived.append((chunk, rows, idx))
        sizes += self._send_level(np.flatnonzero(~covered))
        self._merge_arrived(arrived, merged, jumps, nxt, parts, sizes)
        arrived = []
        while not merged.all():
            for chunk in self._back():
                if chunk.level == number and chunk.use is not None:
                    arrived.append((chunk, None, chunk.use))
                elif id(chunk) in waiting:
                    arrived.append((chunk, *waiting.pop(id(chunk))))
                # else: an early chunk of the next level (kept in self.early) or one no level uses
            # merging and looking for early targets costs this process ~1 ms per call: done when the workers
            # are about to run out of queued chunks, or when the level is all back
            level_back = not any(c.level == number and (c.use is not None or id(c) in waiting)
                                 for c in self.in_pool.values())
            if arrived and (level_back or len(self.in_pool) <= self.pool.size):
                self._merge_arrived(arrived, merged, jumps, nxt, parts, sizes)
                arrived = []
        return parts, sizes

    def _merge_arrived(self, arrived: list, merged, jumps, nxt, parts, sizes) -> None:
        """Merge the chunks that came back for this level ((chunk, its rows or None for all, level indices));
        early results that do not hold with this level's limit are sent again. Then start the next level's
        targets this made final."""
        idx_parts, res_parts, again = [], [], []
        for chunk, rows, idx in arrived:
            if rows is None:
                idx_parts.append(idx)
                res_parts.append(chunk.results)
                continue
            agree = _limits_agree(chunk.results, chunk.tasks.start, rows, chunk.rules.limit, self.rules.limit)
            self.profile["early_used"] += int(agree.sum())
            if agree.any():
                idx_parts.append(idx[agree])
                res_parts.append(_take(chunk.results, chunk.tasks.start, rows[agree]))
            again.append(idx[~agree])
        if again:
            sizes += self._send_level(np.concatenate(again))
        if idx_parts:
            idx = np.concatenate(idx_parts)
            res = _joined(res_parts)
            tij = self.claims.tij
            with _signals_held():
                _merge(self.state, self.claims, idx, res, merged, jumps, nxt)
                self.pending[tij[idx, 0], tij[idx, 1]] = False
            parts.append((idx, res))
            self._find_early(tij[idx])
        self._flush(final=bool(merged.all()))

    def _find_early(self, done: np.ndarray) -> None:
        """Queue the next level's targets that the merged targets ``done`` (with those merged before) made
        final, with their claimants: this level's expanded targets, in frontier order (:func:`_claim`)."""
        a = self.state.arrays
        n0, n1 = self.state.grid.shape
        near = (done[:, None, :] + _STENCIL[None, :, :]).reshape(-1, 2)    # a merged node in their stencil
        inside = (near[:, 0] >= 0) & (near[:, 0] < n0) & (near[:, 1] >= 0) & (near[:, 1] < n1)
        lin = np.unique(near[inside, 0] * n1 + near[inside, 1])
        ui, uj = lin // n1, lin % n1
        keep = ~a["solved"][ui, uj] & ~self.seen[ui, uj]
        ui, uj = ui[keep], uj[keep]
        for di, dj in _STENCIL:
            si, sj = ui + di, uj + dj
            ins = (si >= 0) & (si < n0) & (sj >= 0) & (sj < n1)
            ok = ~ins
            ok[ins] = ~self.pending[si[ins], sj[ins]]
            ui, uj = ui[ok], uj[ok]
        if ui.size == 0:
            return
        self.seen[ui, uj] = True
        t_parts, c_parts = [], []
        for k, (di, dj) in enumerate(NEIGHBOURS):
            ci, cj = ui + di, uj + dj
            ins = (ci >= 0) & (ci < n0) & (cj >= 0) & (cj < n1)
            t = np.flatnonzero(ins)
            ci, cj = ci[ins], cj[ins]
            back = int(_BACK[k])
            claim = (self.level_of[ci, cj] == self.number) & a["solved"][ci, cj] & \
                (a["reason"][ci, cj] == StopReason.EXPANDED) & ((a["tried"][ci, cj] >> back) & 1 == 0)
            t_parts.append(t[claim])
            c_parts.append(np.stack([ci[claim], cj[claim], np.full(int(claim.sum()), back)], axis=1))
        t = np.concatenate(t_parts)
        if t.size == 0:
            return
        c = np.concatenate(c_parts).astype(np.int64)
        order = np.lexsort((c[:, 1], c[:, 0], t))                  # per target, its claimants in frontier order
        t, c = t[order], c[order]
        owners, counts = np.unique(t, return_counts=True)
        self.buffer.append((c, counts, np.stack([ui[owners], uj[owners]], axis=1)))
        self.buffered += owners.size

    def _flush(self, final: bool) -> None:
        """Send the queued early targets: in full chunks, or all of them when the workers would otherwise run out
        of work (nothing queued behind the running chunks) or the level is merged."""
        if not self.buffered:
            return
        starving = len(self.in_pool) <= self.pool.size
        if not (final or starving or self.buffered >= self.chunk_size):
            return
        cands = np.concatenate([b[0] for b in self.buffer])
        counts = np.concatenate([b[1] for b in self.buffer])
        tij = np.concatenate([b[2] for b in self.buffer])
        self.buffer, self.buffered = [], 0
        claims = _Claims(cands, np.r_[0, np.cumsum(counts)].astype(np.int64), tij)
        tasks = _build_tasks(self.model, self.state, claims, self.rules, self.inv_scale, self.tangent_failed)
        n = tij.shape[0]
        pieces = max(1, round(n / self.chunk_size))
        bounds = np.linspace(0, n, pieces + 1).round().astype(int).tolist()
        keys = tij.tolist()
        for s, e in zip(bounds[:-1], bounds[1:]):
            chunk = _Chunk(self.number + 1, _slice(tasks, s, e), self.rules, None)
            self._submit(chunk)
            for r, (i, j) in enumerate(keys[s:e]):
                self.early[(i, j)] = (chunk, r)
        self.profile["early_targets"] += n

    # -- ending -- #
    def committed(self) -> None:
        """The current level is merged whole (and its jumps joined the running median)."""
        self.snapshot = None

    def rollback(self, merged: np.ndarray | None) -> None:
        """Undo the merged part of an unfinished level (before its claims are undone) and drop the pool's work."""
        self.close()
        if self.snapshot is not None:
            _restore(self.state, self.snapshot)
            self.snapshot = None
            if merged is not None:
                merged[:] = False

    def close(self) -> None:
        """Drop what is still in the pool (nothing, after the last level)."""
        for fut in self.in_pool:
            fut.cancel()
        self.in_pool.clear()
        self.early.clear()
        self.buffer, self.buffered = [], 0


def _snapshot(state: FloodState, claims: _Claims) -> tuple:
    """What merging a level can change: its targets' rows of every array and the claimants' failed bits."""
    ti, tj = claims.tij[:, 0], claims.tij[:, 1]
    ci, cj = claims.cands[:, 0], claims.cands[:, 1]
    return (ti, tj, {k: v[ti, tj].copy() for k, v in state.arrays.items()}, state.z[ti, tj].copy(),
            state.lam[ti, tj].copy(), state.tangent[ti, tj].copy(), ci, cj, state.arrays["failed"][ci, cj].copy())


def _restore(state: FloodState, snap: tuple) -> None:
    """Put back a :func:`_snapshot` (claimants and targets are different nodes: solved and unsolved ones)."""
    ti, tj, arrays, z, lam, tangent, ci, cj, failed = snap
    for k, v in arrays.items():
        state.arrays[k][ti, tj] = v
    state.z[ti, tj], state.lam[ti, tj], state.tangent[ti, tj] = z, lam, tangent
    state.arrays["failed"][ci, cj] = failed


def flood(model: CprModel, grid: Grid, *, seed: "Sequence[float] | Equilibrium | None" = None,
          state: FloodState | None = None, settings: FloodSettings = FloodSettings(), workers: int = 1,
          pool: WorkerPool | None = None, checkpoint: Callable[[FloodState], None] | None = None,
          desc: str | None = None, on_level: Callable[[dict], None] | None = None) -> FloodState:
    """Breadth-first flood of ``grid`` (module docstring); returns the filled :class:`FloodState`.

    The flood goes level by level: every node of the current frontier (in
    order of BFS depth, then index) claims its untried unsolved neighbours;
    each claimed node is solved from its claimants in that order, the
    first success wins. The nodes of a level are independent, so with
    ``workers > 1`` (or a ``pool`` from :func:`flood_pool`, which may be a
    Dask cluster's) they are solved in parallel, and a node of the next
    level starts as soon as the nodes its task depends on are solved (its
    result is checked against the level's own task and limit: :class:`_Pipeline`);
    the map does not depend on the number of workers (tested). The
    branch-jump limit comes from the running median of the accepted jumps
    at the start of each level.

    ``state``: continue a previous (interrupted or partial) flood; without it
    a new one starts at ``seed`` (checked before any other work).
    ``checkpoint(state)`` is called after a level once ``settings.save_every``
    nodes were attempted since the last call, and at the end.
    ``on_level(info)`` (instrumentation) is called after each level with
    ``info`` = {"level", "targets", "chunks" (chunk sizes; [] if the level
    was solved in this process), "wall_s", "node_seconds" (per target, in
    target order)}.
    ``state.meta["flood_profile"]`` records where the time went (seconds
    spent building the levels' tasks, waiting for the solves, merging, and
    the solves' own compute time summed over processes; for the levels
    sent to workers, their wall time and compute time: the processes were
    busy ``parallel_busy_s / (processes · parallel_wall_s)`` of it) and, on
    a pool, how many targets started before their level (``early_targets``)
    and how many of those results held (``early_used``, :class:`_Pipeline`).
    """
    own_pool = None
    if pool is None and workers > 1:
        pool = own_pool = flood_pool(workers)      # its processes start while the seed is solved
    try:
        state = _start(model, grid, seed, state, settings)
    except BaseException:
        if own_pool is not None:
            own_pool.terminate()
        raise
    a = state.arrays
    problem = "fgsp" if grid.space == "js" else "igsp"
    step = float(np.max(grid.step)) * 1.001
    solver = replace(settings.solver, max_step_rad=step, max_step_m=step)
    predictor_solver = replace(solver, min_step_fraction=1.0)   # Newton only, no continuation
    use_predictor = (grid.space == "js") if settings.predictor is None else bool(settings.predictor)
    inv_scale = 1.0 / model.scales.z
    recent = _RecentJumps(state.meta.get("recent_jumps", []), 256)
    model_ref = pool.share(model) if pool is not None and pool.parallel else None
    n_nodes = grid.shape[0] * grid.shape[1]
    n_workers = pool.size if pool is not None else 1
    bar = progress_bar(n_nodes, desc or f"{grid.space.upper()} flood ({model.variant}"
                       + (f", {n_workers} processes" if n_workers > 1 else "") + f"; at most {n_nodes} grid nodes)",
                       "node", enabled=settings.progress, initial=int(np.count_nonzero(state.arrays["solved"])))
    since_save = 0
    levels = 0
    t0 = time.perf_counter()
    profile = {"build_s": 0.0, "solve_wall_s": 0.0, "merge_s": 0.0, "busy_s": 0.0,
               "parallel_wall_s": 0.0, "parallel_busy_s": 0.0, "chunks": 0, "levels_in_process": 0,
               "level_sizes": []}
    tangent_failed: set[tuple[int, int]] = set()
    frontier = np.array(sorted(state.frontier(), key=lambda ij: (int(a["depth"][ij]), ij)),
                        dtype=np.int64).reshape(-1, 2)
    claims: _Claims | None = None
    merged: np.ndarray | None = None
    pipe = _Pipeline(model, state, pool, model_ref, inv_scale, tangent_failed, profile) \
        if pool is not None and pool.parallel else None
    try:
        while frontier.shape[0]:
            levels += 1
            tb = time.perf_counter()
            limit = settings.max_jump * recent.median() if len(recent) >= 8 else settings.first_jump
            rules = _LevelRules(grid.space, problem, solver, predictor_solver, use_predictor, limit)
            claims = _claim(state, frontier)
            n_t = claims.tij.shape[0]
            merged = np.zeros(n_t, bool)        # targets of this level whose outcome is stored
            tasks = _build_tasks(model, state, claims, rules, inv_scale, tangent_failed)
            nxt: list[np.ndarray] = []
            jumps: list[tuple[np.ndarray, np.ndarray]] = []
            profile["level_sizes"].append(n_t)
            ts = time.perf_counter()
            profile["build_s"] += ts - tb

            # A level is merged whole or not at all: the outcomes are collected first and merged with
            # SIGINT/SIGTERM held back, so an interrupt drops the unfinished level (its claims are undone
            # below) and a resumed flood repeats it exactly. (Merging chunks as they finished left a
            # half-merged level whose new nodes joined the next frontier early: the resumed map differed.)
            # (on a pool the parts are merged as they come back, and an unfinished level is rolled back:
            # _Pipeline)
            if pipe is not None and pipe.takes(n_t):
                parts, chunk_sizes = pipe.solve_level(levels, claims, tasks, rules, merged, jumps, nxt)
                profile["parallel_wall_s"] += time.perf_counter() - ts
                in_process = False
            else:
                parts = _solve_level(model, tasks, rules, profile)
                chunk_sizes, in_process = [], True
            tm = time.perf_counter()
            profile["solve_wall_s"] += tm - ts
            with _signals_held():
                if in_process:
                    for idx, res in parts:
                        _merge(state, claims, idx, res, merged, jumps, nxt)
                if jumps:
                    t_idx = np.concatenate([t for t, _ in jumps])
                    values = np.concatenate([v for _, v in jumps])
                    for jv in values[np.argsort(t_idx, kind="stable")]:
                        recent.append(jv)
                if pipe is not None:
                    pipe.committed()
            profile["merge_s"] += time.perf_counter() - tm
            if on_level is not None:
                secs = np.zeros(n_t)
                for idx, res in parts:
                    secs[idx] = res.node_seconds
                on_level({"level": levels, "targets": n_t, "wall_s": tm - ts, "node_seconds": secs,
                          "chunks": [] if in_process else chunk_sizes})
            since_save += n_t
            bar.update(n_t)
            nx = np.concatenate(nxt) if nxt else np.zeros((0, 2), np.int64)
            frontier = nx[np.lexsort((nx[:, 1], nx[:, 0]))] if nx.shape[0] else nx
            if checkpoint is not None and since_save >= settings.save_every:
                state.meta["recent_jumps"] = list(recent)
                checkpoint(state)
                since_save = 0
    except (KeyboardInterrupt, WorkerDied):
        # keep the finished levels; the unfinished one is dropped (on a pool: its merged part rolled back)
        # and its claims are untried again, so a resumed flood solves those nodes as the uninterrupted one
        # would. The worker processes ignore SIGINT (cpr_sim.parallel): stop them now rather than wait for
        # their chunks. A worker that died (killed, out of memory) ends the flood the same way: what the
        # finished levels hold is saved.
        if pipe is not None:
            pipe.rollback(merged)
        if own_pool is not None:
            own_pool.terminate()
            own_pool = None
        _undo_claims(state, claims, merged)
        state.meta["recent_jumps"] = list(recent)
        if checkpoint is not None:
            state.meta["interrupted"] = True       # the checkpoint saves now, whatever its own schedule
            checkpoint(state)
        raise
    except BaseException:
        # any other error (a failed task, a failed checkpoint): nothing is saved here, but the state in memory
        # is left at a level boundary too, so a caller that saves or continues it gets a consistent flood
        if pipe is not None:
            pipe.rollback(merged)
        _undo_claims(state, claims, merged)
        raise
    finally:
        if pipe is not None:
            pipe.close()
        if own_pool is not None:
            own_pool.close()
        bar.close()
    state.meta["recent_jumps"] = list(recent)
    state.meta["flood_seconds"] = state.meta.get("flood_seconds", 0.0) + time.perf_counter() - t0
    state.meta["levels"] = state.meta.get("levels", 0) + levels
    state.meta["flood_profile"] = {**{k: v for k, v in profile.items() if k != "level_sizes"},
                                   "processes": n_workers, "levels": levels,
                                   "largest_level": max(profile["level_sizes"], default=0),
                                   "median_level": float(np.median(profile["level_sizes"]))
                                   if profile["level_sizes"] else 0.0}
    if checkpoint is not None:
        checkpoint(state)
    return state


# --------------------------------------------------------------------------- #
# Sheet seams
# --------------------------------------------------------------------------- #
def mark_seams(model: CprModel, state: FloodState, settings: FloodSettings = FloodSettings()) -> int:
    """Mark grid edges whose two solved nodes lie on different branches (sheets); returns their number.

    Where the solution set over the grid is multi-valued (the JS near the
    stretched line q_a1 = q_a2: inside the cusp of the T2a folds two stable
    configurations exist, the opened one and the sagging one, joined through
    the hanging pose), two flood fronts can arrive on different sheets and
    meet along a seam. A node that failed from one side (the fold) is then
    solved from the other, and nothing in the per-node data shows the fold.
    An edge between solved nodes is a seam candidate if solving across it
    failed during the flood (``failed`` bit) or if its scaled shape change
    exceeds ``settings.max_jump`` × the median over all edges; a candidate
    is a seam unless Newton from one end, at the other end's point, returns
    that end's stored state (:func:`same_branch`, either way round). Sets
    the symmetric ``seam`` bits and ``state.meta["seams_checked"]``.
    """
    a = state.arrays
    grid = state.grid
    n0, n1 = grid.shape
    d = model.layout.d
    inv_z = 1.0 / model.scales.z
    inv = inv_z[d]
    step = float(np.max(grid.step)) * 1.001
    # Newton only (same_branch), full steps from one grid step away: where it converges it does so in a few
    # iterations, and a line search only prolongs the failures (as for the boundary bisection)
    solver = replace(settings.solver, max_step_rad=step, max_step_m=step, line_search=False, max_iterations=8)
    problem = "fgsp" if grid.space == "js" else "igsp"
    ok = a["solved"]
    edges = []
    jumps = []
    for k in (0, 2):                       # (1, 0) and (0, 1): every edge once, from its lower node
        di, dj = NEIGHBOURS[k]
        back = NEIGHBOURS.index((-di, -dj))
        A = (slice(0, n0 - di), slice(0, n1 - dj))
        B = (slice(di, n0), slice(dj, n1))
        both = ok[A] & ok[B]
        zb = _unwound(model, np.nan_to_num(state.z[B]), np.nan_to_num(state.z[A]))
        dz = (zb[..., d] - state.z[A][..., d]) * inv
        jump = np.where(both, np.max(np.abs(dz), axis=-1, initial=0.0, where=both[..., None]), np.nan)
        failed = (((a["failed"][A] >> k) & 1) | ((a["failed"][B] >> back) & 1)).astype(bool)
        edges.append((k, back, both, jump, failed))
        jumps.append(jump[both])
    all_j = np.concatenate(jumps) if jumps else np.zeros(0)
    if all_j.size == 0:
        state.meta["seams_checked"] = True
        return 0
    limit = settings.max_jump * float(np.median(all_j))
    a["seam"][:] = 0
    count = 0
    for k, back, both, jump, failed in edges:
        di, dj = NEIGHBOURS[k]
        cand = both & (failed | (jump > limit))
        for i, j in zip(*np.nonzero(cand)):
            i, j = int(i), int(j)
            ii, jj = i + di, j + dj
            ea = state.equilibrium(model, i, j, problem)
            eb = state.equilibrium(model, ii, jj, problem)
            if same_branch(model, grid.space, grid.point(ii, jj), ea, eb, solver, inv_z) or \
                    same_branch(model, grid.space, grid.point(i, j), eb, ea, solver, inv_z):
                continue
            a["seam"][i, j] |= np.uint8(1 << k)
            a["seam"][ii, jj] |= np.uint8(1 << back)
            count += 1
    state.meta["seams_checked"] = True
    return count
