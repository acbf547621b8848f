"""Metrics: the paper's errors on hand-computable geometry, statistics, confusion counts, failures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.energy.curves import CurvePoint
from cpr_sim.validation.metrics import (FailureKind, closest_point, confusion_counts, e_m, e_p, e_q, failures,
                                        region_counts, stats, summarize_records)
from cpr_sim.validation.records import (Curve, PerturbedConfiguration, RampCase, RampEvent, StablePoint, Status,
                                        TaskFailure, Variant)


def _line() -> list[CurvePoint]:
    """A straight predicted curve q = (s, -s) for s = 0, 10, 20 with p = (s/100, 0, 0)."""
    return [CurvePoint(s, s, (s, -s), (s / 100, 0.0, 0.0), "fold") for s in (0.0, 10.0, 20.0)]


def test_paper_errors_on_a_straight_curve():
    # the perpendicular foot of (6, -4) on the line q2 = -q1 is (5, -5); distance sqrt(2)
    q_t, p_t, dist = closest_point(_line(), (6.0, -4.0))
    assert np.allclose(q_t, (5.0, -5.0)) and np.allclose(p_t, (0.05, 0.0, 0.0))
    assert e_q((6.0, -4.0), _line()) == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert e_q((-3.0, 0.0), _line()) == pytest.approx(3.0)          # beyond the end: the end point
    assert e_q((1.0, 1.0), []) is None
    assert e_p((0.05, 0.003, 0.004), p_t) == pytest.approx(5.0)      # a 3-4-5 triangle, in mm
    assert e_m((0.0, 0.0, 0.0), (0.0, -0.012, 0.0)) == pytest.approx(12.0)


def test_stats_are_sample_statistics_of_the_finite_values():
    s = stats([1.0, None, 2.0, float("nan"), 6.0])
    assert (s.n, s.mean, s.median, s.max) == (3, 3.0, 2.0, 6.0)
    assert s.std == pytest.approx(math.sqrt(7.0))                    # ddof = 1: (4 + 1 + 9) / 2
    assert stats([4.0]).std == 0.0 and stats([None]).n == 0 and stats([]).mean is None
    assert s.to_json() == {"n": 3, "mean": 3.0, "median": 2.0, "max": 6.0, "std": s.std}


def _conf(i, engine, region, ref, eng, status=Status.OK):
    return PerturbedConfiguration(i, engine, (0.0, 0.0), 0.0, 0.0, region, ref, eng, None, status, "", 0.0)


def test_confusion_counts_and_regions():
    S, P = Variant.SPATIAL, Variant.PLANAR
    recs = [_conf(0, "e", "1", {S: True, P: True}, True),      # tp
            _conf(1, "e", "1", {S: True, P: True}, False),     # fp: model stable, perturbation grows
            _conf(2, "e", "4", {S: False, P: True}, False),    # tn (spatial), fp (planar)
            _conf(3, "e", "4", {S: False, P: None}, True),     # fn (spatial), no planar label
            _conf(4, "e", "4", {S: False, P: True}, None, Status.FAILED),
            TaskFailure({"index": 5, "engine": "e", "region": "4"}, "boom", "tb", 0.0)]
    k = confusion_counts(recs, S)
    assert (k.tp, k.fp, k.tn, k.fn) == (1, 1, 1, 1) and k.agreement == 0.5 and k.decided == 4
    assert (k.stable_undetermined, k.unstable_undetermined, k.no_reference) == (0, 1, 1)
    assert k.by_region == {"1": (1, 2), "4": (1, 2)}
    kp = confusion_counts(recs, P)
    assert (kp.tp, kp.fp, kp.no_reference, kp.stable_undetermined) == (1, 2, 2, 1) and kp.agreement == 1 / 3
    assert region_counts(recs, [S, P]) == {"1": (2, {S: (1, 2), P: (1, 2)}), "4": (4, {S: (1, 2), P: (0, 1)})}


def _case(curve, engine, status, e_q_deg=None):
    ev = RampEvent("snap", (0.0, 0.0), (0.0, 0.0, 0.0), "") if status is Status.EVENT else None
    return RampCase(curve, 0, engine, 0.0, status, f"{status}", event=ev, e_q_deg=e_q_deg, file=f"cases/{engine}")


def test_summary_and_the_one_failure_rule():
    cases = [_case(Curve.T2A, "m", Status.EVENT, 0.5), _case(Curve.T2A, "m", Status.EVENT, 1.5),
             _case(Curve.T2A, "m", Status.NO_EVENT), _case(Curve.TL, "x", Status.FAILED),
             TaskFailure({"curve": "TL", "index": 1, "sigma": 0.0, "engine": "x"}, "raised", "tb", 0.0, "cases/f")]
    stable = [StablePoint(0, "m", (0.0, 0.0), 0.0, 0.0, True, "", (0.0,) * 3, None, "ref failed", 0.0, None),
              StablePoint(1, "m", (0.0, 0.0), 0.0, 0.0, False, "no rest", (0.0,) * 3, (0.0,) * 3, "", 0.0, None)]
    s = summarize_records(cases, stable, [])
    t2a = s.tables[Curve.T2A]["m"]
    assert (t2a.cases, t2a.events, t2a.failed) == (3, 2, 0) and t2a.errors["e_q_deg"].mean == 1.0
    assert (s.tables[Curve.TL]["x"].cases, s.tables[Curve.TL]["x"].failed) == (2, 2)
    assert s.stable_points["m"].not_converged == 1 and s.stable_points["m"].error.n == 0
    assert s.engines == ("m", "x")
    kinds = [f.kind for f in failures([*cases, *stable], [("bad.json", "unreadable")])]
    assert kinds == [FailureKind.UNREADABLE, FailureKind.NO_EVENT, FailureKind.FAILED, FailureKind.FAILED,
                     FailureKind.NO_REFERENCE, FailureKind.NOT_CONVERGED]
    # summary.json lists the tasks that failed, labelled curve/index/engine as before
    assert s.to_json()["failures"] == [{"file": "TL/0/x", "message": "failed"}, {"file": "TL/1/x", "message": "raised"}]
    assert any("1 of 3 ramps produced no T2a event" in n for n in s.notes)
