"""Analytic tangent of the static equations of an Exudyn system: no finite differences.

At a state (q, λ) Exudyn's static residual is r(q, λ) = f(q) + C_q(q)ᵀλ
(f: loads minus the items' internal forces, ``ComputeODE2RHS``; C_qᵀλ: the
constraints' reaction forces, ``ComputeItem(..., ReactionForces)``). The
tangent stiffness at fixed λ is

    K_t = -∂r/∂q = Σ_items ∂(ODE2LHS)/∂q - ∂(loads)/∂q - ∂(C_qᵀλ)/∂q,

assembled here item by item from what Exudyn computes analytically
(``mbs.ComputeItem``, Exudyn >= 1.13.6):

* beams and connectors: ``JacobianODE2`` (the analytic Jacobian the solver
  uses); rigid bodies and mass points contribute nothing at rest;
* loads: a force or torque vector on a marker adds
  ``JacobianTTimesVectorDerivative`` of its marker; mass-proportional loads
  on rigid bodies and beams are constant;
* the constraint-force stiffness ∂(C_qᵀλ)/∂q, which Exudyn's own Newton
  Jacobian leaves out (cpr_sim.exudyn.stability): for an
  ``ObjectJointGeneric`` with its three positions constrained, C_qᵀλ =
  J_p1ᵀλ_p - J_p0ᵀλ_p + (J_r0 - J_r1)ᵀτ with τ = Σ_k λ_k a_k × b_k over its
  rotation equations g_k = a_k · b_k (a_k a column of marker 0's rotation,
  b_k of marker 1's). With δa = δθ₀ × a, δb = δθ₁ × b its derivative is the
  markers' ``JacobianTTimesVectorDerivative`` with the vectors [∓λ_p, ±τ]
  plus (J_r0 - J_r1)ᵀ (P₀ J_r0 + P₁ J_r1), P₀ = Σ λ_k (a_k b_kᵀ - (a_k·b_k) I),
  P₁ = Σ λ_k ((a_k·b_k) I - b_k a_kᵀ). Coordinate constraints are linear.

Closed forms. Where the nodes are ``NodeRigidBodyRxyz``, the ComputeItem calls
per joint (orientation, rotation Jacobian, Jacobian derivative), the
JointGeneric constraint Jacobians and the mass matrices of
``BeamGeometricallyExact3D`` and ``RigidBody`` objects are replaced by numpy
expressions over all items of a group at once (:mod:`.rxyz`: Exudyn's
conventions as measured against ComputeItem).

A closed form replaces a group of items (a joint group's blocks, its C_q rows,
the beams' or the rigid bodies' masses) only if, when the plan is built, it
equals ComputeItem for every item of the group to 1e-12 of each block's
largest entry (mass entries: of √(M_ii M_jj)) at the current state and at a
perturbed, out-of-plane one; otherwise the group keeps ComputeItem.
``TangentPlan.closed_forms = False`` takes the ComputeItem path throughout.

Items outside this list (other joints, user functions, Euler-parameter nodes,
body-fixed loads) make :func:`tangent_plan` return a plan whose ``reason`` says
why: the caller then uses finite differences. The result equals central
differences of the residual to their own accuracy (7e-11 of the largest entry
on the default robot, tests/exudyn/test_tangent.py).

The per-system data (item lists, the sparsity pattern and where each item's
block lands in it, the closed forms' parameters and node reference coordinates)
is built once and kept in ``mbs.sys``, keyed by the system's sizes and item counts.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sps

from . import rxyz as rx
from .lib import exudyn_module

__all__ = ["TangentPlan", "tangent_plan", "analytic_stiffness", "constraint_force_stiffness", "sparse_mass",
           "constraint_jacobian", "constraint_jacobian_blocks", "loads_are_constant"]

_SYS_KEY = "cpr_sim.tangent_plan"

#: Bodies whose internal forces vanish at rest (no stiffness of their own).
_RIGID_TYPES = ("RigidBody", "RigidBody2D", "MassPoint", "MassPoint2D", "Ground", "PointGround")

#: Bodies whose mass-proportional load does not depend on the coordinates.
_CONSTANT_MASS_LOAD_BODIES = ("RigidBody", "RigidBody2D", "MassPoint", "MassPoint2D", "BeamGeometricallyExact3D",
                              "BeamGeometricallyExact2D")


class _Assembler:
    """Sum of dense item blocks scattered into one fixed CSR pattern (positions computed once)."""

    def __init__(self, n_rows: int, n_cols: int, blocks: list[tuple[np.ndarray, np.ndarray]]) -> None:
        self.shape = (n_rows, n_cols)
        rows, cols, keep = [], [], []
        for r, c in blocks:
            rr, cc = np.meshgrid(r, c, indexing="ij")
            ok = (rr >= 0) & (cc >= 0)
            rows.append(rr[ok])
            cols.append(cc[ok])
            keep.append(ok.ravel())
        self.keep = np.concatenate(keep) if keep else np.zeros(0, dtype=bool)
        r = np.concatenate(rows) if rows else np.zeros(0, dtype=int)
        c = np.concatenate(cols) if cols else np.zeros(0, dtype=int)
        key = r.astype(np.int64) * n_cols + c
        uniq, self.position = np.unique(key, return_inverse=True)
        self.indices = (uniq % n_cols).astype(np.int32)
        counts = np.bincount((uniq // n_cols).astype(np.int64), minlength=n_rows)
        self.indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        self.nnz = uniq.size

    def assemble(self, values: np.ndarray) -> sps.csr_matrix:
        """CSR matrix from the concatenated, flattened blocks (in the order given at construction)."""
        data = np.bincount(self.position, weights=values[self.keep], minlength=self.nnz)
        return sps.csr_matrix((data, self.indices.copy(), self.indptr.copy()), shape=self.shape)


@dataclass
class _RigidMarkers:
    """Rigid markers on RigidBodyRxyz nodes, for the closed forms: ``BodyRigid`` on a ``RigidBody`` at local
    position b, or ``NodeRigid`` (b = 0)."""

    coords: np.ndarray             # (M, 6) ODE2 indices of each marker's node
    ref_angles: np.ndarray         # (M, 3) the node's reference angles (read when the plan is built)
    offset: np.ndarray             # (M, 3) b


@dataclass
class _JointClosedForm:
    """A joint group's markers for the closed forms, and which closed forms agreed with ComputeItem."""

    m0: _RigidMarkers
    m1: _RigidMarkers
    blocks: bool = False           # ∂(C_qᵀλ)/∂q (:func:`_joint_blocks_closed`)
    jacobian: bool = False         # C_q rows (:func:`_joint_jacobian_closed`)
    positions: np.ndarray | None = None   # where the joints' C_q blocks go in the stacked constraint values
    pairs: tuple = ()              # (joint, equation, column of A0, column of A1) of every rotation equation


