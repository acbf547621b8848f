"""The error budget from a results folder of known numbers (TEST DATA) and the packaged convergence study."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from cpr_sim.data import packaged
from cpr_sim.validation.budget import error_budget, find_convergence, load_convergence
from cpr_sim.validation.records import Manifest, ReferenceCurves, StablePoint
from cpr_sim.validation.report import write_report
from cpr_sim.validation.report.results import load_results

from .conftest import make_results_dir

PACKAGED = json.loads(packaged("convergence", "rfrfr_prototype").read_text())


def _entry(model: str, quantity: str, parameter: str) -> dict:
    return next(s for s in PACKAGED["studies"] if s["model"] == model and s["quantity"] == quantity
                and s["parameter"] == parameter and not s["fixed"])


def _study(model: str, quantity: str, parameter: str) -> float:
    return _entry(model, quantity, parameter)["default_error"]


def _limit(model: str, quantity: str, parameter: str) -> np.ndarray:
    e = _entry(model, quantity, parameter)["extrapolations"]
    return np.array([e[c]["limit"] for c in sorted(e)])


def _budget_dir(tmp_path, fingerprints=None, levels=None):
    """The test results folder plus what the budget reads: model fingerprints in the manifest, an identified-
    stiffness reference 0.7 mm from the formula's at every stable point, identified curves 1 deg of delta off."""
    d = make_results_dir(tmp_path / "run")
    man = Manifest.from_json(json.loads((d / "manifest.json").read_text()))
    extra = {**man.extra, "model_fingerprints": dict(PACKAGED["fingerprints"] if fingerprints is None else fingerprints)}
    if levels is not None:
        extra["model_levels"] = levels
    (d / "manifest.json").write_text(json.dumps(replace(man, extra=extra).to_json()))
    for p in sorted((d / "stable").glob("*.json")):
        rec = json.loads(p.read_text())
        if "ee_reference_m" in rec:
            x, y, z = rec["ee_reference_m"]
            rec["ee_reference_identified_m"] = [x, y + 0.7e-3, z]
            p.write_text(json.dumps(rec))
    curves = ReferenceCurves.from_json(json.loads((d / "reference" / "curves.json").read_text()))
    ident = {c: tuple(replace(pt, q_deg=(pt.q_deg[0] + 1.0, pt.q_deg[1] - 1.0))
                      for pt in curves.points("with_rod_torsion", c)) for c in ("T2a", "TL")}
    (d / "reference" / "curves.json").write_text(json.dumps(ReferenceCurves(
        {**curves.readings, "identified": {k: v for k, v in ReferenceCurves.from_traced(
            {"x": ident}).readings["x"].items()}}).to_json()))
    return d


def test_each_part_is_the_number_it_says(tmp_path):
    b = error_budget(load_results(_budget_dir(tmp_path)))
    assert "packaged convergence stud" in b.convergence_source and "'rfrfr_prototype'" in b.convergence_source
    assert "'rfrfr_prototype_mujoco_linearised'" in b.convergence_source      # both packaged studies match
    st = b.column("stable points", "mujoco")
    # mujoco's stable errors 0.5 / 0.9 / 1.3 mm (index 3 raised), exudyn's 0.2 mm more at the same EE y offsets
    assert st.measured_mean == pytest.approx(0.9) and st.n == 3
    assert st.term("engine against engine").value == pytest.approx(0.2)
    beam = st.term("equivalent beam (formula − identified)")
    assert beam.value == pytest.approx(0.7) and not beam.part
    # the model form: the engine's converged EE against the reference's (x, y), from the same study
    form = st.term("model form")
    assert form.part and form.value == pytest.approx(float(np.linalg.norm(
        _limit("mujoco", "stable", "segments_per_span") - _limit("reference", "stable", "modes"))))
    assert st.term("reference discretisation").value == pytest.approx(_study("reference", "stable", "modes"))
    assert st.term("engine discretisation").value == pytest.approx(
        _study("mujoco", "stable", "segments_per_span") + _study("mujoco", "stable", "timestep_s"))
    assert st.parts_sum == pytest.approx(sum(t.value for t in st.terms if t.part))
    assert st.unexplained == pytest.approx(max(0.0, st.measured_mean - st.parts_sum))
    t2a = b.column("T2a", "exudyn")
    # crossings apart by (0.3, -0.15)(1 + k) deg on the ramps both engines found (k = 0, 1, 2)
    assert t2a.term("engine against engine").value == pytest.approx(math.hypot(0.3, 0.15) * 2.0)
    # delta errors count sqrt(2) times as motor angles
    assert t2a.term("engine discretisation").value == pytest.approx(
        math.sqrt(2) * _study("exudyn", "T2a", "elements_per_segment"))
    # the identified curve lies (1, -1) deg off the formula's: q_t is sqrt(2) deg from it
    assert t2a.term("equivalent beam (formula − identified)").value == pytest.approx(math.sqrt(2.0), rel=0.05)
    assert t2a.term("model form").value == pytest.approx(math.sqrt(2) * abs(float(
        _limit("exudyn", "T2a", "elements_per_segment")[0] - _limit("reference", "T2a", "modes")[0])))
    assert t2a.term("detection method (dynamic − linearised)").value is None


