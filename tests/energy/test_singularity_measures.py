"""The singularity measures mean something: each vanishes on its own singularity and is O(1e-2..1e-1) elsewhere.

The measures (``Analysis.inverse_condition_T1/T2/U``, :func:`~cpr_sim.energy.stability.measure_scales`)
are checked along reference paths through every singularity of the default robot, located
independently of them (bisection on the sign of det T1, on the existence of the FGSP solution, on
the stability of H_r):

* the symmetric opening q_a = (-90 + d, -90 - d) deg: the stretched line d = 0 (aligned straight legs:
  T1 and T2 singular), the stable opening, TL (U singular, hence T1 and T2 too; spatial model only);
* the closing at sigma = -150 deg (paper Fig. 6b): the Type-1 crossing T1a, then the fold T2a.

And over a family of robot files the values away from every singularity stay O(1e-2..1e-1), where the
measure in the solver's variables was the chains' stiffness ratio (2e-6..3e-4).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cpr_sim.energy import analyse, build_model, solve_fgsp
from cpr_sim.energy.ramp import locate_stability_loss
from cpr_sim.energy.stability import inverse_condition, measures
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints, sd_to_q

ROBOT = load_robot()
THRESHOLD = ROBOT.model.singularity_threshold       # 1e-5, the paper's
#: "order one": the smallest value the three measures take at the stable configurations of this module that
#: lie >= 10 deg from every singular curve (measured 1.5e-2, EE mass 0.5 kg at (-90, 45) deg)
AWAY = 1e-2


def new(a) -> np.ndarray:
    return np.array([a.inverse_condition_T1, a.inverse_condition_T2, a.inverse_condition_U])


def old(a) -> np.ndarray:
    """The former measures: the same matrices in the solver's variables (Analysis keeps them there)."""
    return np.array([inverse_condition(a.T1), inverse_condition(a.T2), inverse_condition(a.U)])


def sym(d_deg: float) -> np.ndarray:
    return np.radians(sd_to_q(-90.0, d_deg))


@pytest.fixture(scope="module", params=["planar", "spatial"])
def model(request):
    return build_model(ROBOT, variant=request.param)


@pytest.fixture(scope="module")
def spatial():
    return build_model(ROBOT, variant="spatial")


# --------------------------------------------------------------------------- the symmetric opening
def test_stretched_line_t1_and_t2_vanish_linearly(model):
    """At d -> 0 the legs are straight and aligned: Φ_x loses a rank (both legs fix the same radial distance),
    so T1 (the workspace boundary, Type-1) and T2 vanish, linearly in d; U does not.

    Tolerances: the ratio of the values at d = 0.1 and 0.01 deg is 10 for a linear law; measured 10.00 (both
    models), 5 % allows for the quadratic term. The threshold flags d = 0.01 deg (measured T1 5.8e-6 planar,
    2.2e-6 spatial) and not d = 0.1 deg (ten times more). U stays >= 1.3e-3 there (spatial, measured: the
    platform's twist about the aligned legs is resisted by torsion only), 0.19 planar."""
    e1 = solve_fgsp(model, sym(0.01))
    e2 = solve_fgsp(model, sym(0.1), initial=e1)
    a1, a2 = analyse(e1, maps=False), analyse(e2, maps=False)
    ratio = new(a2)[:2] / new(a1)[:2]
    assert np.all(np.abs(ratio - 10.0) < 0.5), ratio
    assert a1.type1_singular and a1.type2_singular and not a1.leg_singular
    assert not (a2.type1_singular or a2.type2_singular or a2.leg_singular)
    assert a1.inverse_condition_U > 1e-3