@dataclass
class _MassGroup:
    """Mass objects whose matrices are computed together: ``kind`` "beam" (BeamGeometricallyExact3D on two
    Rxyz nodes) or "rigid" (RigidBody on an Rxyz node) in closed form, "items" by ComputeItem."""

    kind: str
    members: list[int]             # positions of the objects in ``TangentPlan.mass_objects``
    index: list                    # exudyn.ObjectIndex of each object (the ComputeItem path)
    positions: np.ndarray          # where the flattened matrices go in the stacked mass values
    coords: np.ndarray | None = None        # (E, nodes, 6) ODE2 indices
    ref_angles: np.ndarray | None = None    # (E, nodes, 3)
    mass: np.ndarray | None = None          # (E,) beam: ρA L; rigid body: m
    inertia: np.ndarray | None = None       # (E, 3, 3) beam: J L / 2 (one Gauss point's weight); rigid body: J
    com: np.ndarray | None = None           # (E, 3) rigid body: centre of mass


@dataclass
class _Joints:
    """Generic joints of one marker layout (n0 marker-0 and n1 marker-1 coordinates), vectorised."""

    objects: list[int]
    markers: list[tuple[Any, Any]]
    n0: int
    n1: int
    ae: np.ndarray                 # (J, 6) AE indices of each joint's equations
    pair_eq: np.ndarray            # (J, 3) equation of each rotation pair g = A0[:, c0] . A1[:, c1] (0 if unused)
    pair_col0: np.ndarray          # (J, 3) c0
    pair_col1: np.ndarray          # (J, 3) c1
    pair_mask: np.ndarray          # (J, 3) 1.0 for the joint's pairs, 0.0 for padding
    rot0: np.ndarray               # (J, 3, 3) rotationMarker0
    rot1: np.ndarray
    ltg: np.ndarray                # (J, n0 + n1) ODE2 indices
    nodes: list[tuple[int | None, int | None]] = field(default_factory=list)  # node giving each marker's rotation
    closed: _JointClosedForm | None = None    # the group's closed forms (None: ComputeItem only)


@dataclass
class TangentPlan:
    """What the analytic tangent of one system needs, built once (``reason`` is empty if it applies)."""

    n: int
    n_ae: int
    key: tuple
    reason: str = ""
    stiff_objects: list[int] = field(default_factory=list)
    mass_objects: list[int] = field(default_factory=list)
    #: typed indices (exudyn.ObjectIndex) of the lists above and of ``constraints``: building one costs
    #: as much as a ComputeItem call
    stiff_index: list = field(default_factory=list)
    mass_index: list = field(default_factory=list)
    constraint_index: list = field(default_factory=list)
    joints: list[_Joints] = field(default_factory=list)
    vector_loads: list[tuple[int, Any, bool]] = field(default_factory=list)   # (load, marker, is_torque)
    constraints: list[tuple[int, np.ndarray, np.ndarray]] = field(default_factory=list)  # (object, AE, ODE2)
    stiffness_assembler: _Assembler | None = None
    mass_assembler: _Assembler | None = None
    joint_slices: list[slice] = field(default_factory=list)
    load_slices: list[slice] = field(default_factory=list)
    stiff_size: int = 0
    constraint_rows: np.ndarray | None = None    # AE row / ODE2 column of every entry of the stacked C_q blocks
    constraint_cols: np.ndarray | None = None
    constraint_size: int = 0
    #: False: every block from ComputeItem (the path the closed forms are checked against)
    closed_forms: bool = True
    mass_groups: list[_MassGroup] = field(default_factory=list)
    constraint_item_index: list = field(default_factory=list)   # constraints not in a closed-form joint group
    constraint_item_positions: np.ndarray | None = None
    #: free space for callers that keep per-system state next to the plan (e.g. an eigen-solver warm start)
    cache: dict = field(default_factory=dict)

    @property
    def supported(self) -> bool:
        return not self.reason


def _system_key(mbs: Any) -> tuple:
    sd = mbs.systemData
    return (int(sd.ODE2Size()), int(sd.AEsize()), int(sd.NumberOfNodes()), int(sd.NumberOfObjects()),
            int(sd.NumberOfMarkers()), int(sd.NumberOfLoads()))


def tangent_plan(mbs: Any) -> TangentPlan:
    """The analytic-tangent plan of ``mbs`` (from ``mbs.sys`` if its sizes and item counts are unchanged)."""
    key = _system_key(mbs)
    plan = mbs.sys.get(_SYS_KEY)
    if isinstance(plan, TangentPlan) and plan.key == key:
        return plan
    plan = _build_plan(mbs, key)
    mbs.sys[_SYS_KEY] = plan
    return plan


def _as_index(x) -> np.ndarray:
    return np.asarray(x, dtype=np.int64).reshape(-1)


def _joint_pairs(axes: list[int]) -> list[tuple[int, int, int]]:
    """(equation index, column of A0, column of A1) of each rotation equation g = A0[:, i] . A1[:, j]
    of an ObjectJointGeneric, as CObjectJointGeneric::ComputeAlgebraicEquations writes them."""
    rot = [int(a) for a in axes[3:]]
    n = sum(rot)
    if n == 3:
        return [(3, 2, 1), (4, 2, 0), (5, 0, 1)]
    if n == 2:
        free = rot.index(0)
        locked = [a for a in range(3) if a != free]
        return [(locked[0] + 3, free, locked[0]), (locked[1] + 3, free, locked[1])]
    if n == 1:
        locked = rot.index(1)
        free = [a for a in range(3) if a != locked]
        return [(locked + 3, free[0], free[1])]
    return []


