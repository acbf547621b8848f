"""Identify the equivalent-beam stiffness of ONE chain from the detailed Exudyn model (validation item 5).

The reference model replaces a chain (``n`` rods stacked along z at spacing h,
tied by ``n_b`` rigid spacers) by one beam with K = diag(K_x, K_y, K_z)
(in-plane bending, out-of-plane bending, torsion; paper Appendix A,
:func:`cpr_sim.chains.chain_stiffness`). Here the chain is built exactly as
:func:`~cpr_sim.exudyn.builder.build_model` builds it -- the same rod section
and element count, the rods at ``rod_z_offsets``, the spacers as rigid bodies
clamped to every rod at ``spacer_arclengths`` -- but alone: along +x from a
clamp fixed to the ground at the origin, with a rigid tip body clamped to all
rods at s = L, and no gravity. Chain axes = world axes: x along the chain,
y in the motion plane, z normal to it (the stacking direction).

Small tip moments M about z (in-plane bending), y (out-of-plane bending) and x
(torsion) give the effective K = M L / theta of a uniform cantilever; each is
solved at two load levels (``load_fraction`` and twice that, as a rotation of
about that many radians) and the relative difference is the linearity check.
Small tip forces along y and z give the tip deflection and the effective
bending stiffness F L^3 / (3 delta) (equal to the moment value for a uniform
Euler-Bernoulli beam; the out-of-plane one also contains the shear (Vierendeel)
flexibility of the rod-and-spacer frame, which a pure moment does not load).

What to expect, from the mechanics of the model (and what the tests measure):

* K_x = n E I exactly (rods in parallel, offset along the bending axis, so no
  rod is loaded axially).
* K_z = n G J + 12 E I sum(z_i^2) (n_b + 1)^2 / L^2: the rods' own torsion in
  parallel with the spacer mechanism (each segment between spacers/clamps is a
  clamped-clamped rod bent in the plane by a relative lateral offset z_i dphi);
  :func:`torsion_segment_model` gives it. There are n_b + 1 segments in the
  detailed model (the paper counts n_b), and the spacer term's coefficient is
  12 sum (z_i / h)^2: 60 for 4 rods, 6 for 2 rods at +-h/2 (the paper prints 12).
* K_y under a pure moment approaches the composite section E A sum(z_i^2) +
  n E I (plane sections kept by the spacers, rods in tension/compression); it
  is far above Eq. 15's 48 n_b^2 E I for the prototype, which only matters
  through K_y >> K_x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .lib import exudyn_module, item_interface
from ..chains import TORSION_READINGS, ChainStiffness, chain_stiffness, rod_z_offsets, spacer_arclengths
from ..params import RobotParams
from .builder import add_rod, rod_section
from .settings import ExudynSettings

__all__ = ["ChainIdentification", "ChainModel", "build_chain", "identify_chain_stiffness",
           "identified_robot_stiffness_table", "torsion_segment_model"]

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass
class ChainModel:
    """One chain alone: base clamped to the ground at the origin, along +x, rigid tip body at x = L."""

    system_container: Any
    mbs: Any
    tip_node: int
    tip_force_load: int
    tip_torque_load: int
    rod_nodes: list[list[int]]
    spacer_bodies: list[int]
    rod_z_m: np.ndarray
    length_m: float

    def set_tip_load(self, force_n=(0.0, 0.0, 0.0), torque_nm=(0.0, 0.0, 0.0)) -> None:
        self.mbs.SetLoadParameter(self.tip_force_load, "loadVector", [float(v) for v in force_n])
        self.mbs.SetLoadParameter(self.tip_torque_load, "loadVector", [float(v) for v in torque_nm])

    def tip_displacement(self) -> np.ndarray:
        exu = exudyn_module()
        p = np.asarray(self.mbs.GetNodeOutput(self.tip_node, exu.OutputVariableType.Position), dtype=float)
        return p - np.array([self.length_m, 0.0, 0.0])

    def tip_rotation_vector(self) -> np.ndarray:
        """Rotation vector (rad) of the tip body from its rotation matrix (exact log map)."""
        exu = exudyn_module()
        r = np.asarray(self.mbs.GetNodeOutput(self.tip_node, exu.OutputVariableType.RotationMatrix),
                       dtype=float).reshape(3, 3)
        return _log_so3(r)


def _log_so3(r: np.ndarray) -> np.ndarray:
    c = float(np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0))
    a = math.acos(c)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return 0.5 * w * (a / math.sin(a) if a > 1e-8 else 1.0)


def build_chain(robot: RobotParams, chain: str = "inner", *, n_rods: int | None = None,
                settings: ExudynSettings | None = None) -> ChainModel:
    """Build one chain of ``robot`` as :func:`build_model` does, alone (module docstring).

    ``n_rods`` overrides the chain's rod count (1 gives an isolated rod with its spacers).
    """
    exu, eii = exudyn_module(), item_interface()
    settings = settings or ExudynSettings()
    if chain not in ("inner", "outer"):
        raise ValueError(f"build_chain: chain must be 'inner' or 'outer', got {chain!r}")
    ch, sp, geo = robot.chains, robot.spacers, robot.geometry
    n = (ch.inner_rods if chain == "inner" else ch.outer_rods) if n_rods is None else n_rods
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"build_chain: n_rods must be an integer >= 1, got {n!r}")
    L, h = geo.flexible_length_m, ch.rod_spacing_m
    n_el = (ch.connecting_constraints + 1) * settings.elements_per_segment
    section = rod_section(robot, settings)
    z = rod_z_offsets(n, h, 0.0)
    s_sp = spacer_arclengths(L, ch.connecting_constraints)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(eii.ObjectGround(name="ground"))
    w, ls = sp.width_m, sp.length_along_rod_m
    span = (n - 1) * h + robot.rods.diameter_m

    def body(name: str, x: float, mass: float) -> tuple[int, int]:
        nd = mbs.AddNode(eii.NodeRigidBodyRxyz(name=f"{name}/node", referenceCoordinates=[x, 0.0, 0.0, 0.0, 0.0, 0.0]))
        inertia = [mass * (w * w + span * span) / 12, mass * (ls * ls + span * span) / 12,
                   mass * (ls * ls + w * w) / 12]
        b = mbs.AddObject(eii.ObjectRigidBody(name=name, nodeNumber=nd, mass=mass, inertia=inertia + [0.0, 0.0, 0.0]))
        return nd, b

    def clamp(name: str, b: int, local, node: int) -> int:
        m0 = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=b, localPosition=[float(v) for v in local]))
        m1 = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=node))
        return mbs.AddObject(eii.ObjectJointGeneric(name=name, markerNumbers=[m0, m1]))

    spacers = [body(f"spacer{k}", float(s), sp.mass_kg) for k, s in enumerate(s_sp)]
    tip_node, tip_body = body("tip", L, max(sp.mass_kg, 1e-6))
    rods = []
    for j, zj in enumerate(z):
        nodes, _ = add_rod(mbs, f"rod{j}", np.array([0.0, 0.0, zj]), 0.0, L, n_el, section, robot.rods.radius_m,
                            np.zeros(3))
        rods.append(nodes)
        clamp(f"rod{j}/base", ground, (0.0, 0.0, zj), nodes[0])
        for k, (_, b) in enumerate(spacers):
            clamp(f"rod{j}/spacer{k}", b, (0.0, 0.0, zj), nodes[(k + 1) * settings.elements_per_segment])
        clamp(f"rod{j}/tip", tip_body, (0.0, 0.0, zj), nodes[-1])
    mt = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=tip_body, localPosition=[0.0, 0.0, 0.0]))
    lf = mbs.AddLoad(eii.LoadForceVector(name="tip_force", markerNumber=mt, loadVector=[0.0, 0.0, 0.0]))
    lt = mbs.AddLoad(eii.LoadTorqueVector(name="tip_torque", markerNumber=mt, loadVector=[0.0, 0.0, 0.0]))
    mbs.Assemble()
    return ChainModel(sc, mbs, tip_node, lf, lt, rods, [b for _, b in spacers], z, float(L))


def torsion_segment_model(robot: RobotParams, n_rods: int, *, segments: int | None = None) -> float:
    """K_z of the rods-and-spacers model: n G J + 12 E I sum(z_i^2) N^2 / L^2, N = n_b + 1 segments (N m^2)."""
    r, ch = robot.rods, robot.chains
    n_seg = ch.connecting_constraints + 1 if segments is None else segments
    z = rod_z_offsets(n_rods, ch.rod_spacing_m, 0.0)
    L = robot.geometry.flexible_length_m
    return float(n_rods * r.torsional_stiffness_nm2 + 12 * r.bending_stiffness_nm2 * np.sum(z**2) * n_seg**2 / L**2)


@dataclass(frozen=True)
class ChainIdentification:
    """Effective stiffness of one chain of the detailed model beside the paper's Eq. 15 (N m^2)."""

    chain: str
    n_rods: int
    connecting_constraints: int
    rod_spacing_m: float
    length_m: float
    identified: ChainStiffness                     # K_x, K_y, K_z = M L / theta (small tip moments)
    linearity: dict[str, float]                    # axis -> |K(2 load) / K(load) - 1|
    coupling: float                                # largest off-axis / on-axis tip rotation under the moments
    force_in_plane_nm2: float                      # F L^3 / (3 delta_y) under a tip force along y
    force_out_of_plane_nm2: float                  # F L^3 / (3 delta_z) under a tip force along z
    tip_displacement_per_n: tuple[float, float]    # delta_y / F_y, delta_z / F_z (m/N)
    formulas: dict[str, ChainStiffness]            # Eq. 15 under each torsion reading
    ratios: dict[str, tuple[float, float, float]]  # identified / formula, per reading (K_x, K_y, K_z)
    torsion_model_nm2: float                       # n G J + 12 E I sum z^2 (n_b + 1)^2 / L^2
    composite_out_of_plane_nm2: float              # E A sum z^2 + n E I (plane sections)
    elapsed_s: float = 0.0
    notes: list[str] = field(default_factory=list)

    def row(self) -> dict[str, float]:
        """A flat record (for tables and JSON)."""
        k = self.identified
        out = {"chain": self.chain, "n_rods": self.n_rods, "n_b": self.connecting_constraints,
               "K_x": k.in_plane_nm2, "K_y": k.out_of_plane_nm2, "K_z": k.torsion_nm2,
               "K_y_force": self.force_out_of_plane_nm2, "K_x_force": self.force_in_plane_nm2,
               "K_z_model": self.torsion_model_nm2, "K_y_composite": self.composite_out_of_plane_nm2,
               "K_z/K_x": k.torsion_to_bending, "linearity_max": max(self.linearity.values())}
        for reading, f in self.formulas.items():
            out[f"K_z_{reading}"] = f.torsion_nm2
            out[f"K_z/K_z_{reading}"] = self.ratios[reading][2]
        out["K_y_eq15"] = self.formulas["literal"].out_of_plane_nm2
        return out


