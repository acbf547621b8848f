"""Linearisation at an equilibrium: singularities, stability, kinemato-static maps (paper Eq. 8–14).

At a solved :class:`~cpr_sim.energy.statics.Equilibrium`, with L = V + λᵀΦ:

    A_L = ∂(∇_x L)/∂q_a,  U_L = ∂(∇_x L)/∂q_d,  P_L = ∂(∇_x L)/∂q_p,  W_L = ∂(∇_x L)/∂f_p
    Λ = ∇_xΦᵀ,   Z: orthonormal basis of the left null space of Λ (Zᵀ Λ = 0 ⟺ Φ_x Z = 0)
    A = [Zᵀ A_L; Φ_a],  U = [Zᵀ U_L; Φ_d],  P = [Zᵀ P_L; Φ_p],  W = [Zᵀ W_L; 0]
    T1 = [A U] (Type-1),  T2 = [P U] (Type-2),  H_r = Zᵀ ∂²L/∂x² Z  (stable ⟺ H_r ≻ 0)
    J = −T2⁻¹ A,  C = −T2⁻¹ W   (forward kinemato-static maps, Eq. 12)

The matrices of :class:`Analysis`, H_r, J, C and the determinant signs are in
the solver's scaled variables (curvatures × L, lengths / L, energies /
(EI_ref/L)); stability is invariant under this congruence and the reported
Hessian eigenvalues are in units of EI_ref / L.

**Singularity measures.** The inverse condition numbers σ_min/σ_max of T1,
T2 and U are those of the same matrices built in *stiffness-scaled*
coordinates (:func:`measure_scales`): every strain coordinate q_i of q_e is
measured in the unit in which its own stiffness is EI_ref/L,

    q_i = q̃_i · √(E_0 / k_i),   k_i = max(K_i ∫φ_i² ds, |∂²L/∂q_i²|),   E_0 = EI_ref / L,

i.e. k_i is the larger of the coordinate's material stiffness and the
magnitude of its total (material + load) stiffness at this state (a Jacobi
scaling bounded below by the material stiffness); the platform coordinates
and the closure equations keep the solver's scales (lengths / L, angles in
rad). The scaling is a congruence with a positive, bounded diagonal, so each
matrix is singular exactly where it was, and the measure vanishes linearly
with the matrix's distance to that singularity; but it no longer measures
the chains' stiffness ratio. In the solver's variables the out-of-plane
bending rows of the spatial model set σ_max ≈ K_y/K_x = 768 (inner chain,
default robot), so T1, T2 and U all read 5e-5–8e-5 at every configuration
(2e-6–3e-4 over n_b = 4–50), 5–10× the threshold. Measured alternatives
(issue 11): scaling by the material stiffness alone leaves the load
stiffness of the soft torsion coordinates (up to 18× their material
stiffness at (σ, δ) = (−90°, 90°)) as a residual ratio: 4.7e-3–6e-3 at
(−90°, 45°–90°) for n_b = 4; iterative equilibration of the bordered matrix
[[∂²L/∂x², Λ], [Λᵀ, 0]] is either not unique (Ruiz ∞-norm scaling: the
measure changed by factors 1e-3–7 with random starting scales in
[1e-3, 1e3]) or removes a real singularity (Sinkhorn–Knopp: its scales
diverge where the closure rows of the straightened legs vanish, so T1 stayed
0.17–0.24 on the stretched line q_a1 = q_a2, where it must vanish). The
measures do not change with the normalisation (the units) of the strain
modes (tested; the former ones changed by a factor 5).

Measured on the default robot (tests/energy/test_singularity_measures.py):
away from every singular curve the three measures are 1e-2–1e-1 in both
models; they fall linearly to 0 at their own singularity — T1 at Type-1
(T1a, and the stretched line q_a1 = q_a2, where the aligned straight legs
make Φ_x rank deficient and T2 vanishes with it: the hanging pose is where
the T2a folds meet that line), T2 at Type-2 (T2a/T2b folds, as the square
root of the motor-angle distance, and TL), U at the leg singularity TL.

**Threshold.** As in the paper, a matrix is singular when its measure is
below the robot file's ``model.singularity_threshold`` (1e-5): σ_min/σ_max
is the relative 2-norm distance of the scaled matrix to the nearest singular
matrix, so 1e-5 flags configurations whose matrix is within a relative
perturbation 1e-5 of a singular one. On the default robot (measured slopes)
that is within 9e-4° of TL, 0.03° of T1a at σ = −150°, 0.02–0.05° of the
stretched line, and 2e-6–1e-5° of a T2a fold, in motor angle (the measure
falls as the square root of the distance to a fold: a fold bracketed to
1e-6 rad carries up to 5e-5, 1.2e-5 at the end of the reference ramp at
σ = −150°). The maps do not use the threshold to find
curves (:mod:`cpr_sim.maps.boundaries`: sign changes, eigenvalue crossings
and folds are located on the grid segments); it is stored with them.

Singularity type: T2 singular ⟺ H_r singular (tested; where Φ_x has full
rank). At a T2 singularity the null vector of T2 = [P U] tells which kind: if
its q_p part vanishes, U itself is rank deficient — the leg singularity TL
(both T1 and T2 singular); otherwise a Type-2 singularity (T2a/T2b).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from .assembly import evaluate
from .rod import bending_curvature_table, max_bending_curvature
from .robot import CprModel, Layout
from .statics import Equilibrium, SolverSettings, Status, problem_indices

__all__ = ["Analysis", "analyse", "inverse_condition", "measure_scales", "Measures", "measures", "SINGULARITY_MEASURES",
           "MeasureData", "build_measure_data", "MeasuredSolve", "measured_newton"]

#: What the stored inverse condition numbers are (part of the fingerprint of saved maps: files with the former,
#: solver-scaled values are not resumed as if they were these)
SINGULARITY_MEASURES = "1/cond of T1, T2, U in stiffness-scaled coordinates (measure_scales, issue 11)"


def inverse_condition(M: np.ndarray) -> float:
    """σ_min / σ_max of ``M`` (0 for a rank-deficient or empty matrix)."""
    if M.size == 0:
        return 0.0
    s = np.linalg.svd(M, compute_uv=False)
    k = min(M.shape)
    if s[0] == 0.0 or len(s) < k:
        return 0.0
    return float(s[k - 1] / s[0])


def material_diagonal(model: CprModel) -> np.ndarray:
    """Material stiffness K_i ∫φ_i² ds of every strain coordinate q_e, (n_e,) in SI (J per unit of q_i²)."""
    return np.concatenate([leg.rod.elastic_diagonal() for leg in model.legs])


def measure_scales(model: CprModel, hessian: np.ndarray) -> np.ndarray:
    """Variable scales of the singularity measures' coordinates, (n_z,): SI value = scaled value × scale.

    ``hessian`` is the SI ∂²L/∂z² at the state (:class:`~cpr_sim.energy.assembly.Evaluation`). Strain
    coordinates get √(E_0 / max(k_material, |∂²L/∂q_i²|)) with E_0 = EI_ref / L; every other coordinate
    keeps the solver's scale (:attr:`CprModel.scales`). Module docstring for why.
    """
    lay = model.layout
    zs = model.scales.z.copy()
    e = lay.e
    energy = model.reference_stiffness_nm2 / model.length_scale_m
    k = np.maximum(material_diagonal(model), np.abs(np.diagonal(hessian)[e]))
    zs[e] = np.sqrt(energy / k)
    return zs


def _blocks(Hs: np.ndarray, Gs: np.ndarray, Z: np.ndarray, lay: Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, U, P of the scaled Hessian ``Hs`` (n_z, n_z) and closure Jacobian ``Gs`` (n_c, n_z) with basis Z."""
    xi = np.arange(lay.x.start, lay.x.stop)

    def block(cols: slice) -> np.ndarray:
        return np.vstack([Z.T @ Hs[np.ix_(xi, np.arange(cols.start, cols.stop))], Gs[:, cols]])

    return block(lay.a), block(lay.d), block(lay.p)


