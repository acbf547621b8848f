"""Regions and boundary curves of a flooded JS/WS map (paper Section 4.2, Figs. 6–7).

Regions (per node): ``stable`` (solved, H_r ≻ 0, strain ok), ``unstable``
(solved, H_r not positive definite), ``strain`` (solved beyond the strain
limit), ``none`` (no solution / not reached).

Boundaries are found between grid neighbours (i, j)–(i', j') and located on
that segment, so the curves are not limited by the grid step:

=============  =========================================  =====================================
crossing       detected by                                located by
=============  =========================================  =====================================
stability      the number of negative H_r eigenvalues      regula falsi on the eigenvalue that
               changes between two solved nodes            crosses zero (T2 ⟺ H_r singular)
type1          oriented sign of det T1 changes (JS)        regula falsi on sign·(1/cond T1)
fold           a solved node next to one without           bisection on "solvable from the
               solution (or a branch jump)                 solved side" (the solver's limit)
seam           two solved nodes on different branches      the same bisection from each end on
               (``mark_seams``)                            its own branch (none if it goes on)
strain         solved node next to a strain violation      regula falsi on ε − ε_max
=============  =========================================  =====================================

Each located point is classified from the linearisation there:

* stability crossing: ``TL`` if the null vector of T2 has (almost) no q_p
  part (U singular, ``t2_null_qp_fraction < qp_tol``), else Type-2;
* fold in the JS (FGSP limit): Type-2 if the lowest H_r eigenvalue is ≈ 0
  there, else ``no_solution``;
* fold in the WS (IGSP limit): ``T1a`` if 1/cond(T1) has dropped well
  below its typical value, else ``no_solution``;
* type1 crossing: ``T1a``; strain: ``strain``.

Type-2 points are named by where the EE is (the paper names the two curves
but gives no rule): ``T2a`` in the outer part of the reach (EE farther than
``BoundarySettings.t2a_reach_fraction`` × :attr:`CprModel.reach_m` from the
motor axis: the nearly stretched configurations just beyond T1a, bounding
the region (2) that only joint commands reach), ``T2b`` in the inner part
(the folded configurations around the motor axis, enclosing the unstable
WS region (3)). On the default robot the two groups are far apart: T2a at
0.45–0.564 m, T2b below 0.15 m. (An earlier rule, the side of T1 by the
sign of det T1, broke down on the JS's multi-valued sheets near q_a1 = q_a2.)

The inverse condition numbers are the stiffness-scaled singularity measures
of :mod:`cpr_sim.energy.stability` (1e-2–1e-1 away from singular curves in
both models, vanishing on their own curve). The curves are found from sign
changes, eigenvalue crossings and folds located on the grid segments, not
from the paper's 1e-5 threshold, which flags only states within 1e-3–5e-2° of
a transversal crossing and 1e-5° of a fold: no grid node would carry it. The
threshold is stored with the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..progress import progress_bar
from ..continuation import last_good
from .flood import NEIGHBOURS, FloodState, StopReason, same_branch, solve_node
from ..energy.robot import CprModel
from ..energy.statics import Equilibrium, SolverSettings
from ..energy.stability import analyse, measures

__all__ = ["BoundarySettings", "Crossing", "BoundaryPoint", "find_crossings", "locate_crossing", "region_map",
           "REGIONS", "region_areas", "curves_from_points", "CURVE_NAMES"]

REGIONS = {0: "none", 1: "stable", 2: "unstable", 3: "strain"}
CURVE_NAMES = ("T1a", "T2a", "T2b", "TL", "strain", "no_solution")


@dataclass(frozen=True)
class BoundarySettings:
    """``t_tol``: location tolerance as a fraction of the grid segment (1e-3: 100× finer than the
    refinement requirement of 0.1 step). ``qp_tol``: TL if the T2 null vector's q_p share is below it (an
    out-of-plane null vector on the in-plane branch has none, ~1e-16; planar Type-2 null vectors
    have a few percent or more, 0.055–0.07 measured at the motor axis).
    ``fold_eigenvalue_tol``: a JS fold is Type-2 if |λ(H_r)| at the limit is below it (EI_ref/L units;
    regular states have ~0.04–0.9). ``solver``: see the comment at the field. ``type1_drop``: a WS fold is Type-1 if 1/cond(T1) at the limit is
    below this fraction of its median over the map. ``t2a_reach_fraction``: Type-2 points with the EE
    farther than this fraction of the reach from the motor axis are T2a, the others T2b (module docstring)."""

    t_tol: float = 1e-3
    max_evaluations: int = 40
    qp_tol: float = 1e-3
    fold_eigenvalue_tol: float = 0.02
    type1_drop: float = 0.25
    t2a_reach_fraction: float = 0.5
    # Newton from a solved state at most half a segment away: full steps converge in a few iterations where
    # a solution exists, and a line search only prolongs the failures beyond a fold (2x the cost; the
    # located points moved by < 2e-5 of a segment on 200 crossings of the spatial JS when it was switched off)
    solver: SolverSettings = SolverSettings(max_iterations=8, line_search=False, min_step_fraction=0.5)


@dataclass(frozen=True)
class Crossing:
    i: int
    j: int
    ii: int
    jj: int
    kind: str   # "stability" | "type1" | "fold" | "seam" | "strain"


@dataclass(frozen=True)
class BoundaryPoint:
    """A located boundary point: ``point`` in grid coordinates (rad or m), ``other`` in the other space."""

    name: str
    kind: str
    point: tuple[float, float]
    other: tuple[float, float]
    t: float
    segment: tuple[int, int, int, int]
    inverse_condition_T1: float
    inverse_condition_T2: float
    inverse_condition_U: float
    eigenvalue: float
    t2_null_qp_fraction: float
    evaluations: int

    def row(self) -> list[float]:
        return [*self.point, *self.other, self.t, *self.segment, self.inverse_condition_T1,
                self.inverse_condition_T2, self.inverse_condition_U, self.eigenvalue, self.t2_null_qp_fraction]


ROW_COLUMNS = ("p0", "p1", "o0", "o1", "t", "i", "j", "ii", "jj", "ic_T1", "ic_T2", "ic_U", "eigenvalue",
               "t2_null_qp_fraction")


# --------------------------------------------------------------------------- regions
def _flood_state(state, what: str) -> FloodState:
    """The :class:`FloodState` of ``state`` (a state, or a map holding one: ``WorkspaceMap.state``)."""
    inner = getattr(state, "state", state)
    if not isinstance(inner, FloodState):
        raise TypeError(f"{what} takes a WorkspaceMap (compute_map, load_map) or its .state, "
                        f"got {type(state).__name__}")
    return inner


def region_map(state: FloodState) -> np.ndarray:
    """Region code per node (see :data:`REGIONS`), int8, grid-shaped (``state``: a FloodState or a map)."""
    state = _flood_state(state, "region_map")
    a = state.arrays
    r = np.zeros(state.grid.shape, np.int8)
    solved = a["solved"]
    r[solved & a["stable"]] = 1
    r[solved & ~a["stable"]] = 2
    r[solved & (a["reason"] == StopReason.STRAIN_LIMIT)] = 3
    return r


def region_areas(state: FloodState) -> dict[str, float]:
    """Area of each region (m² for the WS, rad² for the JS; the CLI prints deg²): the sum of its nodes'
    :meth:`~cpr_sim.maps.flood_state.Grid.node_areas` (``state``: a FloodState or a WorkspaceMap).

    Each node stands for its cell clipped to the grid (an edge node for half a cell, a corner node for a
    quarter), so the areas of all regions, ``none`` included, sum to the grid's extent, and a region that
    fills the grid has the grid's area, on any grid."""
    state = _flood_state(state, "region_areas")
    r = region_map(state)
    w = state.grid.node_areas()
    return {name: float(w[r == code].sum()) for code, name in REGIONS.items() if name != "none"}


