"""The design sweep (TL against n_b): the case section, the ramps, the record, the report and one real engine run."""

from __future__ import annotations

import json

import pytest

from cpr_sim.plots.validation import figure_design_sweep
from cpr_sim.validation.cases import CaseError, DesignSweepSpec, load_case
from cpr_sim.validation.design_sweep import DELTA_MAX_DEG, design_point, opening_ramp
from cpr_sim.validation.records import DesignPoint, Status, read_record
from cpr_sim.validation.report import write_report
from cpr_sim.validation.report.results import load_results

from .conftest import make_results_dir


def test_the_packaged_cases_sweep_n_b():
    quick, full = load_case("quick"), load_case("full")
    assert quick.design.nb == (4, 8, 16) and quick.design.engines_at(quick.engines, 16) == ["mujoco", "exudyn"]
    assert full.design.nb == (4, 8, 16, 32, 50, 64)
    assert full.design.engines_at(full.engines, 50) == ["exudyn"]     # max_nb: mujoco up to 32


@pytest.mark.parametrize("section, msg", [
    ("nb = [4, 0]", "nb must be a list of integers >= 1"),
    ("nb = [4]\nmax_nb = { reference = 8 }", "max_nb must map engines of the case"),
    ("nb = [4]\nsigma_deg = 120.0", "sigma_deg must be a number in \\[-90, 90\\]"),
    ("nb = [4]\nspeed = 2", "unknown key"),
])
def test_a_bad_design_sweep_section_says_what_is_wrong(tmp_path, section, msg):
    from importlib.resources import files

    text = files("cpr_sim.data").joinpath("validation", "quick.toml").read_text()
    text = text[: text.index("[design_sweep]")] + "[design_sweep]\n" + section + "\n"
    p = tmp_path / "case.toml"
    p.write_text(text)
    with pytest.raises(CaseError, match=msg):
        load_case(p)


def test_opening_ramps_bracket_the_reference_tl_or_cover_the_closing_range():
    spec = DesignSweepSpec(nb=(8,), sigma_deg=-90.0, steps_per_deg=0.5)
    r = opening_ramp(spec, 173.7).to_dict()
    assert r["start_deg"] == pytest.approx([-90 + 165.7, -90 - 165.7]) and r["end_deg"][0] == pytest.approx(89.5)
    assert r["steps"] == 7                                       # 13.8 deg at 0.5 per deg, rounded up
    r = opening_ramp(spec, None).to_dict()
    assert 0.5 * (r["end_deg"][0] - r["end_deg"][1]) == pytest.approx(DELTA_MAX_DEG)
    assert 0.5 * (r["start_deg"][0] - r["start_deg"][1]) == pytest.approx(spec.no_tl_from_deg)


def _point(nb, engine, tl, ref, paper, status=Status.EVENT, err=0.2):
    return DesignPoint(nb, engine, -90.0, status, "TEST DATA", tl, ref, paper, (ref or 150.0, 179.5), (30.0, -150.0),
                       err, 1.0)


def test_the_record_says_whether_the_engine_agrees(tmp_path):
    p = _point(4, "exudyn", 161.6, 165.8, 124.8)
    assert p.agrees is True and p.tl_difference_deg == pytest.approx(-4.2)
    assert _point(16, "exudyn", None, None, 131.0, Status.NO_EVENT).agrees is True
    assert _point(16, "mujoco", 175.0, None, 131.0).agrees is False
    assert _point(16, "mujoco", None, 170.0, 131.0, Status.FAILED).agrees is None
    f = tmp_path / "d.json"
    f.write_text(json.dumps(p.to_json()))
    assert read_record(f, "design") == p