def test_the_error_at_the_runs_own_level(tmp_path):
    """A run records its discretisation levels; the budget takes each study's error at that level (N_f = 6 here),
    and says so where the study has no such level."""
    levels = {"reference": {"modes": 6.0}, "mujoco": {"segments_per_span": 7.0, "timestep_s": 0.01},
              "exudyn": {"elements_per_segment": 4.0}}
    b = error_budget(load_results(_budget_dir(tmp_path, levels=levels)))
    st = b.column("stable points", "exudyn")
    ref = _entry("reference", "stable", "modes")
    assert st.term("reference discretisation").value == pytest.approx(ref["errors"][ref["levels"].index(6)])
    assert st.term("reference discretisation").value < 0.1 * ref["default_error"]     # converged at 6
    mj = b.column("stable points", "mujoco").term("engine discretisation")
    assert "nodes per span 7: not studied at this level" in mj.source
    assert mj.value == pytest.approx(_study("mujoco", "stable", "timestep_s"))         # the time step's part only


def test_mujoco_ramps_take_the_linearised_study_where_there_is_one(tmp_path):
    """MuJoCo's T2a/TL e_q is the linearised crossing: its discretisation and model form come from the study's
    *_linearised levels when a study has them (a second study may add them), else the dynamic one is context."""
    from cpr_sim.validation.convergence import ConvergenceResult

    r = load_results(_budget_dir(tmp_path))
    main = ConvergenceResult.from_json(PACKAGED)
    if main.study("segments_per_span", "TL_linearised") is None:
        t = error_budget(r, [main]).column("TL", "mujoco").term("engine discretisation")
        assert not t.part and "DYNAMIC" in t.source
    # a second study holding only MuJoCo's linearised TL (the dynamic TL's numbers, relabelled: TEST DATA)
    lin = dict(PACKAGED)
    lin["studies"] = [{**st, "quantity": "TL_linearised",
                       "measurements": [{**m, "quantity": "TL_linearised"} for m in st["measurements"]]}
                      for st in PACKAGED["studies"] if st["model"] == "mujoco" and st["quantity"] == "TL"
                      and st["parameter"] in ("segments_per_span", "timestep_s") and not st["fixed"]]
    b = error_budget(r, [ConvergenceResult.from_json(PACKAGED), ConvergenceResult.from_json(lin)])
    col = b.column("TL", "mujoco")
    t = col.term("engine discretisation")
    assert t.part and "linearised" in t.source
    assert t.value == pytest.approx(math.sqrt(2) * (_study("mujoco", "TL", "segments_per_span")
                                                    + _study("mujoco", "TL", "timestep_s")))
    assert col.term("model form").value == pytest.approx(math.sqrt(2) * abs(float(
        _limit("mujoco", "TL", "segments_per_span")[0] - _limit("reference", "TL", "modes")[0])))
    assert col.parts_sum == pytest.approx(sum(t.value for t in col.terms if t.part and t.value is not None))