# --------------------------------------------------------------------------- crossings
def find_crossings(state: FloodState) -> list[Crossing]:
    """Every grid edge across which the map changes (module table). ``i, j`` is the solved side.

    Seam edges (two solved nodes on different branches, see
    :func:`~cpr_sim.maps.flood.mark_seams`) are not stability or
    Type-1 crossings (the two states are not joined along the edge); each
    end gives a ``seam`` crossing instead: a fold searched on that end's
    own branch towards the other node.
    """
    a = state.arrays
    n0, n1 = state.grid.shape
    ok = a["solved"] & (a["reason"] != StopReason.ANALYSIS_FAILED)
    fail = (a["reason"] == StopReason.NO_SOLUTION) | (a["reason"] == StopReason.BRANCH_JUMP)
    strain = a["solved"] & (a["reason"] == StopReason.STRAIN_LIMIT)
    out: list[Crossing] = []
    for k in (0, 2):   # (1, 0) and (0, 1): every edge once
        di, dj = NEIGHBOURS[k]
        A = (slice(0, n0 - di), slice(0, n1 - dj))
        B = (slice(di, n0), slice(dj, n1))
        seam = ((a["seam"][A] >> k) & 1).astype(bool)
        both = ok[A] & ok[B] & ~strain[A] & ~strain[B]
        for name, diff in (("stability", a["negative_eigenvalues"][A] != a["negative_eigenvalues"][B]),
                           ("type1", a["sign_T1"][A] != a["sign_T1"][B])):
            for i, j in zip(*np.nonzero(both & diff & ~seam)):
                out.append(Crossing(int(i), int(j), int(i + di), int(j + dj), name))
        for i, j in zip(*np.nonzero(both & seam)):
            out.append(Crossing(int(i), int(j), int(i + di), int(j + dj), "seam"))
            out.append(Crossing(int(i + di), int(j + dj), int(i), int(j), "seam"))
        for kind, bad in (("fold", fail), ("strain", strain)):
            good = ok & ~strain
            for i, j in zip(*np.nonzero(good[A] & bad[B])):
                out.append(Crossing(int(i), int(j), int(i + di), int(j + dj), kind))
            for i, j in zip(*np.nonzero(bad[A] & good[B])):
                out.append(Crossing(int(i + di), int(j + dj), int(i), int(j), kind))
    if state.grid.space == "ws":   # the WS map is one IGSP sheet: T1 is its edge (a fold), not a crossing
        out = [c for c in out if c.kind != "type1"]
    return out


