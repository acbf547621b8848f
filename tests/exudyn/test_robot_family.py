"""The Exudyn model over a family of robot files, not only the default one.

Independent truths used here:

* the round-off floor of the static residual, measured by Newton iterations
  past convergence, must lie below Newton's absolute tolerance (else Newton
  stagnates at the floor and the solve fails, as it did for every n_b >= 12
  with the former fixed 1e-8 N), and not far below it (else the tolerance is
  looser than it needs to be);
* the reference model (spatial, ``with_rod_torsion``, spacers as point
  masses) settles the same robot at the same motor angles along the same
  approach path; Exudyn's EE must agree with it within 0.5 mm. Measured over
  the family below (20 robot files x 2 configurations): 0.00-0.20 mm, mean
  0.05 mm, the largest at n_b = 4, (30, -150) deg; the tolerance is 2.5x
  that (the issue asks for about 1 mm).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.energy import build_model as build_reference, solve_fgsp
from cpr_sim.exudyn import ExudynSettings, build_model, settle
from cpr_sim.exudyn.stability import static_residual
from cpr_sim.exudyn.statics import StaticSolver, newton_absolute_tolerance, residual_roundoff_n
from cpr_sim.paths import ASSEMBLY_Q_RAD, approach_waypoints
from cpr_sim.validation.robot_family import ROBOT_FAMILY, family_member

exu = pytest.importorskip("exudyn")

FAMILY = ROBOT_FAMILY
#: the two configurations settled (deg), each reached along the validation's approach path
CONFIGURATIONS = [(30.0, -150.0), (-50.0, -130.0)]
#: the default suite's members: the smallest failing n_b of the former fixed tolerance, and a chain layout
FAST = [("nb12", (30.0, -150.0)), ("inner_2", (30.0, -150.0))]
TOLERANCE_MM = 0.5


_robot = family_member


def _residual_floor(model) -> float:
    """Largest static residual (N) over single Newton iterations past convergence at the current state."""
    ss = exu.SimulationSettings()
    st = ss.staticSolver
    st.useLoadFactor, st.numberOfLoadSteps, st.adaptiveStep, st.verboseMode = False, 1, False, 0
    st.newton.absoluteTolerance, st.newton.relativeTolerance, st.newton.maxIterations = 1e-300, 1e-300, 1
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    sd, cur = model.mbs.systemData, exu.ConfigurationType.Current
    floor = []
    exu.config.printToConsole = False
    try:
        for _ in range(4):
            sd.SetSystemState(sd.GetSystemState(cur), exu.ConfigurationType.Initial)
            try:
                model.mbs.SolveStatic(ss)   # one iteration; "fails" against the unreachable tolerance
            except Exception:
                pass
            floor.append(static_residual(model.mbs)[0])
    finally:
        exu.config.printToConsole = True
    return max(floor)


@pytest.mark.parametrize("nb, per_segment", [(12, 4), (24, 2)])
def test_newton_tolerance_sits_above_the_roundoff_floor(nb, per_segment):
    """The assembly pose solves, and the measured floor lies between 1/50 and 1/2 of the tolerance.

    The estimate is 4-6x the measured floor (0.17-0.26 of it over n_b = 4..64 and 2..8 elements per
    segment) and the tolerance twice the estimate, so floor / tolerance is about 0.1: the bounds allow
    a factor 5 either way for other states and machines.
    """
    robot = _robot(f"nb{nb}")
    settings = ExudynSettings(elements_per_segment=per_segment)
    model = build_model(robot, settings)
    res = StaticSolver(model).solve(ASSEMBLY_Q_RAD)
    assert res.success, res.message
    tol = newton_absolute_tolerance(robot, settings, model.n_ode2)
    assert tol == pytest.approx(2.0 * residual_roundoff_n(robot, settings, model.n_ode2))
    floor = _residual_floor(model)
    assert tol / 50 < floor < tol / 2, (floor, tol)


def _settled_pair(name: str, q_deg):
    robot = _robot(name)
    q = np.radians(q_deg)
    approach = approach_waypoints(0.5 * (q_deg[0] + q_deg[1]))
    ref = solve_fgsp(build_reference(robot, variant="spatial"), q, approach=approach)
    st = settle(robot, q, approach=approach)
    return ref, st


def _check_agreement(name: str, q_deg) -> None:
    ref, st = _settled_pair(name, q_deg)
    assert ref.success, ref.message
    assert st.converged, f"{name} at {q_deg}: {st.message}"
    assert "UNSTABLE" not in st.message, st.message
    d_mm = 1e3 * float(np.linalg.norm(np.asarray(st.ee_position_m) - np.asarray(ref.ee_position)))
    assert d_mm < TOLERANCE_MM, f"{name} at {q_deg}: Exudyn {st.ee_position_m} vs reference {ref.ee_position}"


@pytest.mark.parametrize("name, q_deg", FAST)
def test_small_family_members_settle_like_the_reference(name, q_deg):
    _check_agreement(name, q_deg)


@pytest.mark.slow
@pytest.mark.parametrize("q_deg", CONFIGURATIONS)
@pytest.mark.parametrize("name", list(FAMILY))
def test_every_family_member_settles_like_the_reference(name, q_deg):
    _check_agreement(name, q_deg)
