"""Total potential energy, closure constraints and their exact derivatives for a :class:`CprModel`.

For ``z = [q_a, x]`` (see :mod:`cpr_sim.energy.robot`) and multipliers λ:

    V(z)   = Σ_legs [ ½ q_eᵀ K q_e − ρA gᵀ ∫p ds − Σ_k m_k gᵀ p(s_k) ] − m gᵀ p_G − f_pᵀ p_p
    Φ(z)   = leg-tip attachment points meet the platform, plus orientation rows
    L(z,λ) = V + λᵀ Φ

The elastic term carries the physical ½ (the paper's Eq. 3 omits it). Each
leg's attachment point is a = p_tip + R_tip d (d the rigid tip part); the
platform point is b = p_p + R_p r; m_k are a leg's point masses (spacers)
at arc lengths s_k. Position rows are a − b. Orientation rows
use M = R_pᵀ R_tip:

* spatial clamp: vee(skew(M)) = ½ (M₃₂ − M₂₃, M₁₃ − M₃₁, M₂₁ − M₁₂) — zero at
  M = I, a regular constraint there;
* spatial revolute about z: M₁₃ = M₂₃ = 0 (tip e₃ ⟂ platform x and y);
* planar clamp: the relative angle atan2(M₂₁, M₁₁) (exactly linear in z).

All derivatives come from the exact first and second derivatives of the rod
kinematics (:func:`~cpr_sim.energy.rod.evaluate_kinematics`) and of R_p; no
finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .kernels.assembly import leg_kernel, platform_kernel
from .robot import CprModel
from .rod import RodKinematics, evaluate_kinematics, interior_breaks, planar_tables, point_nodes, spatial_tables

__all__ = ["Evaluation", "evaluate", "evaluate_reference", "platform_rotation", "platform_pose", "platform_position",
           "assembly_state", "build_assembly_data", "build_stacked_assembly_data",
           "StackedAssemblyData"]


def _hat(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


_EX, _EY, _EZ = np.eye(3)
_HX, _HY, _HZ = _hat(_EX), _hat(_EY), _hat(_EZ)


def _rot(axis_hat: np.ndarray, angle: float) -> np.ndarray:
    return np.eye(3) + math.sin(angle) * axis_hat + (1.0 - math.cos(angle)) * axis_hat @ axis_hat


def platform_rotation(angles: np.ndarray, planar: bool):
    """R_p and its first/second derivatives w.r.t. the pose angles.

    planar: angles = (φ,), R = Rz(φ); spatial: (φ, β, γ), R = Rz(φ) Ry(β) Rx(γ).
    Returns R (3,3), dR (3,3,k), ddR (3,3,k,k).
    """
    hats = (_HZ,) if planar else (_HZ, _HY, _HX)
    facs = [_rot(h, a) for h, a in zip(hats, angles)]
    d1 = [h @ f for h, f in zip(hats, facs)]
    d2 = [h @ h @ f for h, f in zip(hats, facs)]
    k = len(facs)

    def prod(mats):
        out = mats[0]
        for m in mats[1:]:
            out = out @ m
        return out

    R = prod(facs)
    dR = np.zeros((3, 3, k))
    ddR = np.zeros((3, 3, k, k))
    for a in range(k):
        dR[:, :, a] = prod([d1[i] if i == a else facs[i] for i in range(k)])
        for b in range(k):
            if a == b:
                ddR[:, :, a, a] = prod([d2[i] if i == a else facs[i] for i in range(k)])
            else:
                ddR[:, :, a, b] = prod([d1[i] if i in (a, b) else facs[i] for i in range(k)])
    return R, dR, ddR


def platform_position(model: CprModel, z: np.ndarray) -> np.ndarray:
    """Platform origin p_p (3,) at ``z`` (the first pose coordinates; z = 0 for a planar model)."""
    idx = model.layout.pose_index
    if model.planar:
        return np.array([z[idx[0]], z[idx[1]], 0.0])
    return np.array([z[idx[0]], z[idx[1]], z[idx[2]]])


def platform_pose(model: CprModel, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(platform origin p_p (3,), R_p (3,3)) at ``z``."""
    pose = np.asarray(z)[list(model.layout.pose_index)]
    if model.planar:
        p = np.array([pose[0], pose[1], 0.0])
        R, _, _ = platform_rotation(pose[2:3], True)
    else:
        p = pose[:3].copy()
        R, _, _ = platform_rotation(pose[3:6], False)
    return p, R


