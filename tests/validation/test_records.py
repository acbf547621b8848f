"""The result schema: every record round-trips, and the files a 9778d20 run wrote load and write back byte for byte.

``data/run_9778d20/`` holds result files copied from a quick validation run made with the code at
commit 9778d20 (before the records existed): the format the records must keep.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cpr_sim.ramps import Event, EventKind, Mode
from cpr_sim.validation.records import (Curve, IdentifiedStiffness, Manifest, PerturbedConfiguration, RampCase,
                                        RampEvent, RecordError, ReferenceCurves, StablePoint, Status, StiffnessRow,
                                        StiffnessStudy, TaskFailure, Variant, VideoRender, read_record,
                                        task_record_from_json)
from cpr_sim.validation.runner import write_json

from .conftest import make_results_dir

OLD_RUN = Path(__file__).parent / "data" / "run_9778d20"
KINDS = {"cases": ("curve", RampCase), "stable": ("stable", StablePoint),
         "confusion": ("confusion", PerturbedConfiguration), "videos": ("video", VideoRender)}


def _roundtrip(record):
    """The record after to_json -> JSON text -> from_json."""
    return type(record).from_json(json.loads(json.dumps(record.to_json())))


@pytest.mark.parametrize("sub", sorted(KINDS))
def test_files_of_a_9778d20_run_load_and_write_back_unchanged(sub, tmp_path):
    kind, cls = KINDS[sub]
    files = sorted((OLD_RUN / sub).glob("*.json"))
    assert files
    for p in files:
        rec = read_record(p, kind, f"{sub}/{p.name}")
        assert isinstance(rec, cls) and rec.file == f"{sub}/{p.name}"
        out = tmp_path / p.name
        write_json(out, rec.to_json())  # the runner's writer (cpr_sim.io: ends the file with a newline)
        assert out.read_text().rstrip("\n") == p.read_text(), p.name
        assert _roundtrip(rec) == rec


def test_whole_file_records_of_a_9778d20_run(tmp_path):
    for name, cls in (("manifest.json", Manifest), ("reference/curves.json", ReferenceCurves),
                      ("reference/identified_stiffness.json", IdentifiedStiffness)):
        p = OLD_RUN / name
        rec = cls.from_json(json.loads(p.read_text()))
        write_json(tmp_path / "x.json", rec.to_json())
        assert (tmp_path / "x.json").read_text().rstrip("\n") == p.read_text(), name
    curves = ReferenceCurves.from_json(json.loads((OLD_RUN / "reference" / "curves.json").read_text()))
    assert {"with_rod_torsion", "literal", "identified"} <= set(curves.readings)
    assert curves.points("with_rod_torsion", Curve.TL) and curves.points("nope", "TL") == ()
    tl = curves.points("with_rod_torsion", "TL")[0]
    assert curves.delta_at("with_rod_torsion", Curve.TL, tl.sigma_deg) == tl.delta_deg
    assert curves.delta_at("with_rod_torsion", Curve.TL, 1234.5) is None


def test_enums_carry_the_stored_strings():
    case = read_record(OLD_RUN / "cases" / "TL_01_exudyn.json", "curve")
    assert case.curve is Curve.TL and case.status is Status.EVENT and case.status == "event"
    assert f"{case.curve}_{case.index:02d}" == "TL_01" and str(Status.NO_EVENT) == "no_event"
    conf = read_record(OLD_RUN / "confusion" / "00_mujoco.json", "confusion")
    assert set(conf.reference_stable) == set(Variant)


def test_every_record_type_round_trips(tmp_path):
    """Records the quick run does not write (stiffness, failures, optional fields) round-trip too."""
    d = make_results_dir(tmp_path / "run")
    for sub, (kind, _) in KINDS.items():
        for p in sorted((d / sub).glob("*.json")):
            rec = read_record(p, kind)
            assert _roundtrip(rec) == rec
            assert json.loads(json.dumps(rec.to_json())) == json.loads(p.read_text())
    study = read_record(d / "stiffness.json", "stiffness")
    assert isinstance(study, StiffnessStudy) and _roundtrip(study) == study
    row = StiffnessRow("outer", 16, (1.0, 2.0, 3.0), {"literal": (1.0, 2.0, 0.5)}, {"K_x": 1.0})
    assert StiffnessRow.from_json(row.to_json()) == row
    fail = TaskFailure({"curve": "TL", "index": 2, "sigma": 10.0, "engine": "mujoco"}, "RuntimeError: x",
                       "Traceback ...", 0.25)
    assert _roundtrip(fail) == fail and fail.curve is Curve.TL and fail.engine == "mujoco"
    case = RampCase(Curve.T2A, 0, "exudyn", -40.0, Status.EVENT, "", e_q_identified_deg=0.3,
                    p_m_message="reference FGSP at q_exp failed", engine_status="limit_point")
    assert _roundtrip(case) == case
    assert "p_m_message" in case.to_json() and "e_q_identified_deg" in case.to_json()
    assert "p_m_message" not in RampCase(Curve.T2A, 0, "exudyn", -40.0, Status.NO_EVENT, "").to_json()
    dyn = RampEvent(EventKind.SNAP, (-56.25, -63.75), (0.19, -0.53, 0.0), "dynamic observation: snap")
    case = RampCase(Curve.T2A, 0, "mujoco", -60.0, Status.EVENT, "", dynamic_event=dyn, dynamic_lag_deg=0.7,
                    e_q_dynamic_deg=0.63, engine_status="limit_point")
    assert _roundtrip(case) == case and "dynamic_event" in case.to_json()
    assert "dynamic_event" not in RampCase(Curve.T2A, 0, "exudyn", -40.0, Status.NO_EVENT, "").to_json()
    conf = PerturbedConfiguration(0, "mujoco", (1.0, 2.0), -60.0, 40.0, "1", {Variant.SPATIAL: True}, True, 0.1,
                                  Status.OK, "", 1.0, engine_stable_dynamic=False)
    assert _roundtrip(conf) == conf and conf.to_json()["engine_stable_dynamic"] is False
    ev = Event("bifurcation", 3, 1.5, (0.1, 0.2), (0.0, -0.3, 0.001), "out of plane", Mode.OUT_OF_PLANE)
    video = VideoRender("videos/a.mp4", ("videos/a.png",), 10, (ev,))
    assert _roundtrip(video) == video and "curve" not in video.to_json()
    full = VideoRender("videos/b.mp4", ("videos/b_still1_before.png", "videos/b_still2_peak.png"), 10, (ev,),
                       ("before the TL buckling: t = 1.0 s", "TL buckling, the EE at its fastest"), "TL",
                       "TL ramp at sigma = -90 deg", ("TL buckling: t = 1.0 .. 4.0 s at 1.5x real time",), 12.3)
    assert _roundtrip(full) == full and full.curve is Curve.TL
    with pytest.raises(RecordError, match="2 stills but 1 captions"):
        VideoRender("videos/b.mp4", full.stills, 10, (ev,), full.still_captions[:1])


def test_a_failure_written_by_9778d20_is_a_task_failure():
    """The 9778d20 runner wrote {**task.args, status, message, traceback, wall_s} for a task that raised."""
    old = {"index": 3, "sigma": 10.0, "delta": 60.0, "engine": "mujoco", "status": "failed",
           "message": "RuntimeError: settle did not converge", "traceback": "Traceback ...", "wall_s": 0.1}
    rec = task_record_from_json("stable", old)
    assert isinstance(rec, TaskFailure) and rec.to_json() == old and rec.index == 3


def test_bad_files_are_record_errors(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("{ truncated")
    with pytest.raises(RecordError, match="unreadable result file"):
        read_record(p, "curve")
    d = json.loads((OLD_RUN / "cases" / "T2a_00_mujoco.json").read_text())
    del d["e_q_deg"]
    with pytest.raises(RecordError, match="missing key 'e_q_deg' for a curve result"):
        task_record_from_json("curve", d)
    with pytest.raises(RecordError, match="not a JSON object"):
        task_record_from_json("stable", [1, 2])
    d = json.loads((OLD_RUN / "cases" / "T2a_00_mujoco.json").read_text())
    d["status"] = "exploded"
    with pytest.raises(RecordError, match="ill-formed curve result"):
        task_record_from_json("curve", d)
