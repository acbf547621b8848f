"""Equilibrium stability of a constrained Exudyn system, with the constraint-force stiffness.

At an equilibrium (q, λ) of  r(q, λ) = f(q) - C_q(q)ᵀ λ = 0,  g(q) = 0  (Exudyn's
static residual, f the ODE2 right-hand side), the tangent stiffness that
decides stability is the full derivative at fixed λ,

    K_t = -∂r/∂q = -∂f/∂q + ∂(C_qᵀ λ)/∂q,

projected on the null space Z of C_q (the admissible variations):

    K_r = Zᵀ K_t Z,     M_r = Zᵀ M Z,     K_r φ = ω² M_r φ.

The equilibrium is stable iff every ω² > 0. Exudyn's
``ComputeODE2Eigenvalues`` (and, in 1.13.6, the static Newton Jacobian too:
measured on a pendulum, tests/exudyn/test_stability.py) uses only -∂f/∂q: the
second term, the stiffness of the constraint forces, is missing, so a loaded
closed loop gets wrong eigenvalues (a pendulum gives the same value hanging
and inverted); by default it also returns absolute values, which hides signs.

How K_t is obtained: on systems whose items :mod:`cpr_sim.exudyn.tangent`
covers (the robot, beams, rigid bodies, generic joints, coordinate
constraints) it is assembled analytically from Exudyn's item Jacobians plus
the constraint-force stiffness (:func:`analytic_tangent`, the default of the
sparse path); otherwise, and always on the dense path, ∂r/∂q is taken by
central finite differences of Exudyn's own static residual
(``MainSolverStatic.ComputeNewtonResidual``), column by column, with λ held
fixed (:func:`constrained_tangent`, :func:`sparse_tangent`). The two agree to
the differences' accuracy (7e-11 of the largest entry on the default robot,
tests/exudyn/test_tangent.py). C_q is Exudyn's analytic constraint Jacobian; M
its mass matrix.
The generalised problem with M_r makes the eigenvalues ω² (rad²/s²)
independent of how translations and rotations are scaled, and comparable with
a free-vibration frequency from a dynamic run. The out-of-plane share of each
mode (mass-weighted share of z, rot_x, rot_y) separates the in-plane fold
(T2a) from the out-of-plane mode (TL).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import dataclasses
import hashlib
from collections import OrderedDict

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from .lib import exudyn_module
from ._quiet import no_solution_file, quiet
from .bordered import BorderedPattern
from .tangent import analytic_stiffness, constraint_jacobian, constraint_jacobian_blocks, sparse_mass, tangent_plan

__all__ = ["StabilityResult", "TangentMatrices", "SparseTangent", "constrained_tangent", "sparse_tangent",
           "analytic_tangent", "stability_eigenvalues", "builtin_eigenvalues", "static_residual", "mass_matrix"]

#: ``method="auto"`` uses the sparse path from this many ODE2 coordinates up.
SPARSE_MIN_COORDINATES = 200



@dataclass(frozen=True)
class TangentMatrices:
    """Full-space matrices at the current state (n = ODE2 size, m = AE size)."""

    stiffness: np.ndarray            # (n, n)  K_t = -dr/dq at fixed lambda (includes constraint forces)
    elastic_stiffness: np.ndarray    # (n, n)  -df/dq as Exudyn assembles it (no constraint-force term)
    constraint_jacobian: np.ndarray  # (m, n)  C_q
    mass: np.ndarray                 # (n, n)
    residual_norm: float             # |r| at the state (equilibrium check)


@dataclass(frozen=True)
class SparseTangent:
    """The same matrices in scipy sparse (CSR) form; C_q without its identically zero rows."""

    stiffness: sps.csr_matrix            # (n, n)  K_t (unsymmetrised)
    constraint_jacobian: sps.csr_matrix  # (m', n) C_q, zero rows dropped
    mass: sps.csr_matrix                 # (n, n)
    residual_norm: float


@dataclass(frozen=True)
class StabilityResult:
    """Stability eigenvalues at one state, ascending."""

    omega2: np.ndarray               # (k,) generalised eigenvalues ω² (rad²/s²) of K_r φ = ω² M_r φ
    out_of_plane_share: np.ndarray   # (k,) mass-weighted out-of-plane share of each mode, in [0, 1]
    stiffness_eigenvalues: np.ndarray  # eigenvalues of sym(K_r) with orthonormal Z (only if asked)
    n_free: int                      # dimension of the null space of C_q
    asymmetry: float                 # |K_r - K_rᵀ| / |K_r| (should be ~ finite-difference noise)
    residual_norm: float
    elapsed_s: float
    out_of_plane_fraction: float = 0.5
    method: str = "dense"            # the path that ran: "dense" or "sparse" (module docstring)
    note: str = ""                   # why the sparse path fell back to the dense one, if it did
    tangent_method: str = "finite differences"  # how K_t was obtained: "analytic" or "finite differences"

    @property
    def lowest(self) -> float:
        return float(self.omega2[0])

    @property
    def lowest_in_plane(self) -> float:
        sel = self.omega2[self.out_of_plane_share < self.out_of_plane_fraction]
        return float(sel[0]) if sel.size else float("nan")

    @property
    def lowest_out_of_plane(self) -> float:
        sel = self.omega2[self.out_of_plane_share >= self.out_of_plane_fraction]
        return float(sel[0]) if sel.size else float("nan")

    @property
    def stable(self) -> bool:
        return bool(self.omega2[0] > 0)



def _static_settings():
    exu = exudyn_module()
    ss = exu.SimulationSettings()
    ss.staticSolver.useLoadFactor = False
    ss.staticSolver.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    no_solution_file(ss)
    return ss


def _current_state(mbs: Any):
    """(Current configuration type, systemData, q, q_t, λ) of ``mbs`` (copies, to restore it afterwards)."""
    exu = exudyn_module()
    cur = exu.ConfigurationType.Current
    sd = mbs.systemData
    return (cur, sd, np.array(sd.GetODE2Coordinates(cur), dtype=float),
            np.array(sd.GetODE2Coordinates_t(cur), dtype=float), np.array(sd.GetAECoordinates(cur), dtype=float))


def constrained_tangent(mbs: Any, *, fd_step: float = 1e-6, colored: bool = True) -> TangentMatrices:
    """K_t, -df/dq, C_q and M of ``mbs`` at its current state (coordinates and λ).

    The current state is left unchanged. ``colored=True`` perturbs groups of
    coordinates that share no equation at once (structural pattern from the
    items' coordinate lists), which gives the same matrix as column-by-column
    differences (``colored=False``, 2 n residual evaluations) in ~2 x (number of
    colours) evaluations.
    """
    exu = exudyn_module()
    cur, sd, q0, v0, lam = _current_state(mbs)
    ss = _static_settings()
    solver = exu.MainSolverStatic()
    with quiet():  # the dense-solver size hint: dense matrices are what this routine needs
        solver.InitializeSolver(mbs, ss)
    n = solver.GetODE2size()
    try:
        def residual(q: np.ndarray) -> np.ndarray:
            sd.SetODE2Coordinates(q, cur)
            sd.SetAECoordinates(lam, cur)
            solver.ComputeNewtonResidual(mbs, ss)
            return np.array(solver.GetSystemResidual(), dtype=float)

        r0 = residual(q0)
        solver.ComputeNewtonJacobian(mbs, ss)
        jac = np.array(solver.GetSystemJacobian(), dtype=float)
        steps = fd_step * np.maximum(1.0, np.abs(q0))
        k = np.zeros((n, n))
        # central differences column by column, or for a group of structurally independent columns at once
        # (colouring): each residual row then belongs to one column of the group
        if colored:
            adj = _coupling(mbs, n)
            groups = _colour_groups(adj)
        else:
            adj = [slice(None)] * n
            groups = [[j] for j in range(n)]
        for cols in groups:
            qp = q0.copy()
            qp[cols] += steps[cols]
            rp = residual(qp)[:n]
            qp[cols] -= 2 * steps[cols]
            rm = residual(qp)[:n]
            d = -(rp - rm)
            for j in cols:
                rows = adj[j]
                k[rows, j] = d[rows] / (2 * steps[j])
        sd.SetODE2Coordinates(q0, cur)
        solver.ComputeMassMatrix(mbs)
        mass = np.array(solver.GetSystemMassMatrix(), dtype=float)
    finally:
        solver.FinalizeSolver(mbs, ss)
        sd.SetODE2Coordinates(q0, cur)
        sd.SetODE2Coordinates_t(v0, cur)
        sd.SetAECoordinates(lam, cur)
    return TangentMatrices(stiffness=k, elastic_stiffness=-jac[:n, :n], constraint_jacobian=jac[n:, :n],
                           mass=mass, residual_norm=float(np.linalg.norm(r0)))


class _Structure:
    """What the sparse path needs to know about a system's coordinate coupling (cached per structure)."""

    def __init__(self, mbs: Any, n: int) -> None:
        self.n = n
        adj = _coupling(mbs, n)
        self.groups = _colour_groups(adj)
        # per colour: the (row, column) pairs of K_t it fills, flattened once
        self.colour_entries = []
        for cols in self.groups:
            rows = [adj[j] for j in cols]
            self.colour_entries.append((np.concatenate(rows),
                                        np.repeat(cols, [r.size for r in rows])))
        sd = mbs.systemData
        self.constraints = []  # (object index, AE rows, ODE2 columns) of every item with algebraic equations
        for i in range(sd.NumberOfObjects()):
            ae = np.asarray(sd.GetObjectLTGAE(i), dtype=int)
            if ae.size:
                self.constraints.append((i, ae, np.asarray(sd.GetObjectLTGODE2(i), dtype=int)))
        self.n_ae = int(sd.AEsize())
        self.last_lowest: float | None = None    # previous lowest omega^2 (chooses the shift)
        self.last_vectors: np.ndarray | None = None  # previous modes (start block of the next evaluation)
        self.pattern: BorderedPattern | None = None   # the bordered matrix's pattern and ordering (.bordered)


_STRUCTURES: "OrderedDict[bytes, _Structure]" = OrderedDict()
_MAX_STRUCTURES = 8


def _fingerprint(mbs: Any) -> bytes:
    """Exact structural key of a system: sizes and every item's coordinate lists (a few ms)."""
    sd = mbs.systemData
    h = hashlib.blake2b(digest_size=20)
    h.update(np.array([sd.ODE2Size(), sd.AEsize(), sd.NumberOfObjects(), sd.NumberOfNodes(), sd.NumberOfLoads()],
                      dtype=np.int64).tobytes())
    for i in range(sd.NumberOfObjects()):
        h.update(np.asarray(sd.GetObjectLTGODE2(i), dtype=np.int64).tobytes() + b"|")
        h.update(np.asarray(sd.GetObjectLTGAE(i), dtype=np.int64).tobytes() + b";")
    for i in range(sd.NumberOfNodes()):
        h.update(np.int64(mbs.GetNodeODE2Index(i)).tobytes())
    return h.digest()


def _structure(mbs: Any, n: int) -> _Structure:
    key = _fingerprint(mbs)
    st = _STRUCTURES.get(key)
    if st is None:
        st = _Structure(mbs, n)
        _STRUCTURES[key] = st
        while len(_STRUCTURES) > _MAX_STRUCTURES:
            _STRUCTURES.popitem(last=False)
    else:
        _STRUCTURES.move_to_end(key)
    return st


def _constraint_jacobian(mbs: Any, st: _Structure) -> sps.csr_matrix:
    """Sparse C_q from each constraint's analytic Jacobian (``mbs.ComputeItem``); zero rows dropped."""
    exu = exudyn_module()
    return constraint_jacobian_blocks(mbs, ((exu.ObjectIndex(i), ae, ltg) for i, ae, ltg in st.constraints),
                                      st.n, st.n_ae)


def sparse_tangent(mbs: Any, *, fd_step: float = 1e-6) -> SparseTangent:
    """K_t (coloured central differences, as :func:`constrained_tangent`), C_q and M, sparse.

    Same K_t entries as the dense routine (same residual evaluations); C_q from
    the constraints' analytic Jacobians; the current state is left unchanged.
    """
    exu = exudyn_module()
    cur, sd, q0, v0, lam = _current_state(mbs)
    ss = _static_settings()
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, ss)
    n = solver.GetODE2size()
    st = _structure(mbs, n)
    try:
        def residual(q: np.ndarray) -> np.ndarray:
            sd.SetODE2Coordinates(q, cur)
            sd.SetAECoordinates(lam, cur)
            solver.ComputeNewtonResidual(mbs, ss)
            return np.array(solver.GetSystemResidual(), dtype=float)[:n]

        steps = fd_step * np.maximum(1.0, np.abs(q0))
        data, ri, ci = [], [], []
        for cols, (rows, rep) in zip(st.groups, st.colour_entries):
            qp = q0.copy()
            qp[cols] += steps[cols]
            rp = residual(qp)
            qp[cols] -= 2 * steps[cols]
            rm = residual(qp)
            data.append(-(rp - rm)[rows] / (2 * steps[rep]))
            ri.append(rows)
            ci.append(rep)
        sd.SetODE2Coordinates(q0, cur)
        sd.SetAECoordinates(lam, cur)
        solver.ComputeNewtonResidual(mbs, ss)
        r_full = np.array(solver.GetSystemResidual(), dtype=float)
        solver.ComputeMassMatrix(mbs)
        mass = sps.csr_matrix(np.array(solver.GetSystemMassMatrix(), dtype=float))
        cq = _constraint_jacobian(mbs, st)
    finally:
        solver.FinalizeSolver(mbs, ss)
        sd.SetODE2Coordinates(q0, cur)
        sd.SetODE2Coordinates_t(v0, cur)
        sd.SetAECoordinates(lam, cur)
    k = sps.csr_matrix((np.concatenate(data), (np.concatenate(ri), np.concatenate(ci))), shape=(n, n))
    return SparseTangent(stiffness=k, constraint_jacobian=cq, mass=mass, residual_norm=float(np.linalg.norm(r_full)))