@dataclass
class Evaluation:
    """Energy, constraints and derivatives at one ``(z, λ)``; all SI, shapes in ``z``-space.

    ``hessian`` is ∂²L/∂z² = ∂²V/∂z² + Σ λ_i ∂²Φ_i/∂z² (only with order 2).
    ``platform_force_jacobian`` is W_z = ∂(∇_z L)/∂f_p, shape (n_z, 3).
    """

    energy: float
    gradient: np.ndarray          # ∇_z V, (n_z,)
    constraints: np.ndarray       # Φ, (n_c,)
    constraint_jacobian: np.ndarray   # ∂Φ/∂z, (n_c, n_z)
    hessian: np.ndarray | None    # ∂²L/∂z², (n_z, n_z)
    platform_force_jacobian: np.ndarray  # (n_z, 3)
    kinematics: tuple[RodKinematics, ...]


def _leg_local_indices(model: CprModel, j: int) -> np.ndarray:
    lay = model.layout
    sl = lay.leg_slices[j]
    return np.r_[np.arange(sl.start, sl.stop), model.legs[j].motor, np.asarray(lay.pose_index)]


def evaluate_reference(model: CprModel, z: np.ndarray, lam: np.ndarray | None = None, *, order: int = 2,
                       platform_force_n: np.ndarray | None = None) -> Evaluation:
    """Plain-numpy implementation of :func:`evaluate` (readable reference; tests compare the two)."""
    lay = model.layout
    z = np.asarray(z, dtype=float)
    if z.shape != (lay.n_z,):
        raise ValueError(f"z must have {lay.n_z} entries for {model.name}, got {z.shape}")
    n_z, n_c = lay.n_z, lay.n_constraints
    planar = model.planar
    if lam is None:
        lam = np.zeros(n_c)
    lam = np.asarray(lam, dtype=float)
    grad = np.zeros(n_z)
    H = np.zeros((n_z, n_z)) if order >= 2 else None
    phi = np.zeros(n_c)
    dphi = np.zeros((n_c, n_z))
    g = np.asarray(model.gravity_m_per_s2, dtype=float)
    if planar:
        g = g * np.array([1.0, 1.0, 0.0])

    # ---- platform pose and its derivatives (local pose coordinates)
    pidx = np.asarray(lay.pose_index)
    pose = z[pidx]
    n_pose = model.n_pose
    n_pos = 2 if planar else 3
    ang = pose[n_pos:]
    Rp, dRp_a, ddRp_a = platform_rotation(ang, planar)
    n_ang = ang.size
    # embed the angle derivatives into pose-space tensors (3,3,n_pose[,n_pose])
    dRp = np.zeros((3, 3, n_pose))
    dRp[:, :, n_pos:] = dRp_a
    ddRp = np.zeros((3, 3, n_pose, n_pose))
    ddRp[:, :, n_pos:, n_pos:] = ddRp_a
    pp = np.zeros(3)
    pp[:n_pos] = pose[:n_pos]
    dpp = np.zeros((3, n_pose))
    dpp[np.arange(n_pos), np.arange(n_pos)] = 1.0

    # ---- platform energy: −m gᵀ (p_p + R_p c) − f_pᵀ p_p
    m = model.platform.mass_kg
    c = np.asarray(model.platform.com_m, dtype=float)
    fp = np.zeros(3) if platform_force_n is None else np.asarray(platform_force_n, dtype=float)
    if planar:
        fp = fp * np.array([1.0, 1.0, 0.0])
    pG = pp + Rp @ c
    dpG = dpp + np.einsum("ijk,j->ik", dRp, c)
    energy = -m * float(g @ pG) - float(fp @ pp)
    grad[pidx] += -m * (g @ dpG) - fp @ dpp
    if H is not None:
        ddpG = np.einsum("ijkl,j->ikl", ddRp, c)
        H[np.ix_(pidx, pidx)] += -m * np.einsum("i,ikl->kl", g, ddpG)
    Wz = np.zeros((n_z, 3))
    Wz[pidx, :] = -dpp.T  # ∂(∇_z V)/∂f_p = −(∂p_p/∂z)ᵀ

    kins = []
    for j, leg in enumerate(model.legs):
        rod = leg.rod
        sl = lay.leg_slices[j]
        q = z[sl]
        qa = z[leg.motor]
        kin = evaluate_kinematics(rod, q, qa, leg.clamp_position_m, None, order=max(order, 1),
                                  points=leg.point_arclengths)
        kins.append(kin)
        idx = _leg_local_indices(model, j)
        nv = rod.n_variables        # q_e + q_a
        nw = nv + n_pose
        # -- leg energy: elastic + distributed gravity (over v = [q_e, q_a])
        d = rod.elastic_diagonal()
        energy += 0.5 * float(d @ (q * q))
        grad[sl] += d * q
        if H is not None:
            H[sl, sl] += np.diag(d)
        rho = rod.linear_density_kg_per_m
        if rho > 0.0:
            gg = -rho * g
            energy += float(gg @ kin.position_integral)
            grad[idx[:nv]] += gg @ kin.d_position_integral
            if H is not None:
                H[np.ix_(idx[:nv], idx[:nv])] += np.einsum("i,ikl->kl", gg, kin.dd_position_integral)
        if leg.point_masses:  # point masses: −Σ m_k gᵀ p(s_k)
            fk = np.array([m for _, m in leg.point_masses])[:, None] * g[None, :]  # (K, 3)
            energy -= float(np.einsum("ki,ki->", fk, kin.point_positions))
            grad[idx[:nv]] -= np.einsum("ki,kil->l", fk, kin.d_point_positions)
            if H is not None:
                H[np.ix_(idx[:nv], idx[:nv])] -= np.einsum("ki,kilm->lm", fk, kin.dd_point_positions)

        # -- constraints of this leg over w = [v, pose]
        Rt = kin.tip_rotation
        dvec = np.asarray(leg.tip_offset_m)
        r = np.asarray(leg.attachment_m)
        dRt = np.einsum("kij,jl->ilk", _hat_stack(kin.tip_twist), Rt)  # ∂R_tip/∂v_k = hat(w_k) R_tip, (3,3,nv)
        a = kin.tip_position + Rt @ dvec
        da = kin.d_tip_position + np.einsum("ijk,j->ik", dRt, dvec)
        b = pp + Rp @ r
        db = dpp + np.einsum("ijk,j->ik", dRp, r)
        rows: list[tuple[float, np.ndarray, np.ndarray | None]] = []
        pos_val = a - b
        pos_grad = np.zeros((3, nw))
        pos_grad[:, :nv] = da
        pos_grad[:, nv:] = -db
        if order >= 2:
            pos_hess = np.zeros((3, nw, nw))
            pos_hess[:, :nv, :nv] = kin.dd_tip_position + np.einsum("ijkl,j->ikl", kin.dd_tip_rotation, dvec)
            pos_hess[:, nv:, nv:] = -np.einsum("ijkl,j->ikl", ddRp, r)
        for i in range(n_pos):
            rows.append((pos_val[i], pos_grad[i], pos_hess[i] if order >= 2 else None))

        if planar:
            if leg.joint == "clamped":
                M = Rp.T @ Rt
                val = math.atan2(M[1, 0], M[0, 0])
                gr = np.zeros(nw)
                gr[:nv] = kin.tip_twist[2]
                gr[nv + 2] = -1.0
                rows.append((val, gr, np.zeros((nw, nw)) if order >= 2 else None))
        else:
            M = Rp.T @ Rt
            dM = np.zeros((3, 3, nw))
            dM[:, :, :nv] = np.einsum("ji,jkl->ikl", Rp, dRt)
            dM[:, :, nv:] = np.einsum("jik,jl->ilk", dRp, Rt)
            if order >= 2:
                ddM = np.zeros((3, 3, nw, nw))
                ddM[:, :, :nv, :nv] = np.einsum("ji,jkab->ikab", Rp, kin.dd_tip_rotation)
                ddM[:, :, nv:, nv:] = np.einsum("jiab,jk->ikab", ddRp, Rt)
                mixed = np.einsum("jib,jka->ikab", dRp, dRt)  # (3,3,nv,n_pose)
                ddM[:, :, :nv, nv:] = mixed
                ddM[:, :, nv:, :nv] = mixed.transpose(0, 1, 3, 2)
            if leg.joint == "clamped":
                combos = (((2, 1), (1, 2)), ((0, 2), (2, 0)), ((1, 0), (0, 1)))
                for (p1, p2) in combos:
                    val = 0.5 * (M[p1] - M[p2])
                    gr = 0.5 * (dM[p1[0], p1[1]] - dM[p2[0], p2[1]])
                    hs = 0.5 * (ddM[p1[0], p1[1]] - ddM[p2[0], p2[1]]) if order >= 2 else None
                    rows.append((val, gr, hs))
            else:
                for (i0, j0) in ((0, 2), (1, 2)):
                    rows.append((M[i0, j0], dM[i0, j0], ddM[i0, j0] if order >= 2 else None))

        cs = lay.constraint_slices[j]
        assert len(rows) == cs.stop - cs.start, (len(rows), cs)
        for k, (val, gr, hs) in enumerate(rows):
            ci = cs.start + k
            phi[ci] = val
            dphi[ci, idx] += gr
            if H is not None and lam[ci] != 0.0:
                H[np.ix_(idx, idx)] += lam[ci] * hs
    if H is not None:
        H = 0.5 * (H + H.T)
    return Evaluation(energy, grad, phi, dphi, H, Wz, tuple(kins))


