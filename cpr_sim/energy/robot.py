"""Continuum parallel robot description: legs, platform, joints, variable layout.

A :class:`CprModel` is a set of :class:`Leg` (each a :class:`~cpr_sim.energy.rod.Rod`
with its clamp, the motor that turns it, the rigid tip part and the joint
that attaches it to the platform) and a :class:`Platform` (mass, centre of
mass). It is general (any number of legs and motors, clamped or revolute
joints, planar or spatial); :func:`build_model` makes the RFRFR prototype
from its parameter file.

Variables (paper Section 3), stacked in one vector ``z = [q_a, x]`` with
``x = [q_d, q_p]``, ``q_d = [q_e, q_u]``:

* ``q_a`` motor angles (n_a),
* ``q_e`` elastic coordinates of every leg, in leg order,
* ``q_u`` uncontrolled platform pose: planar ``(φ)``; spatial ``(z, φ, β, γ)``,
* ``q_p`` controlled platform position ``(x, y)``.

The platform rotation is R_p = Rz(φ) Ry(β) Rx(γ): φ is the in-plane angle
(any value), β, γ small out-of-plane tilts, so the parametrisation singularity
(β = ±90°) is far outside the workspace of a nominally planar robot.
"""

from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..chains import leg_stiffnesses, outer_tip_mass_kg, spacer_arclengths
from ..params import MAX_MODES, ParameterError, RobotParams, require_coaxial
from .rod import Rod

__all__ = ["Leg", "Platform", "CprModel", "Layout", "Scales", "build_model", "model_with_stiffness", "JOINT_TYPES"]

JOINT_TYPES = ("clamped", "revolute")


