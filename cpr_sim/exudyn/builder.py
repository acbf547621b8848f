"""Exudyn model of the RFRFR robot built from a :class:`~cpr_sim.params.RobotParams`.

Every rod is its own chain of ``ObjectBeamGeometricallyExact`` elements on
``NodeRigidBodyRxyz`` nodes (geometrically exact 3D beam: extension, shear,
bending in two planes, torsion). Nodes with Euler parameters were not used:
with Exudyn 1.13.6 their Newton Jacobian disagreed with finite differences by
~1.5 % and the static solver stalled; with Rxyz nodes it converges
quadratically. Rxyz angles are singular only at rot_y = +-90 deg, which an
(almost) planar robot never reaches.

Layout (world frame F0: motor axis z, gravity -y; ``cpr_sim.chains`` gives
the rod z offsets and spacer arc lengths shared with the MuJoCo model)::

    ground --CoordinateConstraints(x,y,z,rx,ry fixed; rz = q - q_ref)--> motor1 body
    motor1 --GenericJoint (clamp)--> base node of each inner rod (4 rods, z = rod_z_offsets(4, h, 0))
    ground ... motor2 body --clamp--> base node of each outer rod (2 x 2 rods at z = +-z_o +- h/2)
    spacer k of a chain (rigid body) --GenericJoint--> node at s_k of every rod of that chain
    inner rod tips --clamp--> EE body (mass, inertia, centre of mass on the joint axis)
    outer rod tips --clamp--> outer-tip body --GenericJoint, free about z--> EE body (revolute)

The model is built at the assembly pose :data:`cpr_sim.paths.ASSEMBLY_Q_RAD`
(both clamps at -90 deg, rods straight along -y, unstressed). Motor angles are
then set with :meth:`ExudynModel.set_motor_angles` (constraint offsets).
Names are hierarchical (``inner/rod2/node07``, ``outer_pos/spacer3``) and
every handle a caller needs is in :class:`ExudynModel`; nothing else needs
item indices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .lib import exudyn_module, item_interface
from ..chains import outer_tip_mass_kg, rod_z_offsets, spacer_arclengths
from ..params import RobotParams, require_coaxial
from ..paths import ASSEMBLY_Q_RAD
from .settings import ExudynSettings

__all__ = ["ExudynModel", "RodModel", "build_model", "build_rod", "build_cantilever", "beam_section_matrices",
           "SHEAR_COEFFICIENT_CIRCLE"]

#: Timoshenko shear coefficient of a solid circular section, 6 (1 + nu) / (7 + 6 nu) at nu = 0.3.
SHEAR_COEFFICIENT_CIRCLE = 6 * 1.3 / (7 + 6 * 0.3)

# Transmission bodies: fully guided by the motor constraints, so their inertia
# only has to make the mass matrix regular (values chosen, not physical).
MOTOR_MASS_KG = 0.05
MOTOR_INERTIA_KG_M2 = 1e-5



def beam_section_matrices(robot: RobotParams, settings: ExudynSettings) -> dict[str, Any]:
    """Section data of one rod: 6x6 stiffness / damping (strains: axial, shear y, shear z, torsion,
    bending y, bending z), mass per length, 3x3 rotary inertia per length."""
    r = robot.rods
    ea = r.youngs_modulus_pa * r.area_m2
    ga = SHEAR_COEFFICIENT_CIRCLE * r.shear_modulus_pa * r.area_m2
    k = np.diag([ea, ga, ga, r.torsional_stiffness_nm2, r.bending_stiffness_nm2, r.bending_stiffness_nm2])
    rho = r.density_kg_per_m3
    return {"stiffness": k, "damping": settings.rayleigh_beta_s * k, "mass_per_length": r.linear_density_kg_per_m,
            "inertia": rho * np.diag([r.polar_moment_m4, r.second_moment_m4, r.second_moment_m4])}


def rod_section(robot: RobotParams, settings: ExudynSettings):
    exu = exudyn_module()
    m = beam_section_matrices(robot, settings)
    sec = exu.BeamSection()
    sec.stiffnessMatrix = m["stiffness"].tolist()
    sec.dampingMatrix = m["damping"].tolist()
    sec.massPerLength = m["mass_per_length"]
    sec.inertia = m["inertia"].tolist()
    return sec


def add_rod(mbs, name: str, start: np.ndarray, angle_rad: float, length: float, n_el: int, section,
             radius: float, gravity: np.ndarray) -> tuple[list[int], list[int]]:
    """Straight rod from ``start`` along (cos a, sin a, 0); returns (node indices, element indices).

    Self-weight is applied as mass-proportional loads on the elements (consistent with their mass).
    """
    eii = item_interface()
    d = np.array([math.cos(angle_rad), math.sin(angle_rad), 0.0])
    nodes = [mbs.AddNode(eii.NodeRigidBodyRxyz(name=f"{name}/node{i:02d}",
                                               referenceCoordinates=list(start + d * length * i / n_el)
                                               + [0.0, 0.0, angle_rad]))
             for i in range(n_el + 1)]
    elements = []
    for i in range(n_el):
        e = mbs.AddObject(eii.ObjectBeamGeometricallyExact(name=f"{name}/el{i:02d}", nodeNumbers=[nodes[i], nodes[i + 1]],
                                                           length=length / n_el, sectionData=section))
        elements.append(e)
        if np.any(gravity):
            mk = mbs.AddMarker(eii.MarkerBodyMass(name=f"{name}/el{i:02d}/mass", bodyNumber=e))
            mbs.AddLoad(eii.LoadMassProportional(name=f"{name}/el{i:02d}/gravity", markerNumber=mk,
                                                 loadVector=list(gravity)))
    return nodes, elements


@dataclass
class RodModel:
    """A single cantilever rod (tests): clamped at the origin, along +x, loads at the tip."""

    system_container: Any
    mbs: Any
    nodes: list[int]
    elements: list[int]
    tip_force_load: int
    tip_torque_load: int
    length_m: float

    def set_tip_load(self, force_n=(0.0, 0.0, 0.0), torque_nm=(0.0, 0.0, 0.0)) -> None:
        self.mbs.SetLoadParameter(self.tip_force_load, "loadVector", [float(v) for v in force_n])
        self.mbs.SetLoadParameter(self.tip_torque_load, "loadVector", [float(v) for v in torque_nm])

    def tip_position(self) -> np.ndarray:
        exu = exudyn_module()
        return np.asarray(self.mbs.GetNodeOutput(self.nodes[-1], exu.OutputVariableType.Position))

    def tip_rotation(self) -> np.ndarray:
        exu = exudyn_module()
        return np.asarray(self.mbs.GetNodeOutput(self.nodes[-1], exu.OutputVariableType.RotationMatrix)).reshape(3, 3)


def build_rod(robot: RobotParams, *, n_elements: int | None = None, settings: ExudynSettings | None = None,
              gravity: bool = False) -> RodModel:
    """One rod of ``robot`` as a cantilever along +x, clamped at the origin (the builder's rod, alone).

    ``n_elements`` defaults to the robot's count, ``(n_b + 1) * elements_per_segment``.
    """
    settings = settings or ExudynSettings()
    if n_elements is None:
        n_elements = (robot.chains.connecting_constraints + 1) * settings.elements_per_segment
    m = beam_section_matrices(robot, settings)
    g = np.asarray(robot.model.gravity_m_per_s2) if gravity else np.zeros(3)
    return build_cantilever(robot.geometry.flexible_length_m, m["stiffness"], n_elements=n_elements,
                            mass_per_length=m["mass_per_length"], inertia_per_length=m["inertia"], gravity=g,
                            damping=m["damping"])


def build_cantilever(length_m: float, stiffness, *, n_elements: int, mass_per_length: float,
                     inertia_per_length, gravity=(0.0, 0.0, 0.0), damping=None) -> RodModel:
    """A straight cantilever along +x clamped at the origin, from raw section data.

    ``stiffness``: 6x6 section stiffness (axial, shear y, shear z, torsion,
    bending about local y, bending about local z); used by :func:`build_rod`
    and by tests with non-circular sections (lateral-torsional buckling).
    """
    exu, eii = exudyn_module(), item_interface()
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 1:
        raise ValueError(f"build_cantilever: n_elements must be an integer >= 1, got {n_elements!r}")
    if not (math.isfinite(length_m) and length_m > 0):
        raise ValueError(f"build_cantilever: length_m must be finite and > 0, got {length_m!r}")
    k = np.asarray(stiffness, dtype=float)
    if k.shape != (6, 6):
        raise ValueError(f"build_cantilever: stiffness must be 6x6, got shape {k.shape}")
    sec = exu.BeamSection()
    sec.stiffnessMatrix = k.tolist()
    sec.dampingMatrix = (np.zeros((6, 6)) if damping is None else np.asarray(damping, float)).tolist()
    sec.massPerLength = float(mass_per_length)
    sec.inertia = np.asarray(inertia_per_length, dtype=float).tolist()
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes, elements = add_rod(mbs, "rod", np.zeros(3), 0.0, length_m, n_elements, sec, 0.0,
                               np.asarray(gravity, dtype=float))
    ground = mbs.AddObject(eii.ObjectGround(name="ground"))
    mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    m0 = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddObject(eii.ObjectJointGeneric(name="clamp", markerNumbers=[mg, m0]))
    mt = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nodes[-1]))
    lf = mbs.AddLoad(eii.LoadForceVector(name="tip_force", markerNumber=mt, loadVector=[0.0, 0.0, 0.0]))
    lt = mbs.AddLoad(eii.LoadTorqueVector(name="tip_torque", markerNumber=mt, loadVector=[0.0, 0.0, 0.0]))
    mbs.Assemble()
    return RodModel(sc, mbs, nodes, elements, lf, lt, float(length_m))


@dataclass
class ExudynModel:
    """The built robot and named handles to everything callers need (Exudyn item indices)."""

    robot: RobotParams
    settings: ExudynSettings
    system_container: Any
    mbs: Any
    q_ref_rad: tuple[float, float]
    motor_nodes: dict[str, int]
    motor_constraints: dict[str, int]       # the rz CoordinateConstraint of each motor (offset = q - q_ref)
    ee_node: int
    ee_body: int
    outer_tip_node: int
    outer_tip_body: int
    ee_joint: int                           # revolute GenericJoint EE <-> outer tip (free about z)
    spacer_bodies: dict[str, list[int]]     # chain name -> spacer bodies in order of arc length
    spacer_nodes: dict[str, list[int]]
    rod_nodes: dict[str, list[int]]         # "inner/rod0" -> nodes base..tip
    rod_elements: dict[str, list[int]]
    clamps: dict[str, int]                  # "inner/rod0/base", "inner/rod0/tip", "inner/rod0/spacer3"
    imperfection_load: int
    chains: dict[str, dict[str, Any]] = field(default_factory=dict)  # layout: z offsets, spacer s, motor

    # ------------------------------------------------------------------ motors
    def motor_angles(self) -> tuple[float, float]:
        """Current commanded motor angles (rad), from the constraint offsets."""
        o = [self.mbs.GetObjectParameter(self.motor_constraints[m], "offset") for m in ("motor1", "motor2")]
        return (self.q_ref_rad[0] + o[0], self.q_ref_rad[1] + o[1])

    def set_motor_angles(self, q_a_rad) -> None:
        """Command the motor angles (rad): sets the rz CoordinateConstraint offsets (no solve)."""
        q = np.asarray(q_a_rad, dtype=float)
        if q.shape != (2,) or not np.all(np.isfinite(q)):
            raise ValueError(f"set_motor_angles: q_a_rad must be two finite angles (rad), got {q_a_rad!r}")
        for i, m in enumerate(("motor1", "motor2")):
            self.mbs.SetObjectParameter(self.motor_constraints[m], "offset", float(q[i] - self.q_ref_rad[i]))

    def set_imperfection(self, force_z_n: float) -> None:
        self.mbs.SetLoadParameter(self.imperfection_load, "loadVector", [0.0, 0.0, float(force_z_n)])

    # ------------------------------------------------------------------ outputs
    def ee_position(self) -> np.ndarray:
        """EE joint-axis point (m), shape (3,)."""
        exu = exudyn_module()
        return np.asarray(self.mbs.GetNodeOutput(self.ee_node, exu.OutputVariableType.Position), dtype=float)

    def ee_rotation(self) -> np.ndarray:
        exu = exudyn_module()
        return np.asarray(self.mbs.GetNodeOutput(self.ee_node, exu.OutputVariableType.RotationMatrix),
                          dtype=float).reshape(3, 3)

    def ee_velocity(self) -> np.ndarray:
        exu = exudyn_module()
        return np.asarray(self.mbs.GetNodeOutput(self.ee_node, exu.OutputVariableType.Velocity), dtype=float)

    @property
    def n_ode2(self) -> int:
        return int(self.mbs.systemData.ODE2Size())

    def out_of_plane_mask(self) -> np.ndarray:
        """Boolean mask over the ODE2 coordinates: z, rot_x, rot_y of every node (out-of-plane DOFs)."""
        mask = np.zeros(self.n_ode2, dtype=bool)
        for n in range(self.mbs.systemData.NumberOfNodes()):
            ltg = self.mbs.GetNodeODE2Index(n)
            if ltg < 0:
                continue
            if self.mbs.GetNode(n)["nodeType"] == "RigidBodyRxyz":
                mask[ltg + 2] = mask[ltg + 3] = mask[ltg + 4] = True
        return mask

    def describe(self) -> dict[str, Any]:
        """Counts of what was built (for reports and the exported script)."""
        return {"rods": len(self.rod_nodes), "elements_per_rod": len(next(iter(self.rod_elements.values()))),
                "spacers": sum(len(v) for v in self.spacer_bodies.values()),
                "ode2_coordinates": self.n_ode2, "algebraic_equations": int(self.mbs.systemData.AEsize())}


def _box_inertia(m: float, a: float, b: float, c: float) -> list[float]:
    return [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]


@dataclass
class _Assembly:
    """The system under construction and the item builders the parts share (see :func:`build_model`)."""

    mbs: Any
    gravity: np.ndarray
    ground_coord: int

    def rigid_body(self, name: str, pos, angle: float, mass: float, inertia_diag,
                   gravity: bool = True) -> tuple[int, int]:
        eii, mbs = item_interface(), self.mbs
        n = mbs.AddNode(eii.NodeRigidBodyRxyz(name=f"{name}/node", referenceCoordinates=list(pos) + [0.0, 0.0, angle]))
        b = mbs.AddObject(eii.ObjectRigidBody(name=name, nodeNumber=n, mass=mass,
                                              inertia=list(inertia_diag) + [0.0, 0.0, 0.0]))
        if gravity and np.any(self.gravity):
            mk = mbs.AddMarker(eii.MarkerBodyMass(name=f"{name}/mass", bodyNumber=b))
            mbs.AddLoad(eii.LoadMassProportional(name=f"{name}/gravity", markerNumber=mk, loadVector=list(self.gravity)))
        return n, b

    def clamp(self, name: str, body: int, local_pos, node: int, axes=(1, 1, 1, 1, 1, 1)) -> int:
        eii, mbs = item_interface(), self.mbs
        m0 = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=[float(v) for v in local_pos]))
        m1 = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=node))
        return mbs.AddObject(eii.ObjectJointGeneric(name=name, markerNumbers=[m0, m1], constrainedAxes=list(axes)))


def _add_motors(a: _Assembly) -> tuple[dict, dict, dict]:
    """The motor bodies, each held by six coordinate constraints (the rz one drives it); motor 2 drives both
    outer chains through one body (the transmission). Returns (nodes, rz constraints, bodies) by motor."""
    eii = item_interface()
    motor_nodes, motor_constraints, motor_bodies = {}, {}, {}
    for i, m in enumerate(("motor1", "motor2")):
        n, b = a.rigid_body(m, (0.0, 0.0, 0.0), ASSEMBLY_Q_RAD[i], MOTOR_MASS_KG, [MOTOR_INERTIA_KG_M2] * 3,
                            gravity=False)
        for c in range(6):
            mc = a.mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n, coordinate=c))
            obj = a.mbs.AddObject(eii.ObjectConnectorCoordinate(name=f"{m}/coord{c}",
                                                                markerNumbers=[a.ground_coord, mc], offset=0.0))
            if c == 5:
                motor_constraints[m] = obj
        motor_nodes[m], motor_bodies[m] = n, b
    return motor_nodes, motor_constraints, motor_bodies


def _add_end_effector(a: _Assembly, robot: RobotParams, settings: ExudynSettings) -> dict[str, int]:
    """The EE body and the outer-tip body on the joint axis, their revolute joint and the imperfection load."""
    eii, mbs = item_interface(), a.mbs
    geo, ch, sp, ee = robot.geometry, robot.chains, robot.spacers, robot.end_effector
    q0 = ASSEMBLY_Q_RAD
    tip_r = geo.rigid_base_length_m + geo.flexible_length_m + geo.rigid_tip_length_m
    ee_pos = tip_r * np.array([math.cos(q0[0]), math.sin(q0[0]), 0.0])
    ee_node, ee_body = a.rigid_body("ee", ee_pos, q0[0], ee.mass_kg, ee.inertia_kg_m2)
    if any(ee.com_offset_m):
        raise NotImplementedError("build_model: end_effector.com_offset_m must be [0, 0, 0] (centre of mass on the "
                                  f"joint axis) for the Exudyn backend, got {ee.com_offset_m}")
    span_outer = 2 * ch.outer_chain_offset_m + (ch.outer_rods - 1) * ch.rod_spacing_m + robot.rods.diameter_m
    ot_mass = outer_tip_mass_kg(robot)  # carries both outer chains' clamps: two spacers' mass
    outer_tip_node, outer_tip_body = a.rigid_body("outer_tip", ee_pos, q0[1], ot_mass,
                                                  _box_inertia(ot_mass, sp.length_along_rod_m, sp.width_m, span_outer))
    me = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ee_body, localPosition=[0.0, 0.0, 0.0]))
    mo = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=outer_tip_body, localPosition=[0.0, 0.0, 0.0]))
    ee_joint = mbs.AddObject(eii.ObjectJointGeneric(name="ee_joint", markerNumbers=[me, mo],
                                                    constrainedAxes=[1, 1, 1, 1, 1, 0]))
    mi = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=ee_node))
    imperfection = mbs.AddLoad(eii.LoadForceVector(name="ee/imperfection", markerNumber=mi,
                                                   loadVector=[0.0, 0.0, settings.imperfection_force_n]))
    return {"ee_node": ee_node, "ee_body": ee_body, "outer_tip_node": outer_tip_node,
            "outer_tip_body": outer_tip_body, "ee_joint": ee_joint, "imperfection_load": imperfection}


def _add_chains(a: _Assembly, robot: RobotParams, settings: ExudynSettings, motor_bodies: dict,
                ee: dict[str, int]) -> dict[str, dict]:
    """Every chain: its spacer bodies, its rods (beam elements) and the clamps of each rod to the motor, the
    spacers and its tip body. Returns the handles (chains, rod_nodes, rod_elements, clamps, spacer_bodies,
    spacer_nodes) by name."""
    geo, ch, sp = robot.geometry, robot.chains, robot.spacers
    q0, h = ASSEMBLY_Q_RAD, ch.rod_spacing_m
    L, rb, rt = geo.flexible_length_m, geo.rigid_base_length_m, geo.rigid_tip_length_m
    n_el = (ch.connecting_constraints + 1) * settings.elements_per_segment
    section = rod_section(robot, settings)
    chains = {
        "inner": {"motor": "motor1", "z": rod_z_offsets(ch.inner_rods, h, 0.0), "tip_body": ee["ee_body"],
                  "centre": 0.0},
        "outer_pos": {"motor": "motor2", "z": rod_z_offsets(ch.outer_rods, h, ch.outer_chain_offset_m),
                      "tip_body": ee["outer_tip_body"], "centre": ch.outer_chain_offset_m},
        "outer_neg": {"motor": "motor2", "z": rod_z_offsets(ch.outer_rods, h, -ch.outer_chain_offset_m),
                      "tip_body": ee["outer_tip_body"], "centre": -ch.outer_chain_offset_m},
    }
    s_sp = spacer_arclengths(L, ch.connecting_constraints)
    out = {"chains": chains, "rod_nodes": {}, "rod_elements": {}, "clamps": {}, "spacer_bodies": {},
           "spacer_nodes": {}}
    clamps = out["clamps"]
    for cname, c in chains.items():
        angle = q0[0] if c["motor"] == "motor1" else q0[1]
        d = np.array([math.cos(angle), math.sin(angle), 0.0])
        c["spacer_s_m"] = s_sp
        span = (len(c["z"]) - 1) * h + robot.rods.diameter_m
        bodies, nodes_sp = out["spacer_bodies"].setdefault(cname, []), out["spacer_nodes"].setdefault(cname, [])
        for k, s in enumerate(s_sp):
            n, b = a.rigid_body(f"{cname}/spacer{k}", d * (rb + s) + np.array([0, 0, c["centre"]]), angle, sp.mass_kg,
                                _box_inertia(sp.mass_kg, sp.length_along_rod_m, sp.width_m, span))
            bodies.append(b)
            nodes_sp.append(n)
        for j, z in enumerate(c["z"]):
            rname = f"{cname}/rod{j}"
            nodes, els = add_rod(a.mbs, rname, d * rb + np.array([0.0, 0.0, z]), angle, L, n_el, section,
                                 robot.rods.radius_m, a.gravity)
            out["rod_nodes"][rname], out["rod_elements"][rname] = nodes, els
            clamps[f"{rname}/base"] = a.clamp(f"{rname}/base", motor_bodies[c["motor"]], (rb, 0.0, z), nodes[0])
            for k in range(len(s_sp)):
                node = nodes[(k + 1) * settings.elements_per_segment]
                clamps[f"{rname}/spacer{k}"] = a.clamp(f"{rname}/spacer{k}", bodies[k],
                                                       (0.0, 0.0, z - c["centre"]), node)
            clamps[f"{rname}/tip"] = a.clamp(f"{rname}/tip", c["tip_body"], (-rt, 0.0, z), nodes[-1])
    return out


def build_model(robot: RobotParams, settings: ExudynSettings | None = None) -> ExudynModel:
    """Build the Exudyn model of ``robot`` at the assembly pose (both motors at -90 deg).

    Returns an :class:`ExudynModel` (assembled; motor angles = assembly pose).
    ``robot.model.outer_legs`` does not matter here: the detailed model always
    has both outer chains at +-z_o (that is what it checks the lumped leg against).
    Composed of part builders, called in this order (the order fixes Exudyn's
    item numbers): ground, motors, end effector, chains.
    """
    exu, eii = exudyn_module(), item_interface()
    settings = settings or ExudynSettings()
    require_coaxial(robot)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    mbs.AddObject(eii.ObjectGround(name="ground"))
    ground_node = mbs.AddNode(eii.NodePointGround(name="ground/node"))
    ground_coord = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))
    a = _Assembly(mbs, np.asarray(robot.model.gravity_m_per_s2, dtype=float), ground_coord)
    motor_nodes, motor_constraints, motor_bodies = _add_motors(a)
    ee = _add_end_effector(a, robot, settings)
    parts = _add_chains(a, robot, settings, motor_bodies, ee)
    mbs.Assemble()
    return ExudynModel(robot=robot, settings=settings, system_container=sc, mbs=mbs, q_ref_rad=tuple(ASSEMBLY_Q_RAD),
                       motor_nodes=motor_nodes, motor_constraints=motor_constraints, **ee, **parts)