class _LegData(NamedTuple):
    idx: np.ndarray
    row0: int
    clamped: bool
    pc: np.ndarray
    d: np.ndarray
    r: np.ndarray
    kdiag: np.ndarray
    rho_g: np.ndarray
    tables: tuple
    length: float
    snap: np.ndarray
    snap_f: np.ndarray


_DUMMY2 = np.zeros((1, 1))
_DUMMY1 = np.zeros(1)
_DUMMY4 = np.zeros((1, 3, 2, 1))
_DUMMY_SH = np.zeros((2, 1))


def build_assembly_data(model: CprModel):
    """The kernels' per-leg inputs of ``model``: (legs, gravity, platform pose indices, platform CoM).

    Built once per model by :attr:`CprModel.assembly_data <cpr_sim.energy.robot.CprModel.assembly_data>`.
    """
    lay = model.layout
    g = np.asarray(model.gravity_m_per_s2, dtype=float)
    if model.planar:
        g = g * np.array([1.0, 1.0, 0.0])
    legs = []
    for j, leg in enumerate(model.legs):
        rod = leg.rod
        masses = sorted(leg.point_masses)
        pts = tuple(s for s, _ in masses)
        breaks = interior_breaks(rod, pts)
        if rod.planar:
            *pt, ends = planar_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes, breaks)
            tables = (*pt, _DUMMY4, _DUMMY1, _DUMMY_SH)
            last = pt[1].shape[0] - 1
        else:
            phi, frac, hs, s0, ends = spatial_tables(rod.length_m, rod.modes, rod.steps, rod.normalised_modes, breaks)
            tables = (_DUMMY2, _DUMMY1, _DUMMY1, _DUMMY1, phi, frac, np.ascontiguousarray(np.stack([hs, s0])))
            last = hs.shape[0] - 1
        snap = point_nodes(rod.length_m, pts, breaks, ends, last)
        snap_f = np.array([m * g for _, m in masses], dtype=float).reshape(-1, 3)
        legs.append(_LegData(_leg_local_indices(model, j).astype(np.int64), lay.constraint_slices[j].start,
                             leg.joint == "clamped", np.asarray(leg.clamp_position_m, float),
                             np.asarray(leg.tip_offset_m, float), np.asarray(leg.attachment_m, float),
                             np.ascontiguousarray(rod.elastic_diagonal(), dtype=float),
                             -rod.linear_density_kg_per_m * g, tables, rod.length_m, snap, snap_f))
    return (tuple(legs), g, np.asarray(lay.pose_index, dtype=np.int64),
            np.asarray(model.platform.com_m, dtype=float))


