"""MJCF generator: the RFRFR robot with every rod, spacer, clamp and joint (mjSpec).

The model is built with MuJoCo's ``mjSpec`` API (objects, no XML strings) in
the **assembly pose** of ``cpr_sim.paths.ASSEMBLY_Q_RAD``: both motors at
-90 deg, every rod straight and hanging along gravity (-y), unstressed. The
welds that close the loops take their reference pose from that
configuration (MuJoCo computes a weld's relative pose at ``qpos0`` when none
is given), so the assembly pose is exactly stress free.

Kinematic tree (names are deterministic and hierarchical)::

    world
    ├─ motor1            hinge "motor1" about z, position servo "motor1/inner_chain_angle_rad"
    │   └─ inner/rod0/seg01 … seg{n}     (3 hinges per node, see rod.py)
    │       ├─ inner/spacer{k}           rigid child of rod 0 at s_k
    │       └─ ee                         inner chain clamped to the EE body E_A
    │           └─ outer_tip              hinge "ee/joint" about z: E_B + E_C
    │   └─ inner/rod{1,2,3}/…            tips welded to ee, pieces welded to spacers
    └─ motor2            hinge "motor2": ONE motor drives both outer chains,
    │                    position servo "motor2/outer_chains_angle_rad"
        ├─ outer_pos/rod{0,1}/…          chain centred at z = +z_o
        └─ outer_neg/rod{0,1}/…          chain centred at z = -z_o
                                          (all outer tips welded to outer_tip)

Closed loops are weld equalities (rod piece -> spacer, rod tip -> EE or
outer tip body), anchored at the rod's own point. The motor angle is the
hinge position itself (the hinge ``ref`` is the assembly angle), so
``qpos[motor] = q_a`` and ``ctrl = q_a`` command (radians, limited to
``MOTOR_CTRL_RANGE_RAD``).

**Standalone use.** The model carries a keyframe ``assembly`` (every
``qpos`` at the assembly pose, ``ctrl`` at the assembly motor angles): reset
to it (``mj_resetDataKeyframe(model, data, model.key("assembly").id)``, or
the viewer's *Load key*) and the robot starts at rest. A plain reset
(``ctrl = 0``) would drive both motors from -90 deg to 0 deg on the first
step. The out-of-plane imperfection force of :class:`MujocoSettings` is a
run-time load (``xfrc_applied``, set by the runner) and is not in the file.

Layout comes from :func:`cpr_sim.chains.rod_z_offsets` and
:func:`cpr_sim.chains.spacer_arclengths`, the same functions the Exudyn
builder uses. A spacer is a rigid body (mass and box of the TOML's size)
attached at one point of each rod: its length along the rod only sets its
inertia and picture, not a rigid stretch of rod (a documented
simplification; the rods are flexible right up to the spacer centre).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..chains import outer_tip_mass_kg, rod_z_offsets, spacer_arclengths
from ..io import write_text
from ..params import ParameterError, RobotParams, require_coaxial
from ..paths import ASSEMBLY_Q_RAD
from ..plots import CHAIN_COLORS
from .rod import RodHandles, RodSection, add_rod
from .settings import MujocoSettings

__all__ = ["ModelHandles", "MujocoModel", "build_spec", "build_model", "export_mjcf", "CHAINS",
           "MOTOR_CTRL_RANGE_RAD"]

#: Chain names: the inner chain (motor 1) and the two outer chains (motor 2).
CHAINS = ("inner", "outer_pos", "outer_neg")

_INTEGRATOR = {"discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
               "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
               "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
               "euler": mujoco.mjtIntegrator.mjINT_EULER}
_SOLVER = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG,
           "pgs": mujoco.mjtSolver.mjSOL_PGS}

#: Index of the rod of each chain that carries the spacers (and, inner chain, the EE) in the tree
#: (mirrored for the outer chain at -z_o). Which rod carries them breaks the mirror symmetry z -> -z
#: slightly, because the welds of the other rods keep a small rotational residual (1e-5 rad): on the
#: default robot this acts like an out-of-plane EE force of ~ -9e-3 N (measured by flipping it).
_CARRIER = 0

#: Control range of both motor servos [rad]: one turn either way covers every ramp and map of the package
#: (joint-space maps span -330..150 deg); a command outside it is refused by the runner, not clamped.
MOTOR_CTRL_RANGE_RAD = (-2 * math.pi, 2 * math.pi)

_COLOURS = {chain: (*rgb, 1.0) for chain, rgb in CHAIN_COLORS.items()}


def _quat_z(angle: float) -> list[float]:
    return [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]


@dataclass(frozen=True)
class ModelHandles:
    """Names of everything callers need; resolve them with ``model.body(name)`` etc."""

    motor_joints: tuple[str, str] = ("motor1", "motor2")
    motor_actuators: tuple[str, str] = ("motor1/inner_chain_angle_rad", "motor2/outer_chains_angle_rad")
    assembly_key: str = "assembly"
    motor_bodies: tuple[str, str] = ("motor1", "motor2")
    ee_body: str = "ee"
    ee_site: str = "ee/site"
    ee_joint: str = "ee/joint"
    outer_tip_body: str = "outer_tip"
    chains: dict[str, tuple[str, ...]] = field(default_factory=dict)        # chain -> rod names
    spacer_bodies: dict[str, tuple[str, ...]] = field(default_factory=dict)  # chain -> spacer bodies
    rods: dict[str, RodHandles] = field(default_factory=dict)              # rod name -> handles
    rod_tips: dict[str, str] = field(default_factory=dict)                 # rod name -> tip body
    welds: tuple[str, ...] = ()
    segments_per_rod: int = 0


class MujocoModel:
    """A compiled model with its spec, handles and resolved indices.

    Attributes: ``robot`` (parameters), ``settings``, ``spec`` (MjSpec),
    ``model`` (MjModel), ``handles`` (:class:`ModelHandles`), and index
    arrays used by the runner (``motor_qpos``, ``motor_dof``, ``actuators``,
    ``ee_site_id``, ``ee_body_id``). ``weld_error(data)`` measures the
    closure of every weld independently of MuJoCo's residuals.
    """

    def __repr__(self) -> str:
        m = self.model
        return (f"MujocoModel({self.robot.name!r}: {m.nbody} bodies, nq = {m.nq}, nv = {m.nv}, {m.neq} welds, "
                f"time step {m.opt.timestep:g} s)")

    def __init__(self, robot: RobotParams, settings: MujocoSettings, spec: mujoco.MjSpec,
                 model: mujoco.MjModel, handles: ModelHandles) -> None:
        self.robot, self.settings, self.spec, self.model, self.handles = robot, settings, spec, model, handles
        m = model
        self.motor_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in handles.motor_joints])
        self.motor_dof = np.array([m.jnt_dofadr[m.joint(j).id] for j in handles.motor_joints])
        self.actuators = np.array([m.actuator(a).id for a in handles.motor_actuators])
        self.ee_site_id = m.site(handles.ee_site).id
        self.ee_body_id = m.body(handles.ee_body).id
        self.ee_joint_qpos = m.jnt_qposadr[m.joint(handles.ee_joint).id]
        eq = [m.equality(w) for w in handles.welds]
        self._w_b1 = np.array([m.eq_obj1id[e.id] for e in eq], dtype=int)
        self._w_b2 = np.array([m.eq_obj2id[e.id] for e in eq], dtype=int)
        # Reference: anchor in both body frames and the relative rotation, at qpos0.
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        anchors = np.array([m.eq_data[e.id][:3] for e in eq])  # in body2's frame
        x1, R1 = d.xpos[self._w_b1], d.xmat[self._w_b1].reshape(-1, 3, 3)
        x2, R2 = d.xpos[self._w_b2], d.xmat[self._w_b2].reshape(-1, 3, 3)
        world = x2 + np.einsum("kij,kj->ki", R2, anchors)
        self._w_a2 = anchors
        self._w_a1 = np.einsum("kji,kj->ki", R1, world - x1)
        self._w_rel = np.einsum("kji,kjl->kil", R1, R2)  # R1^T R2 at qpos0

    def weld_error(self, data: mujoco.MjData) -> tuple[float, float]:
        """Largest weld position error (m) and rotation error (rad) in ``data`` (after kinematics)."""
        if self._w_b1.size == 0:
            return 0.0, 0.0
        x1, R1 = data.xpos[self._w_b1], data.xmat[self._w_b1].reshape(-1, 3, 3)
        x2, R2 = data.xpos[self._w_b2], data.xmat[self._w_b2].reshape(-1, 3, 3)
        p1 = x1 + np.matmul(R1, self._w_a1[:, :, None])[:, :, 0]
        p2 = x2 + np.matmul(R2, self._w_a2[:, :, None])[:, :, 0]
        # E = rel0^T R1^T R2; tr(E) = sum_ij (R1 rel0)_ij (R2)_ij; angle from the trace.
        tr = np.sum(np.matmul(R1, self._w_rel) * R2, axis=(1, 2))
        c = np.clip((tr - 1.0) / 2.0, -1.0, 1.0)
        return float(np.max(np.linalg.norm(p1 - p2, axis=1))), float(np.max(np.arccos(c)))

    def to_xml(self) -> str:
        return self.spec.to_xml()


def _check_buildable(robot: RobotParams, settings: MujocoSettings) -> None:
    """Reject robots the generator cannot build, naming the parameter."""
    g, c, sp, rods = robot.geometry, robot.chains, robot.spacers, robot.rods
    nb = c.connecting_constraints
    if nb < 1:
        raise ParameterError(f"{robot.path}: [chains] connecting_constraints = {nb}: the detailed model needs "
                             "at least one spacer per chain (n_b >= 1)")
    if c.rod_spacing_m <= rods.diameter_m:
        raise ParameterError(f"{robot.path}: [chains] rod_spacing_m = {c.rod_spacing_m:g} m must exceed "
                             f"rods.diameter_m = {rods.diameter_m:g} m or neighbouring rods overlap")
    span = g.flexible_length_m / (nb + 1)
    if sp.length_along_rod_m >= span:
        raise ParameterError(
            f"{robot.path}: [spacers] length_along_rod_m = {sp.length_along_rod_m:g} m does not fit between "
            f"neighbouring spacers (span L/(n_b+1) = {span:g} m with connecting_constraints = {nb}); "
            "shorten the spacers or use fewer of them")
    seg = span / settings.segments_per_span
    if settings.segments_per_span < 2:
        raise ParameterError(
            f"MujocoSettings.segments_per_span = {settings.segments_per_span}: a rod needs at least 2 nodes "
            "between spacers, otherwise it cannot take the S-shape by which a chain resists torsion")
    if seg < 2 * rods.diameter_m:
        raise ParameterError(
            f"{robot.path}: rod segments of {seg * 1e3:.2f} mm (span {span * 1e3:.2f} mm / segments_per_span "
            f"{settings.segments_per_span}) are shorter than twice rods.diameter_m; the rigid-segment rod "
            "model needs slender segments: lower MujocoSettings.segments_per_span or "
            "chains.connecting_constraints")
    if sp.width_m < rods.diameter_m:
        raise ParameterError(f"{robot.path}: [spacers] width_m = {sp.width_m:g} m is narrower than the rods "
                             f"({rods.diameter_m:g} m); a spacer must enclose them")


@dataclass
class _Build:
    """What the part builders of :func:`build_spec` share: the spec under construction and its handles."""

    spec: mujoco.MjSpec
    robot: RobotParams
    settings: MujocoSettings
    chains: dict = field(default_factory=dict)
    spacers: dict = field(default_factory=dict)
    rods: dict = field(default_factory=dict)
    rod_tips: dict = field(default_factory=dict)
    welds: list = field(default_factory=list)

    def add_weld(self, name: str, body1: str, body2: str, anchor_in_body2: np.ndarray) -> None:
        data = np.zeros(12)
        data[:3] = anchor_in_body2
        data[10] = 1.0  # torquescale; relpose left zero: MuJoCo computes it at qpos0 (the assembly pose)
        self.spec.add_equality(name=name, name1=body1, name2=body2, data=list(data),
                               type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                               solref=list(self.settings.weld_solref), solimp=list(self.settings.weld_solimp))
        self.welds.append(name)


def _chain_z(robot: RobotParams) -> dict[str, float]:
    zo = robot.chains.outer_chain_offset_m
    return {"inner": 0.0, "outer_pos": zo, "outer_neg": -zo}


def _chain_rods(robot: RobotParams) -> dict[str, int]:
    c = robot.chains
    return {"inner": c.inner_rods, "outer_pos": c.outer_rods, "outer_neg": c.outer_rods}


def _new_spec(robot: RobotParams, settings: MujocoSettings) -> mujoco.MjSpec:
    """Options, rendering defaults and the scene (light, cameras, backdrop, motor axis)."""
    spec = mujoco.MjSpec()
    spec.modelname = "rfrfr_" + "".join(ch if ch.isalnum() else "_" for ch in robot.name).strip("_").lower()
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    opt = spec.option
    opt.gravity = list(robot.model.gravity_m_per_s2)
    opt.timestep = settings.timestep_s
    opt.integrator = _INTEGRATOR[settings.integrator]
    opt.solver = _SOLVER[settings.solver]
    opt.iterations = settings.solver_iterations
    opt.tolerance = settings.solver_tolerance
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT  # rods never touch: no collision work
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    spec.stat.center = [0.0, -0.1, 0.0]
    spec.stat.extent = 1.2

    wb = spec.worldbody
    wb.add_light(name="key", pos=[0.3, 0.8, 2.5], dir=[-0.1, -0.3, -1.0], castshadow=False)
    wb.add_camera(name="front", pos=[0.0, -0.05, 1.55], quat=[1, 0, 0, 0], fovy=45)
    wb.add_geom(name="backdrop", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.5, 1.5, 0.1], pos=[0, 0, -0.1],
                rgba=[0.93, 0.93, 0.95, 1], contype=0, conaffinity=0, group=2)
    wb.add_camera(name="oblique", pos=[1.4, -0.6, 1.6], xyaxes=[0.75, 0, -0.66, 0.2, 0.96, 0.23], fovy=45)
    wb.add_geom(name="motor_axis", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.004, 0.06, 0],
                rgba=[0.3, 0.3, 0.3, 1], contype=0, conaffinity=0)
    return spec


def _add_motors(b: _Build) -> dict:
    """The two motor bodies (hinge, hub, position servo) at the assembly pose; returns them by name."""
    c, settings = b.robot.chains, b.settings
    motors = {}
    for i, (mname, aname, q) in enumerate(zip(("motor1", "motor2"), ModelHandles.motor_actuators, ASSEMBLY_Q_RAD)):
        mb = b.spec.worldbody.add_body(name=mname, pos=[0, 0, 0], quat=_quat_z(q))
        mb.explicitinertial = True
        mb.ipos = [0.0, 0.0, 0.0]
        mb.mass, mb.inertia = 0.05, [1e-4, 1e-4, 1e-4]
        mb.add_joint(name=mname, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1], ref=q,
                     armature=settings.motor_armature_kg_m2)
        hub_z = 0.012 if i == 0 else c.outer_chain_offset_m + 0.012
        mb.add_geom(name=f"{mname}/hub", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.01, 0.006, hub_z],
                    pos=[0.0, 0, 0], rgba=[0.35, 0.35, 0.4, 1], contype=0, conaffinity=0, mass=0)
        act = b.spec.add_actuator(name=aname, target=mname, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                                  ctrlrange=list(MOTOR_CTRL_RANGE_RAD))
        act.set_to_position(kp=settings.motor_kp_nm_per_rad, kv=settings.motor_kv_nms_per_rad)
        motors[mname] = mb
    return motors


def _add_spacers(b: _Build, chain: str, rod_handles: list, carrier: int, zs: np.ndarray) -> None:
    """Spacers of ``chain``: rigid children of the carrier rod, welded to every other rod of the chain."""
    robot = b.robot
    c, rods, sp = robot.chains, robot.rods, robot.spacers
    zc, nr = _chain_z(robot)[chain], _chain_rods(robot)[chain]
    names = []
    sz = 0.5 * (nr - 1) * c.rod_spacing_m + 0.5 * rods.diameter_m + 0.001
    a, b_ = sp.length_along_rod_m, sp.width_m
    for kk, s in enumerate(spacer_arclengths(robot.geometry.flexible_length_m, c.connecting_constraints), start=1):
        piece0, x_local = rod_handles[carrier].piece_at(s)
        sname = f"{chain}/spacer{kk}"
        body = b.spec.body(piece0).add_body(name=sname, pos=[x_local, 0, zc - zs[carrier]])
        body.explicitinertial = True
        body.ipos = [0.0, 0.0, 0.0]  # MJCF export writes <inertial> only with ipos set
        body.mass = sp.mass_kg
        body.inertia = [sp.mass_kg / 12 * (b_**2 + (2 * sz) ** 2), sp.mass_kg / 12 * (a**2 + (2 * sz) ** 2),
                        sp.mass_kg / 12 * (a**2 + b_**2)]
        body.add_geom(name=f"{sname}/geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=[a / 2, b_ / 2, sz],
                      rgba=[0.15, 0.15, 0.15, 0.9], contype=0, conaffinity=0, mass=0)
        for rk in (k for k in range(nr) if k != carrier):
            b.add_weld(f"{chain}/rod{rk}/spacer{kk}", rod_handles[rk].piece_at(s)[0], sname,
                       np.array([0.0, 0.0, zs[rk] - zc]))
        names.append(sname)
    b.spacers[chain] = tuple(names)


def _add_chain(b: _Build, chain: str, parent, section: RodSection) -> tuple:
    """One chain: its clamp on the motor body, its rods and its spacers; returns (carrier rod, its z)."""
    robot, settings = b.robot, b.settings
    c, rods = robot.chains, robot.rods
    L, n_spans = robot.geometry.flexible_length_m, c.connecting_constraints + 1
    x0 = robot.geometry.rigid_base_length_m
    zc, nr = _chain_z(robot)[chain], _chain_rods(robot)[chain]
    zs = rod_z_offsets(nr, c.rod_spacing_m, zc)
    half_z = 0.5 * (nr - 1) * c.rod_spacing_m + rods.diameter_m
    parent.add_geom(name=f"{chain}/clamp", type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=[max(x0, 0.002), 0.004, half_z], pos=[0.0, 0, zc], rgba=[0.2, 0.2, 0.25, 1],
                    contype=0, conaffinity=0, mass=0)
    rod_handles = []
    # Mirror-symmetric carriers for the outer chains (+z_o: its first rod, -z_o: its last one).
    carrier = (nr - 1 - _CARRIER % nr) if chain == "outer_neg" else _CARRIER % nr
    for k, z in enumerate(zs):
        rh = add_rod(parent, name=f"{chain}/rod{k}", origin_m=np.array([x0, 0.0, z]), length_m=L,
                     n_spans=n_spans, nodes_per_span=settings.segments_per_span, layout=settings.node_layout,
                     section=section,
                     damping_time_s=settings.rod_damping_time_s,
                     twist_armature_kg_m2=settings.twist_armature_kg_m2, rgba=_COLOURS[chain])
        rod_handles.append(rh)
        b.rods[rh.name] = rh
        b.rod_tips[rh.name] = rh.tip_body
    b.chains[chain] = tuple(r.name for r in rod_handles)
    _add_spacers(b, chain, rod_handles, carrier, zs)
    return rod_handles[carrier], zs[carrier]


def _add_end_effector(b: _Build, carrier, carrier_z: float) -> None:
    """The EE body (E_A) on the inner carrier rod's tip, welded to the other inner rods, and the outer tip
    body (E_B + E_C) on the EE revolute joint, welded to every outer rod's tip."""
    robot, settings = b.robot, b.settings
    g, c, rods, ee = robot.geometry, robot.chains, robot.rods, robot.end_effector
    tip_len = g.rigid_tip_length_m
    tip_x = g.flexible_length_m - carrier.node_s_m[-1]
    eeb = b.spec.body(carrier.tip_body).add_body(name="ee", pos=[tip_x + tip_len, 0, -carrier_z])
    eeb.explicitinertial = True
    eeb.mass = ee.mass_kg
    eeb.ipos = list(ee.com_offset_m)
    eeb.inertia = list(ee.inertia_kg_m2)
    eeb.add_site(name="ee/site", size=[0.004, 0, 0], rgba=[1, 0, 0, 1])
    half_in = 0.5 * (c.inner_rods - 1) * c.rod_spacing_m + rods.diameter_m
    eeb.add_geom(name="ee/block", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015, 0.015, half_in],
                 pos=[0.0, 0, 0], rgba=[0.8, 0.2, 0.2, 1], contype=0, conaffinity=0, mass=0)
    z_in = rod_z_offsets(c.inner_rods, c.rod_spacing_m, 0.0)
    for rk in (k for k in range(c.inner_rods) if k != _CARRIER % c.inner_rods):
        b.add_weld(f"inner/rod{rk}/tip", b.rod_tips[f"inner/rod{rk}"], "ee", np.array([-tip_len, 0.0, z_in[rk]]))
    ot = eeb.add_body(name="outer_tip", pos=[0, 0, 0])
    ot.explicitinertial = True
    ot.ipos = [0.0, 0.0, 0.0]
    m_ot = outer_tip_mass_kg(robot) if settings.outer_tip_mass_kg is None else settings.outer_tip_mass_kg
    ot.mass = m_ot
    zo = c.outer_chain_offset_m
    ot.inertia = [m_ot * zo**2 / 3 + 1e-7] * 2 + [1e-7]
    ot.add_joint(name="ee/joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                 damping=settings.ee_joint_damping_nms_per_rad)
    ot.add_geom(name="outer_tip/axle", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.004, zo + 0.01, 0],
                rgba=[0.6, 0.6, 0.65, 1], contype=0, conaffinity=0, mass=0)
    for chain in ("outer_pos", "outer_neg"):
        zs = rod_z_offsets(c.outer_rods, c.rod_spacing_m, _chain_z(robot)[chain])
        for rk, z in enumerate(zs):
            rname = f"{chain}/rod{rk}"
            b.add_weld(f"{rname}/tip", b.rod_tips[rname], "outer_tip", np.array([-tip_len, 0.0, z]))


