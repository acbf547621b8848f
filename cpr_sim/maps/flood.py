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
processes solve a level. Where the solution set is multi-valued over the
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
from dataclasses import dataclass, field, replace

import numpy as np

from ..progress import progress_bar
from ..energy.robot import CprModel
from ..parallel import map_tasks, terminate_pool
from ..settings import integer, positive, setting, validate
from ..energy.stability import measures
from ..energy.statics import Equilibrium, SolverSettings, Status, solve_fgsp, solve_igsp

__all__ = ["Grid", "default_grid", "FloodSettings", "FloodState", "StopReason", "NODE_FIELDS", "flood",
           "solve_node", "node_values", "seed_equilibrium", "FloodError", "NEIGHBOURS",
           "same_branch", "fold_sheet_jump", "mark_seams", "flood_pool"]

NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1))   # bit k of ``tried`` = neighbour k of a node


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
    cheap. ``predictor``: start Newton from the secant extrapolation of the
    two previous nodes on the grid line, falling back to the neighbour's own
    state (fewer Newton iterations per node; measured in
    ``benchmarks/NOTES.md``). ``None`` (default): on for the JS, where it
    gives the same map (every node's state within 1e-6, same seams) on the
    default 100 x 100 planar and spatial grids, off for the WS, where near
    the motor axis it can land on another IGSP solution.
    """

    solver: SolverSettings = field(default_factory=lambda: SolverSettings(max_iterations=20,
                                                                          min_step_fraction=1.0 / 16))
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
    run keeps what it solved.
    """

    grid: Grid
    arrays: dict[str, np.ndarray]
    z: np.ndarray
    lam: np.ndarray
    seed_index: tuple[int, int]
    meta: dict = field(default_factory=dict)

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
               settings: SolverSettings) -> Equilibrium:
    """FGSP (JS: ``point`` = motor angles, rad) or IGSP (WS: ``point`` = EE x, y in m)."""
    if space == "js":
        return solve_fgsp(model, point, initial=initial, settings=settings)
    return solve_igsp(model, point, initial=initial, settings=settings)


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


def _store(state: FloodState, i: int, j: int, eq: Equilibrium, vals: dict) -> None:
    a = state.arrays
    for k in NODE_FIELDS:
        if k in vals:
            a[k][i, j] = vals[k]
    state.z[i, j] = eq.z
    state.lam[i, j] = eq.lam
    if not vals.get("analysis_ok", True):
        a["reason"][i, j] = StopReason.ANALYSIS_FAILED
    elif not vals["strain_ok"]:
        a["reason"][i, j] = StopReason.STRAIN_LIMIT
    else:
        a["reason"][i, j] = StopReason.EXPANDED
    a["solved"][i, j] = True       # last: an interrupted store leaves the node unsolved


@dataclass(frozen=True)
class _Candidate:
    """A solved neighbour (i, j) offered to warm-start node (i, j) + NEIGHBOURS[k]."""

    i: int
    j: int
    k: int
    point: np.ndarray              # the neighbour's grid point
    z: np.ndarray
    lam: np.ndarray
    z_pred: np.ndarray | None      # secant predictor 2 z(i, j) - z(i - di, j - dj), if that node is solved
    lam_pred: np.ndarray | None
    n_neg: int                     # the neighbour's number of negative H_r eigenvalues


@dataclass(frozen=True)
class _Outcome:
    failed_from: tuple[int, ...]   # positions of the candidates whose attempt failed
    reason: int                    # StopReason of the node if none succeeded
    used: int = -1                 # position of the candidate it was solved from
    z: np.ndarray | None = None
    lam: np.ndarray | None = None
    iterations: int = 0
    vals: dict | None = None
    jump: float | None = None      # its shape change, if within the limit (it then joins the running median)


@dataclass(frozen=True)
class _LevelRules:
    space: str
    problem: str
    solver: SolverSettings
    predictor_solver: SolverSettings
    use_predictor: bool
    limit: float