class StackedAssemblyData(NamedTuple):
    """Every leg's kernel inputs stacked along a leading leg axis: the model arguments of
    :func:`~cpr_sim.energy.kernels.newton.newton_kernel`, in its order."""

    idx: np.ndarray
    row0: np.ndarray
    clamped: np.ndarray
    pc: np.ndarray
    d: np.ndarray
    r: np.ndarray
    kdiag: np.ndarray
    rho_g: np.ndarray
    pt0: np.ndarray
    pt1: np.ndarray
    pt2: np.ndarray
    pt3: np.ndarray
    st0: np.ndarray
    st1: np.ndarray
    sh: np.ndarray
    length: np.ndarray
    snap: np.ndarray
    snap_f: np.ndarray
    pidx: np.ndarray
    mass: float
    com: np.ndarray
    g: np.ndarray


def build_stacked_assembly_data(model: CprModel) -> StackedAssemblyData | None:
    """The per-leg data of :func:`build_assembly_data` stacked along a leading leg axis.

    None when the legs' index vectors or tables differ in shape (then only the
    per-leg Python dispatch of :func:`evaluate` applies). Built once per model
    by :attr:`CprModel.stacked_assembly_data <cpr_sim.energy.robot.CprModel.stacked_assembly_data>`.
    """
    legs, g, pidx, com = model.assembly_data
    data = None
    first = legs[0] if legs else None
    homogeneous = first is not None and all(
        leg.idx.shape == first.idx.shape and leg.kdiag.shape == first.kdiag.shape
        and all(np.shape(a) == np.shape(b) for a, b in zip(leg.tables, first.tables))
        and leg.snap.shape == first.snap.shape
        for leg in legs)
    if homogeneous:
        def stack(values, dtype=float):
            return np.ascontiguousarray(np.stack([np.asarray(v, dtype=dtype) for v in values]))

        tabs = tuple(stack([leg.tables[k] for leg in legs]) for k in range(7))
        data = StackedAssemblyData(stack([leg.idx for leg in legs], np.int64), stack([leg.row0 for leg in legs], np.int64),
                stack([leg.clamped for leg in legs], np.bool_), stack([leg.pc for leg in legs]),
                stack([leg.d for leg in legs]), stack([leg.r for leg in legs]),
                stack([leg.kdiag for leg in legs]), stack([leg.rho_g for leg in legs]),
                *tabs, stack([leg.length for leg in legs]),
                stack([leg.snap for leg in legs], np.int64),
                stack([leg.snap_f for leg in legs]).reshape(len(legs), -1, 3),
                pidx, float(model.platform.mass_kg), com, g)
    return data


