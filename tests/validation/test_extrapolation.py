"""Extrapolation to the converged limit: exact on the models it assumes, honest where they do not apply."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.validation.convergence_measures import fold_fraction, zero_crossing
from cpr_sim.validation.extrapolation import aitken, extrapolate, richardson


def test_richardson_recovers_limit_and_order_on_unequal_ratios():
    # Q = 3 + 2 h^1.7 through h = 1/2, 1/3, 1/5 (ratios 1.5 and 1.67): the three-point fit is exact,
    # so only round-off (~1e-12 here) separates it from the truth
    h = np.array([1 / 2, 1 / 3, 1 / 5])
    q = 3.0 + 2.0 * h ** 1.7
    limit, p = richardson(h, q)
    assert limit == pytest.approx(3.0, abs=1e-10)
    assert p == pytest.approx(1.7, abs=1e-8)


def test_aitken_recovers_a_geometric_limit():
    n = np.array([4, 5, 6])
    q = 5.0 - 0.3 * 0.4 ** n
    limit, rho = aitken(q)
    assert limit == pytest.approx(5.0, abs=1e-12)
    assert rho == pytest.approx(0.4, abs=1e-12)


def test_extrapolate_error_estimate_covers_the_true_error_of_a_two_term_series():
    # Q = 1 + h^2 + 4 h^3: the three-point fit with one power is not exact; the estimate (larger of the
    # correction and the change of the limit one level coarser) must cover the true error of the limit
    h = np.array([1 / 2, 1 / 3, 1 / 4, 1 / 6, 1 / 8])
    q = 1.0 + h ** 2 + 4 * h ** 3
    e = extrapolate(h, q, kind="algebraic")
    assert e.method == "richardson"
    assert abs(e.limit - 1.0) < abs(q[-1] - 1.0)          # better than the finest level
    assert abs(e.limit - 1.0) <= e.error


def test_extrapolate_declines_non_monotone_and_unresolved_sequences():
    h = [1.0, 0.5, 0.25]
    osc = extrapolate(h, [1.0, 0.9, 0.95])
    assert osc.limit == 0.95 and osc.order is None and "monotone" in osc.method
    assert osc.error == pytest.approx(0.05)
    growing = extrapolate(h, [1.0, 0.9, 0.7])
    assert growing.limit == 0.7 and "do not shrink" in growing.method
    flat = extrapolate(h, [1.0, 0.99, 0.99 + 1e-9], resolution=1e-6)
    assert flat.limit == pytest.approx(0.99 + 1e-9) and flat.error == 1e-6 and "resolution" in flat.method


def test_extrapolate_drops_failed_levels_and_reports_too_few():
    e = extrapolate([1.0, 0.5, 0.25], [math.nan, 2.0, 1.5])
    assert e.limit == 1.5 and e.error == pytest.approx(0.5) and "fewer than three" in e.method
    assert math.isnan(extrapolate([1.0], [math.nan]).limit)


def test_extrapolate_rejects_bad_input():
    with pytest.raises(ValueError, match="kind"):
        extrapolate([1, 2, 3], [1, 2, 3], kind="spline")
    with pytest.raises(ValueError, match="equally spaced"):
        extrapolate([2, 3, 5], [1.0, 0.5, 0.4], kind="geometric")
    with pytest.raises(ValueError, match="h1 > h2 > h3"):
        richardson([0.1, 0.2, 0.3], [1, 2, 3])


def test_fold_fraction_is_exact_on_the_square_root_law():
    # omega^2 = c sqrt(f_c - f): (omega^2)^2 is linear in f, so two states give f_c exactly
    f_c = 0.637
    f = np.array([0.5, 0.6, 0.62])
    lam = 3.0 * np.sqrt(f_c - f)
    assert fold_fraction(f, lam, nominal_step=0.05) == pytest.approx(f_c, abs=1e-12)
    assert fold_fraction(f, lam, nominal_step=0.001) is None        # zero too far beyond the last state
    assert fold_fraction(f, lam[::-1], nominal_step=0.05) is None   # a rising eigenvalue is no fold


def test_zero_crossing_is_exact_for_a_quadratic_and_none_without_sign_change():
    f = np.linspace(0.0, 1.0, 11)
    v = (0.43 - f) * (2.0 + f)            # a root at 0.43, quadratic: the three-point fit is exact
    assert zero_crossing(f, v) == pytest.approx(0.43, abs=1e-12)
    assert zero_crossing(f, np.abs(v) + 1.0) is None