def _measure_blocks(model: CprModel, hessian: np.ndarray, Hs: np.ndarray, Gs: np.ndarray,
                    Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, U, P in the stiffness-scaled coordinates of :func:`measure_scales` (from the solver-scaled ones).

    The change of scale is a congruence x = diag(r) x̃ with r the ratio of the two scales, so the null space
    of the scaled Φ_x is diag(1/r) Z; any orthonormal basis of it gives the same singular values.
    """
    lay = model.layout
    r = measure_scales(model, hessian) / model.scales.z
    Hm = Hs * (r[:, None] * r[None, :])
    Gm = Gs * r[None, :]
    Zm = Z / r[lay.x][:, None]
    if Zm.shape[1]:
        Zm = np.linalg.qr(Zm)[0]
    return _blocks(Hm, Gm, Zm, lay)


@dataclass(frozen=True, repr=False)
class Analysis:
    """Singularity, stability and strain assessment of one equilibrium.

    Matrices are in the solver's scaled variables (module docstring); ``J_si``
    and ``C_si`` are the kinemato-static maps in SI units, rows ordered
    [Δq_p (x, y); Δq_d (q_e…, q_u…)]. ``inverse_condition_T1/T2/U`` are the
    singularity measures: σ_min/σ_max of T1, T2 and U built in the
    stiffness-scaled coordinates of :func:`measure_scales` (so they differ
    from ``inverse_condition(self.T1)``, which is the old, stiffness-ratio
    value); ``type1_singular`` etc. compare them with ``threshold``.
    """

    hessian_eigenvalues: np.ndarray      # of H_r, ascending (units EI_ref / L)
    stable: bool
    inverse_condition_T1: float
    inverse_condition_T2: float
    inverse_condition_U: float
    threshold: float
    max_strain: float
    strain_limit: float
    leg_strains: dict
    A: np.ndarray
    U: np.ndarray
    P: np.ndarray
    W: np.ndarray
    Z: np.ndarray
    Lambda: np.ndarray                   # Λ = ∇_xΦᵀ (scaled), (n_x, n_c)
    H_r: np.ndarray
    J_si: np.ndarray | None
    C_si: np.ndarray | None
    lowest_mode_out_of_plane: float
    #: rows of C_si for the uncontrolled platform coordinates q_u (SI), (n_u, 3); None without the maps
    c_u: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        flags = [name for name, on in (("Type-1", self.type1_singular), ("Type-2", self.type2_singular),
                                       ("leg (U)", self.leg_singular)) if on]
        mode = "" if self.stable else (" (lowest mode out of plane)" if self.lowest_mode_out_of_plane > 0.5
                                       else " (lowest mode in plane)")
        return (f"Analysis({'stable' if self.stable else 'UNSTABLE' + mode}, lowest eigenvalue "
                f"{self.lowest_eigenvalue:.4g} EI_ref/L, 1/cond T1 {self.inverse_condition_T1:.2e} "
                f"T2 {self.inverse_condition_T2:.2e} U {self.inverse_condition_U:.2e} "
                f"(threshold {self.threshold:.0e}{'; singular: ' + ', '.join(flags) if flags else ''}), "
                f"max strain {100 * self.max_strain:.3g} % (limit {100 * self.strain_limit:.3g} %))")

    @cached_property
    def t2_null_qp_fraction(self) -> float:
        """Norm of the q_p part of T2's null vector (unit): ~0 at a T2 singularity means U is singular (TL).

        Computed on first use (one SVD of T2): floods need it only at boundary points.
        """
        _, _, V2 = np.linalg.svd(self.T2)
        n_p = self.P.shape[1]
        return float(np.linalg.norm(V2[-1, :n_p]))

    @property
    def T1(self) -> np.ndarray:
        return np.hstack([self.A, self.U])

    @property
    def T2(self) -> np.ndarray:
        return np.hstack([self.P, self.U])

    @property
    def type1_singular(self) -> bool:
        return self.inverse_condition_T1 < self.threshold

    @property
    def type2_singular(self) -> bool:
        return self.inverse_condition_T2 < self.threshold

    @property
    def leg_singular(self) -> bool:
        """U rank-deficient (the TL curve)."""
        return self.inverse_condition_U < self.threshold

    @property
    def strain_ok(self) -> bool:
        return self.max_strain <= self.strain_limit

    @property
    def lowest_eigenvalue(self) -> float:
        return float(self.hessian_eigenvalues[0]) if self.hessian_eigenvalues.size else float("nan")

    def compliance_uncontrolled(self) -> np.ndarray | None:
        """C_u: rows of C for the uncontrolled platform coordinates q_u (SI), shape (n_u, 3)."""
        return self.c_u

    def oriented_det_T2_sign(self) -> float:
        """sign(det T2 · det[Z Λ]): independent of the (arbitrary) orientation of the basis Z."""
        return float(np.linalg.slogdet(self.T2)[0] * np.linalg.slogdet(np.hstack([self.Z, self.Lambda]))[0])

    def inverse_conditions(self) -> dict[str, float]:
        return {"T1": self.inverse_condition_T1, "T2": self.inverse_condition_T2, "U": self.inverse_condition_U}


def _require_equilibrium(eq: Equilibrium, what: str) -> None:
    """One-line errors for what is not a converged, finite :class:`~cpr_sim.energy.statics.Equilibrium`."""
    if not isinstance(eq, Equilibrium):
        raise TypeError(f"{what} takes an Equilibrium (from solve_fgsp or solve_igsp), got {type(eq).__name__}")
    if not eq.success:
        status = getattr(eq.status, "name", str(eq.status)).lower()
        raise ValueError(f"{what} needs a converged equilibrium; this {eq.problem.upper()} failed ({status}: "
                         f"{' '.join(str(eq.message).split())[:200]}); check eq.success first")
    if not np.all(np.isfinite(eq.z)):
        raise ValueError(f"{what} needs a finite state; eq.z has NaN or infinite entries")


def analyse(eq: Equilibrium, *, threshold: float | None = None, maps: bool = True) -> Analysis:
    """Linearise at ``eq`` and return stability, singularity measures, strains and J, C.

    ``maps=False`` skips the kinemato-static maps J and C (floods need only
    stability and singularities). The solver's last evaluation is reused when
    it was made at exactly this state.

    Raises ``ValueError`` for an equilibrium that did not converge
    (``eq.success`` false: a failed FGSP, a stalled IGSP): its state is not
    an equilibrium, so "stable" would mean nothing.
    """
    _require_equilibrium(eq, "analyse()")
    model = eq.model
    lay = model.layout
    if threshold is not None and (isinstance(threshold, bool) or not isinstance(threshold, (int, float, np.floating))
                                  or not 0.0 <= threshold < 1.0):
        raise ValueError(f"analyse(threshold=) is an inverse condition number in [0, 1), got {threshold!r}")
    thr = model.singularity_threshold if threshold is None else threshold
    ev = _evaluation(eq)
    sc = model.scales
    zs = sc.z
    xs, a_, d_, p_ = lay.x, lay.a, lay.d, lay.p
    # scaled Hessian of L and constraint Jacobian
    Hs = ev.hessian * (zs[:, None] * zs[None, :]) / (model.reference_stiffness_nm2 / model.length_scale_m)
    Gs = ev.constraint_jacobian * sc.con_rows[:, None] * zs[None, :]
    Ws = ev.platform_force_jacobian * zs[:, None] / (model.reference_stiffness_nm2 / model.length_scale_m)
    Ws = Ws * (model.reference_stiffness_nm2 / model.length_scale_m**2)  # force scale EI/L² per column
    Phi_x = Gs[:, xs]
    # Z: orthonormal null space of Φ_x (= left null space of Λ = Φ_xᵀ)
    _, s, Vt = np.linalg.svd(Phi_x)
    rank = int(np.sum(s > s[0] * 1e-12)) if s.size else 0
    Z = Vt[rank:].T
    Hxx = Hs[xs, xs]
    H_r = Z.T @ Hxx @ Z
    H_r = 0.5 * (H_r + H_r.T)
    eig = np.linalg.eigvalsh(H_r)
    A, U, P = _blocks(Hs, Gs, Z, lay)
    xi = np.arange(xs.start, xs.stop)
    W = np.vstack([Z.T @ Ws[xi], np.zeros((lay.n_constraints, 3))])
    T2 = np.hstack([P, U])
    Am, Um, Pm = _measure_blocks(model, ev.hessian, Hs, Gs, Z)
    ic1, ic2, icu = (inverse_condition(np.hstack([Am, Um])), inverse_condition(np.hstack([Pm, Um])),
                     inverse_condition(Um))
    n_p = p_.stop - p_.start
    # out-of-plane share of the lowest H_r mode (spatial): fraction of the mode in out-of-plane coordinates
    oop = 0.0
    if not model.planar and eig.size:
        w, V = np.linalg.eigh(H_r)
        mode = Z @ V[:, 0]  # in scaled x-space
        mask = model.out_of_plane_mask
        oop = float(np.linalg.norm(mode[mask]) / max(np.linalg.norm(mode), 1e-300))
    # maps in SI: Δ[q_p; q_d] = J Δq_a + C Δf_p
    J_si = C_si = None
    try:
        if not maps:
            raise np.linalg.LinAlgError("maps not requested")
        JC = -np.linalg.solve(T2, np.hstack([A, W]))
        Js, Cs = JC[:, : A.shape[1]], JC[:, A.shape[1]:]
        out_scale = np.r_[zs[p_], zs[d_]]
        J_si = Js * out_scale[:, None] / zs[a_][None, :]
        C_si = Cs * out_scale[:, None] / (model.reference_stiffness_nm2 / model.length_scale_m**2)
    except np.linalg.LinAlgError:
        pass
    strains = _strains(eq)
    c_u = None
    if C_si is not None:
        nu = lay.u.stop - lay.u.start
        n_e = lay.e.stop - lay.e.start
        c_u = C_si[n_p + n_e: n_p + n_e + nu]
    return Analysis(eig, bool(eig.size == 0 or eig[0] > 0.0), ic1, ic2, icu, thr,
                    max(strains.values()) if strains else 0.0, model.strain_limit, strains,
                    A, U, P, W, Z, Phi_x.T, H_r, J_si, C_si, oop, c_u)


def _evaluation(eq: Equilibrium):
    """The order-2 evaluation at ``eq``: the solver's own (made at exactly this state) if it carries one."""
    if eq.evaluation is not None:
        return eq.evaluation
    return evaluate(eq.model, eq.z, eq.lam, order=2)


class MeasureData(NamedTuple):
    """Constant inputs of the compiled measures of a model (:attr:`CprModel.measure_data`).

    ``curvature_tables`` (n_legs, 201, N_f) are the legs' mode values at the strain sample points
    (:func:`~cpr_sim.energy.rod.bending_curvature_table`), None when the legs have different N_f (the
    strains are then computed per leg in Python); ``leg_starts`` the first q_e index of each leg in z.
    """

    material: np.ndarray
    energy_scale: float
    curvature_tables: np.ndarray | None
    leg_starts: np.ndarray
    radii: np.ndarray


def build_measure_data(model: CprModel) -> MeasureData:
    """The :class:`MeasureData` of ``model`` (built once per model by :attr:`CprModel.measure_data`)."""
    tables = [bending_curvature_table(leg.rod) for leg in model.legs]
    same = all(t.shape == tables[0].shape for t in tables)
    return MeasureData(np.ascontiguousarray(material_diagonal(model)),
                       float(model.reference_stiffness_nm2 / model.length_scale_m),
                       np.ascontiguousarray(np.stack(tables)) if same else None,
                       np.array([sl.start for sl in model.layout.leg_slices], dtype=np.int64),
                       np.array([leg.rod_radius_m for leg in model.legs], dtype=float))


def _leg_strain_values(model: CprModel, z: np.ndarray) -> np.ndarray:
    """r · max |κ| per leg (the compiled :func:`~cpr_sim.energy.kernels.stability.leg_strains_kernel`)."""
    md = model.measure_data
    if md.curvature_tables is None:
        lay = model.layout
        return np.array([leg.rod_radius_m * max_bending_curvature(leg.rod, z[lay.leg_slices[j]])
                         for j, leg in enumerate(model.legs)])
    from .kernels.stability import leg_strains_kernel

    return leg_strains_kernel(np.ascontiguousarray(z, dtype=float), md.curvature_tables, md.leg_starts,
                              model.planar, md.radii)


def _strains(eq: Equilibrium) -> dict[str, float]:
    values = _leg_strain_values(eq.model, eq.z)
    return {leg.name: float(v) for leg, v in zip(eq.model.legs, values)}


@dataclass(frozen=True)
class Measures:
    """The scalars of :class:`Analysis` a flood stores per node, from :func:`measures` (one compiled call).

    Same definitions and units as the :class:`Analysis` fields of the same
    names; ``sign_T1``/``sign_T2`` are the oriented signs
    sign(det T · det[Z Λ]) (0 if the matrix is not square).
    """

    hessian_eigenvalues: np.ndarray
    inverse_condition_T1: float
    inverse_condition_T2: float
    inverse_condition_U: float
    sign_T1: int
    sign_T2: int
    lowest_mode_out_of_plane: float
    max_strain: float
    strain_limit: float

    @property
    def stable(self) -> bool:
        ev = self.hessian_eigenvalues
        return bool(ev.size == 0 or ev[0] > 0.0)

    @property
    def lowest_eigenvalue(self) -> float:
        return float(self.hessian_eigenvalues[0]) if self.hessian_eigenvalues.size else float("nan")

    @property
    def negative_eigenvalues(self) -> int:
        return int(np.count_nonzero(self.hessian_eigenvalues < 0))

    @property
    def strain_ok(self) -> bool:
        return self.max_strain <= self.strain_limit


def measures(eq: Equilibrium) -> Measures:
    """Stability and singularity measures of ``eq`` (the flood's per-node data), compiled.

    Equal to the corresponding :func:`analyse` results (eigenvalues and signs
    to round-off, inverse condition numbers to the accuracy stated in
    :mod:`~cpr_sim.energy.kernels.stability`; tested). Raises
    ``numpy.linalg.LinAlgError`` where the linearisation fails, ``ValueError`` for an equilibrium that did not
    converge (as :func:`analyse`).
    """
    from .kernels.stability import measures_kernel

    _require_equilibrium(eq, "measures()")
    model = eq.model
    lay = model.layout
    ev = _evaluation(eq)
    sc = model.scales
    md = model.measure_data
    w, ic1, ic2, icu, s1, s2, oop = measures_kernel(
        np.ascontiguousarray(ev.hessian), np.ascontiguousarray(ev.constraint_jacobian), sc.z, sc.con_rows,
        md.energy_scale, lay.x.start, lay.x.stop, lay.a.start, lay.a.stop,
        lay.d.start, lay.d.stop, lay.p.start, lay.p.stop, model.out_of_plane_mask, md.material, lay.e.stop)
    if not (np.all(np.isfinite(w)) and np.isfinite(ic1) and np.isfinite(ic2)):
        raise np.linalg.LinAlgError("non-finite linearisation")
    strains = _leg_strain_values(model, eq.z)
    return Measures(w, float(ic1), float(ic2), float(icu), int(s1), int(s2), float(oop),
                    float(np.max(strains)) if strains.size else 0.0, model.strain_limit)


class MeasuredSolve(NamedTuple):
    """What :func:`measured_newton` returns.

    ``tangent``: d[z; λ]/dp at the solution, (n_z + n_c, 2) in SI (p = motor angles for the FGSP, EE x, y
    for the IGSP; :func:`~cpr_sim.energy.statics.state_tangent`), None if the solve failed or the Jacobian
    is singular; ``measures``: the :func:`measures` of the solution, None if the solve or the linearisation
    failed (``analysis_ok`` False after a successful solve).
    """

    z: np.ndarray
    lam: np.ndarray
    status: Status
    iterations: int
    tangent: np.ndarray | None
    measures: Measures | None
    analysis_ok: bool


def measured_newton(model: CprModel, problem: str, z0: np.ndarray, lam0: np.ndarray,
                    settings: SolverSettings) -> MeasuredSolve | None:
    """Newton from (z0, λ0) (the imposed parameters already set in z0), then the tangent and :func:`measures`
    at the solution, in one compiled call (:mod:`~cpr_sim.energy.kernels.node`): a flood node.

    The same iterates as :func:`~cpr_sim.energy.statics.newton` and the same measures as
    :func:`measures` of the result. None when the model has no compiled path (legs of different shapes).
    """
    stacked = model.stacked_assembly_data
    md = model.measure_data
    if stacked is None or md.curvature_tables is None:
        return None
    from .kernels.node import measured_newton_kernel

    lay = model.layout
    sc = model.scales
    param, unknown = problem_indices(model, problem)
    xs = lay.x
    (z, lam, st, it, tangent, tangent_ok, ok, w, ic1, ic2, icu, s1, s2, oop, max_strain) = measured_newton_kernel(
        model.planar, *stacked, np.zeros(3), np.ascontiguousarray(z0, dtype=float),
        np.ascontiguousarray(lam0, dtype=float), unknown, sc.z, sc.lam, sc.grad_rows, sc.con_rows, xs.start, xs.stop,
        float(settings.tol), int(settings.max_iterations), bool(settings.line_search), param, md.energy_scale,
        lay.a.start, lay.a.stop, lay.d.start, lay.d.stop, lay.p.start, lay.p.stop, model.out_of_plane_mask,
        md.material, lay.e.stop, md.curvature_tables, md.leg_starts, md.radii)
    status = Status(int(st))
    meas = None
    if status == Status.SUCCESS and ok:
        meas = Measures(w, float(ic1), float(ic2), float(icu), int(s1), int(s2), float(oop), float(max_strain),
                        model.strain_limit)
    return MeasuredSolve(z, lam, status, int(it), tangent if tangent_ok else None, meas,
                         bool(status == Status.SUCCESS and ok))