def build_spec(robot: RobotParams, settings: MujocoSettings | None = None) -> tuple[mujoco.MjSpec, ModelHandles]:
    """Build the MjSpec of ``robot`` in its assembly pose; return it with its handles.

    Composed of part builders: the scene, the motors, each chain (clamp, rods,
    spacers) and the end effector. Raises
    :class:`~cpr_sim.params.ParameterError` naming the parameter when the
    robot cannot be built (see :func:`_check_buildable`).
    """
    settings = settings or MujocoSettings()
    _check_buildable(robot, settings)
    rods = robot.rods
    require_coaxial(robot)
    section = RodSection(rods.radius_m, rods.bending_stiffness_nm2,
                         rods.torsional_stiffness_nm2 * settings.rod_twist_stiffness_scale, rods.density_kg_per_m3)
    b = _Build(_new_spec(robot, settings), robot, settings)
    motors = _add_motors(b)
    chain_motor = {"inner": "motor1", "outer_pos": "motor2", "outer_neg": "motor2"}
    carriers = {chain: _add_chain(b, chain, motors[chain_motor[chain]], section) for chain in CHAINS}
    _add_end_effector(b, *carriers["inner"])
    handles = ModelHandles(chains=b.chains, spacer_bodies=b.spacers, rods=b.rods, rod_tips=b.rod_tips,
                           welds=tuple(b.welds), segments_per_rod=settings.segments_per_span
                           * (robot.chains.connecting_constraints + 1))
    return b.spec, handles


def build_model(robot: RobotParams, settings: MujocoSettings | None = None) -> MujocoModel:
    """Build and compile the detailed model of ``robot``."""
    settings = settings or MujocoSettings()
    spec, handles = build_spec(robot, settings)
    model = spec.compile()
    # the keyframe needs nq, known once compiled; the second compile costs ~0.1 s at the default size
    spec.add_key(name=handles.assembly_key, qpos=model.qpos0.tolist(), ctrl=list(ASSEMBLY_Q_RAD))
    model = spec.compile()
    return MujocoModel(robot, settings, spec, model, handles)


def export_mjcf(robot: RobotParams, path: str | Path | None = None,
                settings: MujocoSettings | None = None) -> Path:
    """Write the generated MJCF (opens in MuJoCo's viewer: ``python -m mujoco.viewer --mjcf PATH``).

    ``path`` defaults to ``<robot file stem>.xml`` in the current directory.
    """
    mr = build_model(robot, settings)
    if path is None:
        stem = Path(robot.path).stem if robot.path != "<memory>" else "robot"
        path = Path(f"{stem}.xml")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, mr.to_xml())     # atomic: an interrupted export leaves no half file
    return path
