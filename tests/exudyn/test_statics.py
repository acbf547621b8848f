"""The Exudyn static solver's speed measures change no result beyond Newton's tolerance.

* The predicted Newton start (polynomial extrapolation along the motor path) lands on the same
  equilibria as the start from the last accepted state: coordinates within 1e-9 (Newton stops at a
  residual below 8e-8 N; the stiffest coordinates carry 1.5e7 N/m, the softest modes ~16 N/m, so
  two converged solutions may differ by ~5e-9 m; measured 2e-11), with fewer iterations once three
  states lie on the path (4 -> 1 per 1 deg step on the default robot).
* A start that is not trusted is solved again exactly as before: with a trust fraction of 0 every
  prediction is rejected and the states equal those of the unpredicted solver bit for bit.
* Turning Exudyn's numerical loads Jacobian off where the loads are constant gives the same states bit
  for bit (the Jacobian it computed was exactly zero).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cpr_sim.exudyn.statics as statics
from cpr_sim.exudyn import build_model
from cpr_sim.exudyn.ramp import reach
from cpr_sim.exudyn.statics import StaticSolver
from cpr_sim.params import load_robot

pytest.importorskip("exudyn")

START = (math.radians(-60), math.radians(-120))


def _walk(order: int, steps: int = 6, step_deg: float = 1.0, loads_jacobian: int | None = None):
    model = build_model(load_robot())
    solver = StaticSolver(model)
    solver.predictor_order = order
    if loads_jacobian is not None:
        solver.simulation_settings.staticSolver.computeLoadsJacobian = loads_jacobian
    _, ok, msg = reach(model, START, solver=solver)
    assert ok, msg
    q, states, its = list(START), [], []
    for _ in range(steps):
        q = [q[0] + math.radians(step_deg), q[1] - math.radians(step_deg)]
        res = solver.solve(tuple(q))
        assert res.success, res.message
        states.append(np.array(model.mbs.systemData.GetODE2Coordinates()))
        its.append(res.newton_iterations)
    return np.array(states), its, solver


def test_predicted_start_gives_the_same_states_in_fewer_iterations():
    plain, its0, _ = _walk(0)
    pred, its3, solver = _walk(3)
    assert np.abs(pred - plain).max() < 1e-9
    assert solver.simulation_settings.staticSolver.computeLoadsJacobian == 0   # the robot's loads are constant
    assert all(a < b for a, b in zip(its3[3:], its0[3:]))


def test_untrusted_prediction_is_solved_again_as_before(monkeypatch):
    plain, its0, _ = _walk(0)
    monkeypatch.setattr(statics, "PREDICTION_TRUST", 0.0)
    pred, its, _ = _walk(3)
    assert np.array_equal(pred, plain)
    assert its == its0


def test_loads_jacobian_off_changes_nothing():
    off, _, _ = _walk(0, steps=2, loads_jacobian=0)
    on, _, _ = _walk(0, steps=2, loads_jacobian=1)
    assert np.array_equal(off, on)


def test_rollback_restores_the_predictor_history():
    model = build_model(load_robot())
    solver, ok, msg = reach(model, START)
    assert ok, msg
    q = list(START)
    for _ in range(3):
        q = [q[0] + math.radians(1), q[1] - math.radians(1)]
        assert solver.solve(tuple(q)).success
    snap = solver.snapshot()
    x_snap = np.array(model.mbs.systemData.GetODE2Coordinates())
    q_next = (q[0] + math.radians(1), q[1] - math.radians(1))
    assert solver.solve(q_next).success
    x_next = np.array(model.mbs.systemData.GetODE2Coordinates())
    solver.rollback(snap)
    assert np.array_equal(np.array(model.mbs.systemData.GetODE2Coordinates()), x_snap)
    res = solver.solve(q_next)        # the same prediction as the first time: the same state
    assert res.success
    assert np.array_equal(np.array(model.mbs.systemData.GetODE2Coordinates()), x_next)


def test_the_solve_reports_the_residual_the_stability_test_would_evaluate():
    """Exudyn's last Newton residual is evaluated at the solution (its convergence test): the solver records
    its norm, equal to what the stability evaluation computes at the state (measured: identical to the last
    bit), so that a ramp row passes it on instead of evaluating it again; a rollback restores the older one."""
    from cpr_sim.exudyn.stability import _residual_norm, stability_eigenvalues
    from cpr_sim.exudyn.tangent import tangent_plan

    model = build_model(load_robot())
    solver, ok, msg = reach(model, START)
    assert ok, msg
    q = (START[0] + math.radians(1), START[1] - math.radians(1))
    before = solver.snapshot()
    res = solver.solve(q)
    assert res.success and 0 < res.residual_norm < solver.absolute_tolerance
    assert solver.accepted_residual_norm == res.residual_norm
    assert res.residual_norm == pytest.approx(_residual_norm(model.mbs, tangent_plan(model.mbs).cache), rel=1e-12)
    mask = model.out_of_plane_mask()
    given = stability_eigenvalues(model.mbs, out_of_plane_mask=mask, n_modes=4, residual_norm=res.residual_norm)
    assert given.residual_norm == res.residual_norm
    solver.rollback(before)
    assert solver.accepted_residual_norm == before[3]
