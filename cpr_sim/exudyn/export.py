"""Export the Exudyn model as a standalone script plus the robot's parameter file.

``export_model(robot, out_dir)`` writes

* ``<stem>.py``: a script that needs only ``exudyn`` and ``numpy``. Its
  ``MODEL`` dictionary holds every number of the model (section matrices,
  lengths, masses, inertias, rod z offsets, spacer arc lengths, element
  counts, solver tolerances); its ``build()`` creates the nodes, beams,
  spacer bodies, clamps, the EE joint and the motor constraints from them
  in the same order as :func:`cpr_sim.exudyn.build_model`, and ``reach()``
  solves statically from the assembly pose as :func:`cpr_sim.exudyn.ramp.reach`
  does. ``python <stem>.py Q1 Q2`` prints the static EE position,
  ``--json`` as JSON, ``--view`` opens Exudyn's renderer on the result.
* ``<stem>.toml``: the robot's parameters and sources written from the
  object (:func:`cpr_sim.params.robot_to_toml`), so a derived robot
  (``robot.replace(...)``) is exported as it is, not as its source file.

``tests/exudyn/test_export.py`` checks that the script rebuilds the model
with the same coordinate count and the same static EE positions as the
package's builder.
"""

from __future__ import annotations

import pprint
from pathlib import Path
from typing import Any

from ..chains import rod_z_offsets, spacer_arclengths
from ..io import write_text
from ..params import RobotParams, robot_to_toml
from ..paths import ASSEMBLY_Q_RAD
from .builder import MOTOR_INERTIA_KG_M2, MOTOR_MASS_KG, beam_section_matrices
from .settings import ExudynSettings
from .statics import newton_absolute_tolerance

__all__ = ["export_model", "model_data"]


def model_data(robot: RobotParams, settings: ExudynSettings, ode2_coordinates: int) -> dict[str, Any]:
    """Every number the standalone script needs, as plain Python values (what ``build_model`` computes).

    ``ode2_coordinates`` (of the built model) sets Newton's absolute tolerance as the package's solver does
    (:func:`cpr_sim.exudyn.statics.newton_absolute_tolerance`)."""
    if robot.geometry.motor_distance_m != 0.0:
        raise NotImplementedError(f"export_model: geometry.motor_distance_m = {robot.geometry.motor_distance_m:g}; "
                                  "only coaxial motors (0) are modelled by the Exudyn backend")
    if any(robot.end_effector.com_offset_m):
        raise NotImplementedError("export_model: end_effector.com_offset_m must be [0, 0, 0] for the Exudyn backend")
    geo, ch, sp, ee = robot.geometry, robot.chains, robot.spacers, robot.end_effector
    h, w, ls = ch.rod_spacing_m, sp.width_m, sp.length_along_rod_m

    def box_inertia(m: float, a: float, b: float, c: float) -> list[float]:
        return [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12]

    sec = beam_section_matrices(robot, settings)
    span_outer = 2 * ch.outer_chain_offset_m + (ch.outer_rods - 1) * h + robot.rods.diameter_m
    ot_mass = 2 * sp.mass_kg   # the outer-tip body carries both outer chains' clamps: two spacers' worth
    chains = {}
    for cname, motor, n, centre in (("inner", "motor1", ch.inner_rods, 0.0),
                                    ("outer_pos", "motor2", ch.outer_rods, ch.outer_chain_offset_m),
                                    ("outer_neg", "motor2", ch.outer_rods, -ch.outer_chain_offset_m)):
        z = [float(v) for v in rod_z_offsets(n, h, centre)]
        span = (len(z) - 1) * h + robot.rods.diameter_m
        chains[cname] = {"motor": motor, "z_m": z, "centre_m": float(centre),
                         "tip_body": "ee" if cname == "inner" else "outer_tip",
                         "spacer_inertia_kg_m2": box_inertia(sp.mass_kg, ls, w, span)}
    return {
        "robot": robot.name,
        "assembly_angle_rad": [float(v) for v in ASSEMBLY_Q_RAD],
        "gravity_m_per_s2": [float(v) for v in robot.model.gravity_m_per_s2],
        "flexible_length_m": geo.flexible_length_m,
        "rigid_base_length_m": geo.rigid_base_length_m,
        "rigid_tip_length_m": geo.rigid_tip_length_m,
        "elements_per_segment": settings.elements_per_segment,
        "segments": ch.connecting_constraints + 1,
        "spacer_s_m": [float(v) for v in spacer_arclengths(geo.flexible_length_m, ch.connecting_constraints)],
        "spacer_mass_kg": sp.mass_kg,
        "section": {"stiffness": sec["stiffness"].tolist(), "damping": sec["damping"].tolist(),
                    "mass_per_length_kg_per_m": float(sec["mass_per_length"]), "inertia": sec["inertia"].tolist()},
        "motor_mass_kg": MOTOR_MASS_KG,
        "motor_inertia_kg_m2": [MOTOR_INERTIA_KG_M2] * 3,
        "ee_mass_kg": ee.mass_kg,
        "ee_inertia_kg_m2": list(ee.inertia_kg_m2),
        "outer_tip_mass_kg": ot_mass,
        "outer_tip_inertia_kg_m2": box_inertia(ot_mass, ls, w, span_outer),
        "imperfection_force_n": settings.imperfection_force_n,
        "chains": chains,
        "static_solver": {"newton_abs_tol": newton_absolute_tolerance(robot, settings, ode2_coordinates),
                          "newton_rel_tol": settings.newton_rel_tol,
                          "newton_max_iterations": settings.newton_max_iterations,
                          "approach_step_deg": settings.approach_step_deg,
                          "min_step_fraction": settings.ramp_min_step_fraction},
    }