def test_a_study_of_other_inputs_is_not_used(tmp_path):
    fp = {m: "0" * 16 for m in PACKAGED["fingerprints"]}
    r = load_results(_budget_dir(tmp_path, fp))
    assert find_convergence(fp)[0] == ()
    b = error_budget(r)
    t = b.column("TL", "mujoco").term("engine discretisation")
    assert t.value is None and "cpr-sim convergence" in t.source
    # named explicitly, a study of other inputs is still refused, model by model
    (tmp_path / "conv.json").write_text(json.dumps(PACKAGED))
    b = error_budget(r, load_convergence(tmp_path / "conv.json"), "named")
    assert all(t.value is None for c in b.columns for t in c.terms
               if t.name.endswith("discretisation") or t.name == "model form")


def test_an_explicit_study_and_the_report(tmp_path):
    d = _budget_dir(tmp_path)
    conv = tmp_path / "conv"
    conv.mkdir()
    (conv / "convergence.json").write_text(json.dumps(PACKAGED))
    out = write_report(d, convergence=conv)
    page = out["html"].read_text()
    assert 'id="budget"' in page and "the convergence study in" in page
    data = json.loads(out["error_budget"].read_text())
    col = next(c for c in data["columns"] if c["quantity"] == "stable points" and c["engine"] == "exudyn")
    beam = next(t for t in col["terms"] if t["name"].startswith("equivalent beam"))
    assert beam["value"] == pytest.approx(0.7) and not beam["part"]
    assert [t["name"] for t in col["terms"]][:3] == ["reference discretisation", "engine discretisation", "model form"]
    # several studies (cpr-sim report DIR --convergence A B): the first that has a quantity is used for it
    lin = json.loads(packaged("convergence", "rfrfr_prototype_mujoco_linearised").read_text())
    (tmp_path / "lin.json").write_text(json.dumps(lin))
    out = write_report(d, convergence=[conv, tmp_path / "lin.json"])
    data = json.loads(out["error_budget"].read_text())
    assert "the convergence studies in" in data["convergence_source"] and "lin.json" in data["convergence_source"]
    col = next(c for c in data["columns"] if c["quantity"] == "TL" and c["engine"] == "mujoco")
    t = next(t for t in col["terms"] if t["name"] == "engine discretisation")
    assert t["part"] and "linearised" in t["source"]
    with pytest.raises(FileNotFoundError, match="no convergence study"):
        load_convergence(tmp_path / "nowhere")
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="not a convergence study"):
        load_convergence(tmp_path / "bad.json")


def test_each_case_takes_the_study_nearest_its_sigma():
    """TL studies at several sigma (packaged: -90 and +40 deg): each case's parts come from the nearest, and the
    term is their mean over the cases (here 3 cases near -90 deg at 1.0 and 1 near +40 deg at 3.0: 1.5)."""
    from types import SimpleNamespace

    from cpr_sim.validation.budget import BudgetTerm, _over_cases, _Source

    def source(sigma, value):
        study = SimpleNamespace(targets={"TL": SimpleNamespace(sigma_deg=sigma)}, value=value)
        return _Source(study, {"exudyn": True})

    sources = [source(-90.0, 1.0), source(40.0, 3.0)]
    term = _over_cases(lambda s: BudgetTerm("engine discretisation", s[0].study.value, f"at {s[0].study.value}",
                                            True), sources, "TL", [-90.0, -60.0, -35.0, 60.0])
    assert term.value == pytest.approx((3 * 1.0 + 3.0) / 4) and term.part
    assert "3 of 4 cases" in term.source and "study at σ = 40°" in term.source
    # every case nearest the same study: that study's term as it is
    one = _over_cases(lambda s: BudgetTerm("x", s[0].study.value, "s", True), sources, "TL", [-90.0, -80.0])
    assert one.value == 1.0 and one.source == "s"