def analytic_tangent(mbs: Any, *, residual_norm: float | None = None) -> SparseTangent:
    """K_t, C_q and M at the current state, sparse, without finite differences (:mod:`.tangent`).

    ``residual_norm``: |r| of the static equations at this state when the caller knows it (the static
    solve that reached it); else it is evaluated here. Raises ValueError for a system the analytic
    tangent does not cover (the reason is in the message); :func:`sparse_tangent` gives the same
    matrices by finite differences for any system."""
    plan = tangent_plan(mbs)
    if not plan.supported:
        raise ValueError(f"analytic_tangent: {plan.reason}; use sparse_tangent (finite differences)")
    k = analytic_stiffness(mbs, plan)
    cq = constraint_jacobian(mbs, plan)
    mass = sparse_mass(mbs, plan)
    known = residual_norm is not None and np.isfinite(residual_norm)
    return SparseTangent(stiffness=k, constraint_jacobian=cq, mass=mass,
                         residual_norm=float(residual_norm) if known else _residual_norm(mbs, plan.cache))


def _residual_norm(mbs: Any, cache: dict) -> float:
    """|r| (ODE2 and AE parts) of the static equations at the current state; the state is left unchanged.

    The static solver that evaluates it is initialised once per system and kept in ``cache`` (its
    initialisation cost as much as the evaluation)."""
    exu = exudyn_module()
    sd = mbs.systemData
    state = sd.GetSystemState(exu.ConfigurationType.Current)
    held = cache.get("residual_solver")
    if held is None:
        ss = _static_settings()
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        solver = exu.MainSolverStatic()
        try:
            solver.InitializeSolver(mbs, ss)  # copies the initial state into the current one
        finally:
            sd.SetSystemState(state, exu.ConfigurationType.Current)
        held = cache["residual_solver"] = (solver, ss)
    solver, ss = held
    try:
        solver.ComputeNewtonResidual(mbs, ss)
        r = np.array(solver.GetSystemResidual(), dtype=float)
    finally:
        sd.SetSystemState(state, exu.ConfigurationType.Current)
    return float(np.linalg.norm(r))


