"""Discretisation of one elastic rod as a chain of rigid segments (mjSpec).

The rod (length ``L``) is cut into ``n_spans`` equal spans -- on the robot
the spans between two consecutive fixed points of a chain (clamp, spacers,
tip clamp) -- and every span gets ``nodes_per_span`` nodes at its
Gauss-Legendre points (:func:`node_layout`). Each node carries three hinges
in series: twist about the rod axis (stiffness ``G J / w``) and bending
about the two section axes (``E I / w``), ``w`` being the rod length the
node lumps (span x Gauss weight). This is Gauss quadrature of the strain
energy ``1/2 ∫ u^T K u ds``; with one node per span it is the midpoint rule
(joints at ``(i + 1/2) l``). Pure twist is exact for any node count
(``sum T w / GJ = T L / GJ``); large-deflection bending converges at second
order (see ``tests/mujoco/test_rod.py`` for the measured table).

The rigid pieces between nodes are cylinders of the rod's section, so the
rod's mass and its distribution are exact; the part before the first node
belongs to the parent (the clamp) and the last piece ends at the tip.
Piece ``j`` (``j = 1 .. n``) is a body whose frame sits at node ``j - 1``
with x along the rod; :meth:`RodHandles.piece_at` finds the piece and the
local offset of any arclength (where the generator welds spacers).

Hinge damping is stiffness-proportional, ``c = beta k`` (Kelvin-Voigt), so
slow motions are quasi-static and the discretisation adds no damping
pattern of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

__all__ = ["RodSection", "RodHandles", "add_rod", "node_layout", "ROD_AXIS_QUAT"]

#: Order of the three hinges of a node (outermost first).
_HINGE_ORDER = ("twist", "bend_y", "bend_z")

#: Rotates a geom's z axis (MuJoCo's cylinder axis) onto the rod axis x.
ROD_AXIS_QUAT = np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0])


@dataclass(frozen=True)
class RodSection:
    """Section properties of one rod (SI)."""

    radius_m: float
    bending_stiffness_nm2: float
    torsional_stiffness_nm2: float
    density_kg_per_m3: float


@dataclass(frozen=True)
class RodHandles:
    """Names of what one rod put into the spec."""

    name: str
    node_s_m: tuple[float, ...]  # arclength of each node (hinge triple)
    pieces: tuple[str, ...]       # body names; piece j (1-based) starts at node j-1
    joints: tuple[str, ...]       # hinge names, 3 per node
    tip_body: str                 # the last piece, ending at s = L

    def piece_at(self, s_m: float) -> tuple[str, float]:
        """(body name, x in that body's frame) of the rod point at arclength ``s_m`` (s > first node)."""
        nodes = np.asarray(self.node_s_m)
        j = int(np.searchsorted(nodes, s_m, side="right"))  # nodes[j-1] <= s < nodes[j]
        if j < 1:
            raise ValueError(f"{self.name}: s = {s_m:g} m lies on the clamped part (before the first node)")
        return self.pieces[j - 1], float(s_m - nodes[j - 1])


def node_layout(length_m: float, n_spans: int, nodes_per_span: int) -> tuple[np.ndarray, np.ndarray]:
    """Node arclengths and the rod length each node lumps (Gauss-Legendre points of each span).

    The rod is cut into ``n_spans`` equal spans (between spacers on the
    robot); each span gets ``nodes_per_span`` nodes at its Gauss-Legendre
    points, each lumping the span length times its Gauss weight. One node per
    span is the midpoint rule. Two or more integrate the bending energy of a
    span exactly when the moment varies linearly along it (the clamped-clamped
    S-shape between two spacers, which is how a chain resists torsion and
    out-of-plane bending); the midpoint rule with ``n`` equal segments would
    overestimate that stiffness by ``n^2 / (n^2 - 1)`` (+33 % for n = 2).
    Returns ``(s, w)``, each of shape ``(n_spans * nodes_per_span,)``.
    """
    if n_spans < 1 or nodes_per_span < 1:
        raise ValueError(f"node_layout: n_spans and nodes_per_span must be >= 1, got {n_spans}, {nodes_per_span}")
    xg, wg = np.polynomial.legendre.leggauss(nodes_per_span)
    span = length_m / n_spans
    starts = span * np.arange(n_spans)
    s = (starts[:, None] + span * 0.5 * (xg[None, :] + 1.0)).ravel()
    w = np.tile(span * 0.5 * wg, n_spans)
    return s, w


def add_rod(parent: mujoco.MjsBody, *, name: str, origin_m: np.ndarray, length_m: float, n_spans: int,
            nodes_per_span: int, section: RodSection, damping_time_s: float, twist_armature_kg_m2: float,
            rgba: tuple[float, float, float, float] = (0.9, 0.85, 0.6, 1.0)) -> RodHandles:
    """Add a rod along +x of ``parent``'s frame, starting at ``origin_m`` (its clamp).

    Nodes from :func:`node_layout`; body names are ``{name}/seg{j:02d}``
    (``j = 1 .. n``), joint names ``{name}/seg{j:02d}/{twist,bend_y,bend_z}``.
    """
    s_nodes, w_nodes = node_layout(float(length_m), n_spans, nodes_per_span)
    n = s_nodes.size
    r = section.radius_m
    origin = np.asarray(origin_m, dtype=float)
    geom_kw = dict(type=mujoco.mjtGeom.mjGEOM_CYLINDER, quat=ROD_AXIS_QUAT, density=section.density_kg_per_m3,
                   contype=0, conaffinity=0, rgba=list(rgba), group=0)
    # Clamped part [0, s_0]: belongs to the parent.
    parent.add_geom(name=f"{name}/clamped", size=[r, s_nodes[0] / 2, 0], pos=origin + [s_nodes[0] / 2, 0, 0],
                    **geom_kw)
    ends = np.append(s_nodes[1:], float(length_m))
    body, pieces, joints = parent, [], []
    for j in range(1, n + 1):
        piece_len = ends[j - 1] - s_nodes[j - 1]
        pos = origin + [s_nodes[0], 0, 0] if j == 1 else np.array([s_nodes[j - 1] - s_nodes[j - 2], 0.0, 0.0])
        seg = f"{name}/seg{j:02d}"
        body = body.add_body(name=seg, pos=pos)
        w = w_nodes[j - 1]
        hinges = (("twist", (1, 0, 0), section.torsional_stiffness_nm2 / w, twist_armature_kg_m2),
                  ("bend_y", (0, 1, 0), section.bending_stiffness_nm2 / w, 0.0),
                  ("bend_z", (0, 0, 1), section.bending_stiffness_nm2 / w, 0.0))
        for jname, axis, k, arm in sorted(hinges, key=lambda h: _HINGE_ORDER.index(h[0])):
            body.add_joint(name=f"{seg}/{jname}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis),
                           stiffness=k, damping=damping_time_s * k, armature=arm)
            joints.append(f"{seg}/{jname}")
        body.add_geom(name=f"{seg}/geom", size=[r, piece_len / 2, 0], pos=[piece_len / 2, 0, 0], **geom_kw)
        pieces.append(seg)
    return RodHandles(name, tuple(float(x) for x in s_nodes), tuple(pieces), tuple(joints), pieces[-1])


def build_cantilever(section: RodSection, length_m: float, *, n_spans: int, nodes_per_span: int,
                     timestep_s: float = 0.002, damping_time_s: float = 0.02,
                     twist_armature_kg_m2: float = 1e-7, gravity: bool = False) -> mujoco.MjModel:
    """One rod of the generator's discretisation as a cantilever along +x, clamped at the origin.

    Used to check the discretisation against the elastica and ``T L / G J``.
    The model has a site ``tip`` at ``s = L`` on the last body; apply loads
    there with ``mj_applyFT``. ``gravity=False`` gives a weightless rod.
    """
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.option.gravity = [0.0, -9.81, 0.0] if gravity else [0.0, 0.0, 0.0]
    spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    base = spec.worldbody.add_body(name="clamp")
    rh = add_rod(base, name="rod", origin_m=np.zeros(3), length_m=length_m, n_spans=n_spans,
                 nodes_per_span=nodes_per_span, section=section, damping_time_s=damping_time_s,
                 twist_armature_kg_m2=twist_armature_kg_m2)
    spec.body(rh.tip_body).add_site(name="tip", pos=[length_m - rh.node_s_m[-1], 0, 0])
    return spec.compile()