def test_the_report_section_and_figure(tmp_path):
    d = make_results_dir(tmp_path / "run")
    (d / "design").mkdir()
    pts = [_point(4, "mujoco", 162.8, 165.8, 124.8), _point(4, "exudyn", 161.6, 165.8, 124.8),
           _point(16, "mujoco", None, None, 131.0, Status.NO_EVENT), _point(16, "exudyn", 175.0, None, 131.0),
           _point(32, "exudyn", None, None, None, Status.NO_EVENT, err=0.4)]
    for p in pts:
        (d / "design" / f"nb{p.n_b:02d}_{p.engine}.json").write_text(json.dumps(p.to_json()))
    r = load_results(d)
    assert [(x.n_b, x.engine) for x in r.design] == [(4, "exudyn"), (4, "mujoco"), (16, "exudyn"), (16, "mujoco"),
                                                      (32, "exudyn")]
    fig = figure_design_sweep(r)
    ax = fig.axes[0]
    drawn = {c.get_label(): c.get_offsets().tolist() for c in ax.collections}
    assert drawn["exudyn: eigenvalue crossing"] == [[4.0, 161.6], [16.0, 175.0]]
    assert drawn["mujoco: no crossing up to 179.5°"][0][0] == 16.0
    from cpr_sim.validation.metrics import verdicts

    s = r.summary
    assert s.design["exudyn"].decided == 3 and s.design["exudyn"].agree == 2
    assert s.design["mujoco"].agree == 2 and s.design["exudyn"].tl_difference.mean == pytest.approx(-4.2)
    v = {x.engine: x for x in verdicts(s) if x.goal.startswith("design sweep")}
    assert v["exudyn"].met is False and v["exudyn"].measured == pytest.approx(200.0 / 3.0) and v["mujoco"].met
    page = write_report(d)["html"].read_text()
    sec = page[page.index('id="design"'):page.index('id="budget"')]
    assert "4 of 5" in sec and "disagrees" in sec and "mujoco at n_b = 32" in sec and "none" in sec


def test_exudyn_confirms_the_reference_tl_with_four_spacers():
    """n_b = 4, sigma = -90: the reference (with_rod_torsion, N_f = 6) puts TL at delta = 165.61 deg (165.82 at
    N_f = 4); Exudyn's crossing was measured at 161.64 deg (4.0 deg early: with four spacers the chain departs
    most from one equivalent beam; at n_b = 8 the gap is 0.6 deg). Tolerance 5 deg on TL; the stable point
    (30, -150) within 0.5 mm (measured 0.20)."""
    case = load_case("quick")
    p = design_point(case.robot(), case.robot_paper(), case.variant, "exudyn", 4, case.design, (30.0, -150.0))
    assert p.status is Status.EVENT, p.message
    assert p.reference_tl_delta_deg == pytest.approx(165.61, abs=0.05)
    assert p.tl_delta_deg == pytest.approx(p.reference_tl_delta_deg, abs=5.0)
    assert p.paper_tl_delta_deg < p.reference_tl_delta_deg - 30.0    # literal Eq. 15 keeps TL far earlier
    assert p.stable_error_mm < 0.5


def test_a_ramp_splits_into_consecutive_parts_that_share_their_boundary_states():
    from cpr_sim.validation.design_sweep import segment_ramp

    spec = DesignSweepSpec(nb=(32,), sigma_deg=-90.0, steps_per_deg=1.0)
    whole = opening_ramp(spec, None)                       # 150 -> 179.5 deg in 30 steps
    parts = [segment_ramp(whole, -90.0, j, 4) for j in range(4)]
    assert [p.steps for p in parts] == [7, 8, 7, 8] and sum(p.steps for p in parts) == whole.steps
    for a, b in zip(parts[:-1], parts[1:]):
        assert a.to_dict()["end_deg"] == pytest.approx(b.to_dict()["start_deg"], abs=1e-12)
    assert parts[0].to_dict()["start_deg"] == pytest.approx(whole.to_dict()["start_deg"])
    assert parts[-1].to_dict()["end_deg"] == pytest.approx(whole.to_dict()["end_deg"])
    assert all(p.rate_rad_per_s == whole.rate_rad_per_s for p in parts)
    # the states of the parts are the whole ramp's states (delta = 150 + i * 29.5 / 30)
    h = 29.5 / 30
    assert 0.5 * (parts[1].to_dict()["start_deg"][0] - parts[1].to_dict()["start_deg"][1]) == pytest.approx(150 + 7 * h)
    with pytest.raises(ValueError, match="segment 4 of 4"):
        segment_ramp(whole, -90.0, 4, 4)


def _part(j, k, status=Status.NO_EVENT, tl=None, ends=(5.0, 4.0), ref=None):
    from cpr_sim.validation.design_sweep import RampSegment

    lo = 150.0 + j * 30.0 / k
    return RampSegment(32, "mujoco", -90.0, j, k, status, f"msg{j}", tl, ref, None, (150.0, 179.5),
                       (lo, lo + 30.0 / k), ends, 10.0)


