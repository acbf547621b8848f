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

Here ∂r/∂q is taken by central finite differences of Exudyn's own static
residual (``MainSolverStatic.ComputeNewtonResidual``), column by column, with
λ held fixed; C_q is Exudyn's analytic constraint Jacobian; M its mass matrix.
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

import numpy as np
import scipy.linalg as sla

__all__ = ["StabilityResult", "TangentMatrices", "constrained_tangent", "stability_eigenvalues",
           "builtin_eigenvalues", "static_residual", "mass_matrix"]


@dataclass(frozen=True)
class TangentMatrices:
    """Full-space matrices at the current state (n = ODE2 size, m = AE size)."""

    stiffness: np.ndarray            # (n, n)  K_t = -dr/dq at fixed lambda (includes constraint forces)
    elastic_stiffness: np.ndarray    # (n, n)  -df/dq as Exudyn assembles it (no constraint-force term)
    constraint_jacobian: np.ndarray  # (m, n)  C_q
    mass: np.ndarray                 # (n, n)
    residual_norm: float             # |r| at the state (equilibrium check)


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


def _exu():
    import exudyn as exu
    return exu


def _static_settings():
    exu = _exu()
    ss = exu.SimulationSettings()
    ss.staticSolver.useLoadFactor = False
    ss.staticSolver.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    ss.solutionSettings.writeSolutionToFile = False
    ss.solution.file.writeInitialValues = False
    return ss


def constrained_tangent(mbs: Any, *, fd_step: float = 1e-6, colored: bool = True) -> TangentMatrices:
    """K_t, -df/dq, C_q and M of ``mbs`` at its current state (coordinates and λ).

    The current state is left unchanged. ``colored=True`` perturbs groups of
    coordinates that share no equation at once (structural pattern from the
    items' coordinate lists), which gives the same matrix as column-by-column
    differences (``colored=False``, 2 n residual evaluations) in ~2 x (number of
    colours) evaluations.
    """
    exu = _exu()
    cur = exu.ConfigurationType.Current
    sd = mbs.systemData
    q0 = np.array(sd.GetODE2Coordinates(cur), dtype=float)
    v0 = np.array(sd.GetODE2Coordinates_t(cur), dtype=float)
    lam = np.array(sd.GetAECoordinates(cur), dtype=float)
    ss = _static_settings()
    solver = exu.MainSolverStatic()
    exu.SuppressWarnings(True)  # the dense-solver size hint: dense matrices are what this routine needs
    try:
        solver.InitializeSolver(mbs, ss)
    finally:
        exu.SuppressWarnings(False)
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
        if colored:
            adj = _coupling(mbs, n)
            for cols in _colour_groups(adj):
                qp = q0.copy()
                qp[cols] += steps[cols]
                rp = residual(qp)[:n]
                qp[cols] -= 2 * steps[cols]
                rm = residual(qp)[:n]
                d = -(rp - rm)
                for j in cols:
                    rows = adj[j]
                    k[rows, j] = d[rows] / (2 * steps[j])
        else:
            for j in range(n):
                qp = q0.copy()
                qp[j] += steps[j]
                rp = residual(qp)[:n]
                qp[j] -= 2 * steps[j]
                rm = residual(qp)[:n]
                k[:, j] = -(rp - rm) / (2 * steps[j])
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


def _coupling(mbs: Any, n: int) -> list[np.ndarray]:
    """For each ODE2 coordinate, the coordinates it shares an item (element, body, joint, load) with."""
    sd = mbs.systemData
    groups = [np.asarray(sd.GetObjectLTGODE2(i), dtype=int) for i in range(sd.NumberOfObjects())]
    for i in range(sd.NumberOfNodes()):  # a node couples its own coordinates (loads act on nodes/bodies)
        j = mbs.GetNodeODE2Index(i)
        nc = len(mbs.GetNodeOutput(i, _exu().OutputVariableType.Coordinates)) if j >= 0 else 0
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
    exu = _exu()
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
    exu = _exu()
    ss = _static_settings()
    solver = exu.MainSolverStatic()
    sd = mbs.systemData
    state = sd.GetSystemState(exu.ConfigurationType.Current)
    exu.SuppressWarnings(True)
    try:
        solver.InitializeSolver(mbs, ss)
        sd.SetSystemState(state, exu.ConfigurationType.Current)
        solver.ComputeMassMatrix(mbs)
        m = np.array(solver.GetSystemMassMatrix(), dtype=float)
    finally:
        exu.SuppressWarnings(False)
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
                          out_of_plane_fraction: float = 0.5, tangent: TangentMatrices | None = None,
                          use_constraint_stiffness: bool = True, colored: bool = True,
                          n_modes: int | None = 12, stiffness_signs: bool = False) -> StabilityResult:
    """Stability eigenvalues ω² of ``mbs`` at its current (equilibrium) state, ascending.

    ``out_of_plane_mask``: boolean (n,) marking out-of-plane coordinates (e.g.
    :meth:`ExudynModel.out_of_plane_mask`); without it the shares are NaN.
    ``use_constraint_stiffness=False`` drops ∂(C_qᵀλ)/∂q (what the built-in
    routine does), for comparison only. ``n_modes``: how many of the lowest
    eigenvalues to compute (None: all); ``stiffness_signs``: also the eigenvalues
    of sym(K_r) with an orthonormal null-space basis (metric-dependent values,
    same signs by Sylvester's law of inertia).
    """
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
    share = np.full(w2.shape, np.nan)
    if out_of_plane_mask is not None:
        full = z @ phi
        mfull = tm.mass @ full
        energy = np.abs(full * mfull)
        tot = energy.sum(axis=0)
        share = energy[out_of_plane_mask].sum(axis=0) / np.where(tot > 0, tot, 1.0)
    ks = np.linalg.eigvalsh(kr) if stiffness_signs else np.full(0, np.nan)
    return StabilityResult(omega2=w2, out_of_plane_share=share, stiffness_eigenvalues=ks, n_free=z.shape[1],
                           asymmetry=asym, residual_norm=tm.residual_norm, elapsed_s=time.perf_counter() - t0,
                           out_of_plane_fraction=out_of_plane_fraction)


def builtin_eigenvalues(mbs: Any) -> np.ndarray:
    """Exudyn's own ``ComputeODE2Eigenvalues`` at the CURRENT state, signed (useAbsoluteValues=False).

    Only for comparison: it misses the constraint-force stiffness (module docstring).
    The current state is copied to the initial state, because the routine works there.
    """
    exu = _exu()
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