# --------------------------------------------------------------------------- locating
class _Segment:
    """Solves along the segment from the solved node A (t = 0) towards B (t = 1), warm-started."""

    def __init__(self, model: CprModel, state: FloodState, c: Crossing, settings: BoundarySettings):
        self.model, self.grid, self.settings = model, state.grid, settings
        self.pa = state.grid.point(c.i, c.j)
        self.pb = state.grid.point(c.ii, c.jj)
        problem = "fgsp" if state.grid.space == "js" else "igsp"
        self.known: dict[float, Equilibrium] = {0.0: state.equilibrium(model, c.i, c.j, problem)}
        # across a seam the other node's state is on another branch: never start from it
        if state.arrays["solved"][c.ii, c.jj] and c.kind != "seam":
            self.known[1.0] = state.equilibrium(model, c.ii, c.jj, problem)
        self.inv_scale = 1.0 / model.scales.z
        self.evaluations = 0
        self.check_sheet = c.kind in ("fold", "seam")
        self.n_neg0 = int(state.arrays["negative_eigenvalues"][c.i, c.j])

    def solve(self, t: float) -> Equilibrium | None:
        t0 = min(self.known, key=lambda s: abs(s - t))
        start = self.known[t0]
        self.evaluations += 1
        eq = solve_node(self.model, self.grid.space, self.pa + t * (self.pb - self.pa), start, self.settings.solver)
        if not eq.success:
            return None
        d = self.model.layout.d
        if np.max(np.abs((eq.z[d] - start.z[d]) * self.inv_scale[d])) > 0.5:   # maybe a branch jump (FloodSettings)
            point = self.pa + t0 * (self.pb - self.pa)
            if not same_branch(self.model, self.grid.space, point, eq, start, self.settings.solver, self.inv_scale):
                return None
        if self.grid.space == "js" and self.check_sheet:
            n_neg, oop = _stability_signature(eq)
            if n_neg != self.n_neg0 and not oop:
                return None      # crossed an in-plane Type-2 fold onto the other sheet (see flooding.fold_sheet_jump)
        self.known[t] = eq
        return eq