def _build_plan(mbs: Any, key: tuple) -> TangentPlan:
    exu = exudyn_module()
    ct = exu.ComputeItemType
    sd = mbs.systemData
    n, n_ae = key[0], key[1]
    plan = TangentPlan(n=n, n_ae=n_ae, key=key)
    ae_total = 0
    joint_groups: dict[tuple[int, int], dict[str, list]] = {}
    for i in range(sd.NumberOfObjects()):
        obj = mbs.GetObject(i)
        kind = obj["objectType"]
        ltg = _as_index(sd.GetObjectLTGODE2(i))
        ae = _as_index(sd.GetObjectLTGAE(i))
        ae_total += ae.size
        what = list(mbs.ComputeItem(exu.ObjectIndex(i)))
        if ct.MassMatrix in what and ltg.size:
            plan.mass_objects.append(i)
        if ae.size:
            plan.constraints.append((i, ae, ltg))
            if kind == "ConnectorCoordinate":
                if obj.get("offsetUserFunction", 0) or obj.get("offsetUserFunction_t", 0) or obj.get("velocityLevel",
                                                                                                       False):
                    plan.reason = f"object {i} ({kind}): user function or velocity level"
                    return plan
                continue    # linear in the coordinates: no constraint-force stiffness
            if kind != "JointGeneric":
                plan.reason = f"object {i}: constraint type {kind} has no analytic constraint-force stiffness here"
                return plan
            axes = [int(a) for a in obj["constrainedAxes"]]
            if (not obj.get("activeConnector", True) or obj.get("offsetUserFunction", 0)
                    or obj.get("alternativeConstraints", False) or axes[:3] != [1, 1, 1]):
                plan.reason = (f"object {i} (JointGeneric): inactive, offset user function, alternative constraints "
                               "or free translations")
                return plan
            m0, m1 = (exu.MarkerIndex(int(m)) for m in obj["markerNumbers"])
            need = {ct.RotationJacobian, ct.JacobianTTimesVectorDerivative, ct.Kinematics}
            if not all(need <= set(mbs.ComputeItem(m)) for m in (m0, m1)):
                plan.reason = f"object {i} (JointGeneric): a marker without rotation (not a rigid marker)"
                return plan
            n0 = int(np.asarray(mbs.ComputeItem(m0, ct.RotationJacobian)).shape[1])
            n1 = int(np.asarray(mbs.ComputeItem(m1, ct.RotationJacobian)).shape[1])
            if n0 + n1 != ltg.size or ae.size != 6:
                plan.reason = f"object {i} (JointGeneric): unexpected coordinate layout"
                return plan
            g = joint_groups.setdefault((n0, n1), {k: [] for k in ("objects", "markers", "ae", "pairs", "rot0",
                                                                   "rot1", "ltg")})
            g["objects"].append(i)
            g["markers"].append((m0, m1))
            g["ae"].append(ae)
            g["pairs"].append(_joint_pairs(axes))
            g["rot0"].append(np.asarray(obj["rotationMarker0"], dtype=float).reshape(3, 3))
            g["rot1"].append(np.asarray(obj["rotationMarker1"], dtype=float).reshape(3, 3))
            g["ltg"].append(ltg)
            continue
        if ct.JacobianODE2 in what:
            plan.stiff_objects.append(i)
        elif kind not in _RIGID_TYPES:
            plan.reason = f"object {i}: {kind} has neither an analytic Jacobian nor is it a rigid body"
            return plan
    if ae_total != n_ae:
        plan.reason = "nodes with algebraic equations (Euler parameters)"
        return plan
    plan.stiff_index = [exu.ObjectIndex(i) for i in plan.stiff_objects]
    plan.mass_index = [exu.ObjectIndex(i) for i in plan.mass_objects]
    plan.constraint_index = [exu.ObjectIndex(i) for i, _, _ in plan.constraints]
    for (n0, n1), g in joint_groups.items():
        pad = [p + [(0, 0, 0)] * (3 - len(p)) for p in g["pairs"]]
        pairs = np.array(pad, dtype=np.int64).reshape(len(pad), 3, 3)
        mask = np.array([[1.0] * len(p) + [0.0] * (3 - len(p)) for p in g["pairs"]])
        plan.joints.append(_Joints(g["objects"], g["markers"], n0, n1, np.array(g["ae"]), pairs[:, :, 0],
                                   pairs[:, :, 1], pairs[:, :, 2], mask, np.array(g["rot0"]), np.array(g["rot1"]),
                                   np.array(g["ltg"]),
                                   [(_orientation_node(mbs, m0), _orientation_node(mbs, m1)) for m0, m1 in g["markers"]]))
    for j in range(sd.NumberOfLoads()):
        load = mbs.GetLoad(j)
        kind = load["loadType"]
        marker = exu.MarkerIndex(int(load["markerNumber"]))
        if load.get("loadVectorUserFunction", 0):
            plan.reason = f"load {j}: user function"
            return plan
        if kind == "MassProportional":
            mk = mbs.GetMarker(marker)
            body = mk.get("bodyNumber", None)
            if body is None or mbs.GetObject(int(body))["objectType"] not in _CONSTANT_MASS_LOAD_BODIES:
                plan.reason = f"load {j}: mass-proportional load on a body it is not known to be constant on"
                return plan
            continue
        if kind in ("ForceVector", "TorqueVector"):
            if load.get("bodyFixed", False):
                plan.reason = f"load {j}: body-fixed {kind}"
                return plan
            if ct.JacobianTTimesVectorDerivative not in set(mbs.ComputeItem(marker)):
                plan.reason = f"load {j}: its marker has no Jacobian derivative"
                return plan
            plan.vector_loads.append((j, marker, kind == "TorqueVector"))
            continue
        plan.reason = f"load {j}: load type {kind} not supported by the analytic tangent"
        return plan
    _build_assemblers(mbs, plan)
    _build_closed_forms(mbs, plan)
    return plan