def test_parts_merge_into_the_design_point_of_the_whole_ramp(tmp_path):
    from cpr_sim.validation.design_sweep import RampSegment, StablePart, merge_parts

    stable = StablePart(32, "mujoco", (30.0, -150.0), 0.01, "converged", 5.0)
    p = merge_parts([_part(1, 3), _part(0, 3), _part(2, 3)], stable)          # any order in
    assert p.status is Status.NO_EVENT and p.tl_delta_deg is None and p.agrees is True
    assert p.stable_error_mm == 0.01 and p.wall_s == pytest.approx(35.0) and p.ramp_delta_deg == (150.0, 179.5)
    assert "part 1/3" in p.message and "part 3/3" in p.message
    # the first crossing wins; a later part's failure does not change it
    p = merge_parts([_part(0, 3), _part(1, 3, Status.EVENT, 165.2), _part(2, 3, Status.FAILED)], stable)
    assert p.status is Status.EVENT and p.tl_delta_deg == 165.2
    # a failure before any crossing fails the point, as the whole ramp would have stopped there
    p = merge_parts([_part(0, 3, Status.FAILED), _part(1, 3, Status.EVENT, 165.2), _part(2, 3)], stable)
    assert p.status is Status.FAILED and p.agrees is None
    # omega^2 > 0 at the end of part 1 and <= 0 at the start of part 2: a crossing on their shared state
    p = merge_parts([_part(0, 3, ends=(5.0, 0.1)), _part(1, 3, ends=(-0.1, -3.0)), _part(2, 3, ends=(-3.0, -4.0))],
                    None)
    assert p.status is Status.EVENT and p.tl_delta_deg == pytest.approx(160.0) and "boundary" in p.message
    assert p.stable_error_mm is None and p.stable_q_deg is None
    with pytest.raises(ValueError, match="incomplete"):
        merge_parts([_part(0, 3), _part(2, 3)], stable)
    r = _part(1, 3, Status.EVENT, 165.2)
    assert RampSegment.from_json(json.loads(json.dumps(r.to_json()))) == r
    assert StablePart.from_json(json.loads(json.dumps(stable.to_json()))) == stable


def test_the_runner_splits_long_design_ramps_and_merges_their_parts(tmp_path, monkeypatch):
    """The full case: MuJoCo's ramp at n_b = 32 (the longest task before) runs in parts, the short ones whole;
    after the tasks, the parts of each point make design/nb<n_b>_<engine>.json (read by the report)."""
    from cpr_sim.validation import runner
    from cpr_sim.validation.design_sweep import RampSegment, StablePart

    case = load_case("full")
    tasks = runner.design_part_tasks(case)
    k = {(t.args["n_b"], t.args["engine"]): t.args["segments"] for t in tasks if t.kind == "design_ramp"}
    assert k[(32, "mujoco")] >= 3 and k[(4, "exudyn")] == 1 and k[(64, "exudyn")] == 1
    assert sum(t.kind == "design_stable" for t in tasks) == len(k)
    assert all(t.key.startswith("design/parts/") for t in tasks)
    # merge: fake parts of n_b = 32 MuJoCo written as the tasks would
    digest = "d" * 16
    mine = [t for t in tasks if (t.args["n_b"], t.args["engine"]) == (32, "mujoco")]
    for t in mine:
        if t.kind == "design_ramp":
            rec = _part(t.args["segment"], t.args["segments"],
                        Status.EVENT if t.args["segment"] == 1 else Status.NO_EVENT,
                        170.0 if t.args["segment"] == 1 else None).to_json()
        else:
            rec = StablePart(32, "mujoco", (30.0, -150.0), 0.02, "converged", 3.0).to_json()
        (tmp_path / t.key).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / t.key).write_text(json.dumps({**rec, "fingerprint": digest}))
    assert runner.merge_design_points(case, tmp_path, digest) == 1     # the other points have no parts yet
    p = read_record(tmp_path / "design" / "nb32_mujoco.json", "design")
    assert p.status is Status.EVENT and p.tl_delta_deg == 170.0 and p.stable_error_mm == 0.02
    assert json.loads((tmp_path / "design" / "nb32_mujoco.json").read_text())["fingerprint"] == digest
