"""Discretisation of one elastic rod as a chain of rigid segments (mjSpec).

The rod (length ``L``) is cut into ``n_spans`` equal spans -- on the robot
the spans between two consecutive fixed points of a chain (clamp, spacers,
tip clamp) -- and every span gets ``nodes_per_span`` nodes
(:func:`node_layout`). Each node carries three hinges in series: twist about
the rod axis (stiffness ``G J / w``) and bending about the two section axes
(``E I / w``), ``w`` being the rod length the node lumps (its *cell*). The
hinge springs are a quadrature of the strain energy ``1/2 ∫ u^T K u ds``.

Two conditions make the chain second-order accurate, and the default layout
(``"centred"``) meets both for every node count:

* **The quadrature of a span is exact for quadratics**, so the clamped-clamped
  S-shape between two spacers (linear moment), by which a chain resists
  torsion and out-of-plane bending, has exactly the beam's stiffness
  ``12 E I / l^3``. (Equal segments with mid hinges -- the midpoint rule --
  overestimate it by ``n^2 / (n^2 - 1)``, +33 % for n = 2.)
* **Every rigid piece is centred on the boundary between the cells of its two
  nodes.** A piece's direction is the rotation accumulated over the cells
  before it, i.e. the rod's tangent at that cell boundary; integrating the
  position along the piece with it is then the midpoint rule (second order).
  A piece off that centre integrates the position with the tangent of another
  point, a local first-order error.

``"centred"``: equal spacing ``h`` between the nodes of a span, the first and
last nodes ``d`` from the span ends (so the piece across a spacer, of length
``2 d``, is centred on it), the cell boundaries at the piece midpoints, and
``d`` chosen so that the span's quadrature integrates ``s^2`` exactly
(``d = 0.2113 l`` for 2 nodes, 0.1388 l for 3, 0.1035 l for 4, 0.0686 l for 6;
the piece across a spacer is 0.73-0.80 h). For two nodes this is the
Gauss-Legendre rule. ``"gauss_legendre"`` (the layout before issue 11's TL
study, kept for comparison): the span's Gauss points and weights; from three
nodes on its pieces are off their cell boundaries (e.g. 0.028 l for 3 nodes),
which slowed the convergence of MuJoCo's linearised TL crossing: on the
sigma = -90 deg opening it came 0.97 / 0.57 deg before its limit at 3 / 4 nodes
per span against 0.56 / 0.30 deg with ``"centred"`` (``docs/convergence/findings.md``).
One node per span is the midpoint rule in both. Pure twist is exact for any
node count (``sum T w / GJ = T L / GJ``); large-deflection bending converges
at second order (see ``tests/mujoco/test_rod.py`` for the measured table).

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

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from .settings import NODE_LAYOUTS

__all__ = ["RodSection", "RodHandles", "add_rod", "node_layout", "NODE_LAYOUTS", "ROD_AXIS_QUAT"]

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


@functools.lru_cache(maxsize=None)
def _centred_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and cell widths of the ``"centred"`` rule on the unit span (module docstring).

    Nodes ``d + i h`` (``h = (1 - 2 d) / (n - 1)``), cell boundaries at the midpoints between nodes; ``d``
    solves ``sum w s^2 = 1/3``. That moment falls monotonically in ``d`` (checked numerically for n <= 50)
    from ``1/3 + h^2/6`` at ``d = 0`` (the trapezoid rule) to ``1/3 - 1/(12 n^2)`` at ``d = 1/(2n)`` (the
    midpoint rule), so bisection finds the one root; the rule is symmetric, so constants and ``s`` are exact
    too. The arrays are read-only (cached).
    """
    def rule(d: float) -> tuple[np.ndarray, np.ndarray]:
        s = d + (1.0 - 2.0 * d) / (n - 1) * np.arange(n)
        b = np.concatenate(([0.0], 0.5 * (s[:-1] + s[1:]), [1.0]))
        return s, np.diff(b)

    def frozen(s: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s.setflags(write=False)    # cached: callers share these arrays
        w.setflags(write=False)
        return s, w

    if n == 1:
        return frozen(np.array([0.5]), np.array([1.0]))

    lo, hi = 0.0, 0.5 / n
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        s, w = rule(mid)
        if float(w @ s**2) > 1.0 / 3.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-16:
            break
    return frozen(*rule(0.5 * (lo + hi)))


def node_layout(length_m: float, n_spans: int, nodes_per_span: int,
                layout: str = NODE_LAYOUTS[0]) -> tuple[np.ndarray, np.ndarray]:
    """Node arclengths and the rod length each node lumps (its cell), span by span.

    The rod is cut into ``n_spans`` equal spans (between spacers on the
    robot); each span gets ``nodes_per_span`` nodes of the rule ``layout``
    (:data:`NODE_LAYOUTS`; the module docstring says what each satisfies):
    ``"centred"`` (equal node spacing, every rigid piece centred on a cell
    boundary, exact for quadratics from two nodes on) or ``"gauss_legendre"``
    (the span's Gauss points and weights). One node per span is the midpoint
    rule in both. Returns ``(s, w)``, each of shape ``(n_spans * nodes_per_span,)``.
    """
    if n_spans < 1 or nodes_per_span < 1:
        raise ValueError(f"node_layout: n_spans and nodes_per_span must be >= 1, got {n_spans}, {nodes_per_span}")
    if layout == "centred":
        xs, ws = _centred_rule(int(nodes_per_span))
    elif layout == "gauss_legendre":
        xg, wg = np.polynomial.legendre.leggauss(nodes_per_span)
        xs, ws = 0.5 * (xg + 1.0), 0.5 * wg
    else:
        raise ValueError(f"node_layout: layout must be one of {', '.join(NODE_LAYOUTS)}, got {layout!r}")
    span = length_m / n_spans
    starts = span * np.arange(n_spans)
    s = (starts[:, None] + span * xs[None, :]).ravel()
    w = np.tile(span * ws, n_spans)
    return s, w


def add_rod(parent: mujoco.MjsBody, *, name: str, origin_m: np.ndarray, length_m: float, n_spans: int,
            nodes_per_span: int, section: RodSection, damping_time_s: float, twist_armature_kg_m2: float,
            rgba: tuple[float, float, float, float] = (0.9, 0.85, 0.6, 1.0),
            layout: str = NODE_LAYOUTS[0]) -> RodHandles:
    """Add a rod along +x of ``parent``'s frame, starting at ``origin_m`` (its clamp).

    Nodes from :func:`node_layout` (rule ``layout``); body names are ``{name}/seg{j:02d}``
    (``j = 1 .. n``), joint names ``{name}/seg{j:02d}/{twist,bend_y,bend_z}``.
    """
    s_nodes, w_nodes = node_layout(float(length_m), n_spans, nodes_per_span, layout)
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
                     twist_armature_kg_m2: float = 1e-7, gravity: bool = False,
                     layout: str = NODE_LAYOUTS[0]) -> mujoco.MjModel:
    """One rod of the generator's discretisation as a cantilever along +x, clamped at the origin.

    Used to check the discretisation against the elastica, the Kirchhoff rod and ``T L / G J``; ``layout``
    as in :func:`node_layout`.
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
                 twist_armature_kg_m2=twist_armature_kg_m2, layout=layout)
    spec.body(rh.tip_body).add_site(name="tip", pos=[length_m - rh.node_s_m[-1], 0, 0])
    return spec.compile()