def test_symmetric_opening_through_tl(spatial):
    """Spatial model: order one over the stable opening, then all three vanish at TL (U singular), linearly.

    TL is located by bisection of the stability of H_r to 1e-7 rad. Tolerances: values at 1, 0.1 and 0.01 deg
    before TL scale as the distance (measured ratios 10.0 and 10.0; 10 % allowed for the curvature over 1 deg);
    at TL the three are below the threshold (measured 3.3e-8) and >= 3 orders below their value at d = 90 deg
    (measured 6 orders; the former measures dropped from 7.3e-5 only). The planar model at the same motor
    angles has no TL: its measures stay order one."""
    eq = solve_fgsp(spatial, sym(45.0))
    for d in (45.0, 90.0, 120.0, 160.0):
        eq = solve_fgsp(spatial, sym(d), initial=eq)
        a = analyse(eq, maps=False)
        assert a.stable and np.all(new(a) > AWAY), (d, new(a))
    far = new(analyse(solve_fgsp(spatial, sym(90.0)), maps=False))
    last, _ = locate_stability_loss(spatial, eq, sym(185.0), tol_rad=1e-7)
    d_tl = math.degrees(0.5 * (last.q_a[0] - last.q_a[1]))
    assert 170.0 < d_tl < 178.0, d_tl      # the default robot's TL, 173.7 deg (README)
    at = analyse(last, maps=False)
    assert at.type1_singular and at.type2_singular and at.leg_singular, new(at)
    assert at.t2_null_qp_fraction < 1e-3 and np.all(new(at) < 1e-3 * far)
    before = [new(analyse(solve_fgsp(spatial, sym(d_tl - dd), initial=eq), maps=False)) for dd in (1.0, 0.1, 0.01)]
    for hi, lo in zip(before, before[1:]):
        assert np.all(np.abs(hi / lo - 10.0) < 1.0), (hi, lo)
    planar = build_model(ROBOT, variant="planar")
    ap = analyse(solve_fgsp(planar, sym(d_tl)), maps=False)
    assert ap.stable and np.all(new(ap) > AWAY), new(ap)


# --------------------------------------------------------------------------- closing at sigma = -150 deg
SIGMA = -150.0


def _q(d_deg: float) -> np.ndarray:
    return np.radians(sd_to_q(SIGMA, d_deg))


@pytest.fixture(scope="module")
def closing(model):
    """(states by name, T1a delta, fold delta): the closing at sigma = -150 deg from delta = 40 deg.

    T1a: march in 1 deg steps until the oriented sign of det T1 flips, bisect it to 1e-7 deg. T2a: the last
    FGSP solution before the fold, by bisection to 1e-9 rad from the T1a state."""
    eq40 = solve_fgsp(model, _q(40.0), waypoints=approach_waypoints(SIGMA))
    assert eq40.success, eq40.message
    s0, d, eq = measures(eq40).sign_T1, 40.0, eq40
    while True:
        e = solve_fgsp(model, _q(d - 1.0), initial=eq, continuation=False)
        assert e.success and d > 2.0, (d, e.message)
        if measures(e).sign_T1 != s0:
            break
        eq, d = e, d - 1.0
    lo, hi = d, d - 1.0
    while lo - hi > 1e-7:
        mid = 0.5 * (lo + hi)
        e = solve_fgsp(model, _q(mid), initial=eq, continuation=False)
        if measures(e).sign_T1 == s0:
            lo, eq = mid, e
        else:
            hi = mid
    fold, _ = locate_stability_loss(model, eq, _q(lo - 3.0), tol_rad=1e-9, criterion="solvable")
    d_fold = math.degrees(0.5 * (fold.q_a[0] - fold.q_a[1]))
    return {"start": eq40, "t1a": eq, "fold": fold}, lo, d_fold


def test_t1a_crossing_only_t1_vanishes(model, closing):
    """At the Type-1 crossing T1 vanishes (linearly: values 0.1 and 0.01 deg before it in the ratio 10, measured
    9.85; 10 % allowed for the curvature), T2 and U stay >= 100x the threshold (measured 2.4e-3 / 6.7e-3
    spatial, 4.8e-3 / 1.35e-2 planar: the fold T2a is only 0.73 deg further)."""
    states, d_t1, d_fold = closing
    assert 0.3 < d_t1 - d_fold < 1.5, (d_t1, d_fold)   # region (2), README: 0.73 deg
    a0, a = analyse(states["start"], maps=False), analyse(states["t1a"], maps=False)
    assert a.type1_singular and not a.type2_singular and not a.leg_singular, new(a)
    assert a.inverse_condition_T1 < 1e-3 * a0.inverse_condition_T1
    assert a.inverse_condition_T2 > 1e-3 and a.inverse_condition_U > 3e-3, new(a)
    v = [analyse(solve_fgsp(model, _q(d_t1 + dd), initial=states["t1a"], continuation=False),
                 maps=False).inverse_condition_T1 for dd in (0.1, 0.01)]
    assert abs(v[0] / v[1] - 10.0) < 1.0, v