def _orientation_node(mbs: Any, marker: Any) -> int | None:
    """The node whose rotation matrix is the marker's orientation (a node marker, or a marker on a rigid
    body), checked against the marker's own kinematics; None where it is not (then asked per call)."""
    exu = exudyn_module()
    mk = mbs.GetMarker(marker)
    node = None
    if mk["markerType"] == "NodeRigid":
        node = int(mk["nodeNumber"])
    elif mk["markerType"] == "BodyRigid":
        body = mbs.GetObject(int(mk["bodyNumber"]))
        if body["objectType"] in ("RigidBody", "RigidBody2D") and "nodeNumber" in body:
            node = int(body["nodeNumber"])
    if node is None:
        return None
    a_node = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix), dtype=float).reshape(3, 3)
    a_marker = np.asarray(mbs.ComputeItem(marker, exu.ComputeItemType.Kinematics)["rotationMatrix"], dtype=float)
    return node if np.array_equal(a_node, a_marker) else None


def _build_assemblers(mbs: Any, plan: TangentPlan) -> None:
    sd = mbs.systemData
    blocks = [(ltg := _as_index(sd.GetObjectLTGODE2(i)), ltg) for i in plan.stiff_objects]
    plan.stiff_size = sum(b[0].size ** 2 for b in blocks)
    start = plan.stiff_size
    for jg in plan.joints:
        size = (jg.n0 + jg.n1) ** 2
        for ltg in jg.ltg:
            blocks.append((ltg, ltg))
        plan.joint_slices.append(slice(start, start + size * len(jg.objects)))
        start += size * len(jg.objects)
    for _, marker, _ in plan.vector_loads:
        ltg = _marker_ltg(mbs, marker)
        blocks.append((ltg, ltg))
        plan.load_slices.append(slice(start, start + ltg.size ** 2))
        start += ltg.size ** 2
    plan.stiffness_assembler = _Assembler(plan.n, plan.n, blocks)
    mblocks = [(ltg := _as_index(sd.GetObjectLTGODE2(i)), ltg) for i in plan.mass_objects]
    plan.mass_assembler = _Assembler(plan.n, plan.n, mblocks)


def _marker_ltg(mbs: Any, marker: Any) -> np.ndarray:
    """ODE2 indices of the coordinates a marker acts on (its body's or node's)."""
    sd = mbs.systemData
    mk = mbs.GetMarker(marker)
    if "bodyNumber" in mk:
        return _as_index(sd.GetObjectLTGODE2(int(mk["bodyNumber"])))
    node = int(mk["nodeNumber"])
    start = int(mbs.GetNodeODE2Index(node))
    size = int(np.asarray(mbs.ComputeItem(marker, exudyn_module().ComputeItemType.PositionJacobian)).shape[1])
    return np.arange(start, start + size, dtype=np.int64)


# ---------------------------------------------------------------------------------------------------------
# closed forms over RigidBodyRxyz nodes (module docstring), each checked against ComputeItem when the plan
# is built (_build_closed_forms)

#: agreement a closed form must reach with ComputeItem, relative to each block's largest entry
_CHECK_RTOL = 1e-12
#: the check is also made at the state plus this (deterministic, out-of-plane) perturbation of q
_CHECK_PERTURBATION = 0.2