def _solve_target(model: CprModel, point: np.ndarray, cands: list[_Candidate], rules: _LevelRules,
                  inv_scale: np.ndarray) -> _Outcome:
    """Solve one node from its candidate neighbours in order (module docstring: the node rules)."""
    failed: list[int] = []
    reason = int(StopReason.NO_SOLUTION)
    space = rules.space
    for pos, c in enumerate(cands):
        start = Equilibrium(model, c.z.copy(), c.lam.copy(), True, Status.SUCCESS, "flood neighbour", 0, 0.0, (),
                            rules.problem)
        eq = None
        if rules.use_predictor and c.z_pred is not None:
            pred = replace(start, z=c.z_pred.copy(), lam=c.lam_pred.copy(), evaluation=None)
            eq = solve_node(model, space, point, pred, rules.predictor_solver)
            if not eq.success or _jump(model, eq.z, c.z, inv_scale) > 2.0 * rules.limit:
                eq = None
        if eq is None:
            eq = solve_node(model, space, point, start, rules.solver)
        if not eq.success:
            failed.append(pos)
            reason = int(StopReason.NO_SOLUTION)
            continue
        jump = _jump(model, eq.z, c.z, inv_scale)
        if jump > rules.limit and not same_branch(model, space, c.point, eq, start, rules.solver, inv_scale):
            failed.append(pos)
            reason = int(StopReason.BRANCH_JUMP)
            continue
        vals = node_values(eq, space)
        if space == "js" and fold_sheet_jump(vals, c.n_neg):
            failed.append(pos)
            reason = int(StopReason.BRANCH_JUMP)
            continue
        return _Outcome(tuple(failed), reason, pos, eq.z, eq.lam, eq.iterations, vals,
                        jump if jump <= rules.limit else None)
    return _Outcome(tuple(failed), reason)


# worker processes of a parallel flood: the model is sent once, at start-up
_WORKER_MODEL: CprModel | None = None


def _worker_init(model: CprModel) -> None:
    global _WORKER_MODEL
    _WORKER_MODEL = model


def _solve_chunk(rules: _LevelRules, tasks: list) -> list[_Outcome]:
    model = _WORKER_MODEL
    inv_scale = 1.0 / model.scales.z
    return [_solve_target(model, point, cands, rules, inv_scale) for point, cands in tasks]