def _solve(model: ChainModel, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0), scale: float = 1.0):
    from .statics import solve_static
    exu = exudyn_module()
    model.set_tip_load(force, torque)
    # From the stored (undeformed) initial state. The problem is linear to O(theta^2): Newton's
    # first step already is the answer, and the residual then sits on a round-off floor of
    # ~1e-9..1e-7 (EA ~ 1e5 N, growing with the element count), so the tolerance is relaxed
    # until Newton stops on that floor; the two-level linearity check sees a bad solve.
    for tol in (max(1e-8, 1e-7 * scale), 1e-7, 1e-6):
        try:
            solve_static(model.mbs, load_steps=1, warm_start=False, abs_tol=tol, max_iterations=12)  # quiet
            break
        except exu.SolverError:
            continue
    else:
        model.set_tip_load()
        raise RuntimeError(f"identify_chain_stiffness: static solve failed under tip force {force}, torque {torque}")
    out = model.tip_displacement(), model.tip_rotation_vector()
    model.set_tip_load()
    return out


def identify_chain_stiffness(robot: RobotParams, chain: str = "inner", *, settings: ExudynSettings | None = None,
                             load_fraction: float = 1e-3, n_rods: int | None = None,
                             forces: bool = True) -> ChainIdentification:
    """Identify K_x, K_y, K_z of one chain of ``robot`` from the detailed model (module docstring).

    ``load_fraction``: the moments are sized to rotate the tip by about that
    many radians (from Eq. 15 / the segment model), and repeated at twice that
    for the linearity check. ``n_rods`` overrides the rod count (1: a single
    rod, whose K must be (EI, EI, GJ)); ``forces=False`` skips the tip-force
    solves.
    """
    import time
    t0 = time.perf_counter()
    if not isinstance(robot, RobotParams):
        raise TypeError(f"robot must be a cpr_sim.params.RobotParams, got {type(robot).__name__}")
    if not (math.isfinite(load_fraction) and 0 < load_fraction <= 0.05):
        raise ValueError(f"identify_chain_stiffness: load_fraction must be in (0, 0.05] (small rotation, rad), "
                         f"got {load_fraction!r}")
    settings = settings or ExudynSettings()
    model = build_chain(robot, chain, n_rods=n_rods, settings=settings)
    n = len(model.rod_nodes)
    r, ch = robot.rods, robot.chains
    L = robot.geometry.flexible_length_m
    ei, gj, ea = r.bending_stiffness_nm2, r.torsional_stiffness_nm2, r.youngs_modulus_pa * r.area_m2
    z = model.rod_z_m
    k_comp = float(ea * np.sum(z**2) + n * ei)
    k_tor = torsion_segment_model(robot, n)
    guess = {"z": n * ei, "y": k_comp, "x": k_tor}
    k_id, lin, coupling = {}, {}, 0.0
    for axis, kg in guess.items():
        i = _AXES[axis]
        ks = []
        for level in (1.0, 2.0):
            m = np.zeros(3)
            m[i] = level * load_fraction * kg / L
            _, rot = _solve(model, torque=m, scale=abs(m[i]))
            if not abs(rot[i]) > 0:
                raise RuntimeError(f"identify_chain_stiffness: no tip rotation about {axis} under the moment")
            ks.append(m[i] * L / rot[i])
            coupling = max(coupling, float(np.max(np.abs(np.delete(rot, i))) / abs(rot[i])))
        k_id[axis] = ks[0]
        lin[axis] = abs(ks[1] / ks[0] - 1.0)
    fy = fz = float("nan")
    dy = dz = float("nan")
    if forces:
        f = load_fraction * 3 * n * ei / L**2  # ~ load_fraction of L deflection in plane
        d, _ = _solve(model, force=(0.0, f, 0.0), scale=f)
        dy = float(d[1] / f)
        fy = f * L**3 / (3 * d[1])
        f = load_fraction * 3 * k_comp / L**2
        d, _ = _solve(model, force=(0.0, 0.0, f), scale=f)
        dz = float(d[2] / f)
        fz = f * L**3 / (3 * d[2])
    ident = ChainStiffness(float(k_id["z"]), float(k_id["y"]), float(k_id["x"]))
    formulas, ratios = {}, {}
    for reading in TORSION_READINGS:
        fk = chain_stiffness(r.youngs_modulus_pa, r.diameter_m, n, ch.connecting_constraints, ch.rod_spacing_m, L,
                             reading, r.poisson_ratio)
        formulas[reading] = fk
        ratios[reading] = tuple(float(a / b) if b else float("nan") for a, b in zip(ident.as_tuple(), fk.as_tuple()))
    notes = []
    if max(lin.values()) > 1e-2:
        notes.append(f"nonlinear: K changes by {max(lin.values()):.2%} between the two load levels")
    return ChainIdentification(chain=chain, n_rods=n, connecting_constraints=ch.connecting_constraints,
                               rod_spacing_m=ch.rod_spacing_m, length_m=L, identified=ident, linearity=lin,
                               coupling=coupling, force_in_plane_nm2=float(fy), force_out_of_plane_nm2=float(fz),
                               tip_displacement_per_n=(dy, dz), formulas=formulas, ratios=ratios,
                               torsion_model_nm2=k_tor, composite_out_of_plane_nm2=k_comp,
                               elapsed_s=time.perf_counter() - t0, notes=notes)


def identified_robot_stiffness_table(robot: RobotParams, nb_values: Sequence[int] = (4, 8, 16, 32, 50), *,
                                     chains: Sequence[str] = ("inner", "outer"),
                                     settings: ExudynSettings | None = None,
                                     load_fraction: float = 1e-3, forces: bool = True) -> list[dict[str, float]]:
    """Identified stiffness of each chain of ``robot`` at each spacer count n_b (rows of :meth:`ChainIdentification.row`).

    Everything else (h, rods, E, nu, element density per segment) is the robot's.
    """
    rows = []
    for nb in nb_values:
        rb = robot.replace({"chains.connecting_constraints": int(nb)})
        for c in chains:
            res = identify_chain_stiffness(rb, c, settings=settings, load_fraction=load_fraction, forces=forces)
            row = res.row()
            row["elapsed_s"] = res.elapsed_s
            rows.append(row)
    return rows