def evaluate(model: CprModel, z: np.ndarray, lam: np.ndarray | None = None, *, order: int = 2,
             platform_force_n: np.ndarray | None = None) -> Evaluation:
    """Energy, closure constraints and exact derivatives at ``z`` (and ``λ`` for the Hessian).

    Compiled implementation (:mod:`.assembly_kernels`); same results as
    :func:`evaluate_reference`. ``kinematics`` of the result is empty here
    (use :func:`~cpr_sim.energy.rod.evaluate_kinematics` for a leg's details).
    """
    lay = model.layout
    z = np.ascontiguousarray(z, dtype=float)
    if z.shape != (lay.n_z,):
        raise ValueError(f"z must have {lay.n_z} entries for {model.name}, got {z.shape}")
    n_z, n_c = lay.n_z, lay.n_constraints
    lam = np.zeros(n_c) if lam is None else np.ascontiguousarray(lam, dtype=float)
    legs, g, pidx, com = model.assembly_data
    fp = np.zeros(3) if platform_force_n is None else np.asarray(platform_force_n, dtype=float).copy()
    if model.planar:
        fp[2] = 0.0
    grad = np.zeros(n_z)
    H = np.zeros((n_z, n_z))
    phi = np.zeros(n_c)
    dphi = np.zeros((n_c, n_z))
    Wz = np.zeros((n_z, 3))
    energy, pp, dpp, Rp, dRp, ddRp = platform_kernel(z[pidx], model.planar, model.platform.mass_kg, com, g, fp,
                                                     pidx, grad, H, Wz, order)
    for leg in legs:
        t = leg.tables
        e, _, _ = leg_kernel(model.planar, order, z, lam, leg.idx, leg.row0, leg.clamped, leg.pc, leg.d, leg.r,
                             leg.kdiag, leg.rho_g, t[0], t[1], t[2], t[3], t[4], t[5], t[6], leg.length,
                             leg.snap, leg.snap_f, pp, dpp, Rp, dRp, ddRp, grad, H, phi, dphi)
        energy += e
    if order >= 2:
        H = 0.5 * (H + H.T)
    return Evaluation(energy, grad, phi, dphi, H if order >= 2 else None, Wz, ())


