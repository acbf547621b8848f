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