def _coupling(mbs: Any, n: int) -> list[np.ndarray]:
    """For each ODE2 coordinate, the coordinates it shares an item (element, body, joint, load) with."""
    sd = mbs.systemData
    groups = [np.asarray(sd.GetObjectLTGODE2(i), dtype=int) for i in range(sd.NumberOfObjects())]
    for i in range(sd.NumberOfNodes()):  # a node couples its own coordinates (loads act on nodes/bodies)
        j = mbs.GetNodeODE2Index(i)
        nc = len(mbs.GetNodeOutput(i, exudyn_module().OutputVariableType.Coordinates)) if j >= 0 else 0
        if j >= 0 and nc:
            groups.append(np.arange(j, j + nc))
    adj = np.zeros((n, n), dtype=bool)
    for g in groups:
        g = g[(g >= 0) & (g < n)]
        if g.size:
            adj[np.ix_(g, g)] = True
    return [np.nonzero(adj[j])[0] for j in range(n)]


def _colour_groups(adj: list[np.ndarray]) -> list[np.ndarray]:
    """Greedy distance-2 colouring: columns in one group touch disjoint sets of rows."""
    n = len(adj)
    owner = np.full(n, -1)          # row -> colour that already uses it (per colour pass)
    colour = np.full(n, -1)
    row_sets: list[np.ndarray] = []
    for j in np.argsort([-a.size for a in adj], kind="stable"):
        rows = adj[j]
        for c, used in enumerate(row_sets):
            if not used[rows].any():
                used[rows] = True
                colour[j] = c
                break
        else:
            used = np.zeros(n, dtype=bool)
            used[rows] = True
            row_sets.append(used)
            colour[j] = len(row_sets) - 1
    del owner
    return [np.nonzero(colour == c)[0] for c in range(len(row_sets))]