def _marker_state(mk: _RigidMarkers, q: np.ndarray) -> tuple[tuple, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`.rxyz.rxyz` of each marker's node at coordinates q."""
    return rx.rxyz(mk.ref_angles + q[mk.coords[:, 3:]])


def _beam_mass_blocks(mg: _MassGroup, q: np.ndarray) -> np.ndarray | None:
    """:func:`.rxyz.beam_mass_blocks` of the group's elements at the coordinates q."""
    return rx.beam_mass_blocks(mg.ref_angles + q[mg.coords[:, :, 3:]], mg.mass, mg.inertia)


def _rigid_mass_blocks(mg: _MassGroup, q: np.ndarray) -> np.ndarray:
    """:func:`.rxyz.rigid_mass_blocks` of the group's bodies at the coordinates q."""
    return rx.rigid_mass_blocks(mg.ref_angles[:, 0] + q[mg.coords[:, 0, 3:]], mg.mass, mg.inertia, mg.com)


def _joint_blocks_closed(jg: _Joints, lam: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:func:`_joint_blocks` from the closed forms."""
    cf = jg.closed
    t0, a0, g0, gl0 = _marker_state(cf.m0, q)
    t1, a1, g1, gl1 = _marker_state(cf.m1, q)
    out, v0, v1 = _joint_algebra(jg, lam, a0, a1, rx.rotation_jacobian(g0), rx.rotation_jacobian(g1))
    out[:, :6, :6] += rx.jtv_derivative(t0, a0, gl0, cf.m0.offset, v0)
    out[:, 6:, 6:] += rx.jtv_derivative(t1, a1, gl1, cf.m1.offset, v1)
    return out


def _joint_jacobian_closed(jg: _Joints, q: np.ndarray) -> np.ndarray:
    """C_q of every joint of a group (J, 6, 12): rows [-J_p0 | J_p1] for the positions, [(a×b)ᵀJ_r0 | (b×a)ᵀJ_r1]
    for each rotation equation g = a · b, zero rows for the free axes (their equations g = λ)."""
    cf = jg.closed
    _, a0, g0, gl0 = _marker_state(cf.m0, q)
    _, a1, g1, gl1 = _marker_state(cf.m1, q)
    n_j = len(jg.objects)
    c = np.zeros((n_j, 6, 12))
    c[:, :3, :6] = -rx.position_jacobian(a0, gl0, cf.m0.offset)
    c[:, :3, 6:] = rx.position_jacobian(a1, gl1, cf.m1.offset)
    k, eq, c0, c1 = cf.pairs
    n = rx.cross((a0 @ jg.rot0)[k, :, c0], (a1 @ jg.rot1)[k, :, c1])         # a × b
    c[k, eq, 3:6] = n[:, 0, None] * g0[k, 0] + n[:, 1, None] * g0[k, 1] + n[:, 2, None] * g0[k, 2]
    c[k, eq, 9:12] = -(n[:, 0, None] * g1[k, 0] + n[:, 1, None] * g1[k, 1] + n[:, 2, None] * g1[k, 2])
    return c


def _rigid_marker(mbs: Any, marker: Any) -> tuple[int, np.ndarray] | None:
    """(node, local position b) of a marker the closed forms cover (module docstring), else None."""
    mk = mbs.GetMarker(marker)
    if mk["markerType"] == "NodeRigid":
        node, b = int(mk["nodeNumber"]), np.zeros(3)
    elif mk["markerType"] == "BodyRigid":
        body = mbs.GetObject(int(mk["bodyNumber"]))
        if body["objectType"] != "RigidBody":
            return None
        node, b = int(body["nodeNumber"]), np.asarray(mk["localPosition"], dtype=float).reshape(3)
    else:
        return None
    ht = np.asarray(mk.get("localHT", np.eye(4)), dtype=float)
    if (ht.shape != (4, 4) or not np.array_equal(ht[:3, :3], np.eye(3)) or not np.array_equal(ht[:3, 3], b)
            or not np.array_equal(ht[3], [0.0, 0.0, 0.0, 1.0])):
        return None
    return (node, b) if _rxyz_node(mbs, node) is not None else None


def _rxyz_node(mbs: Any, node: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(ODE2 indices, reference angles) of a RigidBodyRxyz node, else None."""
    nd = mbs.GetNode(node)
    if nd["nodeType"] != "RigidBodyRxyz":
        return None
    start = int(mbs.GetNodeODE2Index(node))
    ref = np.asarray(nd["referenceCoordinates"], dtype=float).reshape(6)
    return np.arange(start, start + 6, dtype=np.int64), ref[3:].copy()


def _rigid_markers(mbs: Any, markers: list) -> _RigidMarkers | None:
    found = [_rigid_marker(mbs, m) for m in markers]
    if any(f is None for f in found):
        return None
    nodes = [_rxyz_node(mbs, node) for node, _ in found]
    return _RigidMarkers(np.array([c for c, _ in nodes]).reshape(-1, 6), np.array([r for _, r in nodes]).reshape(-1, 3),
                         np.array([b for _, b in found]).reshape(-1, 3))


def _agree(closed: np.ndarray, reference: list, mass: bool = False) -> bool:
    """Whether every block of ``closed`` equals its ComputeItem ``reference`` to _CHECK_RTOL of the block's
    largest entry (``mass``: entry (i, j) to _CHECK_RTOL √(M_ii M_jj), as sharp for the small rotational
    inertias as for the masses)."""
    ref = np.array([np.asarray(r, dtype=float).ravel() for r in reference])
    mine = np.asarray(closed, dtype=float).reshape(ref.shape[0], -1)
    if mine.shape != ref.shape or not np.all(np.isfinite(mine)):
        return False
    if mass:
        m = int(round(np.sqrt(ref.shape[1])))
        diag = np.abs(ref.reshape(-1, m, m)[:, np.arange(m), np.arange(m)])
        scale = np.sqrt(diag[:, :, None] * diag[:, None, :]).reshape(ref.shape)
    else:
        scale = np.abs(ref).max(axis=1)[:, None]
    return bool(np.all(np.abs(mine - ref) <= _CHECK_RTOL * scale))


def _build_closed_forms(mbs: Any, plan: TangentPlan) -> None:
    """Set up the closed forms (module docstring) where the items are of the kinds they cover and they agree
    with ComputeItem for every item they replace, at the current state and at a perturbed one (the state is
    restored); the rest keeps the ComputeItem path."""
    exu = exudyn_module()
    ct = exu.ComputeItemType
    sd = mbs.systemData
    for jg in plan.joints:
        if jg.n0 != 6 or jg.n1 != 6:
            continue
        m0 = _rigid_markers(mbs, [m for m, _ in jg.markers])
        m1 = _rigid_markers(mbs, [m for _, m in jg.markers])
        if m0 is not None and m1 is not None and np.array_equal(jg.ltg, np.concatenate([m0.coords, m1.coords], 1)):
            k, p = np.nonzero(jg.pair_mask > 0)
            jg.closed = _JointClosedForm(m0, m1, blocks=True, jacobian=True,
                                         pairs=(k, jg.pair_eq[k, p], jg.pair_col0[k, p], jg.pair_col1[k, p]))
    # mass objects: closed-form groups by kind, the rest by ComputeItem
    sizes = [_as_index(sd.GetObjectLTGODE2(i)).size ** 2 for i in plan.mass_objects]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    members: dict[str, list[int]] = {"beam": [], "rigid": [], "items": []}
    for k, i in enumerate(plan.mass_objects):
        members[_mass_kind(mbs, i)].append(k)
    closed_mass = [_mass_group(mbs, plan, kind, members[kind], offsets) for kind in ("beam", "rigid") if members[kind]]
    # the check: every replaced item at the current state and at the perturbed one
    cur = exu.ConfigurationType.Current
    q0 = np.array(sd.GetODE2Coordinates(cur), dtype=float)
    vectors = (np.array([1.3, -0.7, 0.9, 0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0, 0.8, 1.1, -0.6]))
    if not closed_mass and all(jg.closed is None for jg in plan.joints):
        states = ()
    else:
        states = (q0, q0 + _CHECK_PERTURBATION * np.sin(1.3 * np.arange(q0.size) + 0.4))
    try:
        for q in states:
            sd.SetODE2Coordinates(q, cur)
            for jg in plan.joints:
                cf = jg.closed
                if cf is None:
                    continue
                for mk, markers in ((cf.m0, [m for m, _ in jg.markers]), (cf.m1, [m for _, m in jg.markers])):
                    trig, a, g, gl = _marker_state(mk, q)
                    ok = (_agree(a, [mbs.ComputeItem(m, ct.Kinematics)["rotationMatrix"] for m in markers])
                          and _agree(rx.rotation_jacobian(g), [mbs.ComputeItem(m, ct.RotationJacobian)
                                                                    for m in markers]))
                    for v in vectors:
                        vv = np.tile(v, (len(markers), 1))
                        ok = ok and _agree(rx.jtv_derivative(trig, a, gl, mk.offset, vv),
                                           [mbs.ComputeItem(m, ct.JacobianTTimesVectorDerivative, vector=v.tolist())
                                            for m in markers])
                    cf.blocks = cf.blocks and ok
                cf.jacobian = cf.jacobian and _agree(_joint_jacobian_closed(jg, q), [
                    mbs.ComputeItem(exu.ObjectIndex(i), ct.ConstraintJacobian) for i in jg.objects])
            for mg in closed_mass:
                if mg.kind != "items":
                    blocks = _beam_mass_blocks(mg, q) if mg.kind == "beam" else _rigid_mass_blocks(mg, q)
                    if blocks is None or not _agree(blocks, [mbs.ComputeItem(i, ct.MassMatrix) for i in mg.index],
                                                        mass=True):
                        mg.kind = "items"      # falls back to ComputeItem
    finally:
        sd.SetODE2Coordinates(q0, cur)
    for jg in plan.joints:
        if jg.closed is not None and not (jg.closed.blocks or jg.closed.jacobian):
            jg.closed = None
    # mass: the groups that passed, and one ComputeItem group for the rest
    rest = sorted(members["items"] + [k for mg in closed_mass if mg.kind == "items" for k in mg.members])
    plan.mass_groups = [mg for mg in closed_mass if mg.kind != "items"]
    if rest:
        plan.mass_groups.append(_mass_group(mbs, plan, "items", rest, offsets))
    # constraints: positions of each joint group's C_q blocks, and the constraints left to ComputeItem
    sizes = [ae.size * ltg.size for _, ae, ltg in plan.constraints]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    which = {obj: k for k, (obj, _, _) in enumerate(plan.constraints)}
    closed = set()
    for jg in plan.joints:
        if jg.closed is not None and jg.closed.jacobian:
            ks = [which[i] for i in jg.objects]
            jg.closed.positions = np.concatenate([np.arange(offsets[k], offsets[k + 1]) for k in ks])
            closed.update(ks)
    rest = [k for k in range(len(plan.constraints)) if k not in closed]
    plan.constraint_item_index = [plan.constraint_index[k] for k in rest]
    plan.constraint_item_positions = (np.concatenate([np.arange(offsets[k], offsets[k + 1]) for k in rest])
                                      if rest else np.zeros(0, dtype=np.int64))


def _mass_kind(mbs: Any, i: int) -> str:
    """The closed-form mass group object i structurally belongs to ("items" if none)."""
    obj = mbs.GetObject(i)
    kind = obj["objectType"]
    ltg = _as_index(mbs.systemData.GetObjectLTGODE2(i))
    if kind == "BeamGeometricallyExact3D":
        nodes = [_rxyz_node(mbs, int(n)) for n in obj["nodeNumbers"]]
        if all(n is not None for n in nodes) and np.array_equal(ltg, np.concatenate([c for c, _ in nodes])):
            return "beam"
    elif kind == "RigidBody":
        node = _rxyz_node(mbs, int(obj["nodeNumber"]))
        if node is not None and np.array_equal(ltg, node[0]):
            return "rigid"
    return "items"


def _mass_group(mbs: Any, plan: TangentPlan, kind: str, members: list[int], offsets: np.ndarray) -> _MassGroup:
    """The mass group of ``plan.mass_objects[k]`` for k in ``members``."""
    objs = [plan.mass_objects[k] for k in members]
    mg = _MassGroup(kind, list(members), [plan.mass_index[k] for k in members],
                    np.concatenate([np.arange(offsets[k], offsets[k + 1]) for k in members]))
    if kind == "beam":
        nodes = [[_rxyz_node(mbs, int(n)) for n in mbs.GetObject(i)["nodeNumbers"]] for i in objs]
        sections = [mbs.GetObject(i) for i in objs]
        mg.coords = np.array([[c for c, _ in nd] for nd in nodes])
        mg.ref_angles = np.array([[r for _, r in nd] for nd in nodes])
        mg.mass = np.array([float(o["sectionData"].massPerLength) * float(o["length"]) for o in sections])
        mg.inertia = np.array([0.5 * float(o["length"]) * np.asarray(o["sectionData"].inertia, dtype=float)
                               for o in sections])
    elif kind == "rigid":
        bodies = [mbs.GetObject(i) for i in objs]
        nodes = [_rxyz_node(mbs, int(o["nodeNumber"])) for o in bodies]
        mg.coords = np.array([[c] for c, _ in nodes])
        mg.ref_angles = np.array([[r] for _, r in nodes])
        mg.mass = np.array([float(o["mass"]) for o in bodies])
        j6 = np.array([np.asarray(o["inertia"], dtype=float) for o in bodies])
        mg.inertia = j6[:, [0, 5, 4, 5, 1, 3, 4, 3, 2]].reshape(-1, 3, 3)
        mg.com = np.array([np.asarray(o["centerOfMass"], dtype=float) for o in bodies])
    return mg


def loads_are_constant(mbs: Any) -> bool:
    """Whether no load of ``mbs`` depends on the coordinates: mass-proportional loads on rigid bodies and
    beams and force vectors on node markers only (False when the tangent plan does not apply)."""
    plan = tangent_plan(mbs)
    if not plan.supported:
        return False
    for _, marker, is_torque in plan.vector_loads:
        if is_torque or "nodeNumber" not in mbs.GetMarker(marker):
            return False
    return True


def _require(plan: TangentPlan) -> None:
    if not plan.supported:
        raise ValueError(f"analytic tangent not available for this system: {plan.reason}")


def _joint_blocks(mbs: Any, jg: _Joints, lam: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
    """∂(C_qᵀλ)/∂q of every joint of a group: (J, n0 + n1, n0 + n1); from the closed forms if the group has them
    and ``q`` (the ODE2 coordinates) is given, else from ComputeItem."""
    if q is not None and jg.closed is not None and jg.closed.blocks:
        return _joint_blocks_closed(jg, lam, q)
    exu = exudyn_module()
    ct = exu.ComputeItemType
    ci, node_out = mbs.ComputeItem, mbs.GetNodeOutput
    rotation, kin, rot_jac = exu.OutputVariableType.RotationMatrix, ct.Kinematics, ct.RotationJacobian
    n_j = len(jg.objects)

    def orientation(marker, node):
        return ci(marker, kin)["rotationMatrix"] if node is None else node_out(node, rotation)

    a_rot0 = np.reshape([orientation(m0, nd0) for (m0, _), (nd0, _) in zip(jg.markers, jg.nodes)], (n_j, 3, 3))
    a_rot1 = np.reshape([orientation(m1, nd1) for (_, m1), (_, nd1) in zip(jg.markers, jg.nodes)], (n_j, 3, 3))
    # a marker on the ground has no coordinates (its Jacobian is 0 x 0)
    jr0 = (np.reshape([ci(m0, rot_jac) for m0, _ in jg.markers], (n_j, 3, jg.n0)) if jg.n0
           else np.zeros((n_j, 3, 0)))
    jr1 = (np.reshape([ci(m1, rot_jac) for _, m1 in jg.markers], (n_j, 3, jg.n1)) if jg.n1
           else np.zeros((n_j, 3, 0)))
    out, v0, v1 = _joint_algebra(jg, lam, a_rot0, a_rot1, jr0, jr1)
    d_vec = ct.JacobianTTimesVectorDerivative
    if jg.n0:
        for k, ((m0, _), v) in enumerate(zip(jg.markers, v0.tolist())):
            d0 = ci(m0, d_vec, vector=v)
            if np.size(d0):
                out[k, :jg.n0, :jg.n0] += d0
    if jg.n1:
        for k, ((_, m1), v) in enumerate(zip(jg.markers, v1.tolist())):
            d1 = ci(m1, d_vec, vector=v)
            if np.size(d1):
                out[k, jg.n0:, jg.n0:] += d1
    return out


def _joint_algebra(jg: _Joints, lam: np.ndarray, a_rot0: np.ndarray, a_rot1: np.ndarray, jr0: np.ndarray,
                   jr1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(J_r0 - J_r1)ᵀ (P₀ J_r0 + P₁ J_r1) of every joint of a group, and the vectors [∓λ_p, ±τ] whose
    marker Jacobian derivatives complete ∂(C_qᵀλ)/∂q (module docstring), from the markers' rotations and
    rotation Jacobians."""
    n_j = len(jg.objects)
    a0 = np.swapaxes(a_rot0 @ jg.rot0, 1, 2)         # (J, 3, 3): row c = column c of the joint frame 0
    a1 = np.swapaxes(a_rot1 @ jg.rot1, 1, 2)
    lj = lam[jg.ae]                                  # (J, 6)
    rows = np.arange(n_j)[:, None]
    a = a0[rows, jg.pair_col0]                       # (J, 3 pairs, 3)
    b = a1[rows, jg.pair_col1]
    lk = lj[rows, jg.pair_eq] * jg.pair_mask         # (J, 3); 0 for the missing pairs
    ab = np.einsum("kpi,kpi->kp", a, b)
    tau = np.einsum("kp,kpi->ki", lk, np.cross(a, b))
    outer_ab = np.einsum("kp,kpi,kpj->kij", lk, a, b)
    lab = np.einsum("kp,kp->k", lk, ab)[:, None, None] * np.eye(3)
    p0 = outer_ab - lab
    p1 = lab - np.swapaxes(outer_ab, 1, 2)
    jr = np.concatenate([jr0, -jr1], axis=2)         # (J, 3, n0 + n1)
    right = np.concatenate([p0 @ jr0, p1 @ jr1], axis=2)
    out = np.einsum("kai,kaj->kij", jr, right)
    lp = lj[:, :3]
    return out, np.concatenate([-lp, tau], axis=1), np.concatenate([lp, -tau], axis=1)


def _load_blocks(mbs: Any, plan: TangentPlan) -> list[np.ndarray]:
    """∂(generalised load)/∂q of each force / torque vector load."""
    exu = exudyn_module()
    out = []
    for j, marker, is_torque in plan.vector_loads:
        v = np.asarray(mbs.GetLoadParameter(j, "loadVector"), dtype=float)
        size = plan.load_slices[len(out)].stop - plan.load_slices[len(out)].start
        m = int(round(np.sqrt(size)))
        if not np.any(v):
            out.append(np.zeros((m, m)))
            continue
        vec = [0.0, 0.0, 0.0, *v] if is_torque else [*v, 0.0, 0.0, 0.0]
        d = np.asarray(mbs.ComputeItem(marker, exu.ComputeItemType.JacobianTTimesVectorDerivative, vector=vec))
        out.append(d.reshape(m, m) if d.size else np.zeros((m, m)))
    return out


def _closed_form_coordinates(mbs: Any, plan: TangentPlan) -> np.ndarray | None:
    """The current ODE2 coordinates if the plan uses closed forms, else None."""
    return np.asarray(mbs.systemData.GetODE2Coordinates(), dtype=float) if plan.closed_forms else None


def constraint_force_stiffness(mbs: Any, plan: TangentPlan | None = None) -> sps.csr_matrix:
    """∂(C_qᵀλ)/∂q + ∂(loads)/∂q at the current state: the part of -K_t Exudyn's Newton Jacobian lacks
    (loads: when its ``computeLoadsJacobian`` is off). Sparse (n, n), in the assembled pattern."""
    plan = plan or tangent_plan(mbs)
    _require(plan)
    lam = np.asarray(mbs.systemData.GetAECoordinates(), dtype=float)
    q = _closed_form_coordinates(mbs, plan)
    values = np.zeros(plan.stiffness_assembler.keep.size)
    for jg, sl in zip(plan.joints, plan.joint_slices):
        values[sl] = _joint_blocks(mbs, jg, lam, q).ravel()
    for d, sl in zip(_load_blocks(mbs, plan), plan.load_slices):
        values[sl] = d.ravel()
    return plan.stiffness_assembler.assemble(values)


def analytic_stiffness(mbs: Any, plan: TangentPlan | None = None) -> sps.csr_matrix:
    """K_t = -∂r/∂q at the current state and λ (module docstring), sparse (n, n), unsymmetrised."""
    plan = plan or tangent_plan(mbs)
    _require(plan)
    exu = exudyn_module()
    jac = exu.ComputeItemType.JacobianODE2
    ci = mbs.ComputeItem
    lam = np.asarray(mbs.systemData.GetAECoordinates(), dtype=float)
    q = _closed_form_coordinates(mbs, plan)
    values = np.zeros(plan.stiffness_assembler.keep.size)
    if plan.stiff_objects:
        values[:plan.stiff_size] = np.concatenate([np.ravel(ci(i, jac)) for i in plan.stiff_index])
    for jg, sl in zip(plan.joints, plan.joint_slices):
        values[sl] = -_joint_blocks(mbs, jg, lam, q).ravel()
    for d, sl in zip(_load_blocks(mbs, plan), plan.load_slices):
        values[sl] = -d.ravel()
    return plan.stiffness_assembler.assemble(values)


def sparse_mass(mbs: Any, plan: TangentPlan | None = None) -> sps.csr_matrix:
    """The ODE2 mass matrix at the current state from the bodies' own mass matrices, sparse (n, n)."""
    plan = plan or tangent_plan(mbs)
    _require(plan)
    exu = exudyn_module()
    mm = exu.ComputeItemType.MassMatrix
    ci = mbs.ComputeItem
    if not plan.mass_objects:
        return sps.csr_matrix((plan.n, plan.n))
    if not plan.closed_forms:
        return plan.mass_assembler.assemble(np.concatenate([np.ravel(ci(i, mm)) for i in plan.mass_index]))
    q = _closed_form_coordinates(mbs, plan)
    values = np.empty(plan.mass_assembler.keep.size)
    for mg in plan.mass_groups:
        blocks = (_beam_mass_blocks(mg, q) if mg.kind == "beam" else _rigid_mass_blocks(mg, q) if mg.kind == "rigid"
                  else None)
        values[mg.positions] = (np.concatenate([np.ravel(ci(i, mm)) for i in mg.index]) if blocks is None
                                else blocks.ravel())
    return plan.mass_assembler.assemble(values)


def constraint_jacobian(mbs: Any, plan: TangentPlan | None = None) -> sps.csr_matrix:
    """Sparse C_q from each constraint's analytic Jacobian; rows that are identically zero at this state
    (equations g = λ of free joint axes) dropped, the other rows with all their structural entries (zeros
    included), so that the pattern does not change from state to state (:mod:`.bordered`)."""
    plan = plan or tangent_plan(mbs)
    _require(plan)
    exu = exudyn_module()
    what = exu.ComputeItemType.ConstraintJacobian
    ci = mbs.ComputeItem
    if not plan.constraints:
        return sps.csr_matrix((0, plan.n))
    if plan.constraint_rows is None:
        plan.constraint_rows = np.concatenate([np.repeat(ae, ltg.size) for _, ae, ltg in plan.constraints])
        plan.constraint_cols = np.concatenate([np.tile(ltg, ae.size) for _, ae, ltg in plan.constraints])
        plan.constraint_size = int(plan.constraint_rows.size)
    q = _closed_form_coordinates(mbs, plan)
    if q is None:
        vals = np.concatenate([np.ravel(ci(i, what)) for i in plan.constraint_index])
    else:
        vals = np.empty(plan.constraint_size)
        items = [np.ravel(ci(i, what)) for i in plan.constraint_item_index]
        rest = np.concatenate(items) if items else np.zeros(0)
        if rest.size != plan.constraint_item_positions.size:
            return _constraint_jacobian_blocks(mbs, plan)
        vals[plan.constraint_item_positions] = rest
        for jg in plan.joints:
            if jg.closed is not None and jg.closed.jacobian:
                vals[jg.closed.positions] = _joint_jacobian_closed(jg, q).ravel()
    if vals.size != plan.constraint_size:   # a constraint returned no (or another) Jacobian: block by block
        return _constraint_jacobian_blocks(mbs, plan)
    ok = plan.constraint_cols >= 0
    ok &= (np.bincount(plan.constraint_rows[ok & (vals != 0)], minlength=plan.n_ae) > 0)[plan.constraint_rows]
    return _without_empty_rows(plan.constraint_rows[ok], plan.constraint_cols[ok], vals[ok], plan.n_ae, plan.n)


def _without_empty_rows(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, n_ae: int, n: int) -> sps.csr_matrix:
    """The (AE row, ODE2 column, value) entries as a sparse C_q whose rows are only the AE rows that occur."""
    used = np.unique(rows)
    remap = np.full(n_ae, -1)
    remap[used] = np.arange(used.size)
    return sps.csr_matrix((vals, (remap[rows], cols)), shape=(used.size, n))


def constraint_jacobian_blocks(mbs: Any, items: Iterable[tuple[Any, np.ndarray, np.ndarray]], n: int,
                               n_ae: int) -> sps.csr_matrix:
    """Sparse C_q assembled block by block from ``items`` = (exudyn.ObjectIndex, AE rows, ODE2 columns) of each
    constraint: each item's analytic Jacobian (``mbs.ComputeItem``), its identically zero rows dropped (the
    other rows keep their zero entries: the same pattern at every state)."""
    exu = exudyn_module()
    what = exu.ComputeItemType.ConstraintJacobian
    rows, cols, vals = [], [], []
    for oi, ae, ltg in items:
        j = np.asarray(mbs.ComputeItem(oi, what), dtype=float)
        if j.size == 0:
            continue
        j = j.reshape(ae.size, ltg.size)
        r, c = np.nonzero(np.broadcast_to(np.any(j != 0, axis=1)[:, None], j.shape))
        ok = ltg[c] >= 0
        rows.append(ae[r[ok]])
        cols.append(ltg[c[ok]])
        vals.append(j[r[ok], c[ok]])
    if not rows:
        return sps.csr_matrix((0, n))
    return _without_empty_rows(np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), n_ae, n)


def _constraint_jacobian_blocks(mbs: Any, plan: TangentPlan) -> sps.csr_matrix:
    return constraint_jacobian_blocks(mbs, ((oi, ae, ltg) for oi, (_, ae, ltg) in
                                            zip(plan.constraint_index, plan.constraints)), plan.n, plan.n_ae)
