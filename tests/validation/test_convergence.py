"""The convergence study: reference N_f levels and one cheap engine level set on a stable point (fast); the full
study (slow).

The fast study runs in this process (``jobs=1``): N_f = 2..10 of the reference model and Exudyn's
elements per span 2, 3 and its default 4, all at q = (40, -40) deg reached along the default approach.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from cpr_sim.cli import main
from cpr_sim.plots.convergence import figure_convergence
from cpr_sim.validation import convergence as conv
from cpr_sim.validation.convergence import ConvergenceConfig, ConvergenceResult, StudyPlan, run_convergence

FAST = ConvergenceConfig(plans=(StudyPlan("modes", tuple(range(2, 11)), ("stable",)),
                                StudyPlan("elements_per_segment", (2, 3), ("stable",))))


@pytest.fixture(scope="module")
def fast(tmp_path_factory):
    out = tmp_path_factory.mktemp("convergence")
    return out, run_convergence(out, config=FAST, jobs=1, progress=False, command="pytest")


def test_reference_converges_spectrally_in_n_f(fast):
    _, res = fast
    s = res.study("modes", "stable")
    assert s.levels == tuple(float(n) for n in range(2, 11)) and all(m.ok for m in s.measurements)
    err = dict(zip(s.levels, s.errors))
    # spectral convergence of the Legendre modes: each 3 more modes gain at least 10x (measured: 0.38 mm at
    # N_f = 4, 9.5e-4 mm at 7, i.e. ~400x); and the limit is resolved to the Newton tolerance (1e-4 mm)
    assert err[7.0] < err[4.0] / 10 and err[8.0] < err[5.0] / 10
    assert s.limit_error <= 1e-3
    # the default N_f of the robot (6: converged to 1e-2 mm) is the study's default level
    assert s.default_level == 6.0 and s.default_error == pytest.approx(err[6.0]) and err[6.0] < 0.02


def test_exudyn_pair_converges_at_second_order_towards_the_reference(fast):
    _, res = fast
    s = res.study("elements_per_segment", "stable")
    assert s.levels == (2.0, 3.0, 4.0)                     # the default (4) is added to the plan's levels
    assert all(m.ok for m in s.measurements), [m.message for m in s.measurements]
    for c in ("x_mm", "y_mm"):
        e = s.extrapolations[c]
        # beam elements: bending error O(h^2) (the chain's S-shaped torsion ~1/(N^2 - 1)); 1.5..3 admits
        # the pre-asymptotic bias of levels as coarse as 2..4
        assert e.method == "richardson" and 1.5 <= e.order <= 3.0
    ref = res.study("modes", "stable")
    lim = np.array([s.extrapolations[c].limit for c in ("x_mm", "y_mm")])
    ref_lim = np.array([ref.extrapolations[c].limit for c in ("x_mm", "y_mm")])
    # the same physical robot: the converged engine and reference agree within the stable-point goal
    assert np.linalg.norm(lim - ref_lim) <= 0.5
    assert all(m.wall_s > 0 and m.cpu_s > 0 for m in s.measurements)


def test_outputs_round_trip_and_a_rerun_reuses_every_level(fast, monkeypatch):
    out, res = fast
    for name in ("convergence.json", "convergence_levels.csv", "convergence_summary.csv", "convergence.md",
                 "convergence_values.png", "convergence_errors.png"):
        assert (out / name).is_file(), name
    from cpr_sim.io import read_json

    back = ConvergenceResult.from_json(read_json(out / "convergence.json"))
    assert back.studies == res.studies
    md = (out / "convergence.md").read_text()
    assert "## Summary" in md and "4 (default)" in md
    rows = (out / "convergence_levels.csv").read_text().splitlines()
    assert len(rows) == 1 + 9 + 3

    def boom(*a, **k):
        raise AssertionError("a cached level was measured again")

    monkeypatch.setattr(conv, "measure", boom)
    again = run_convergence(out, config=FAST, jobs=1, progress=False, command="pytest")
    assert again.studies == res.studies


def test_figures_are_figures(fast):
    _, res = fast
    for kind in ("values", "errors"):
        fig = figure_convergence(res, kind)
        assert isinstance(fig, Figure) and len([a for a in fig.axes if a.axison]) == 2
    with pytest.raises(ValueError, match="kind"):
        figure_convergence(res, "both")


def test_config_rejects_unknown_parameters_and_quantities():
    with pytest.raises(ValueError, match="refinement parameter"):
        ConvergenceConfig(plans=(StudyPlan("nodes", (1, 2), ("stable",)),))
    with pytest.raises(ValueError, match="no measurement of"):
        ConvergenceConfig(plans=(StudyPlan("modes", (2, 3), ("T2b",)),))
    # the linearised ramps are MuJoCo's quasi-static ones: no other model measures them, no rate refines them
    with pytest.raises(ValueError, match="exudyn measures stable, T2a, TL"):
        ConvergenceConfig(plans=(StudyPlan("elements_per_segment", (2, 3), ("TL_linearised",)),))
    with pytest.raises(ValueError, match="ramps only"):
        ConvergenceConfig(plans=(StudyPlan("rate_deg_per_s", (1, 2), ("TL_linearised",)),))
    with pytest.raises(ValueError, match="ramps only"):
        ConvergenceConfig(plans=(StudyPlan("rate_deg_per_s", (1, 2), ("stable",)),))
    with pytest.raises(ValueError, match="fixed only other settings of exudyn"):
        ConvergenceConfig(plans=(StudyPlan("elements_per_segment", (2, 3), ("stable",),
                                           fixed=(("timestep_s", 0.001),)),))


def test_a_part_of_the_study():
    """--models/--quantities keep the full study's levels of those models and quantities only."""
    c = ConvergenceConfig().restricted(["mujoco"], ["T2a_linearised", "TL_linearised"])
    assert {p.parameter for p in c.plans} == {"segments_per_span", "timestep_s"}
    assert all(p.model == "mujoco" and set(p.quantities) == {"T2a_linearised", "TL_linearised"} for p in c.plans)
    full = {p.parameter: p.levels for p in ConvergenceConfig().plans if not p.fixed}
    assert all(p.levels == full[p.parameter] for p in c.plans)
    with pytest.raises(ValueError, match="no level of models"):
        ConvergenceConfig().restricted(["exudyn"], ["TL_linearised"])