def static_residual(mbs: Any) -> tuple[float, float]:
    """(|ODE2 residual|, |AE residual|) of the static equations at the current state (N / m-rad mix)."""
    exu = exudyn_module()
    cur = exu.ConfigurationType.Current
    sd = mbs.systemData
    q0 = np.array(sd.GetODE2Coordinates(cur), dtype=float)
    lam = np.array(sd.GetAECoordinates(cur), dtype=float)
    ss = _static_settings()
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, ss)
    try:
        sd.SetODE2Coordinates(q0, cur)
        sd.SetAECoordinates(lam, cur)
        solver.ComputeNewtonResidual(mbs, ss)
        r = np.array(solver.GetSystemResidual(), dtype=float)
    finally:
        solver.FinalizeSolver(mbs, ss)
        sd.SetODE2Coordinates(q0, cur)
        sd.SetAECoordinates(lam, cur)
    n = q0.size
    return float(np.linalg.norm(r[:n])), float(np.linalg.norm(r[n:]))


def mass_matrix(mbs: Any) -> np.ndarray:
    """Dense ODE2 mass matrix at the current state."""
    exu = exudyn_module()
    ss = _static_settings()
    solver = exu.MainSolverStatic()
    sd = mbs.systemData
    state = sd.GetSystemState(exu.ConfigurationType.Current)
    try:
        with quiet():
            solver.InitializeSolver(mbs, ss)
        sd.SetSystemState(state, exu.ConfigurationType.Current)
        solver.ComputeMassMatrix(mbs)
        m = np.array(solver.GetSystemMassMatrix(), dtype=float)
    finally:
        solver.FinalizeSolver(mbs, ss)
        sd.SetSystemState(state, exu.ConfigurationType.Current)
    return m