_CODE = r'''

# --------------------------------------------------------------------------------------------------
# The model: built from MODEL in the order of cpr_sim.exudyn.build_model (see the module docstring).
# --------------------------------------------------------------------------------------------------
def build(model=MODEL):
    """Build the robot at the assembly pose; returns (SystemContainer, mbs, handles).

    handles: "motor_constraints" (rz CoordinateConstraint of each motor; offset = q - q_assembly),
    "ee_node", "rod_nodes" ("inner/rod0" -> node indices base..tip), "spacer_bodies", "clamps".
    """
    q0 = model["assembly_angle_rad"]
    g = np.asarray(model["gravity_m_per_s2"], dtype=float)
    L, rb, rt = model["flexible_length_m"], model["rigid_base_length_m"], model["rigid_tip_length_m"]
    eps = model["elements_per_segment"]
    n_el = model["segments"] * eps
    sec = exu.BeamSection()
    sec.stiffnessMatrix = model["section"]["stiffness"]
    sec.dampingMatrix = model["section"]["damping"]
    sec.massPerLength = model["section"]["mass_per_length_kg_per_m"]
    sec.inertia = model["section"]["inertia"]

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    mbs.AddObject(eii.ObjectGround(name="ground"))
    ground_node = mbs.AddNode(eii.NodePointGround(name="ground/node"))
    ground_coord = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))

    def rigid_body(name, pos, angle, mass, inertia_diag, gravity=True):
        n = mbs.AddNode(eii.NodeRigidBodyRxyz(name=f"{name}/node", referenceCoordinates=list(pos) + [0.0, 0.0, angle]))
        b = mbs.AddObject(eii.ObjectRigidBody(name=name, nodeNumber=n, mass=mass,
                                              inertia=list(inertia_diag) + [0.0, 0.0, 0.0]))
        if gravity and np.any(g):
            mk = mbs.AddMarker(eii.MarkerBodyMass(name=f"{name}/mass", bodyNumber=b))
            mbs.AddLoad(eii.LoadMassProportional(name=f"{name}/gravity", markerNumber=mk, loadVector=list(g)))
        return n, b

    def clamp(name, body, local_pos, node, axes=(1, 1, 1, 1, 1, 1)):
        m0 = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body, localPosition=[float(v) for v in local_pos]))
        m1 = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=node))
        return mbs.AddObject(eii.ObjectJointGeneric(name=name, markerNumbers=[m0, m1], constrainedAxes=list(axes)))

    # motors: a body per motor, all six coordinates tied to ground; rz (coordinate 5) is the motor angle
    motor_constraints, motor_bodies = {}, {}
    for i, m in enumerate(("motor1", "motor2")):
        n, b = rigid_body(m, (0.0, 0.0, 0.0), q0[i], model["motor_mass_kg"], model["motor_inertia_kg_m2"],
                          gravity=False)
        for c in range(6):
            mc = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n, coordinate=c))
            obj = mbs.AddObject(eii.ObjectConnectorCoordinate(name=f"{m}/coord{c}", markerNumbers=[ground_coord, mc],
                                                              offset=0.0))
            if c == 5:
                motor_constraints[m] = obj
        motor_bodies[m] = b

    # EE body (inner chain) and outer-tip body (outer chains), joined by a revolute joint about z
    tip_r = rb + L + rt
    d0 = np.array([math.cos(q0[0]), math.sin(q0[0]), 0.0])
    ee_pos = tip_r * d0
    ee_node, ee_body = rigid_body("ee", ee_pos, q0[0], model["ee_mass_kg"], model["ee_inertia_kg_m2"])
    _, outer_tip_body = rigid_body("outer_tip", ee_pos, q0[1], model["outer_tip_mass_kg"],
                                   model["outer_tip_inertia_kg_m2"])
    me = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ee_body, localPosition=[0.0, 0.0, 0.0]))
    mo = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=outer_tip_body, localPosition=[0.0, 0.0, 0.0]))
    mbs.AddObject(eii.ObjectJointGeneric(name="ee_joint", markerNumbers=[me, mo], constrainedAxes=[1, 1, 1, 1, 1, 0]))
    mi = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=ee_node))
    mbs.AddLoad(eii.LoadForceVector(name="ee/imperfection", markerNumber=mi,
                                    loadVector=[0.0, 0.0, model["imperfection_force_n"]]))

    # chains: spacer bodies, then each rod (beam elements on Rxyz nodes) clamped to motor, spacers and tip body
    tip_bodies = {"ee": ee_body, "outer_tip": outer_tip_body}
    rod_nodes, spacer_bodies, clamps = {}, {}, {}
    for cname, c in model["chains"].items():
        angle = q0[0] if c["motor"] == "motor1" else q0[1]
        d = np.array([math.cos(angle), math.sin(angle), 0.0])
        spacer_bodies[cname] = []
        for k, s in enumerate(model["spacer_s_m"]):
            _, b = rigid_body(f"{cname}/spacer{k}", d * (rb + s) + np.array([0, 0, c["centre_m"]]), angle,
                              model["spacer_mass_kg"], c["spacer_inertia_kg_m2"])
            spacer_bodies[cname].append(b)
        for j, z in enumerate(c["z_m"]):
            rname = f"{cname}/rod{j}"
            start = d * rb + np.array([0.0, 0.0, z])
            nodes = [mbs.AddNode(eii.NodeRigidBodyRxyz(name=f"{rname}/node{i:02d}",
                                                       referenceCoordinates=list(start + d * L * i / n_el)
                                                       + [0.0, 0.0, angle]))
                     for i in range(n_el + 1)]
            for i in range(n_el):
                e = mbs.AddObject(eii.ObjectBeamGeometricallyExact(name=f"{rname}/el{i:02d}",
                                                                   nodeNumbers=[nodes[i], nodes[i + 1]],
                                                                   length=L / n_el, sectionData=sec))
                if np.any(g):
                    mk = mbs.AddMarker(eii.MarkerBodyMass(name=f"{rname}/el{i:02d}/mass", bodyNumber=e))
                    mbs.AddLoad(eii.LoadMassProportional(name=f"{rname}/el{i:02d}/gravity", markerNumber=mk,
                                                         loadVector=list(g)))
            rod_nodes[rname] = nodes
            clamps[f"{rname}/base"] = clamp(f"{rname}/base", motor_bodies[c["motor"]], (rb, 0.0, z), nodes[0])
            for k in range(len(model["spacer_s_m"])):
                clamps[f"{rname}/spacer{k}"] = clamp(f"{rname}/spacer{k}", spacer_bodies[cname][k],
                                                     (0.0, 0.0, z - c["centre_m"]), nodes[(k + 1) * eps])
            clamps[f"{rname}/tip"] = clamp(f"{rname}/tip", tip_bodies[c["tip_body"]], (-rt, 0.0, z), nodes[-1])
    mbs.Assemble()
    return sc, mbs, {"motor_constraints": motor_constraints, "ee_node": ee_node, "rod_nodes": rod_nodes,
                     "spacer_bodies": spacer_bodies, "clamps": clamps}


# --------------------------------------------------------------------------------------------------
# Statics: warm-started solves with the full loads, marched from the assembly pose in small motor steps.
# --------------------------------------------------------------------------------------------------
def _settings(model=MODEL):
    s = model["static_solver"]
    ss = exu.SimulationSettings()
    st = ss.staticSolver
    st.useLoadFactor = False       # full loads in every solve (the march, not Exudyn, owns the steps)
    st.numberOfLoadSteps = 1
    st.adaptiveStep = False
    st.verboseMode = 0
    st.newton.absoluteTolerance = s["newton_abs_tol"]
    st.newton.relativeTolerance = s["newton_rel_tol"]
    st.newton.maxIterations = s["newton_max_iterations"]
    st.newton.useModifiedNewton = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.file.writeInitialValues = False
    ss.show.statistics = False
    ss.show.computationTime = False
    return ss


def reach(mbs, handles, q_target_rad, model=MODEL):
    """Solve statically at motor angles q_target_rad (rad), reached from the assembly pose in straight
    steps of at most approach_step_deg (halved on failure). Returns (success, message)."""
    ss = _settings(model)
    q0 = model["assembly_angle_rad"]
    sd = mbs.systemData

    def set_angles(q):
        for i, m in enumerate(("motor1", "motor2")):
            mbs.SetObjectParameter(handles["motor_constraints"][m], "offset", float(q[i] - q0[i]))

    accepted = [sd.GetSystemState(exu.ConfigurationType.Current), tuple(q0)]

    def solve(q):
        set_angles(q)
        sd.SetSystemState(accepted[0], exu.ConfigurationType.Current)
        sd.SetSystemState(accepted[0], exu.ConfigurationType.Initial)
        exu.config.printToConsole, exu.config.suppressWarnings = False, True
        try:
            ok = bool(mbs.SolveStatic(ss))
        except Exception:   # Exudyn raises on a singular or diverging Newton step: that step failed, halve it
            ok = False
        finally:
            exu.config.printToConsole, exu.config.suppressWarnings = True, False
        ok = ok and bool(np.all(np.isfinite(sd.GetODE2Coordinates())))
        if ok:
            accepted[0], accepted[1] = sd.GetSystemState(exu.ConfigurationType.Current), tuple(q)
        else:
            set_angles(accepted[1])
            sd.SetSystemState(accepted[0], exu.ConfigurationType.Current)
        return ok

    if not solve(tuple(q0)):
        return False, "the assembly pose did not solve"
    a, b = np.asarray(q0, float), np.asarray(q_target_rad, float)
    dist = float(np.max(np.abs(b - a)))
    if dist == 0:
        return True, "converged"
    step = math.radians(model["static_solver"]["approach_step_deg"])
    f, h = 0.0, min(1.0, step / dist)
    while f < 1.0 - 1e-12:
        h = min(h, 1.0 - f)
        if solve(tuple(a + (f + h) * (b - a))):
            f += h
            h = min(2 * h, step / dist)
        else:
            h *= 0.5
            if h * dist < step * model["static_solver"]["min_step_fraction"]:
                q = np.degrees(a + f * (b - a))
                return False, f"static solution lost at q = ({q[0]:.3f}, {q[1]:.3f}) deg"
    return True, "converged"


def ee_position(mbs, handles):
    """EE joint-axis point [m]."""
    return [float(v) for v in mbs.GetNodeOutput(handles["ee_node"], exu.OutputVariableType.Position)]


def main(argv=None):
    import argparse
    import json

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("q_deg", type=float, nargs="*", metavar="Q",
                   help="motor angles Q1 Q2 in degrees (default: the assembly pose -90 -90)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--view", action="store_true", help="open Exudyn's renderer on the solved configuration")
    args = p.parse_args(argv)
    if len(args.q_deg) not in (0, 2):
        p.error("give two motor angles Q1 Q2 (degrees) or none")
    q = [math.radians(v) for v in args.q_deg] if args.q_deg else list(MODEL["assembly_angle_rad"])
    sc, mbs, handles = build()
    ok, msg = reach(mbs, handles, q)
    out = {"q_a_deg": [math.degrees(v) for v in q], "converged": ok, "message": msg,
           "ee_position_m": ee_position(mbs, handles), "ode2_coordinates": int(mbs.systemData.ODE2Size()),
           "algebraic_equations": int(mbs.systemData.AEsize())}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{MODEL['robot']}: {out['ode2_coordinates']} ODE2 coordinates, {out['algebraic_equations']} "
              f"algebraic equations")
        print(f"q_a = ({args.q_deg[0] if args.q_deg else -90.0:.2f}, {args.q_deg[1] if args.q_deg else -90.0:.2f}) "
              f"deg: {msg}; EE position [m] = {out['ee_position_m']}")
    if args.view:
        sc.renderer.Start()
        sc.renderer.ZoomAll()
        sc.renderer.DoIdleTasks()   # until the window is closed (or Q is pressed)
        sc.renderer.Stop()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
'''


