"""Linearised stability of a settled MuJoCo state under its equality constraints.

The generated robot is a kinematic tree of hinges (rod nodes, motors, the EE
joint) closed by weld equalities (rod pieces to spacers, rod tips to the EE
bodies). At rest, with ``qvel = 0``, the generalised forces balance,

    r(q, λ) = f(q) + J(q)ᵀ λ = 0,

where ``f`` is MuJoCo's ``qfrc_smooth`` (hinge springs, gravity, applied
loads, actuators) and ``J`` the equality rows of ``efc_J`` with their forces
``λ`` (``efc_force``). The equilibrium is stable iff the reduced Hessian of
the Lagrangian is positive definite on the admissible variations:

    K_t = -∂r/∂q |_λ = ∇²V + Σ_c λ_c ∇²g_c,    K_r = Zᵀ K_t Z,    J Z = 0.

The second term is the stiffness of the constraint forces: a loaded closed
loop has it (a pendulum gets ±g/l from it alone), and dropping it — what a
Jacobian of ``qfrc_smooth`` alone gives — is the naive error
(``constraint_stiffness=False`` keeps it for comparison).

How it is computed (:func:`constrained_tangent`):

* ``λ`` is MuJoCo's own constraint force at the state (``mj_forward`` with
  ``qvel = 0``). A least-squares ``λ`` from ``Jᵀλ = -f`` is *not* usable: the
  welds of a chain's non-carrier rods are redundant in the plane (every rod of
  a chain takes the same in-plane shape, so the axial part of each span's weld
  is implied by the others) and the soft welds leave ``J`` with singular
  values ~1e-8 of the largest; least squares then turns the settling residual
  into weld forces orders of magnitude too large, and eigenvalues wrong by
  several times.
* ``Z`` is an orthonormal basis of the null space of ``J`` restricted to the
  free hinges (the motors are held by their servos and are fixed here), from
  an SVD; singular values below ``rank_tol`` times the largest count as
  redundant constraints, i.e. their directions are admissible. On the default
  robot the spectrum has a clean gap around that tolerance
  (:attr:`ConstrainedTangent.singular_gap` records it at every call).
* ``K_t Z`` by central differences of ``r`` along each column of ``Z`` (all
  coordinates are hinge angles, step ``fd_step`` rad), λ fixed:
  2·dim(Z) evaluations of MuJoCo's position and velocity stages, no
  constraint solve.
* ``K_r φ = ω² M_r φ`` with ``M_r = Zᵀ M Z``: ω² (rad²/s²) is the square of a
  free-vibration frequency of the undamped linearisation, the quantity Exudyn's
  :mod:`cpr_sim.exudyn.stability` reports; the eigenvalues of ``K_r`` itself
  (N m/rad, orthonormal ``Z``) have the same signs.
* The out-of-plane share of each mode is the share of its kinetic energy in
  the z translation and the x/y rotation of every body (plus the armature of
  hinges whose axes lie in the plane): 0 for an in-plane mode, 1 for an
  out-of-plane one at a symmetric in-plane state. It separates the in-plane
  fold (T2a) from the out-of-plane mode (TL).

What it linearises: the robot with rigid welds. MuJoCo's welds are soft
(their compliance depends on the time step and on the welded bodies' masses;
in MuJoCo 4.2 the solref time constant 2e-4 s is *not* raised to two time
steps: ``efc_KBIP`` holds 1/(2e-4 s)^2), which adds compliance where a weld carries torsion between rods: the simulated robot's
static out-of-plane compliance near TL exceeds this rigid-weld value by ~20 %
at the default 10 ms step and ~4 % at 2 ms, converging to it as the step
shrinks (``benchmarks/NOTES.md``). In-plane, where the welds carry almost no
load, the two agree to 0.1–0.3 %. The linearised crossings do not depend on
the welds' softness: TL on the sigma = -90 deg opening moves by <= 0.003 deg
from dt = 0.01 to 0.0025 s and not at all from solref (2e-4, 1) to the direct
stiffness (-1e9, -1e3) (``docs/convergence/findings.md``).

Cost: one evaluation is 2·dim(Z) evaluations of MuJoCo's position and velocity
stages plus an SVD and a dense eigenproblem; on the default robot about as
long as one simulated second of settling the full model, a tenth of a whole
settle from the assembly pose (``benchmarks/bench_mujoco_stability.py``; the
choices above are measured in ``benchmarks/NOTES.md``).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import scipy.linalg as sla

from ..parallel import one_blas_thread

__all__ = ["ConstrainedTangent", "StabilityResult", "constrained_tangent", "stability_eigenvalues",
           "robot_stability", "out_of_plane_share", "DEFAULT_FD_STEP_RAD", "DEFAULT_RANK_TOL"]

#: Central-difference step (rad: every coordinate of the generated models is a hinge angle).
DEFAULT_FD_STEP_RAD = 1e-6
#: Singular values of the constraint Jacobian below this fraction of the largest are redundant constraints.
DEFAULT_RANK_TOL = 1e-5


@dataclass(frozen=True)
class ConstrainedTangent:
    """The reduced matrices at one state (k = dimension of the admissible space).

    ``basis``: Z (nv, k), orthonormal, zero on the fixed dofs. ``stiffness``: K_r = Zᵀ K_t Z
    symmetrised (N m/rad); ``mass``: M_r = Zᵀ M Z. ``singular_gap``: (largest singular value counted
    redundant, smallest one kept), both relative to the largest (0 when none is redundant).
    ``asymmetry``: |K_r - K_rᵀ| / |K_r| before symmetrising (finite-difference noise plus any
    non-conservative load). ``residual_norm``: |Zᵀ r| at the state (N m), the unbalanced generalised
    force in the admissible directions (how well the state is settled).
    """

    stiffness: np.ndarray
    mass: np.ndarray
    basis: np.ndarray
    n_constraints: int
    n_redundant: int
    singular_gap: tuple[float, float]
    asymmetry: float
    residual_norm: float
    constraint_stiffness: bool


@dataclass(frozen=True)
class StabilityResult:
    """Stability eigenvalues at one state, ascending (the lowest ``n_modes``).

    ``omega2``: ω² (rad²/s²) of K_r φ = ω² M_r φ; ``modes``: the mode shapes in the full dof space
    (nv, n_modes), M-normalised; ``out_of_plane_share``: per mode, in [0, 1];
    ``stiffness_eigenvalues``: eigenvalues of K_r (N m/rad, orthonormal Z, same signs). The lowest
    in-plane and out-of-plane ω² are taken over all modes, not only the ``n_modes`` kept.
    """

    omega2: np.ndarray
    modes: np.ndarray
    out_of_plane_share: np.ndarray
    stiffness_eigenvalues: np.ndarray
    lowest_in_plane: float
    lowest_out_of_plane: float
    n_free: int
    n_redundant: int
    singular_gap: tuple[float, float]
    asymmetry: float
    residual_norm: float
    elapsed_s: float
    out_of_plane_fraction: float = 0.5

    @property
    def lowest(self) -> float:
        return float(self.omega2[0])

    @property
    def stable(self) -> bool:
        return bool(self.omega2[0] > 0)


class _Residual:
    """r(q) = qfrc_smooth(q) + J(q)ᵀ λ at qvel = 0 on a private copy of the caller's data."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.m = model
        self.d = copy.copy(data)          # loads (ctrl, xfrc_applied, qfrc_applied) come with it
        self.d.qvel[:] = 0.0
        self.q0 = data.qpos.copy()
        self._jt = np.zeros(model.nv)
        self._dq = np.zeros(model.nq)
        # body forces are mapped to dofs only inside mj_fwdAcceleration (mj_xfrcAccumulate is not exposed)
        self._stages = not np.any(self.d.xfrc_applied)

    def smooth(self, qpos: np.ndarray) -> np.ndarray:
        """qfrc_smooth at ``qpos`` (qvel = 0) and the constraint Jacobian there (for :meth:`jac_t`).

        Without body forces (``xfrc_applied``) only the stages these two depend on run: kinematics,
        tendons, transmissions and the constraint rows, the velocity stage (bias = gravity at rest,
        passive springs) and the actuators, and qfrc_smooth is summed as mj_fwdAcceleration sums it.
        Left out: the mass matrix and its factorisation, collision, the constraint projection
        J M⁻¹ Jᵀ and M⁻¹ qfrc_smooth, which mj_fwdPosition / mj_fwdAcceleration also compute (more than
        half the cost at n_b = 32: 2.8 -> 1.2 ms; the result is bit-identical, tests/mujoco/test_stability.py)."""
        m, d = self.m, self.d
        d.qpos[:] = qpos
        if not self._stages:
            mujoco.mj_fwdPosition(m, d)
            mujoco.mj_fwdVelocity(m, d)
            mujoco.mj_fwdActuation(m, d)
            mujoco.mj_fwdAcceleration(m, d)
            return d.qfrc_smooth.copy()
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_flex(m, d)
        mujoco.mj_tendon(m, d)
        mujoco.mj_makeConstraint(m, d)
        mujoco.mj_transmission(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mj_fwdActuation(m, d)
        out = d.qfrc_passive - d.qfrc_bias
        out += d.qfrc_applied
        out += d.qfrc_actuator
        return out

    def jac_t(self, lam: np.ndarray) -> np.ndarray:
        mujoco.mj_mulJacTVec(self.m, self.d, self._jt, lam)
        return self._jt.copy()

    def displaced(self, direction: np.ndarray, h: float) -> np.ndarray:
        self._dq[:] = self.q0
        mujoco.mj_integratePos(self.m, self._dq, direction, h)
        return self._dq.copy()


def _base_state(res: _Residual) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(λ, dense J, dense M) at the state; λ from MuJoCo's constraint solve with qvel = 0."""
    m, d = res.m, res.d
    d.qpos[:] = res.q0
    mujoco.mj_forward(m, d)
    bad = np.nonzero(d.efc_type != mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
    if bad.size:
        raise ValueError(f"constrained_tangent: {bad.size} active constraint rows are not equalities "
                         "(contacts or limits); only equality-constrained states are supported")
    lam = d.efc_force.copy()
    jac = np.zeros((d.nefc, m.nv))
    if d.nefc:
        if mujoco.mj_isSparse(m):
            mujoco.mju_sparse2dense(jac, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
        else:
            jac[:] = d.efc_J.reshape(d.nefc, m.nv)
    mass = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, mass)
    return lam, jac, mass


def _null_space(jac: np.ndarray, rank_tol: float) -> tuple[np.ndarray, int, tuple[float, float]]:
    """Orthonormal null-space basis of ``jac`` (columns), the number of redundant rows and the gap."""
    n = jac.shape[1]
    if jac.shape[0] == 0:
        return np.eye(n), 0, (0.0, 0.0)
    _, s, vt = np.linalg.svd(jac, full_matrices=True)
    top = float(s[0]) if s.size and s[0] > 0 else 1.0
    rank = int(np.sum(s > rank_tol * top))
    dropped = float(s[rank] / top) if rank < s.size else 0.0
    kept = float(s[rank - 1] / top) if rank else 0.0
    return vt[rank:].T, jac.shape[0] - rank, (dropped, kept)


def constrained_tangent(model: mujoco.MjModel, data: mujoco.MjData, *, fixed_dofs: Sequence[int] = (),
                        fd_step: float = DEFAULT_FD_STEP_RAD, rank_tol: float = DEFAULT_RANK_TOL,
                        constraint_stiffness: bool = True) -> ConstrainedTangent:
    """K_r and M_r of the state in ``data`` (``qpos`` and loads; ``qvel`` is taken as zero).

    ``fixed_dofs``: dof indices held fixed (the motors of the robot). ``data`` is not modified.
    ``constraint_stiffness=False`` drops Σ λ ∇²g (the naive tangent; for comparison only).
    See the module docstring for the method.
    """
    if not (np.isfinite(fd_step) and fd_step > 0):
        raise ValueError(f"constrained_tangent: fd_step must be finite and > 0, got {fd_step!r}")
    if not (0 < rank_tol < 1):
        raise ValueError(f"constrained_tangent: rank_tol must lie in (0, 1), got {rank_tol!r}")
    res = _Residual(model, data)
    lam, jac, mass = _base_state(res)
    nv = model.nv
    free = np.setdiff1d(np.arange(nv), np.asarray(fixed_dofs, dtype=int))
    zf, n_red, gap = _null_space(jac[:, free], rank_tol)
    z = np.zeros((nv, zf.shape[1]))
    z[free] = zf
    lam_used = lam if constraint_stiffness else np.zeros_like(lam)
    r0 = res.smooth(res.q0) + res.jac_t(lam)
    kz = np.zeros((nv, z.shape[1]))
    for j in range(z.shape[1]):
        rp = res.smooth(res.displaced(z[:, j], fd_step)) + res.jac_t(lam_used)
        rm = res.smooth(res.displaced(z[:, j], -fd_step)) + res.jac_t(lam_used)
        kz[:, j] = -(rp - rm) / (2.0 * fd_step)
    kr = z.T @ kz
    asym = float(np.linalg.norm(kr - kr.T) / max(float(np.linalg.norm(kr)), 1e-300))
    mr = z.T @ mass @ z
    return ConstrainedTangent(stiffness=0.5 * (kr + kr.T), mass=0.5 * (mr + mr.T), basis=z,
                              n_constraints=int(jac.shape[0]), n_redundant=n_red, singular_gap=gap,
                              asymmetry=asym, residual_norm=float(np.linalg.norm(z.T @ r0)),
                              constraint_stiffness=constraint_stiffness)


def out_of_plane_share(model: mujoco.MjModel, data: mujoco.MjData, modes: np.ndarray) -> np.ndarray:
    """Share of each mode's kinetic energy out of the x-y plane: z translation, x/y rotation.

    ``modes``: (nv, k) velocity shapes at the configuration ``data.qpos``. Per body: ½ m v_z² of its
    centre of mass and ½ ω⊥ᵀ I ω⊥ with ω⊥ = (ω_x, ω_y, 0) in world axes; per hinge armature:
    ½ a φ² times the in-plane part of its axis (x² + y²). ``data`` is not modified.
    """
    m = model
    d = copy.copy(data)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    modes = np.atleast_2d(np.asarray(modes, dtype=float).T).T
    rot_i = d.ximat.reshape(-1, 3, 3)
    inertia = np.einsum("bij,bj,bkj->bik", rot_i, m.body_inertia, rot_i)      # world-frame inertia
    arm_axis = np.zeros(m.nv)
    hinge = m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    arm_axis[m.jnt_dofadr[hinge]] = np.sum(d.xaxis[hinge, :2] ** 2, axis=1)
    offset = d.xipos - d.subtree_com[m.body_rootid]
    shares = np.zeros(modes.shape[1])
    for k in range(modes.shape[1]):
        d.qvel[:] = modes[:, k]
        mujoco.mj_comVel(m, d)
        w, v = d.cvel[:, :3], d.cvel[:, 3:] + np.cross(d.cvel[:, :3], offset)
        rot_all = np.einsum("bi,bij,bj->b", w, inertia, w)
        w_perp = w.copy()
        w_perp[:, 2] = 0.0
        rot_out = np.einsum("bi,bij,bj->b", w_perp, inertia, w_perp)
        arm = m.dof_armature * modes[:, k] ** 2
        total = np.sum(m.body_mass * np.sum(v * v, axis=1) + rot_all) + np.sum(arm)
        out = np.sum(m.body_mass * v[:, 2] ** 2 + rot_out) + np.sum(arm * arm_axis)
        shares[k] = out / total if total > 0 else np.nan
    return shares


def stability_eigenvalues(model: mujoco.MjModel, data: mujoco.MjData, *, fixed_dofs: Sequence[int] = (),
                          n_modes: int = 12, out_of_plane_fraction: float = 0.5,
                          tangent: ConstrainedTangent | None = None, fd_step: float = DEFAULT_FD_STEP_RAD,
                          rank_tol: float = DEFAULT_RANK_TOL, constraint_stiffness: bool = True) -> StabilityResult:
    """The lowest stability eigenvalues ω² of the state in ``data`` and their modes (module docstring).

    A mode whose out-of-plane share is at least ``out_of_plane_fraction`` counts as out of plane.
    ``tangent``: reuse matrices from :func:`constrained_tangent` at the same state.
    """
    t0 = time.perf_counter()
    with one_blas_thread():   # small dense matrices: BLAS threads only contend (benchmarks/NOTES.md)
        tg = tangent or constrained_tangent(model, data, fixed_dofs=fixed_dofs, fd_step=fd_step, rank_tol=rank_tol,
                                            constraint_stiffness=constraint_stiffness)
        k_free = tg.stiffness.shape[0]
        if k_free == 0:
            raise ValueError("stability_eigenvalues: the state has no admissible variation (every dof fixed)")
        w2, phi = sla.eigh(tg.stiffness, tg.mass)
        ks = np.linalg.eigvalsh(tg.stiffness)
    full = tg.basis @ phi
    share = out_of_plane_share(model, data, full)
    is_out = share >= out_of_plane_fraction
    keep = min(int(n_modes), k_free)
    return StabilityResult(
        omega2=w2[:keep], modes=full[:, :keep], out_of_plane_share=share[:keep],
        stiffness_eigenvalues=ks,
        lowest_in_plane=float(w2[~is_out][0]) if np.any(~is_out) else float("nan"),
        lowest_out_of_plane=float(w2[is_out][0]) if np.any(is_out) else float("nan"),
        n_free=k_free, n_redundant=tg.n_redundant, singular_gap=tg.singular_gap, asymmetry=tg.asymmetry,
        residual_norm=tg.residual_norm, elapsed_s=time.perf_counter() - t0,
        out_of_plane_fraction=out_of_plane_fraction)


def robot_stability(mr, data: mujoco.MjData, **kwargs) -> StabilityResult:
    """:func:`stability_eigenvalues` of the generated robot ``mr`` (a :class:`~cpr_sim.mujoco.MujocoModel`)
    at the state in ``data``, its motors held fixed (position-controlled clamps)."""
    return stability_eigenvalues(mr.model, data, fixed_dofs=tuple(int(i) for i in mr.motor_dof), **kwargs)
