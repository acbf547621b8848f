"""Single-rod statics against independent truth: elastica, Euler, Prandtl; Newton's order.

Tolerances are stated per test; "L" is the rod length (1 m here).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cpr_sim.energy import (Rod, RodLoads, RodSolveError, RodSolveSettings, RodSolveStatus, TipConstraint,
                            solve_rod)
from cpr_sim.oracles.elastica import cantilever_tip

PLANARITY = [True, False]
IDS = ["planar", "spatial"]


def _tip_error(rod, loads, ref):
    res = solve_rod(rod, loads)
    return float(np.hypot(res.tip_position[0] - ref[0], res.tip_position[1] - ref[1])), res


@pytest.mark.parametrize("planar", PLANARITY, ids=IDS)
@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0, 10.0])
def test_tip_load_converges_with_modes(planar, alpha):
    """Error falls as N_f grows; N_f = 8 within 1e-5 L for α ≤ 5 (the accuracy contract)."""
    ref = cantilever_tip(1.0, 1.0, (0.0, -alpha))
    errs = [_tip_error(Rod(1.0, (1.0, 2.0, 0.8), n, planar), RodLoads((0, -alpha, 0)), ref)[0] for n in (2, 4, 8)]
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < (1e-5 if alpha <= 5 else 2e-5), errs
    # the spatial solution of an in-plane load stays in the plane
    if not planar:
        res = solve_rod(Rod(1.0, (1.0, 2.0, 0.8), 4, False), RodLoads((0, -alpha, 0)))
        assert np.all(res.q_e[4:] == 0.0) and res.stable


@pytest.mark.parametrize("planar", PLANARITY, ids=IDS)
def test_distributed_load_and_oblique_tip_force(planar):
    # uniform load w L³/EI = 6 (gravity on ρA) and a tip force at 30° from -y; N_f = 8: 1e-5 L
    rod = Rod(1.0, (1.0, 3.0, 1.0), 8, planar, linear_density_kg_per_m=6.0 / 9.81)
    ref = cantilever_tip(1.0, 1.0, distributed_force_n_per_m=(0.0, -6.0))
    err, res = _tip_error(rod, RodLoads(gravity_m_per_s2=(0, -9.81, 0)), ref)
    assert err < 1e-5 and res.stable
    f = (1.5, -2.6)
    ref = cantilever_tip(1.0, 1.0, f)
    err, _ = _tip_error(rod, RodLoads((f[0], f[1], 0.0)), ref)
    assert err < 1e-5


@pytest.mark.parametrize("planar", PLANARITY, ids=IDS)
def test_pure_tip_moment_gives_circular_arc(planar):
    # θ(s) = M s / EI lies in the mode space: only integration error remains.  Planar
    # Gauss quadrature of cos/sin is ~1e-12 accurate; the spatial 2-point-per-step
    # tangent quadrature is 4th order, ~4e-6 L at the default 9 steps for 229° of
    # bending, so the spatial check uses 48 steps (expected ~1e-9 L).
    m = 4.0  # 229° of tip rotation
    rod = Rod(1.0, (1.0, 1.0, 1.0), 3, planar, steps=None if planar else 48)
    res = solve_rod(rod, RodLoads(tip_moment_nm=(0, 0, m)))
    np.testing.assert_allclose(res.tip_position[:2], [math.sin(m) / m, (1 - math.cos(m)) / m], atol=1e-8)
    np.testing.assert_allclose(res.q_e[0], m, atol=1e-9)


def test_newton_converges_quadratically():
    res = solve_rod(Rod(1.0, (1.0, 1.0, 1.0), 6, True), RodLoads((0, -5.0, 0)))
    h = np.array(res.residual_history)
    assert h[-1] < 1e-14 and res.iterations <= 6
    pre = [(a, b) for a, b in zip(h[:-1], h[1:]) if a > 1e-7]  # before round-off
    assert len(pre) >= 2
    for a, b in pre:
        assert b <= 1.0 * a * a, h  # r_{k+1} <= C r_k², C = 1 (observed ~0.05)


def _lowest_eig(rod, force, **kw):
    return solve_rod(rod, RodLoads(force), **kw).hessian_eigenvalues[0]


@pytest.mark.parametrize("planar", PLANARITY, ids=IDS)
def test_euler_column_critical_load(planar):
    """Clamped-free column, dead axial load: P_cr = π² EI / (4 L²) within 0.5 % at N_f = 4."""
    ei = 2.0
    rod = Rod(1.0, (ei, 3 * ei, ei), 4, planar)
    p_cr = math.pi**2 * ei / 4
    p = brentq(lambda P: _lowest_eig(rod, (-P, 0, 0)), 0.5 * p_cr, 1.5 * p_cr, xtol=1e-10)
    assert abs(p / p_cr - 1) < 5e-3
    # below: stable, above: unstable (the straight state remains an equilibrium)
    assert solve_rod(rod, RodLoads((-0.99 * p, 0, 0))).stable
    assert not solve_rod(rod, RodLoads((-1.01 * p, 0, 0))).stable


def test_propped_column_uses_reduced_hessian():
    """Clamped-pinned (tip y = 0 by a multiplier): P_cr = 20.19 EI/L² (tan kL = kL), within 0.5 % at N_f = 6."""
    rod = Rod(1.0, (1.0, 1.0, 1.0), 6, True)
    con = TipConstraint((0.0, 0.0, 0.0), components=(1,))
    p_cr = 4.493409457909064**2
    p = brentq(lambda P: _lowest_eig(rod, (-P, 0, 0), tip_constraint=con), 15.0, 25.0, xtol=1e-9)
    assert abs(p / p_cr - 1) < 5e-3
    # the constraint holds and the multiplier is the reaction of a transverse load
    res = solve_rod(rod, RodLoads((0, -3.0, 0)), tip_constraint=con)
    assert abs(res.tip_position[1]) < 1e-12 and res.success
    assert abs(res.multipliers[0] - (-3.0)) < 1e-9  # the prop carries the whole load


@pytest.mark.parametrize("ratio, tol", [(1e3, 0.02), (1e4, 0.005)])
def test_lateral_torsional_buckling_spatial_only(ratio, tol):
    """Narrow cantilever, in-plane tip load in the stiff plane (K_x ≫ K_y).

    Prandtl (1899): P_cr = 4.0126 √(K_y K_z)/L² for K_x → ∞; a finite ratio
    raises it by ≈ 1/√((1 − K_y/K_x)(1 − K_z/K_x)) (pre-buckling curvature),
    0.1 % at 1e3.  The planar model cannot see the mode and stays stable.
    """
    ky, kz = 1.0, 1.0 / 1.3
    rod = Rod(1.0, (ratio * ky, ky, kz), 6, False)
    p_prandtl = 4.0126 * math.sqrt(ky * kz)
    p = brentq(lambda P: _lowest_eig(rod, (0, -P, 0)), 0.5 * p_prandtl, 2 * p_prandtl, xtol=1e-8)
    assert abs(p / p_prandtl - 1) < tol
    planar = solve_rod(Rod(1.0, (ratio * ky, ky, kz), 6, True), RodLoads((0, -1.5 * p, 0)))
    assert planar.stable and planar.hessian_eigenvalues[0] > 0.5 * ratio * ky


def test_failure_is_reported_or_raised():
    rod = Rod(1.0, (1.0, 1.0, 1.0), 4, True)
    bad = RodSolveSettings(max_iterations=1, min_load_step=0.25, max_step_rad=0.05, throw=False)
    res = solve_rod(rod, RodLoads((0, -50.0, 0)), settings=bad)
    assert not res.success and res.status is not RodSolveStatus.SUCCESS
    assert "failed" in res.message and ("load_steps" in res.message or "max_iterations" in res.message)
    with pytest.raises(RodSolveError, match="q0"):
        solve_rod(rod, RodLoads((0, -50.0, 0)), settings=RodSolveSettings(max_iterations=1, min_load_step=0.25,
                                                                           max_step_rad=0.05))
    with pytest.raises(ValueError, match="min_load_step"):
        RodSolveSettings(min_load_step=0.0)
    with pytest.raises(ValueError, match="components"):
        TipConstraint(components=(3,))


def test_warm_start_and_alpha_ten_from_straight():
    rod = Rod(1.0, (1.0, 1.0, 1.0), 8, False)
    cold = solve_rod(rod, RodLoads((0, -10.0, 0)))
    warm = solve_rod(rod, RodLoads((0, -10.2, 0)), q0=cold.q_e)
    assert cold.success and warm.success and warm.iterations < cold.iterations