def test_t2a_fold_only_t2_vanishes_as_the_square_root(model, closing):
    """At the fold (the FGSP's limit, located to 1e-9 rad) T2 is below the threshold (measured 9e-7 / 6e-7),
    >= 2 orders below its value at delta = 40 deg, and falls as the square root of the motor-angle distance
    (a fold: 1e-3 and 1e-5 rad before it give the ratio sqrt(100) = 10, measured 9.7-9.8; 15 % allowed for the
    next term of the expansion). U stays >= 3e-3 (not TL: the null vector of T2 has a q_p part), T1 above
    the threshold (the fold is 0.73 deg past T1a: 3.9e-4 measured)."""
    states, d_t1, d_fold = closing
    a0, a = analyse(states["start"], maps=False), analyse(states["fold"], maps=False)
    assert a.type2_singular and not a.type1_singular and not a.leg_singular, new(a)
    assert a.inverse_condition_T2 < 1e-2 * a0.inverse_condition_T2
    assert a.inverse_condition_U > 3e-3 and a.t2_null_qp_fraction > 1e-2, (new(a), a.t2_null_qp_fraction)
    v = []
    for dr in (1e-3, 1e-5):
        e = solve_fgsp(model, _q(d_fold + math.degrees(dr)), initial=states["t1a"])
        assert e.success and measures(e).stable
        v.append(analyse(e, maps=False).inverse_condition_T2)
    assert abs(v[0] / v[1] - 10.0) < 1.5, v


# --------------------------------------------------------------------------- not a stiffness ratio
FAMILY = {
    "default": {},
    "n_b = 4": {"chains.connecting_constraints": 4},
    "n_b = 16": {"chains.connecting_constraints": 16},
    "n_b = 50": {"chains.connecting_constraints": 50},
    "h = 5 mm": {"chains.rod_spacing_m": 0.005},
    "h = 20 mm": {"chains.rod_spacing_m": 0.02, "chains.outer_chain_offset_m": 0.06},
    "EE 0.1 kg": {"end_effector.mass_kg": 0.1},
    "EE 0.5 kg": {"end_effector.mass_kg": 0.5},
    "rod torsion": {"chains.torsion_reading": "with_rod_torsion"},
}


def test_away_from_singularities_order_one_over_robot_files():
    """Spatial model at (sigma, delta) = (-90, 45) and (-90, 90) deg, stable and >= 30 deg from every singular
    curve in every member: all three measures > 1e-2 (measured 1.5e-2..1.1e-1), and at (-90, 90) their spread
    over the family is < 2.5x (measured 1.5-1.7x) although the inner chain's K_y/K_x varies from 192 to 30000
    and K_z/K_x from 0.024 to 3.75. The former measures spread 40x (3.6e-6..1.5e-4) with the stiffness ratios."""
    at90_new, at90_old = [], []
    for name, change in FAMILY.items():
        m = build_model(ROBOT.replace(change) if change else ROBOT, variant="spatial")
        for d in (45.0, 90.0):
            a = analyse(solve_fgsp(m, sym(d)), maps=False)
            assert a.stable and np.all(new(a) > AWAY), (name, d, new(a))
        at90_new.append(new(a))
        at90_old.append(old(a))
    n, o = np.array(at90_new), np.array(at90_old)
    assert np.all(n.max(0) / n.min(0) < 2.5), n
    assert np.all(o.max(0) / o.min(0) > 10.0), o


