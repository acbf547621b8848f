"""The flood's grid, settings and state, and how one node is solved and judged (:mod:`cpr_sim.maps.flood`).

A :class:`Grid` of motor angles (JS) or end-effector positions (WS), the :class:`FloodSettings`, the
:class:`FloodState` a flood fills (grid-shaped arrays, :data:`NODE_FIELDS`), the stop reasons, and the node rules:
:func:`solve_node`, :func:`node_values`, :func:`same_branch`, :func:`fold_sheet_jump`, :func:`seed_equilibrium`.
"""

from __future__ import annotations

import bisect
import enum
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..energy.robot import CprModel
from ..settings import flag, integer, positive, setting, validate
from ..energy.stability import measures
from ..paths import MOTOR_RANGE_DEG
from ..energy.statics import Equilibrium, SolverSettings, Status, solve_fgsp, solve_igsp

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
@dataclass(frozen=True, eq=False)
class Grid:
    """A rectangular grid over the JS (rad) or the WS (m): node (i, j) = (axis0[i], axis1[j]).

    Two grids are equal if they have the same space and the same nodes (hashable: usable as a key)."""

    space: str
    axis0: np.ndarray
    axis1: np.ndarray

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Grid):
            return NotImplemented
        return self.space == other.space and np.array_equal(self.axis0, other.axis0) and \
            np.array_equal(self.axis1, other.axis1)

    def __hash__(self) -> int:
        return hash((self.space, self.axis0.tobytes(), self.axis1.tobytes()))

    def __post_init__(self) -> None:
        if self.space not in ("js", "ws"):
            raise FloodError(f"Grid.space must be 'js' (motor angles) or 'ws' (EE position), got {self.space!r}")
        for name in ("axis0", "axis1"):
            try:
                a = np.asarray(getattr(self, name), float)
            except (TypeError, ValueError):
                raise FloodError(f"Grid.{name} must be a sequence of numbers, got {getattr(self, name)!r}") from None
            if a.ndim != 1:
                raise FloodError(f"Grid.{name} must be one row of node coordinates (1-D), got an array of shape "
                                 f"{a.shape}")
            if a.size < 2:
                raise FloodError(f"Grid.{name} needs at least 2 nodes, got {a.size}; use --grid N with N >= 2")
            if not np.all(np.isfinite(a)) or not np.all(np.diff(a) > 0):
                raise FloodError(f"Grid.{name} must be finite and strictly increasing")
            if self.space == "js" and np.max(np.abs(a)) > math.radians(MOTOR_RANGE_DEG) * (1 + 1e-12):
                raise FloodError(f"Grid.{name}: JS motor angles must lie within ±{MOTOR_RANGE_DEG:g} deg (one turn), "
                                 f"got {math.degrees(a[0]):g} .. {math.degrees(a[-1]):g} deg")
            object.__setattr__(self, name, a)

    @classmethod
    def uniform(cls, space: str, lower: Sequence[float], upper: Sequence[float], n: int | Sequence[int]) -> "Grid":
        """``n`` (or (n0, n1)) equally spaced nodes from ``lower`` to ``upper`` (both included), SI units."""
        counts = (n, n) if np.isscalar(n) else tuple(n)
        if len(counts) != 2 or not all(_whole(c) for c in counts):
            raise FloodError(f"a grid's node count must be a whole number n or a pair (n0, n1), got {n!r}")
        n0, n1 = (int(c) for c in counts)
        if n0 < 2 or n1 < 2:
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
        """The mean cell's area (the product of :attr:`step`)."""
        return float(np.prod(self.step))

    def node_areas(self) -> np.ndarray:
        """The area each node stands for, grid-shaped: the part of the grid nearer to it than to its
        neighbours along each axis (half a step to either side; at the grid's edges only inwards), so the
        nodes' areas sum to the grid's extent on any grid, uniform or not (the trapezoidal rule's weights)."""
        return np.outer(_node_widths(self.axis0), _node_widths(self.axis1))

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


def _whole(n: object) -> bool:
    """Is ``n`` a whole number (an integer, or a float with no fraction; not a bool)?"""
    if isinstance(n, (bool, np.bool_)):
        return False
    if isinstance(n, (int, np.integer)):
        return True
    return isinstance(n, (float, np.floating)) and math.isfinite(n) and float(n).is_integer()


def _node_widths(axis: np.ndarray) -> np.ndarray:
    """Half the distance between each node's two neighbours on ``axis`` (one neighbour at the ends)."""
    d = np.diff(axis)
    return np.r_[d[0], d[:-1] + d[1:], d[-1]] / 2.0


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
    progress: bool = setting(True, flag())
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

    def __repr__(self) -> str:      # not the grid-shaped arrays
        n0, n1 = self.grid.shape
        return (f"FloodState({self.grid.space.upper()} {n0} x {n1}: {self.n_solved} nodes solved of "
                f"{self.n_attempted} attempted)")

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
    node = grid.point(*ij)
    eq = solve_node(model, grid.space, node, initial, settings)
    if not eq.success:
        far = np.abs(node - np.asarray(p, float)) > 0.25 * grid.step
        if far.any():       # a coarse grid moved the seed: the point asked for is not the point solved
            raise FloodError(f"the seed {grid._fmt(p)} lies between the nodes of this coarse grid; its nearest "
                             f"node {grid._fmt(node)} does not converge ({eq.message}); use a finer grid "
                             "(e.g. --grid 9 or more) or a seed on a node")
        raise FloodError(f"the seed node {grid._fmt(node)} does not converge ({eq.message}); "
                         "choose a seed inside the workspace (e.g. the default "
                         f"{grid._fmt(default_seed(grid.space))})")
    return ij, eq


# --------------------------------------------------------------------------- #
# The running jump median, node value rows, storing a node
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