def _hat_stack(w: np.ndarray) -> np.ndarray:
    """hat() of each column of ``w`` (3, n): out[k] = hat(w[:, k]), shape (n, 3, 3)."""
    n = w.shape[1]
    out = np.zeros((n, 3, 3))
    out[:, 0, 1], out[:, 0, 2] = -w[2], w[1]
    out[:, 1, 0], out[:, 1, 2] = w[2], -w[0]
    out[:, 2, 0], out[:, 2, 1] = -w[1], w[0]
    return out


def assembly_state(model: CprModel, angle_rad: float = -math.pi / 2) -> np.ndarray:
    """``z`` of the unstressed assembly pose: every motor at ``angle_rad``, every leg straight.

    With the default −90° all legs hang along gravity, which is an exact
    equilibrium (the distributed and EE weights load the legs axially).
    Requires every leg to reach the same platform point when straight (true
    for the RFRFR robot); raises otherwise.
    """
    lay = model.layout
    z = np.zeros(lay.n_z)
    z[: model.n_motors] = angle_rad
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    points = []
    for leg in model.legs:
        p_tip = Rz @ (np.asarray(leg.clamp_position_m) + np.array([leg.rod.length_m, 0.0, 0.0]))
        a = p_tip + Rz @ np.asarray(leg.tip_offset_m)
        points.append(a - Rz @ np.asarray(leg.attachment_m))
    points = np.array(points)
    if np.max(np.abs(points - points[0])) > 1e-12:
        raise ValueError("assembly_state: the straight legs do not meet at one platform pose; "
                         "give an initial configuration instead")
    pidx = lay.pose_index
    z[pidx[0]], z[pidx[1]] = points[0][0], points[0][1]
    if model.planar:
        z[pidx[2]] = angle_rad
    else:
        z[pidx[2]] = points[0][2]
        z[pidx[3]] = angle_rad
    return z
