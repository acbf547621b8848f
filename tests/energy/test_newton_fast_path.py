"""The compiled Newton iteration (newton_kernel) against the Python loop of statics.newton."""

import dataclasses

import numpy as np
import pytest

from cpr_sim.energy import build_model, solve_fgsp
from cpr_sim.energy import statics
from cpr_sim.energy.assembly import evaluate
from cpr_sim.params import load_robot

SETTINGS = statics.SolverSettings()
Q0 = np.radians([-40.0, -140.0])


@pytest.fixture(scope="module", params=[("planar", "lumped"), ("planar", "separate"),
                                        ("spatial", "lumped"), ("spatial", "separate")],
                ids=lambda p: "-".join(p))
def case(request):
    variant, outer = request.param
    model = build_model(load_robot(), variant=variant, outer_legs=outer)
    rng = np.random.default_rng({"planar": 1, "spatial": 2}[variant] * 10 + {"lumped": 1, "separate": 2}[outer])
    bases = [solve_fgsp(model, Q0 + np.radians(rng.uniform(-8.0, 8.0, 2))) for _ in range(2)]
    assert all(b.success for b in bases)
    assert model.stacked_assembly_data is not None
    return model, bases, rng


def _compare(model, z0, lam0, unknown, settings=SETTINGS, platform_force_n=None):
    slow = statics.newton(model, z0, lam0, unknown, settings, platform_force_n, compiled=False)
    fast = statics.newton(model, z0, lam0, unknown, settings, platform_force_n)
    assert fast.status == slow.status
    assert fast.iterations == slow.iterations
    assert len(fast.history) == len(slow.history)
    np.testing.assert_allclose(fast.history, slow.history, rtol=1e-9, atol=1e-14)
    for a, b in ((fast.z, slow.z), (fast.lam, slow.lam)):
        scale = max(float(np.max(np.abs(b))), 1e-300)
        assert float(np.max(np.abs(a - b))) <= 1e-12 * scale
    return fast


def test_fgsp_warm_solves_match_python_path(case):
    model, bases, rng = case
    lay = model.layout
    unknown = np.arange(lay.n_a, lay.n_z)
    for k in range(7):
        base = bases[k % len(bases)]
        z0 = base.z.copy()
        z0[: lay.n_a] = base.q_a + np.radians(rng.uniform(-4.0, 4.0, lay.n_a))
        z, lam, st, _, _, ev = _compare(model, z0, base.lam, unknown)
        assert st == statics.Status.SUCCESS
        # the evaluation the result carries (analyse() reuses it) is that of the returned state
        ref = evaluate(model, z, lam)
        for name in ("gradient", "constraints", "constraint_jacobian", "hessian", "platform_force_jacobian"):
            np.testing.assert_array_equal(getattr(ev, name), getattr(ref, name))
        assert ev.energy == ref.energy


def test_igsp_warm_solves_match_python_path(case):
    model, bases, rng = case
    lay = model.layout
    unknown = np.r_[np.arange(0, lay.n_a), np.arange(lay.d.start, lay.d.stop)]
    pi = np.arange(lay.p.start, lay.p.stop)
    for k in range(6):
        base = bases[k % len(bases)]
        z0 = base.z.copy()
        z0[pi] = base.z[pi] + rng.uniform(-0.01, 0.01, 2)
        st = _compare(model, z0, base.lam, unknown).status
        assert st == statics.Status.SUCCESS


def test_failures_and_platform_force_match_python_path(case):
    model, bases, rng = case
    lay = model.layout
    unknown = np.arange(lay.n_a, lay.n_z)
    base = bases[0]
    # a long jump with few iterations: the same non-converged status and iterates
    z0 = base.z.copy()
    z0[: lay.n_a] = base.q_a + np.radians([25.0, -25.0])
    st = _compare(model, z0, base.lam, unknown, statics.SolverSettings(max_iterations=2)).status
    assert st != statics.Status.SUCCESS
    # without line search
    z0[: lay.n_a] = base.q_a + np.radians([2.0, -1.0])
    _compare(model, z0, base.lam, unknown, statics.SolverSettings(line_search=False))
    # with a platform force
    _compare(model, z0, base.lam, unknown, platform_force_n=np.array([0.3, -0.2, 0.1]))


def test_fallback_when_legs_are_heterogeneous(case):
    model, bases, _ = case
    model = dataclasses.replace(model)    # a fresh copy: its cached kernel data is set below
    lay = model.layout
    unknown = np.arange(lay.n_a, lay.n_z)
    base = bases[0]
    z0 = base.z.copy()
    z0[: lay.n_a] = base.q_a + np.radians([1.0, -1.0])
    zf, lf, stf, itf, _, _ = statics.newton(model, z0, base.lam, unknown, SETTINGS)
    model.__dict__["stacked_assembly_data"] = None     # as for legs of different shapes (cached_property slot)
    z, lam, st, it, _, _ = statics.newton(model, z0, base.lam, unknown, SETTINGS)
    assert st == stf == statics.Status.SUCCESS and it == itf
    np.testing.assert_allclose(zf, z, rtol=1e-12, atol=1e-15)