def _null_space(c: np.ndarray) -> np.ndarray:
    """Orthonormal basis of null(C) (columns), from a pivoted QR of Cᵀ; rank from the R diagonal."""
    n = c.shape[1]
    if c.shape[0] == 0:
        return np.eye(n)
    q, r, _ = sla.qr(c.T, mode="full", pivoting=True)
    d = np.abs(np.diag(r))
    rank = int(np.sum(d > 1e-10 * d.max())) if d.size else 0
    return q[:, rank:]


def stability_eigenvalues(mbs: Any, *, out_of_plane_mask: np.ndarray | None = None, fd_step: float = 1e-6,
                          out_of_plane_fraction: float = 0.5,
                          tangent: TangentMatrices | SparseTangent | None = None,
                          use_constraint_stiffness: bool = True, colored: bool = True,
                          n_modes: int | None = 12, stiffness_signs: bool = False,
                          method: str = "auto", tangent_method: str = "auto",
                          residual_norm: float | None = None) -> StabilityResult:
    """Stability eigenvalues ω² of ``mbs`` at its current (equilibrium) state, ascending.

    ``out_of_plane_mask``: boolean (n,) marking out-of-plane coordinates (e.g.
    :meth:`ExudynModel.out_of_plane_mask`); without it the shares are NaN.
    ``use_constraint_stiffness=False`` drops ∂(C_qᵀλ)/∂q (what the built-in
    routine does), for comparison only. ``n_modes``: how many of the lowest
    eigenvalues to compute (None: all); ``stiffness_signs``: also the eigenvalues
    of sym(K_r) with an orthonormal null-space basis (metric-dependent values,
    same signs by Sylvester's law of inertia).

    ``method``: ``"dense"``, ``"sparse"`` or ``"auto"`` (sparse from
    :data:`SPARSE_MIN_COORDINATES` coordinates up, unless an option only the
    dense path offers is asked for: ``n_modes=None``, ``stiffness_signs``,
    ``use_constraint_stiffness=False``, ``colored=False``). See the module
    docstring. With a mask, the sparse path widens its mode count until the
    set holds at least one in-plane and one out-of-plane mode (so that both
    ``lowest_in_plane`` and ``lowest_out_of_plane`` are defined, as with the
    dense path's 12 of all).

    ``tangent_method`` (sparse path, when no ``tangent`` is given): ``"analytic"``
    (:func:`analytic_tangent`), ``"fd"`` (:func:`sparse_tangent`, coloured central
    differences) or ``"auto"``: analytic where :mod:`.tangent` covers the system,
    else finite differences. The dense path always uses finite differences.

    ``residual_norm``: |r| of the static equations at the state, when the caller knows it (e.g.
    :attr:`~cpr_sim.exudyn.statics.StaticSolver.accepted_residual_norm` right after a static solve); the
    analytic path then does not evaluate it again (it is recorded, not used in the eigenvalues).
    """
    if method not in ("auto", "dense", "sparse"):
        raise ValueError(f"stability_eigenvalues: method must be 'auto', 'dense' or 'sparse', got {method!r}")
    if tangent_method not in ("auto", "analytic", "fd"):
        raise ValueError(f"stability_eigenvalues: tangent_method must be 'auto', 'analytic' or 'fd', "
                         f"got {tangent_method!r}")
    dense_only = n_modes is None or stiffness_signs or not use_constraint_stiffness or not colored
    if method == "sparse" and dense_only:
        raise ValueError("stability_eigenvalues: method='sparse' computes a few of the lowest eigenvalues of the "
                         "full tangent; n_modes=None, stiffness_signs, use_constraint_stiffness=False and "
                         "colored=False need method='dense'")
    if method == "auto":
        if isinstance(tangent, SparseTangent):
            method = "sparse"
        elif dense_only or isinstance(tangent, TangentMatrices):
            method = "dense"
        else:
            method = "sparse" if int(mbs.systemData.ODE2Size()) >= SPARSE_MIN_COORDINATES else "dense"
    if method == "sparse":
        t0 = time.perf_counter()
        try:
            return _sparse_eigenvalues(mbs, t0, out_of_plane_mask, fd_step, out_of_plane_fraction, tangent,
                                       int(n_modes), tangent_method, residual_norm)
        except _NeedDense as exc:
            if isinstance(tangent, SparseTangent):
                raise RuntimeError(f"stability_eigenvalues: the sparse path failed on the given SparseTangent "
                                   f"({exc}); call with method='dense' and no tangent") from None
            note = f"sparse path failed ({exc}); dense fallback"
            tangent = None  # fall through to the dense path
            r = _dense_eigenvalues(mbs, out_of_plane_mask, fd_step, out_of_plane_fraction, None,
                                   use_constraint_stiffness, colored, n_modes, stiffness_signs)
            return dataclasses.replace(r, note=note, elapsed_s=time.perf_counter() - t0)
    if isinstance(tangent, SparseTangent):
        raise ValueError("stability_eigenvalues: method='dense' needs a dense TangentMatrices (or none)")
    return _dense_eigenvalues(mbs, out_of_plane_mask, fd_step, out_of_plane_fraction, tangent,
                              use_constraint_stiffness, colored, n_modes, stiffness_signs)