def _header(robot: RobotParams, settings: ExudynSettings, d: dict[str, Any], toml_name: str) -> str:
    return f'''#!/usr/bin/env python
"""Exudyn model of {robot.name}: standalone (needs only exudyn and numpy), exported by cpr_sim.

Model: {d["rods"]} rods x {d["elements_per_rod"]} ObjectBeamGeometricallyExact elements on NodeRigidBodyRxyz nodes,
{d["spacers"]} spacer rigid bodies (GenericJoint clamp to each rod), 2 motor bodies whose rz coordinates are
the motor angles (CoordinateConstraints; motor 2 drives both outer chains), an EE body (inner chain) and an
outer-tip body (outer chains) joined by a revolute GenericJoint about z; gravity along -y; a constant
{settings.imperfection_force_n:g} N force along z on the EE (the out-of-plane imperfection).
{d["ode2_coordinates"]} ODE2 coordinates, {d["algebraic_equations"]} algebraic equations.
Built at the assembly pose (both motors at -90 deg, rods straight along -y, unstressed).

Parameters: {robot.origin.replace(robot.path, Path(robot.path).name)} (also written beside this file as
{toml_name});
numerical settings: {settings}.

    python {{script}} Q1 Q2 [--json] [--view]   # static EE position at motor angles Q1 Q2 (deg)

Imported: build() -> (SystemContainer, mbs, handles), reach(mbs, handles, q_rad), ee_position(mbs, handles).
"""

import math
import sys

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

# Every number of the model (SI units; angles in rad).
MODEL = {pprint.pformat(model_data(robot, settings, d["ode2_coordinates"]), indent=1, width=110, sort_dicts=False)}
'''


def export_model(robot: RobotParams, out_dir: str | Path = ".", *, stem: str = "rfrfr_exudyn",
                 settings: ExudynSettings | None = None) -> tuple[Path, Path]:
    """Write ``<out_dir>/<stem>.toml`` (parameters) and ``<out_dir>/<stem>.py`` (standalone script); returns both."""
    from .builder import build_model

    settings = settings or ExudynSettings()
    if not stem or "/" in stem or not stem.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"export_model: stem must be a plain file name (letters, digits, _ or -), got {stem!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    toml_path, py_path = out / f"{stem}.toml", out / f"{stem}.py"
    d = build_model(robot, settings).describe()
    text = _header(robot, settings, d, toml_path.name).replace("{script}", py_path.name) + _CODE
    write_text(toml_path, robot_to_toml(robot))     # atomic: an interrupted export leaves no half file
    write_text(py_path, text)
    return toml_path, py_path