def test_invariant_to_the_normalisation_of_the_strain_modes(model):
    """Unnormalised Legendre modes (phi_k = P_k instead of sqrt(2k+1) P_k) rescale every strain coordinate:
    the same equilibrium, the same measures (1e-9: both solves converge to 1e-10; measured 1e-14), also in the
    compiled kernel; the former measures changed (spatial: by 16-25 % on the default robot, measured)."""
    other = dataclasses.replace(model, legs=tuple(
        dataclasses.replace(leg, rod=dataclasses.replace(leg.rod, normalised_modes=False)) for leg in model.legs))
    q = np.radians(sd_to_q(-150.0, 40.0))
    e1 = solve_fgsp(model, q, waypoints=approach_waypoints(-150.0))
    e2 = solve_fgsp(other, q, waypoints=approach_waypoints(-150.0))
    assert np.max(np.abs(e1.ee_position - e2.ee_position)) < 1e-9
    a1, a2 = analyse(e1, maps=False), analyse(e2, maps=False)
    assert np.allclose(new(a2), new(a1), rtol=1e-9, atol=0)
    f = measures(e2)
    assert np.allclose([f.inverse_condition_T1, f.inverse_condition_T2, f.inverse_condition_U], new(a1),
                       rtol=1e-9, atol=0)
    if not model.planar:   # the former measures are not invariant: ratios 0.75-0.84 measured (0.2 with Eq. 15)
        assert np.all(np.abs(old(a2) / old(a1) - 1.0) > 0.1), old(a2) / old(a1)


# --------------------------------------------------------------------------- the reference ramps
def test_reference_ramps_through_t1a_t2a_and_tl_record_the_measures():
    """The same singularities seen through the reference ramps' histories (default angle tolerance 1e-6 rad).

    Symmetric opening d = 10 -> 185 deg in 5 deg steps: order one for 45 <= d <= 150 deg, all three below the
    threshold at the TL event (1e-6 rad from TL: 3.9e-7 measured). Closing at
    sigma = -150 deg, d = 40 -> 5 deg in 1 deg steps: T1 drops >= 2 orders at the row next to T1a
    (d = 9 deg, 0.1 deg from it: 3.9e-5 against 8.4e-3 measured), the ramp ends at the fold T2a with T2
    < 1e-4 (the square-root law: 1.2e-5 measured, the fold bracketed to 1e-6 rad) and U > 3e-3."""
    from cpr_sim.energy.ramp import run_ramp
    from cpr_sim.ramps import Ramp

    h = run_ramp(ROBOT, Ramp.from_degrees(sd_to_q(-90, 10), sd_to_q(-90, 185), steps=35), progress=False)
    ev = h.event("bifurcation")
    assert ev is not None and ev.detail.startswith("TL")
    cols = np.stack([h["inverse_condition_T1"], h["inverse_condition_T2"], h["inverse_condition_U"]], axis=1)
    d = np.degrees(0.5 * (h["q_a_rad"][:, 0] - h["q_a_rad"][:, 1]))
    mid = (d >= 45 - 1e-9) & (d <= 150 + 1e-9)
    assert mid.sum() >= 21 and np.all(cols[mid] > AWAY), cols[mid].min(0)
    assert np.all(cols[ev.index] < THRESHOLD), cols[ev.index]

    h = run_ramp(ROBOT, Ramp.from_degrees(sd_to_q(SIGMA, 40), sd_to_q(SIGMA, 5), steps=35),
                 approach=approach_waypoints(SIGMA), progress=False)
    assert h.status == "limit_point"
    d = np.degrees(0.5 * (h["q_a_rad"][:, 0] - h["q_a_rad"][:, 1]))
    t1, t2, u = h["inverse_condition_T1"], h["inverse_condition_T2"], h["inverse_condition_U"]
    near_t1a = int(np.argmin(np.abs(d - 9.0)))
    assert abs(d[near_t1a] - 9.0) < 1e-9 and t1[near_t1a] < 1e-2 * t1[0], (t1[near_t1a], t1[0])
    assert t2[-1] < 1e-4 and t2[-1] < 1e-2 * t2[0] and u[-1] > 3e-3, (t2[-1], t2[0], u[-1])
