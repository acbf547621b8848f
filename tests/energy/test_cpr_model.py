"""CPR reference model (issue 3): derivatives, Newton, FGSP/IGSP, planar vs spatial, singularities.

Independent truths used here: central finite differences (derivatives and
the kinemato-static maps J and C, which are checked against re-solved
equilibria), the rotation invariance of an unloaded robot with coaxial
clamps, and the identity "T2 singular <=> H_r singular" (paper Section 3.1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.energy.assembly import assembly_state, evaluate
from cpr_sim.energy.robot import CprModel, Leg, Platform, build_model
from cpr_sim.energy.rod import Rod
from cpr_sim.energy.stability import analyse
from cpr_sim.energy.statics import SolveError, SolverSettings, Status, solve_fgsp, solve_igsp
from cpr_sim.params import load_robot

ROBOT = load_robot()
DEG = math.pi / 180


def rfrfr(variant, **kw):
    return build_model(ROBOT, variant=variant, **kw)


def sym(d_deg):
    """Symmetric opening from the hanging assembly pose: clamps at -90 +- d."""
    return np.radians([-90 + d_deg, -90 - d_deg])


@pytest.fixture(scope="module")
def path_solutions():
    """Planar and spatial FGSP along the symmetric opening d = 0..185 deg (warm-started; TL at ~174 deg on the
    default robot, whose chains' torsion includes the rods' own)."""
    out = {}
    for variant in ("planar", "spatial"):
        m = rfrfr(variant)
        eq, sols = None, {}
        for d in range(0, 186, 5):
            eq = solve_fgsp(m, sym(d), initial=eq)
            assert eq.success, eq.message
            sols[d] = eq
        out[variant] = sols
    return out


# --------------------------------------------------------------------------- derivatives
def test_gravity_number_is_the_rods_weight_against_their_bending_stiffness():
    """rho A g L^3 / EI of a round rod is 16 rho g L^3 / (E d^2) whatever the rod count of a chain: computed here
    from the robot file's own numbers, against the model's assembled chain stiffness and density."""
    from cpr_sim.energy.statics import gravity_number

    from pathlib import Path

    try:
        import tomllib
    except ModuleNotFoundError:      # Python 3.10
        import tomli as tomllib
    raw = tomllib.loads(Path(ROBOT.path).read_text())
    rods, geo = raw["rods"], raw["geometry"]
    length = geo["flexible_length_m"]
    expect = 16 * rods["density_kg_per_m3"] * 9.81 * length ** 3 / (rods["youngs_modulus_pa"] * rods["diameter_m"] ** 2)
    for variant in ("planar", "spatial"):
        gamma, at = gravity_number(rfrfr(variant))
        assert gamma == pytest.approx(expect, rel=1e-12) and at == length
    assert 0.3 < expect < 0.4     # the prototype: of order one, far below the note's threshold


@pytest.mark.parametrize("variant", ["planar", "spatial"])
@pytest.mark.parametrize("outer, spacer_mass", [("lumped", "smeared"), ("separate", "smeared"),
                                                ("lumped", "bodies"), ("separate", "bodies")])
def test_hessian_and_constraint_jacobian_match_central_differences(variant, outer, spacer_mass):
    """Every block of ∂²L/∂z² and ∂Φ/∂z (q_a, q_e, q_u, q_p) against central differences.

    h = 1e-6 gives truncation ~h² |f'''| ~ 1e-12 and round-off ~eps |f|/h ~
    1e-10 relative to the entries, so 1e-7 (relative to the largest entry)
    leaves a margin of 1000 while still catching any wrong term.
    ``spacer_mass="bodies"`` adds the spacers as point masses (dead point
    forces at interior arc lengths) and the outer tip body.
    """
    m = rfrfr(variant, outer_legs=outer, spacer_mass=spacer_mass)
    lay = m.layout
    rng = np.random.default_rng(7)
    z = assembly_state(m) + 0.3 * rng.standard_normal(lay.n_z)
    lam = rng.standard_normal(lay.n_constraints)
    ev = evaluate(m, z, lam)
    h = 1e-6
    Hfd = np.zeros_like(ev.hessian)
    Jfd = np.zeros_like(ev.constraint_jacobian)
    gfd = np.zeros(lay.n_z)
    for i in range(lay.n_z):
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        ep, em = evaluate(m, zp, lam, order=1), evaluate(m, zm, lam, order=1)
        Hfd[:, i] = ((ep.gradient + ep.constraint_jacobian.T @ lam) - (em.gradient + em.constraint_jacobian.T @ lam)) / (2 * h)
        Jfd[:, i] = (ep.constraints - em.constraints) / (2 * h)
        gfd[i] = (ep.energy - em.energy) / (2 * h)
    assert np.max(np.abs(Hfd - ev.hessian)) < 1e-7 * np.max(np.abs(ev.hessian))
    assert np.max(np.abs(Jfd - ev.constraint_jacobian)) < 1e-7 * np.max(np.abs(ev.constraint_jacobian))
    assert np.max(np.abs(gfd - ev.gradient)) < 1e-7 * np.max(np.abs(ev.gradient))
    assert np.allclose(ev.hessian, ev.hessian.T, rtol=0, atol=1e-12 * np.max(np.abs(ev.hessian)))


@pytest.mark.parametrize("variant", ["planar", "spatial"])
def test_newton_converges_quadratically(variant):
    m = rfrfr(variant)
    eq0 = solve_fgsp(m, sym(60))
    eq = solve_fgsp(m, sym(60) + np.radians([2.0, -1.0]), initial=eq0)
    r = np.array(eq.residual_history)
    assert eq.success and r[-1] < 1e-10
    # e_{k+1} <= C e_k^2 on the iterations above round-off (C ~ O(1) in scaled units)
    k = [i for i in range(len(r) - 1) if r[i + 1] > 1e-13]
    assert len(k) >= 2
    ratios = [r[i + 1] / r[i] ** 2 for i in k]
    assert max(ratios) < 50, (r, ratios)
    assert all(r[i + 1] < 0.1 * r[i] for i in range(len(r) - 1))


# --------------------------------------------------------------------------- FGSP / IGSP
@pytest.mark.parametrize("variant", ["planar", "spatial"])
def test_fgsp_igsp_round_trip(variant):
    m = rfrfr(variant)
    q = np.radians([-30.0, -160.0])
    f = solve_fgsp(m, q)
    assert f.success, f.message
    near = solve_fgsp(m, q + np.radians([3.0, -2.0]), initial=f)
    i = solve_igsp(m, f.ee_position[:2], initial=near)
    assert i.success, i.message
    assert np.max(np.abs(i.q_a - q)) < 1e-9
    assert np.max(np.abs(i.z - f.z)) < 1e-8 * max(1.0, np.max(np.abs(f.z)))
    # and a cold IGSP (continuation from the assembly pose along the EE line)
    c = solve_igsp(m, f.ee_position[:2])
    assert c.success and np.max(np.abs(c.q_a - q)) < 1e-9


def test_spatial_reproduces_planar_in_plane_solution():
    """No out-of-plane load: same EE position (1e-9 m) at stable states; H_r has extra eigenvalues.

    The rods use 192 Magnus steps (spatial) and 16 x 4 Gauss points (planar) so that the integration error
    (4th order, ~4e-6 m at the default 12 steps in strongly bent states) is
    below 1e-9 m; the planar rod integrates the angle polynomial exactly.
    """
    mp, ms = rfrfr("planar", steps=16), rfrfr("spatial", steps=192)
    ep = es = None
    for d in (30, 60, 90):
        ep = solve_fgsp(mp, sym(d), initial=ep)
        es = solve_fgsp(ms, sym(d), initial=es)
        ap, a_s = analyse(ep), analyse(es)
        assert ap.stable and a_s.stable
        assert np.linalg.norm(ep.ee_position - es.ee_position) < 1e-9
        assert abs(es.ee_position[2]) < 1e-12
        assert a_s.hessian_eigenvalues.size > ap.hessian_eigenvalues.size
    for qp, qs in zip(ep.q_e(0), es.q_e(0)[: ms.legs[0].rod.modes]):
        assert abs(qp - qs) < 1e-6 * max(1, abs(qp))


def test_rotation_invariance_of_an_unloaded_coaxial_robot():
    """Equal legs clamped on one axis, no gravity, massless platform: only q_a1 - q_a2 matters."""
    rod = Rod(0.5, (0.1, 10.0, 0.05), modes=4, planar=False)
    legs = (Leg("a", rod, 0, "clamped"), Leg("b", rod, 1, "revolute"))
    m = CprModel("coaxial", legs, Platform(0.0), planar=False, gravity_m_per_s2=(0, 0, 0))
    e1 = solve_fgsp(m, np.radians([-50.0, -130.0]))
    e2 = solve_fgsp(m, np.radians([-50.0 + 37.0, -130.0 + 37.0]), initial=e1)
    assert e1.success and e2.success
    c, s = math.cos(37 * DEG), math.sin(37 * DEG)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    assert np.allclose(e2.ee_position, Rz @ e1.ee_position, atol=1e-12)
    assert np.allclose(e2.q_e(0), e1.q_e(0), atol=1e-9) and np.allclose(e2.q_e(1), e1.q_e(1), atol=1e-9)
    assert math.isclose(e2.ee_angle - e1.ee_angle, 37 * DEG, abs_tol=1e-12)


# --------------------------------------------------------------------------- linearisation
def test_kinemato_static_maps_match_resolved_equilibria():
    """J = -T2^-1 A and C = -T2^-1 W against central differences of re-solved FGSPs."""
    m = rfrfr("spatial")
    eq = solve_fgsp(m, sym(70))
    an = analyse(eq)
    lay = m.layout
    h = 1e-6
    rows = np.r_[np.arange(lay.p.start, lay.p.stop), np.arange(lay.d.start, lay.d.stop)]
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        ep = solve_fgsp(m, eq.q_a + dq, initial=eq)
        em = solve_fgsp(m, eq.q_a - dq, initial=eq)
        fd = (ep.z[rows] - em.z[rows]) / (2 * h)
        assert np.allclose(an.J_si[:, k], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))
    for k in range(3):
        f = np.zeros(3)
        f[k] = 1e-4
        ep = solve_fgsp(m, eq.q_a, initial=eq, platform_force_n=f)
        em = solve_fgsp(m, eq.q_a, initial=eq, platform_force_n=-f)
        fd = (ep.z[rows] - em.z[rows]) / 2e-4
        assert np.allclose(an.C_si[:, k], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(an.C_si)))


def _bisect_stability(m, lo_deg, hi_deg, initial, tol_deg=1e-7):
    """Bisect the symmetric-opening angle where the lowest H_r eigenvalue changes sign."""
    eq_lo = solve_fgsp(m, sym(lo_deg), initial=initial)
    while hi_deg - lo_deg > tol_deg:
        mid = 0.5 * (lo_deg + hi_deg)
        e = solve_fgsp(m, sym(mid), initial=eq_lo)
        assert e.success
        if analyse(e).stable:
            lo_deg, eq_lo = mid, e
        else:
            hi_deg = mid
    return lo_deg, eq_lo


def test_default_prototype_TL_seen_by_spatial_model_only(path_solutions):
    """The symmetric opening: both models agree and are stable, then the spatial one reports U singular."""
    planar, spatial = path_solutions["planar"], path_solutions["spatial"]
    assert analyse(spatial[60]).stable and analyse(planar[60]).stable  # mid-workspace stable point
    first_unstable = None
    for d in sorted(spatial):
        ap, a_s = analyse(planar[d]), analyse(spatial[d])
        assert ap.stable, f"planar model unstable at d = {d}"
        assert np.linalg.norm(planar[d].ee_position - spatial[d].ee_position) < 1e-5  # same in-plane shape
        if not a_s.stable and first_unstable is None:
            first_unstable = d
    # the default robot's TL at delta = 173.7 deg (README; 129.9 deg with the paper's literal Eq. 15)
    assert first_unstable is not None and 165 <= first_unstable <= 180
    d_c, eq_c = _bisect_stability(rfrfr("spatial"), first_unstable - 5, first_unstable, spatial[first_unstable - 5])
    a = analyse(eq_c)
    # at the crossing: T2, T1 and U all singular; the null vector of T2 has no q_p part (TL);
    # the lost mode is out of plane
    assert a.inverse_condition_T2 < 1e-8 and a.inverse_condition_T1 < 1e-8 and a.inverse_condition_U < 1e-8
    assert a.t2_null_qp_fraction < 1e-6
    assert a.lowest_mode_out_of_plane > 0.99
    # the out-of-plane compliance C_u blows up as TL is approached
    a_far = analyse(spatial[first_unstable - 30])
    assert np.max(np.abs(a.compliance_uncontrolled())) > 1e3 * np.max(np.abs(a_far.compliance_uncontrolled()))


def test_t2_singular_iff_hr_singular_along_a_stability_change(path_solutions):
    """Along the path the sign of det(T2) flips exactly where det(H_r) does, and nowhere else.

    det(T2) depends on the orientation of the null-space basis Z (any
    Z Q with det Q = -1 is as valid), so it is oriented by det[Z Λ].
    """
    m = rfrfr("spatial")
    spatial = path_solutions["spatial"]
    ds = np.arange(150.0, 185.0, 1.0)
    eq = spatial[150]
    sd_t2, sd_h = [], []
    for d in ds:
        eq = solve_fgsp(m, sym(d), initial=eq)
        a = analyse(eq)
        sd_t2.append(a.oriented_det_T2_sign())
        sd_h.append(np.sign(np.prod(a.hessian_eigenvalues)))
    flips_t2 = np.nonzero(np.diff(sd_t2))[0]
    flips_h = np.nonzero(np.diff(sd_h))[0]
    assert flips_h.size >= 1 and np.array_equal(flips_t2, flips_h)


def test_approaching_a_fold_t2_and_hr_vanish_together():
    """Planar model near an in-plane fold (FGSP limit): λ_min(H_r) and σ_min(T2) go to zero together."""
    m = rfrfr("planar")
    q1 = -20.0
    eq = solve_fgsp(m, np.radians([q1, -90.0]))
    assert eq.success
    # drive motor 2 up until the FGSP continuation can no longer follow (the fold)
    q2, step = -90.0, 4.0
    while step > 1e-6:
        e = solve_fgsp(m, np.radians([q1, q2 + step]), initial=eq)
        if e.success and analyse(e).stable:
            eq, q2 = e, q2 + step
        else:
            step /= 2
    a = analyse(eq)
    assert a.lowest_eigenvalue < 1e-3 * analyse(solve_fgsp(m, np.radians([q1, -90.0]))).lowest_eigenvalue
    assert a.inverse_condition_T2 < 1e-4


# --------------------------------------------------------------------------- bad input
def test_bad_input_gives_messages_not_states():
    m = rfrfr("planar")
    r = solve_fgsp(m, [float("nan"), 0.0])
    assert not r.success and r.status == Status.BAD_INPUT and "finite" in r.message
    r = solve_igsp(m, [1.0, 0.0])  # 1 m from the axis: beyond the 0.564 m links
    assert not r.success and r.status == Status.CONTINUATION_STALLED and "outside the workspace" in r.message
    with pytest.raises(SolveError, match="outside the workspace"):
        solve_igsp(m, [1.0, 0.0], settings=SolverSettings(throw=True))
    r = solve_fgsp(m, np.radians([-30.0, -90.0]), settings=SolverSettings(max_iterations=1, max_step_rad=1.0,
                                                                          min_step_fraction=0.5))
    assert not r.success and "stalled" in r.message


@pytest.mark.parametrize("variant", ["planar", "spatial"])
@pytest.mark.parametrize("outer, spacer_mass", [("lumped", "smeared"), ("separate", "smeared"),
                                                ("lumped", "bodies"), ("separate", "bodies")])
def test_compiled_assembly_equals_numpy_reference(variant, outer, spacer_mass):
    """The numba kernels reproduce the readable numpy assembly to round-off (1e-12 relative)."""
    from cpr_sim.energy.assembly import evaluate_reference

    m = rfrfr(variant, outer_legs=outer, spacer_mass=spacer_mass)
    lay = m.layout
    rng = np.random.default_rng(3)
    z = assembly_state(m) + 0.3 * rng.standard_normal(lay.n_z)
    lam = rng.standard_normal(lay.n_constraints)
    f = rng.standard_normal(3)
    a, b = evaluate(m, z, lam, platform_force_n=f), evaluate_reference(m, z, lam, platform_force_n=f)
    for name in ("gradient", "hessian", "constraints", "constraint_jacobian", "platform_force_jacobian"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.max(np.abs(x - y)) <= 1e-12 * max(1.0, np.max(np.abs(y))), name
    assert math.isclose(a.energy, b.energy, rel_tol=1e-12, abs_tol=1e-14)