def _dense_eigenvalues(mbs, out_of_plane_mask, fd_step, out_of_plane_fraction, tangent, use_constraint_stiffness,
                       colored, n_modes, stiffness_signs) -> StabilityResult:
    t0 = time.perf_counter()
    tm = tangent or constrained_tangent(mbs, fd_step=fd_step, colored=colored)
    k = tm.stiffness if use_constraint_stiffness else tm.elastic_stiffness
    z = _null_space(tm.constraint_jacobian)
    kr = z.T @ k @ z
    asym = float(np.linalg.norm(kr - kr.T) / max(np.linalg.norm(kr), 1e-300))
    kr = 0.5 * (kr + kr.T)
    mr = z.T @ tm.mass @ z
    mr = 0.5 * (mr + mr.T)
    k_modes = kr.shape[0] if n_modes is None else min(int(n_modes), kr.shape[0])
    w2, phi = sla.eigh(kr, mr)  # all of them: LAPACK's subset drivers were slower here
    w2, phi = w2[:k_modes], phi[:, :k_modes]
    # Rayleigh quotients of the eigenvectors: eigh's eigenvalues carry the conditioning of M_r (rod-node
    # rotary inertia ~1e-11 kg m^2 beside the 0.218 kg EE: ~5e-6 relative scatter on the robot), the
    # quotient of its vectors is second order in their error (agrees with the sparse path to ~1e-9)
    w2 = np.einsum("ij,ij->j", phi, kr @ phi) / np.einsum("ij,ij->j", phi, mr @ phi)
    order = np.argsort(w2, kind="stable")
    w2, phi = w2[order], phi[:, order]
    share = np.full(w2.shape, np.nan)
    if out_of_plane_mask is not None:
        share = _shares(z @ phi, tm.mass, out_of_plane_mask)
    ks = np.linalg.eigvalsh(kr) if stiffness_signs else np.full(0, np.nan)
    return StabilityResult(omega2=w2, out_of_plane_share=share, stiffness_eigenvalues=ks, n_free=z.shape[1],
                           asymmetry=asym, residual_norm=tm.residual_norm, elapsed_s=time.perf_counter() - t0,
                           out_of_plane_fraction=out_of_plane_fraction, method="dense")


def _shares(full: np.ndarray, mass, mask: np.ndarray) -> np.ndarray:
    """Mass-weighted share of the masked coordinates in each mode (columns of ``full``)."""
    energy = np.abs(full * (mass @ full))
    tot = energy.sum(axis=0)
    return energy[np.asarray(mask, dtype=bool)].sum(axis=0) / np.where(tot > 0, tot, 1.0)


class _NeedDense(Exception):
    """The sparse path cannot answer (singular bordered matrix, too few free coordinates)."""


def _to_sparse(tm: TangentMatrices) -> SparseTangent:
    c = tm.constraint_jacobian
    c = c[np.any(c != 0, axis=1)]
    return SparseTangent(sps.csr_matrix(tm.stiffness), sps.csr_matrix(c), sps.csr_matrix(tm.mass), tm.residual_norm)


class _WarmStart:
    """The previous evaluation's lowest ω² (chooses the shift) and modes (start block), and the
    bordered matrix's pattern (:mod:`.bordered`), per system."""

    def __init__(self) -> None:
        self.last_lowest: float | None = None
        self.last_vectors: np.ndarray | None = None
        self.pattern: BorderedPattern | None = None