@dataclass(frozen=True)
class Leg:
    """One flexible leg.

    ``clamp_position_m`` is where the flexible part starts when the motor
    angle is 0 (it turns with the motor about world z through the origin);
    the rod tangent at the clamp is Rz(q_a) e_x. ``tip_offset_m`` is the
    rigid part from the flexible tip to the attachment point, in the tip
    section frame (e_1 tangent). ``attachment_m`` is that point in the
    platform frame. A ``"clamped"`` joint also fixes the tip section frame to
    the platform frame (R_p = R_tip); a ``"revolute"`` one keeps the tip's
    e_3 axis parallel to the platform's z axis (spatial) and nothing else.
    ``point_masses`` ((s, m), ...) are rigid masses m [kg] carried at arc
    lengths s ∈ (0, L] of the flexible part (the spacers): dead loads m g at
    p(s), with the model's gravity.
    """

    name: str
    rod: Rod
    motor: int
    joint: str
    clamp_position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tip_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attachment_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rods_in_chain: int = 1
    rod_radius_m: float = 0.0
    point_masses: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if self.joint not in JOINT_TYPES:
            raise ValueError(f"Leg {self.name!r}: joint must be one of {JOINT_TYPES}, got {self.joint!r}")
        if self.motor < 0:
            raise ValueError(f"Leg {self.name!r}: motor index must be >= 0, got {self.motor}")
        for name in ("clamp_position_m", "tip_offset_m", "attachment_m"):
            v = tuple(float(a) for a in getattr(self, name))
            if len(v) != 3 or not all(map(math.isfinite, v)):
                raise ValueError(f"Leg {self.name!r}: {name} must be 3 finite numbers, got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)
        masses = []
        for item in self.point_masses:
            try:
                s, m = (float(x) for x in item)
            except (TypeError, ValueError):
                raise ValueError(f"Leg {self.name!r}: point_masses entries must be (arc_length_m, mass_kg), "
                                 f"got {item!r}") from None
            if not (math.isfinite(s) and 0.0 < s <= self.rod.length_m) or not (math.isfinite(m) and m >= 0.0):
                raise ValueError(f"Leg {self.name!r}: point mass ({s!r} m, {m!r} kg) needs 0 < s <= L = "
                                 f"{self.rod.length_m:g} m and a finite mass >= 0")
            masses.append((s, m))
        object.__setattr__(self, "point_masses", tuple(masses))

    @property
    def point_arclengths(self) -> tuple[float, ...]:
        """Arc lengths of the point masses, in their order."""
        return tuple(s for s, _ in self.point_masses)

    def n_constraints(self, planar: bool) -> int:
        if planar:
            return 3 if self.joint == "clamped" else 2
        return 6 if self.joint == "clamped" else 5


@dataclass(frozen=True)
class Platform:
    """The rigid platform (end-effector): mass and centre of mass in its frame."""

    mass_kg: float
    com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Layout:
    """Index layout of ``z = [q_a, q_e(leg 1..n), q_u, q_p]`` and of the constraints."""

    n_a: int
    leg_slices: tuple[slice, ...]
    u: slice
    p: slice
    pose_index: tuple[int, ...]      # z-index of each pose coordinate (x, y[, z], φ[, β, γ])
    constraint_slices: tuple[slice, ...]

    @property
    def n_z(self) -> int:
        return self.p.stop

    @property
    def n_x(self) -> int:
        return self.n_z - self.n_a

    @property
    def n_constraints(self) -> int:
        return self.constraint_slices[-1].stop if self.constraint_slices else 0

    @property
    def a(self) -> slice:
        return slice(0, self.n_a)

    @property
    def x(self) -> slice:
        return slice(self.n_a, self.n_z)

    @property
    def e(self) -> slice:
        return slice(self.n_a, self.u.start)

    @property
    def d(self) -> slice:
        """q_d = [q_e, q_u] (contiguous)."""
        return slice(self.n_a, self.u.stop)


@dataclass(frozen=True)
class Scales:
    """Scales of the solvers' dimensionless system (:attr:`CprModel.scales`)."""

    z: np.ndarray          # SI value = z̃ * z
    lam: np.ndarray        # SI multiplier = λ̃ * lam
    grad_rows: np.ndarray  # F̃_grad = F_grad * grad_rows  (energy / unit(z) -> dimensionless)
    con_rows: np.ndarray   # F̃_con = Φ * con_rows


@dataclass(frozen=True)
class CprModel:
    """A continuum parallel robot model (planar or spatial), ready for the solvers.

    Create the prototype with :func:`build_model`; any other robot by
    listing its legs.
    """

    name: str
    legs: tuple[Leg, ...]
    platform: Platform
    planar: bool
    gravity_m_per_s2: tuple[float, float, float] = (0.0, -9.81, 0.0)
    n_motors: int = 2
    singularity_threshold: float = 1e-5
    strain_limit: float = math.inf
    params: RobotParams | None = field(default=None, compare=False, repr=False)

    def __repr__(self) -> str:      # the legs' rods and mode tables would fill a notebook cell
        return (f"CprModel({self.name!r}: {len(self.legs)} legs, {self.layout.n_z} unknowns, "
                f"{self.layout.n_constraints} constraints)")

    def __post_init__(self) -> None:
        if not self.legs:
            raise ValueError("CprModel needs at least one leg")
        for leg in self.legs:
            if leg.rod.planar != self.planar:
                raise ValueError(f"leg {leg.name!r}: rod.planar = {leg.rod.planar} but the model is "
                                 f"{'planar' if self.planar else 'spatial'}")
            if leg.motor >= self.n_motors:
                raise ValueError(f"leg {leg.name!r} uses motor {leg.motor} but the model has {self.n_motors}")
        names = [leg.name for leg in self.legs]
        if len(set(names)) != len(names):
            raise ValueError(f"leg names must be unique, got {names}")
        object.__setattr__(self, "gravity_m_per_s2", tuple(float(g) for g in self.gravity_m_per_s2))

    @property
    def variant(self) -> str:
        return "planar" if self.planar else "spatial"

    @property
    def n_pose(self) -> int:
        return 3 if self.planar else 6

    @cached_property
    def layout(self) -> Layout:
        n_a = self.n_motors
        start = n_a
        leg_slices = []
        for leg in self.legs:
            leg_slices.append(slice(start, start + leg.rod.n_elastic))
            start += leg.rod.n_elastic
        n_u = 1 if self.planar else 4
        u = slice(start, start + n_u)
        p = slice(u.stop, u.stop + 2)
        if self.planar:  # pose (x, y, φ)
            pose = (p.start, p.start + 1, u.start)
        else:  # pose (x, y, z, φ, β, γ)
            pose = (p.start, p.start + 1, u.start, u.start + 1, u.start + 2, u.start + 3)
        cs, c0 = [], 0
        for leg in self.legs:
            m = leg.n_constraints(self.planar)
            cs.append(slice(c0, c0 + m))
            c0 += m
        return Layout(n_a, tuple(leg_slices), u, p, pose, tuple(cs))

    @cached_property
    def reference_stiffness_nm2(self) -> float:
        """Largest in-plane bending stiffness of the legs: the energy scale EI/L of the scaled equations."""
        return max(leg.rod.stiffness_nm2[0] for leg in self.legs)

    @cached_property
    def length_scale_m(self) -> float:
        return max(leg.rod.length_m for leg in self.legs)

    @cached_property
    def reach_m(self) -> float:
        """Largest distance of the platform origin from the motor axis: the shortest leg, straight."""
        return min(float(np.hypot(*leg.clamp_position_m[:2])) + leg.rod.length_m
                   + float(np.linalg.norm(leg.tip_offset_m)) + float(np.linalg.norm(leg.attachment_m))
                   for leg in self.legs)

    @cached_property
    def scales(self) -> "Scales":
        """Variable, multiplier and equation scales of the solvers' dimensionless system."""
        lay = self.layout
        L = self.length_scale_m
        energy = self.reference_stiffness_nm2 / L
        zs = np.ones(lay.n_z)
        zs[lay.e] = 1.0 / L
        for i in lay.pose_index[: (2 if self.planar else 3)]:
            zs[i] = L
        con = np.ones(lay.n_constraints)
        n_pos = 2 if self.planar else 3
        for cs in lay.constraint_slices:
            con[cs.start: cs.start + n_pos] = 1.0 / L
        return Scales(zs, energy * con, zs / energy, con)

    @cached_property
    def out_of_plane_mask(self) -> np.ndarray:
        """(n_x,) bool: the out-of-plane coordinates of x (rod q_y, q_z modes; platform z, β, γ)."""
        names = self.variable_names()[self.layout.n_a:]
        return np.array([(not self.planar) and ((".q_y" in nm) or (".q_z" in nm) or nm in ("z", "beta", "gamma"))
                         for nm in names], dtype=np.bool_)

    @cached_property
    def assembly_data(self):
        """The compiled kernels' per-leg inputs (:func:`cpr_sim.energy.assembly.build_assembly_data`)."""
        from .assembly import build_assembly_data  # assembly imports this module

        return build_assembly_data(self)

    @cached_property
    def stacked_assembly_data(self):
        """The kernel inputs stacked over legs, or None for legs of different shapes
        (:func:`cpr_sim.energy.assembly.build_stacked_assembly_data`)."""
        from .assembly import build_stacked_assembly_data  # assembly imports this module

        return build_stacked_assembly_data(self)

    @cached_property
    def measure_data(self):
        """The per-node measures' constant inputs (:func:`cpr_sim.energy.stability.build_measure_data`)."""
        from .stability import build_measure_data  # stability imports this module

        return build_measure_data(self)

    def variable_names(self) -> list[str]:
        lay = self.layout
        names = [f"q_a{i + 1}" for i in range(self.n_motors)]
        for leg in self.legs:
            nf = leg.rod.modes
            blocks = ("x",) if self.planar else ("x", "y", "z")
            names += [f"{leg.name}.q_{b}{k}" for b in blocks for k in range(nf)]
        names += ["phi"] if self.planar else ["z", "phi", "beta", "gamma"]
        names += ["x", "y"]
        assert len(names) == lay.n_z
        return names

    def with_modes(self, modes: int) -> "CprModel":
        """The same robot with N_f = ``modes`` in every leg."""
        legs = tuple(_replace_rod(leg, modes=modes) for leg in self.legs)
        return _copy(self, legs=legs)

    def with_gravity(self, gravity_m_per_s2: tuple[float, float, float]) -> "CprModel":
        return _copy(self, gravity_m_per_s2=tuple(gravity_m_per_s2))


def _replace_rod(leg: Leg, **kw) -> Leg:
    return dataclasses.replace(leg, rod=dataclasses.replace(leg.rod, **kw))


def _copy(model: CprModel, **kw) -> CprModel:
    return dataclasses.replace(model, **kw)


def check_modes(modes) -> int:
    """``modes`` (N_f, assumed modes per strain component) as an int in 1..MAX_MODES, or a ValueError."""
    import numbers

    if isinstance(modes, bool) or not isinstance(modes, numbers.Integral):
        if isinstance(modes, float) and modes.is_integer():
            modes = int(modes)
        else:
            raise ValueError(f"modes (N_f) must be a whole number, got {modes!r}")
    modes = int(modes)
    if not 1 <= modes <= MAX_MODES:
        raise ValueError(f"modes (N_f) must be between 1 and {MAX_MODES}, got {modes}: the default quadrature is "
                         f"verified up to N_f = {MAX_MODES} (the EE converges to 0.1 um by N_f = 8-16)")
    return modes


#: how :func:`build_model` carries the spacers' (and the outer tip body's) mass
SPACER_MASS_MODELS = ("bodies", "smeared", "none")


def build_model(robot: RobotParams, *, variant: str = "spatial", modes: int | None = None,
                outer_legs: str | None = None, spacer_mass: str = "bodies",
                steps: int | None = None) -> CprModel:
    """The RFRFR prototype's reference model from its parameters.

    ``variant``: ``"planar"`` (in-plane curvature, platform (x, y, φ)) or
    ``"spatial"`` (3 strain components, 6-DoF platform). ``outer_legs``
    overrides the file's ``model.outer_legs`` (``"lumped"``: one outer leg
    with 2 K_out on the mid-plane, the paper's model; ``"separate"``: one leg
    per outer chain at z = ±z_o). ``spacer_mass`` says how the spacers'
    mass enters (the paper does not say):

    * ``"bodies"`` (default): as the detailed models carry it: each spacer a point
      mass at its arc length (:func:`cpr_sim.chains.spacer_arclengths`) on
      its chain's leg, and the outer tip body
      (:func:`cpr_sim.chains.outer_tip_mass_kg`, on the joint axis) added to
      the platform;
    * ``"smeared"``: the spacers' mass spread evenly into the chains'
      distributed weight (same total, no outer tip body);
    * ``"none"``: massless spacers.

    Motor 1 (index 0) turns the inner chain, motor 2 both outer ones.
    """
    if not isinstance(robot, RobotParams):
        raise TypeError(f"build_model takes a RobotParams (cpr_sim.params.load_robot(name or file)), got "
                        f"{type(robot).__name__} {robot!r:.60}")
    if spacer_mass not in SPACER_MASS_MODELS:
        raise ValueError(f"spacer_mass must be one of {', '.join(SPACER_MASS_MODELS)}, got {spacer_mass!r}")
    if variant not in ("planar", "spatial"):
        raise ValueError(f"variant must be 'planar' or 'spatial', got {variant!r}")
    require_coaxial(robot)
    planar = variant == "planar"
    if planar and robot.model.gravity_m_per_s2[2] != 0.0:
        raise ParameterError(f"{robot.path}: [model] gravity_m_per_s2 = {list(robot.model.gravity_m_per_s2)} has an "
                         "out-of-plane (z) component, which the planar model cannot take; use the spatial model "
                         "(--model spatial) or gravity in the x-y plane")
    nf = check_modes(robot.model.modes_per_strain if modes is None else modes)
    outer = robot.model.outer_legs if outer_legs is None else outer_legs
    if outer not in ("lumped", "separate"):
        raise ValueError(f"outer_legs must be 'lumped' or 'separate', got {outer!r}")
    if outer != robot.model.outer_legs:
        robot = robot.replace({"model.outer_legs": outer})
    g = robot.geometry
    L = g.flexible_length_m
    rho_a = robot.rods.linear_density_kg_per_m
    nb = robot.chains.connecting_constraints
    spacer_per_m = nb * robot.spacers.mass_kg / L if spacer_mass == "smeared" else 0.0
    s_spacers = spacer_arclengths(L, nb) if spacer_mass == "bodies" else np.zeros(0)
    stiff = leg_stiffnesses(robot)
    r = robot.rods.radius_m
    base = (g.rigid_base_length_m, 0.0, 0.0)
    tip = (g.rigid_tip_length_m, 0.0, 0.0)

    def rod(k, n_rods, n_chains=1):
        return Rod(L, k.as_tuple(), modes=nf, planar=planar,
                   linear_density_kg_per_m=n_chains * (n_rods * rho_a + spacer_per_m), steps=steps)

    def spacers(n_chains=1):
        return tuple((float(s), n_chains * robot.spacers.mass_kg) for s in s_spacers)

    legs = [Leg("inner", rod(stiff["inner"], robot.chains.inner_rods), 0, "clamped", base, tip,
                rods_in_chain=robot.chains.inner_rods, rod_radius_m=r, point_masses=spacers())]
    if outer == "lumped":
        legs.append(Leg("outer", rod(stiff["outer"], robot.chains.outer_rods, 2), 1, "revolute", base, tip,
                        rods_in_chain=2 * robot.chains.outer_rods, rod_radius_m=r, point_masses=spacers(2)))
    else:
        zo = robot.chains.outer_chain_offset_m
        for name, sgn in (("outer_pos", 1.0), ("outer_neg", -1.0)):
            legs.append(Leg(name, rod(stiff[name], robot.chains.outer_rods), 1, "revolute",
                            (base[0], 0.0, sgn * zo), tip, (0.0, 0.0, sgn * zo),
                            rods_in_chain=robot.chains.outer_rods, rod_radius_m=r, point_masses=spacers()))
    ee = robot.end_effector
    m_p, com = ee.mass_kg, np.asarray(ee.com_offset_m, dtype=float)
    if spacer_mass == "bodies":  # the outer tip body turns about the joint axis, its centre of mass on it
        m_ot = outer_tip_mass_kg(robot)
        com = com * m_p / (m_p + m_ot)
        m_p = m_p + m_ot
    return CprModel(
        name=f"{robot.name} [{variant}, N_f={nf}, outer legs {outer}]",
        legs=tuple(legs),
        platform=Platform(m_p, tuple(float(c) for c in com)),
        planar=planar,
        gravity_m_per_s2=robot.model.gravity_m_per_s2,
        n_motors=2,
        singularity_threshold=robot.model.singularity_threshold,
        strain_limit=robot.rods.strain_limit,
        params=robot,
    )


def model_with_stiffness(robot: RobotParams, variant: str, stiffness: dict[str, tuple[float, float, float]]) -> CprModel:
    """The reference model with each leg's (K_x, K_y, K_z) replaced, e.g. by identified values.

    ``stiffness`` maps ``"inner"`` and ``"outer"`` (ONE outer chain; the
    lumped outer leg gets twice it, as in :func:`cpr_sim.chains.leg_stiffnesses`).
    """
    m = build_model(robot, variant=variant)
    legs = []
    for leg in m.legs:
        k = np.asarray(stiffness["inner" if leg.name == "inner" else "outer"], float)
        if leg.name == "outer":
            k = 2.0 * k
        legs.append(dataclasses.replace(leg, rod=dataclasses.replace(leg.rod, stiffness_nm2=tuple(k))))
    return dataclasses.replace(m, legs=tuple(legs), name=m.name + " [identified stiffness]")