def _stability_signature(eq: Equilibrium) -> tuple[int, bool]:
    an = measures(eq)
    return an.negative_eigenvalues, bool(an.lowest_mode_out_of_plane > 0.5)


def _regula_falsi(seg: _Segment, g, ga: float, gb: float, settings: BoundarySettings):
    """Illinois regula falsi for g(t) = 0 on [0, 1] with g(0) = ga, g(1) = gb of opposite signs."""
    lo, hi, glo, ghi = 0.0, 1.0, ga, gb
    side = 0
    best = None
    while hi - lo > settings.t_tol and seg.evaluations < settings.max_evaluations:
        t = (lo * ghi - hi * glo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
        # keep the step inside and away from the ends (guards regula falsi's slow side)
        t = min(max(t, lo + 0.02 * (hi - lo)), hi - 0.02 * (hi - lo))
        eq = seg.solve(t)
        if eq is None:
            t = 0.5 * (lo + hi)
            eq = seg.solve(t)
            if eq is None:
                return None
        gt = g(eq)
        best = (t, eq, gt)
        if abs(gt) < 1e-12:
            break
        if np.sign(gt) == np.sign(glo):
            lo, glo = t, gt
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = t, gt
            if side == 1:
                glo *= 0.5
            side = 1
    if hi - lo > 2 * settings.t_tol and (best is None or abs(best[2]) > 1e-9):
        return None     # not bracketed to the tolerance (g jumps on this segment): leave it out
    if best is None:
        return None
    # the last evaluation lies inside the final bracket (within t_tol of every point of it), or it is a root of
    # g to g's resolution (the loop stopped at |g| < 1e-12, or |g| <= 1e-9 on a wider bracket). (This used to
    # return the bracket's midpoint in the second case: a point up to half the bracket away from the root,
    # 0.017 of a segment on a Type-1 crossing where the compiled 1/cond(T1) resolved to exactly 0.)
    return best[:2]


def _bisect_fold(seg: _Segment, settings: BoundarySettings):
    t, eq, _ = last_good(lambda t, _start: seg.solve(t), seg.known[0.0], t_tol=settings.t_tol,
                         max_evaluations=max(0, settings.max_evaluations - seg.evaluations))
    return t, eq


def locate_crossing(model: CprModel, state: FloodState, c: Crossing, *, median_ic_T1: float, settings: BoundarySettings = BoundarySettings()) -> BoundaryPoint | None:
    """Locate crossing ``c`` on its grid segment and classify it (module docstring); None if it cannot."""
    seg = _Segment(model, state, c, settings)
    a = state.arrays
    space = state.grid.space
    if c.kind == "stability":
        k = int(min(a["negative_eigenvalues"][c.i, c.j], a["negative_eigenvalues"][c.ii, c.jj]))

        def g(eq):
            return float(measures(eq).hessian_eigenvalues[k])

        def g_node(i, j, t):   # the flood stored the lowest eigenvalue (k = 0, the usual case)
            return float(a["lowest_eigenvalue"][i, j]) if k == 0 else g(seg.known[t])
        res = _regula_falsi(seg, g, g_node(c.i, c.j, 0.0), g_node(c.ii, c.jj, 1.0), settings)
    elif c.kind == "type1":
        def g(eq):
            m = measures(eq)
            return m.sign_T1 * m.inverse_condition_T1
        # the flood stored the same measures at the two nodes
        res = _regula_falsi(seg, g, float(a["sign_T1"][c.i, c.j] * a["inverse_condition_T1"][c.i, c.j]),
                            float(a["sign_T1"][c.ii, c.jj] * a["inverse_condition_T1"][c.ii, c.jj]), settings)
    elif c.kind == "strain":
        lim = model.strain_limit

        def g(eq):
            return float(measures(eq).max_strain - lim)
        if 1.0 not in seg.known:
            eqb = seg.solve(1.0)
            if eqb is None:
                return None
        res = _regula_falsi(seg, g, g(seg.known[0.0]), g(seg.known[1.0]), settings)
    else:
        if c.kind == "seam" and seg.solve(1.0) is not None:
            return None      # this end's branch goes on across the seam: the fold belongs to the other end
        res = _bisect_fold(seg, settings)
    if res is None:
        return None
    t, eq = res
    an = analyse(eq, maps=False)
    ev = an.hessian_eigenvalues
    lam_near0 = float(ev[np.argmin(np.abs(ev))]) if ev.size else math.nan
    ee = eq.ee_position
    type2_name = "T2a" if math.hypot(ee[0], ee[1]) > settings.t2a_reach_fraction * model.reach_m else "T2b"
    if c.kind == "stability":
        name = "TL" if an.t2_null_qp_fraction < settings.qp_tol else type2_name
    elif c.kind == "type1":
        name = "T1a"
    elif c.kind == "strain":
        name = "strain"
    elif space == "js":
        name = type2_name if abs(lam_near0) < settings.fold_eigenvalue_tol else "no_solution"
        if name != "no_solution" and an.t2_null_qp_fraction < settings.qp_tol:
            name = "TL"
    else:
        name = "T1a" if an.inverse_condition_T1 < settings.type1_drop * median_ic_T1 else "no_solution"
    p = seg.pa + t * (seg.pb - seg.pa)
    other = (float(ee[0]), float(ee[1])) if space == "js" else (float(eq.z[0]), float(eq.z[1]))
    return BoundaryPoint(name, c.kind, (float(p[0]), float(p[1])), other, float(t), (c.i, c.j, c.ii, c.jj),
                         an.inverse_condition_T1, an.inverse_condition_T2, an.inverse_condition_U, lam_near0,
                         an.t2_null_qp_fraction, seg.evaluations)


def locate_all(model: CprModel, state: FloodState, crossings: list[Crossing],
               settings: BoundarySettings = BoundarySettings(), progress: bool = False) -> list[BoundaryPoint]:
    """Locate every crossing (sequentially; :mod:`cpr_sim.maps.pipeline` spreads this over processes)."""
    med = median_inverse_condition_T1(state)
    bar = progress_bar(len(crossings), "boundaries", "crossing", enabled=progress)

    def counted():
        for c in crossings:
            yield c
            bar.update(1)

    try:
        return locate_list(model, state, counted(), med, settings)
    finally:
        bar.close()


def locate_list(model: CprModel, state: FloodState, crossings, median_ic_T1: float,
                settings: BoundarySettings) -> list[BoundaryPoint]:
    """The located points of ``crossings`` in order (those that cannot be located are left out)."""
    out = []
    for c in crossings:
        bp = locate_crossing(model, state, c, median_ic_T1=median_ic_T1, settings=settings)
        if bp is not None:
            out.append(bp)
    return out


def median_inverse_condition_T1(state: FloodState) -> float:
    """Median 1/cond(T1) over the solved nodes: the reference for a WS fold being Type-1."""
    a = state.arrays
    ic = a["inverse_condition_T1"][a["solved"]]
    return float(np.nanmedian(ic)) if ic.size else 0.0


def curves_from_points(points: list[BoundaryPoint]) -> dict[str, np.ndarray]:
    """Boundary points grouped by curve name: name -> (k, len(ROW_COLUMNS)) array (see ROW_COLUMNS)."""
    out: dict[str, list] = {}
    for p in points:
        out.setdefault(p.name, []).append(p.row())
    return {k: np.asarray(v, float) for k, v in sorted(out.items())}