def _sparse_eigenvalues(mbs, t0, mask, fd_step, out_of_plane_fraction, tangent, n_modes,
                        tangent_method="auto", residual_norm=None) -> StabilityResult:
    if isinstance(tangent, TangentMatrices):
        tangent = _to_sparse(tangent)
    how = "finite differences"
    if tangent is not None:
        stg, cache = tangent, None
    else:
        plan = tangent_plan(mbs)
        if tangent_method == "analytic" or (tangent_method == "auto" and plan.supported):
            stg = analytic_tangent(mbs, residual_norm=residual_norm)
            cache = plan.cache.setdefault("eigen_warm_start", _WarmStart())
            how = "analytic"
        else:
            stg = sparse_tangent(mbs, fd_step=fd_step)
            cache = _structure(mbs, stg.stiffness.shape[0])
    n = stg.stiffness.shape[0]
    k_full = stg.stiffness.tocsr()
    mass_full = stg.mass.tocsr()
    c = stg.constraint_jacobian.tocsr()
    pattern = cache.pattern if cache is not None else None
    if pattern is None or not pattern.matches(k_full, mass_full, c):
        pattern = BorderedPattern(k_full, mass_full, c)
        if cache is not None:
            cache.pattern = pattern
    ks, mass = pattern.symmetric_parts(k_full, mass_full)
    m = c.shape[0]
    n_free = n - m
    k_modes = min(max(int(n_modes), 1), n_free // 3)
    if k_modes < 1:
        raise _NeedDense("fewer than 3 free coordinates")
    last = cache.last_lowest if cache is not None else None
    sigma = 0.0 if last is None else min(0.0, last) - 0.5 * abs(last)
    x0 = cache.last_vectors if cache is not None else None
    if x0 is not None and x0.shape[0] != n:
        x0 = None
    w = phi = None
    for _ in range(4):
        op, sigma = _shift_invert(pattern, k_full, mass_full, c, ks, mass, sigma)
        while True:
            w, phi, x0 = _lowest_modes(op, ks, mass, k_modes, sigma, x0)
            if mask is None or k_modes >= min(48, n_free // 3):
                break
            share = _shares(phi, mass, mask)
            if np.any(share >= out_of_plane_fraction) and np.any(share < out_of_plane_fraction):
                break
            k_modes = min(2 * k_modes, 48, n_free // 3)
        if w[0] >= sigma:
            break
        # a mode lies below the shift: put the shift below everything found and look again
        sigma = float(w[0]) - 0.5 * abs(float(w[0])) - 1e-9
    if not np.all(np.isfinite(w)) or np.max(np.abs(c @ phi)) > 1e-8 * max(1.0, float(np.max(np.abs(phi)))):
        raise _NeedDense("non-finite modes or modes violating C_q")
    share = _shares(phi, mass, mask) if mask is not None else np.full(w.shape, np.nan)
    pk = phi.T @ (k_full @ phi)          # its symmetric part is phi^T K_s phi, its skew part phi^T K_a phi
    asym = float(np.linalg.norm(0.5 * (pk - pk.T)) / max(np.linalg.norm(0.5 * (pk + pk.T)), 1e-300))
    if cache is not None:
        cache.last_lowest = float(w[0])
        cache.last_vectors = x0.copy()
    return StabilityResult(omega2=w, out_of_plane_share=share, stiffness_eigenvalues=np.full(0, np.nan),
                           n_free=n_free, asymmetry=asym, residual_norm=stg.residual_norm,
                           elapsed_s=time.perf_counter() - t0, out_of_plane_fraction=out_of_plane_fraction,
                           method="sparse", tangent_method=how)


def _shift_invert(pattern: BorderedPattern, k, mass_full, c, ks, mass, sigma):
    """X -> Z (Zᵀ(K_s - σM)Z)⁻¹ Zᵀ M X for a block X, by one sparse LU of the bordered matrix
    (:mod:`.bordered`: assembled in a pattern and an ordering fixed per system).

    The constraint rows are scaled to the largest diagonal entry of K_s: unscaled, the bordered matrix mixes
    N/m (1e7) with kg (1e-11) and O(1) entries and its solves satisfy C_q y = 0 only to 1e-9 (an iterative
    refinement step, a second solve, restored 1e-14); scaled, one solve gives 1e-16 (measured on the default
    robot)."""
    n, m = ks.shape[0], c.shape[0]
    scale = float(np.max(np.abs(ks.diagonal()))) if n else 1.0
    scale = scale if np.isfinite(scale) and scale > 0 else 1.0
    lu = None
    for trial in (sigma, sigma - 1e-3 * _pencil_scale(ks, mass)):
        try:
            lu = pattern.factor(k, mass_full, c, trial, scale)
            break
        except RuntimeError:  # exactly singular: the shift is an eigenvalue, or redundant constraints
            lu = None
    if lu is None:
        raise _NeedDense("bordered matrix singular")
    if trial != sigma:
        raise _NeedDense("shift hit an eigenvalue exactly")

    def op(x: np.ndarray, mx: np.ndarray | None = None) -> np.ndarray:
        """The operator on the block ``x`` (``mx``: M x where the caller has it)."""
        r = np.zeros((n + m, x.shape[1]))
        r[:n] = mass @ x if mx is None else mx
        return lu.solve(r)[:n]
    return op, trial


def _eigh(a: np.ndarray):
    # scipy's MRRR driver: far faster than numpy's eigh for these small matrices under OpenBLAS
    # threading (benchmarks/NOTES.md)
    return sla.eigh(0.5 * (a + a.T), driver="evr")


def _lowest_modes(op, ks, mass, k: int, sigma: float, x0: np.ndarray | None, *, tol: float = 1e-6,
                  max_dim: int = 150, max_iter: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lowest k eigenpairs of K φ = ω² M φ on the range of ``op`` (= null(C_q)): block shift-invert
    subspace expansion with Rayleigh-Ritz on K itself (so the values are Rayleigh quotients of
    admissible vectors, bounded below by the true ones), restarted from the Ritz vectors.

    Converged when every wanted pair satisfies ‖φ - (ω² - σ) op(φ)‖_M <= tol with ‖φ‖_M = 1
    (zero for an exact eigenpair; the eigenvalue error is second order in it).
    ``x0``: start vectors (the previous evaluation's block), completed by a fixed-seed random block.
    Returns the k values and modes and the whole final block of Ritz vectors (the next evaluation's ``x0``:
    its k + 4 vectors start it closer than the k modes and random ones).
    """
    n = ks.shape[0]
    p = k + 4
    x = np.random.default_rng(0).standard_normal((n, p))
    if x0 is not None:
        q = min(p, x0.shape[1])
        x[:, :q] = x0[:, :q]
    w = op(x)
    mw = mass @ w
    v = np.zeros((n, 0))
    mv = np.zeros((n, 0))
    kv = np.zeros((n, 0))        # K v and M v kept beside the basis: each new direction is multiplied once
    for _ in range(max_iter):
        # M w follows w through the scaling and the orthogonalisations (linear maps of w): one product of M
        # with the new block per iteration, and an exact one for the directions the basis takes on
        nb = np.sqrt(np.abs(np.einsum("ij,ij->j", w, mw)))
        nb = np.where(nb > 0, nb, 1.0)
        w, mw = w / nb, mw / nb
        for _ in range(2):
            if v.shape[1]:
                h = mv.T @ w
                w, mw = w - v @ h, mw - mv @ h
        na = np.sqrt(np.abs(np.einsum("ij,ij->j", w, mw)))
        keep = na > 1e-8  # directions already in the basis (converged) add only noise
        w, mw = w[:, keep], mw[:, keep]
        if w.shape[1]:
            d, u = _eigh(w.T @ mw)
            keep = d > 1e-10 * d.max()
            w = w @ (u[:, keep] / np.sqrt(d[keep]))
            if v.shape[1]:
                w = w - v @ (mv.T @ w)
            v = np.hstack([v, w])
            mv = np.hstack([mv, mass @ w])
            kv = np.hstack([kv, ks @ w])
        if v.shape[1] == 0:
            raise _NeedDense("subspace collapsed")
        th, s = _eigh(v.T @ kv)
        pe = min(p, v.shape[1])
        y, my = v @ s[:, :pe], mv @ s[:, :pe]
        w = op(y, my)
        mw = mass @ w
        e, me = y - w * (th[:pe] - sigma), my - mw * (th[:pe] - sigma)
        res = np.sqrt(np.abs(np.einsum("ij,ij->j", e, me)))
        if pe >= k and np.all(res[:k] <= tol):
            return th[:k], y[:, :k], y
        if pe < p:  # keep the block width: fresh directions while the basis is still thin
            fresh = op(np.random.default_rng(v.shape[1]).standard_normal((n, p - pe)))
            w, mw = np.hstack([w, fresh]), np.hstack([mw, mass @ fresh])
        if v.shape[1] + p > max_dim:
            v, mv, kv = y.copy(), my.copy(), ks @ y  # Ritz vectors: M-orthonormal
    raise _NeedDense("no convergence")


def _pencil_scale(ks, mass) -> float:
    """A typical |K|/|M| ratio (rad²/s²) from the diagonals: only to step off an exact eigenvalue."""
    dk, dm = np.abs(ks.diagonal()), np.abs(mass.diagonal())
    return float(np.median(dk) / max(np.median(dm), 1e-300)) or 1.0


def builtin_eigenvalues(mbs: Any) -> np.ndarray:
    """Exudyn's own ``ComputeODE2Eigenvalues`` at the CURRENT state, signed (useAbsoluteValues=False).

    Only for comparison: it misses the constraint-force stiffness (module docstring).
    The current state is copied to the initial state, because the routine works there.
    """
    exu = exudyn_module()
    sd = mbs.systemData
    init = sd.GetSystemState(exu.ConfigurationType.Initial)
    sd.SetSystemState(sd.GetSystemState(exu.ConfigurationType.Current), exu.ConfigurationType.Initial)
    try:
        ss = _static_settings()
        w2, _ = mbs.ComputeODE2Eigenvalues(simulationSettings=ss, useAbsoluteValues=False,
                                           ignoreAlgebraicEquations=False)
    finally:
        sd.SetSystemState(init, exu.ConfigurationType.Initial)
    return np.sort(np.asarray(w2, dtype=float))
