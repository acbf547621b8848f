"""Same path, same branch: the three models on the default approach path (issue 11, point 5)."""

import json

import pytest

from cpr_sim.params import load_robot
from cpr_sim.validation.branches import Outcome, default_grid, run_branch_study


@pytest.fixture(scope="module")
def small_study():
    # (0, 40): a stable interior point; (0, 5): past the T2a fold that the path (0, 40) -> (0, 5) crosses at
    # delta ~ 11.4 deg in every model (reference 11.43, Exudyn 11.56 deg, MuJoCo snaps near 10.3 deg)
    return run_branch_study(load_robot(), [(0.0, 40.0), (0.0, 5.0)], executor=2)


def test_all_three_models_land_on_the_same_equilibrium(small_study):
    p = small_study.points[0]
    assert [x.outcome for x in p.landings] == [Outcome.REACHED] * 3, [x.message for x in p.landings]
    # the reference and both engines within 1 mm (README "One physical robot": 0.34 mm measured here)
    assert p.verdict == "same equilibrium" and p.spread_m < 1e-3
    assert all(x.stable for x in p.landings if x.engine != "mujoco")


def test_all_three_models_report_the_fold_on_the_path(small_study):
    p = small_study.points[1]
    assert p.verdict == "all past a fold", [(x.engine, x.message) for x in p.landings]
    msgs = {x.engine: x.message for x in p.landings}
    assert "past a fold" in msgs["reference"] and "past a fold" in msgs["mujoco"]
    assert "static solution lost" in msgs["exudyn"]
    # MuJoCo did come to rest, on another branch: far from where the reference stopped
    assert "another equilibrium branch" in msgs["mujoco"]


def test_study_serialises(small_study, tmp_path):
    from cpr_sim.validation.branches import write_study

    paths = write_study(small_study, tmp_path)
    data = json.loads(paths[0].read_text())
    assert data["counts"] == {"same equilibrium": 1, "same branch, beyond tolerance": 0, "all past a fold": 1,
                              "disagree": 0}
    assert paths[1].read_text().count("\n") == 1 + 6
    assert "2 configurations" in small_study.summary()


def test_default_grid_has_at_least_50_configurations_of_both_delta_signs():
    g = default_grid()
    assert len(g) >= 50 and any(d < 0 for _, d in g) and any(d > 0 for _, d in g)


@pytest.mark.slow
def test_default_grid_all_models_agree():
    """>= 50 configurations: every one on the same equilibrium or past a fold in every model."""
    study = run_branch_study(load_robot(), executor=2)
    bad = [(p.sigma_deg, p.delta_deg, [(x.engine, x.outcome.value, x.message[:90]) for x in p.landings])
           for p in study.points if p.verdict == "disagree"]
    assert not bad, bad
    # measured (README): 45/56 within 1 mm, the other 6 reached configurations within 2.6 mm (MuJoCo's 2 nodes
    # per span); reference-Exudyn stays within 1.2 mm everywhere
    assert max(study.pair_spreads_m()["reference-exudyn"]) < 1.5e-3