def test_failing_solves_with_backtracking_match_python_path(case):
    """Beyond reach Newton backtracks at every iteration: its trial points are evaluated to first order only
    (the kernel's shortcut), and the iterates, statuses and residual histories must still be the Python
    loop's (second order everywhere)."""
    model, bases, _ = case
    lay = model.layout
    unknown = np.arange(lay.n_a, lay.n_z)
    base = bases[0]
    for dq in ([60.0, -60.0], [-45.0, 80.0]):
        z0 = base.z.copy()
        z0[: lay.n_a] = base.q_a + np.radians(dq)
        _compare(model, z0, base.lam, unknown, statics.SolverSettings(max_iterations=12))


def _fd_tangent(model, problem, eq, h=1e-6):
    """Central differences of the solution (z, λ) in each imposed parameter, Newton from the solution itself."""
    param, unknown = statics.problem_indices(model, problem)
    tight = statics.SolverSettings(tol=1e-13, max_iterations=20)
    cols = []
    for p in param:
        ends = []
        for sign in (1.0, -1.0):
            z0 = eq.z.copy()
            z0[p] += sign * h
            r = statics.newton(model, z0, eq.lam, unknown, tight)
            assert r.status == statics.Status.SUCCESS
            ends.append(np.r_[r.z, r.lam])
        cols.append((ends[0] - ends[1]) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("problem", ["fgsp", "igsp"])
def test_state_tangent_equals_finite_differences(case, problem):
    """d[z; λ]/dp from the Newton Jacobian at a solution (the flood's predictor) against central differences
    of solutions 1e-6 away (truncation ~h² · |z'''| and round-off ~1e-13 / h: agreement to 1e-6 of the
    largest entry; measured 1e-10–1.4e-9)."""
    model, bases, _ = case
    base = bases[1]
    eq = base if problem == "fgsp" else statics.solve_igsp(model, base.ee_position[:2] + [0.002, 0.0], initial=base)
    assert eq.success
    tan = statics.state_tangent(model, problem, eq.z, eq.lam)
    fd = _fd_tangent(model, problem, eq)
    assert tan.shape == fd.shape == (model.layout.n_z + model.layout.n_constraints, 2)
    assert np.max(np.abs(tan - fd)) <= 1e-6 * np.max(np.abs(fd))
    param, _ = statics.problem_indices(model, problem)
    assert np.array_equal(tan[param], np.eye(2))


def test_measured_newton_is_newton_then_measures(case):
    """The flood's one-call node (Newton, tangent, measures) gives the iterates of newton(), the measures of
    measures() at its result and the tangent state_tangent() computes from the stored state, bit for bit."""
    from cpr_sim.energy.stability import measured_newton, measures

    model, bases, rng = case
    lay = model.layout
    param, unknown = statics.problem_indices(model, "fgsp")
    for base in bases:
        z0 = base.z.copy()
        z0[param] = base.q_a + np.radians(rng.uniform(-3.0, 3.0, 2))
        ref = statics.newton(model, z0, base.lam, unknown, SETTINGS)
        res = measured_newton(model, "fgsp", z0, base.lam, SETTINGS)
        assert res.status == ref.status == statics.Status.SUCCESS and res.iterations == ref.iterations
        assert np.array_equal(res.z, ref.z) and np.array_equal(res.lam, ref.lam)
        eq = statics.Equilibrium(model, ref.z, ref.lam, True, ref.status, "", ref.iterations, 0.0, (), "fgsp",
                                 ref.evaluation)
        m = measures(eq)
        for name in ("hessian_eigenvalues", "inverse_condition_T1", "inverse_condition_T2", "inverse_condition_U",
                     "sign_T1", "sign_T2", "lowest_mode_out_of_plane", "max_strain"):
            assert np.array_equal(getattr(res.measures, name), getattr(m, name)), name
        assert np.array_equal(res.tangent, statics.state_tangent(model, "fgsp", res.z, res.lam))
    # a failed solve: no tangent, no measures
    z0 = bases[0].z.copy()
    z0[param] = bases[0].q_a + np.radians([60.0, -60.0])
    bad = measured_newton(model, "fgsp", z0, bases[0].lam, statics.SolverSettings(max_iterations=3))
    assert bad.status != statics.Status.SUCCESS and bad.tangent is None and bad.measures is None
    assert lay.n_z == bad.z.shape[0]