def _guided_chunks(n: int, n_procs: int, salt: int) -> list[np.ndarray]:
    """Split task indices 0..n-1 for ``n_procs`` processes: shuffled (a fixed permutation per level, so that
    the costly nodes next to a fold do not share a chunk), in chunks that shrink as the level proceeds
    (guided scheduling: size = remaining / (2 n_procs), at least 2), so the processes finish together.
    Fixed chunks of 16 left ~20 % of the processes' time idle at the level ends on the 200 x 200 JS."""
    perm = np.random.default_rng(salt).permutation(n)
    out, pos = [], 0
    while pos < n:
        size = max(2, -(-(n - pos) // (2 * n_procs)))
        out.append(perm[pos:pos + size])
        pos += size
    return out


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


def flood_pool(model: CprModel, workers: int):
    """Processes for :func:`flood` (``pool=``): each holds ``model`` (:func:`cpr_sim.parallel.process_pool`)."""
    from ..parallel import process_pool

    return process_pool(workers, _worker_init, (model,))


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
    return state


def _claim(state: FloodState, frontier: Sequence[tuple[int, int]],
           use_predictor: bool) -> dict[tuple[int, int], list[_Candidate]]:
    """Every frontier node (in order) claims its untried unsolved neighbours; returns target -> candidates.

    The claim is marked ``tried`` on the claimant after it is made, so an interrupt can undo it
    (:func:`_undo_claims`).
    """
    a, grid = state.arrays, state.grid
    n0, n1 = grid.shape
    claims: dict[tuple[int, int], list[_Candidate]] = {}
    for i, j in frontier:
        for k, (di, dj) in enumerate(NEIGHBOURS):
            ii, jj = i + di, j + dj
            if not (0 <= ii < n0 and 0 <= jj < n1) or (a["tried"][i, j] >> k) & 1 or a["solved"][ii, jj]:
                continue
            pi, pj = i - di, j - dj
            zp = lp = None
            if use_predictor and 0 <= pi < n0 and 0 <= pj < n1 and a["solved"][pi, pj]:
                zp = 2.0 * state.z[i, j] - state.z[pi, pj]
                lp = 2.0 * state.lam[i, j] - state.lam[pi, pj]
            claims.setdefault((ii, jj), []).append(_Candidate(
                i, j, k, grid.point(i, j), state.z[i, j].copy(), state.lam[i, j].copy(), zp, lp,
                int(a["negative_eigenvalues"][i, j])))
            a["tried"][i, j] |= np.uint8(1 << k)
    return claims


def _merge(model: CprModel, state: FloodState, problem: str, targets: list, tasks: list, index: Sequence[int],
           outcomes: list[_Outcome], merged: set, jumps: list, nxt: list) -> None:
    """Store the ``outcomes`` of the targets ``index`` of a level: solved nodes, failed claims, stop reasons.

    Every target of a level is a different node, so merging in any order gives the same state (the
    running-median jumps are appended in target order after the level).
    """
    a = state.arrays
    for t, out in zip(index, outcomes):
        ii, jj = targets[t]
        cands = tasks[t][1]
        for pos in out.failed_from:
            c = cands[pos]
            a["failed"][c.i, c.j] |= np.uint8(1 << c.k)
        if out.used < 0:
            a["reason"][ii, jj] = out.reason
            merged.add((ii, jj))
            continue
        c = cands[out.used]
        a["depth"][ii, jj] = a["depth"][c.i, c.j] + 1
        di, dj = NEIGHBOURS[c.k]
        a["tried"][ii, jj] |= np.uint8(1 << NEIGHBOURS.index((-di, -dj)))   # not back where it came from
        eq = Equilibrium(model, out.z, out.lam, True, Status.SUCCESS, "flood node", out.iterations, 0.0, (), problem)
        _store(state, ii, jj, eq, out.vals)
        merged.add((ii, jj))
        if out.jump is not None:
            jumps.append((t, out.jump))
        if a["reason"][ii, jj] == StopReason.EXPANDED:
            nxt.append((ii, jj))


def _solve_level(model: CprModel, tasks: list, rules: "_LevelRules", inv_scale: np.ndarray, pool, n_procs: int,
                 level: int) -> list[tuple[Sequence[int], list[_Outcome]]]:
    """Solve every target of a level, in this process or in ``pool`` (guided chunks); returns
    (target indices, their outcomes) per chunk, for :func:`_merge`."""
    if pool is None or len(tasks) < 16:
        return [(range(len(tasks)), [_solve_target(model, pt, cands, rules, inv_scale) for pt, cands in tasks])]
    chunks = _guided_chunks(len(tasks), n_procs, level)
    return list(zip(chunks, map_tasks(_solve_chunk, [(rules, [tasks[t] for t in idx]) for idx in chunks],
                                      pool, star=True)))


def _undo_claims(state: FloodState, claims: dict, merged: set) -> None:
    """Mark the claims of an unfinished level untried again, so that a resumed flood repeats the level."""
    a = state.arrays
    for target, cands in claims.items():
        if target not in merged:
            for c in cands:
                a["tried"][c.i, c.j] &= np.uint8(~(1 << c.k) & 0xFF)


def flood(model: CprModel, grid: Grid, *, seed: "Sequence[float] | Equilibrium | None" = None,
          state: FloodState | None = None, settings: FloodSettings = FloodSettings(), workers: int = 1,
          pool=None, checkpoint: Callable[[FloodState], None] | None = None, desc: str | None = None) -> FloodState:
    """Breadth-first flood of ``grid`` (module docstring); returns the filled :class:`FloodState`.

    The flood goes level by level: every node of the current frontier (in
    order of BFS depth, then index) claims its untried unsolved neighbours;
    each claimed node is solved from its claimants in that order, the
    first success wins. The nodes of a level are independent, so with
    ``workers > 1`` (or a ``pool`` from :func:`flood_pool`) they are solved
    in parallel; the map does not depend on the number of workers (tested).
    The branch-jump limit comes from the running median of the accepted
    jumps at the start of each level.

    ``state``: continue a previous (interrupted or partial) flood; without it
    a new one starts at ``seed`` (checked before any other work).
    ``checkpoint(state)`` is called after a level once ``settings.save_every``
    nodes were attempted since the last call, and at the end.
    """
    state = _start(model, grid, seed, state, settings)
    a = state.arrays
    problem = "fgsp" if grid.space == "js" else "igsp"
    step = float(np.max(grid.step)) * 1.001
    solver = replace(settings.solver, max_step_rad=step, max_step_m=step)
    predictor_solver = replace(solver, min_step_fraction=1.0)   # Newton only, no continuation
    use_predictor = (grid.space == "js") if settings.predictor is None else bool(settings.predictor)
    inv_scale = 1.0 / model.scales.z
    recent = _RecentJumps(state.meta.get("recent_jumps", []), 256)
    own_pool = None
    if pool is None and workers > 1:
        pool = own_pool = flood_pool(model, workers)
    n_procs = max(1, workers if own_pool is not None else getattr(pool, "_max_workers", 2))
    n_nodes = grid.shape[0] * grid.shape[1]
    bar = progress_bar(n_nodes, desc or f"{grid.space.upper()} flood ({model.variant}"
                       + (f", {workers} processes" if workers > 1 else "") + f"; at most {n_nodes} grid nodes)",
                       "node", enabled=settings.progress, initial=int(np.count_nonzero(state.arrays["solved"])))
    since_save = 0
    levels = 0
    t0 = time.perf_counter()
    frontier = sorted(state.frontier(), key=lambda ij: (int(a["depth"][ij]), ij))
    claims: dict[tuple[int, int], list[_Candidate]] = {}
    merged: set[tuple[int, int]] = set()
    try:
        while frontier:
            levels += 1
            limit = settings.max_jump * recent.median() if len(recent) >= 8 else settings.first_jump
            rules = _LevelRules(grid.space, problem, solver, predictor_solver, use_predictor, limit)
            merged = set()          # targets of this level whose outcome is stored
            claims = _claim(state, frontier, use_predictor)
            targets = list(claims)
            tasks = [(grid.point(ii, jj), claims[(ii, jj)]) for ii, jj in targets]
            nxt: list[tuple[int, int]] = []
            jumps: list[tuple[int, float]] = []

            # A level is merged whole or not at all: the outcomes are collected first and merged with
            # SIGINT/SIGTERM held back, so an interrupt drops the unfinished level (its claims are undone
            # below) and a resumed flood repeats it exactly. (Merging chunks as they finished left a
            # half-merged level whose new nodes joined the next frontier early: the resumed map differed.)
            parts = _solve_level(model, tasks, rules, inv_scale, pool, n_procs, levels)
            with _signals_held():
                for idx, outcomes in parts:
                    _merge(model, state, problem, targets, tasks, idx, outcomes, merged, jumps, nxt)
                for _, jv in sorted(jumps):
                    recent.append(jv)
            since_save += len(tasks)
            bar.update(len(tasks))
            frontier = sorted(nxt)
            if checkpoint is not None and since_save >= settings.save_every:
                state.meta["recent_jumps"] = list(recent)
                checkpoint(state)
                since_save = 0
    except KeyboardInterrupt:
        # keep what this level finished; the claims it did not finish are untried again, so a resumed
        # flood solves those nodes as the uninterrupted one would. The worker processes ignore SIGINT
        # (cpr_sim.parallel): stop them now rather than wait for their chunks.
        if own_pool is not None:
            terminate_pool(own_pool)
            own_pool = None
        _undo_claims(state, claims, merged)
        state.meta["recent_jumps"] = list(recent)
        if checkpoint is not None:
            state.meta["interrupted"] = True       # the checkpoint saves now, whatever its own schedule
            checkpoint(state)
        raise
    finally:
        if own_pool is not None:
            own_pool.shutdown()
        bar.close()
    state.meta["recent_jumps"] = list(recent)
    state.meta["flood_seconds"] = state.meta.get("flood_seconds", 0.0) + time.perf_counter() - t0
    state.meta["levels"] = state.meta.get("levels", 0) + levels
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