@pytest.mark.parametrize("argv, text", [(["--jobs", "0"], "--jobs must be >= 1"),
                                        (["--case", "nope"], "unknown validation case"),
                                        (["--models", "exudyn", "--quantities", "TL_linearised"],
                                         "no level of models")])
def test_cli_bad_input_is_one_line_before_any_work(tmp_path, capsys, argv, text):
    assert main(["convergence", "--out", str(tmp_path / "c"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert text in err and "\n" not in err


@pytest.mark.slow
@pytest.mark.timeout(4 * 3600)   # 35 min measured on the loaded 2-core machine
def test_full_study(tmp_path):
    """Every level runs, and the converged detailed models meet the issue's goals against the converged reference.

    Measured (full study, with_rod_torsion): reference vs Exudyn limits 0.005 deg (T2a) and 0.25 deg (TL), EE
    0.03 mm; MuJoCo's nodes-per-span limit 0.02 mm from the reference. The tolerances are the issue's goals
    (0.3 deg for T2a/TL, 0.5 mm for stable points), not these measurements. MuJoCo's TL by the 2 mm threshold is
    not checked: it does not converge in nodes per span (see the study's report).
    """
    res = run_convergence(tmp_path, progress=False, command="pytest (slow)")
    for s in res.studies:
        failed = [m.message for m in s.measurements
                  if not m.ok and not (s.model == "reference" and s.quantity != "stable" and m.settings["modes"] < 3)]
        assert not failed, (s.model, s.quantity, s.parameter, failed)
        assert all(math.isfinite(s.extrapolations[c].limit) for c in s.components)
        assert s.default_error is not None

    def limit(parameter, q):
        st = res.study(parameter, q)
        return np.array([st.extrapolations[c].limit for c in st.components])

    for q in ("T2a", "TL"):
        assert abs(limit("modes", q) - limit("elements_per_segment", q))[0] <= 0.3, q
        # MuJoCo by the validation's criterion (quasi-static, linearised test)
        assert abs(limit("modes", q) - limit("segments_per_span", f"{q}_linearised"))[0] <= 0.3, q
    for parameter in ("elements_per_segment", "segments_per_span"):
        assert np.linalg.norm(limit("modes", "stable") - limit(parameter, "stable")) <= 0.5, parameter
        for c, e in res.study(parameter, "stable").extrapolations.items():
            # second-order bending discretisations (midpoint/Gauss nodes, beam elements): 1..3 observed
            assert e.method == "richardson" and 1.0 <= e.order <= 3.0, (parameter, c, e)
