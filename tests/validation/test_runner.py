"""Validation runner: cases, bad input before any work, caching/resume, Dask, the report command.

The physics of every task is tested in the engine and reference test suites
and end to end in the slow test at the bottom; here the orchestration is
checked with the task functions replaced by cheap recorders (in-process, so
the replacement is visible), against the real reference curves.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from cpr_sim.cli import main
from cpr_sim.data import packaged
from cpr_sim.validation import runner
from cpr_sim.validation.cases import CaseError, load_case
from cpr_sim.validation.records import (Curve, PerturbedConfiguration, RampCase, ReferenceCurves, StablePoint, Status,
                                        Variant)

TINY = """
name = "tiny"
robot = "{robot}"
engines = ["mujoco", "exudyn"]
video = false
[reference]
variant = "spatial"
torsion_reading = "with_rod_torsion"
paper_reading = "literal"
curve_step_deg = 45.0
[t2a]
count = 2
sigma_range_deg = [-45.0, 0.0]
start_offset_deg = 8.0
end_offset_deg = 4.0
rate_deg_per_s = 1.0
steps_per_deg = 1.0
[tl]
count = 1
sigma_range_deg = [-90.0, -90.0]
start_offset_deg = 8.0
end_offset_deg = 5.0
rate_deg_per_s = 2.0
steps_per_deg = 1.0
[stable_points]
sigma_deg = [0.0]
delta_deg = [60.0]
[confusion]
sigma_deg = [-90.0]
margin_deg = 5.0
[thresholds]
out_of_plane_m = 2e-3
"""


@pytest.fixture()
def tiny_case(tmp_path):
    p = tmp_path / "tiny.toml"
    p.write_text(TINY.format(robot="rfrfr_prototype"))
    return p


def _stable_point(a: dict, error_mm: float) -> StablePoint:
    return StablePoint(a["index"], a["engine"], (0.0, 0.0), a["sigma"], a["delta"], True, "fake", (0.0, 0.0, 0.0),
                       (0.0, 0.0, 0.0), "fake", 0.0, error_mm)


@pytest.fixture()
def fake_tasks(monkeypatch):
    calls = []

    def fake(kind):
        def f(case, out, curves, a):
            calls.append((kind, dict(a)))
            if kind == "curve":
                return RampCase(Curve(a["curve"]), a["index"], a["engine"], a["sigma"], Status.EVENT, "fake",
                                e_q_deg=0.5, e_p_mm=1.0, e_m_mm=2.0, e_q_paper_deg=30.0)
            if kind == "stable":
                return _stable_point(a, 1.5)
            return PerturbedConfiguration(a["index"], a["engine"], (0.0, 0.0), a["sigma"], a["delta"], a["region"],
                                          {Variant.PLANAR: True, Variant.SPATIAL: a["region"] == "1"},
                                          a["region"] == "1", 0.0, Status.OK, "fake", 0.0)
        return f

    for kind in ("curve", "stable", "confusion"):
        monkeypatch.setitem(runner._TASKS, kind, fake(kind))
    return calls


def test_cases_ship_and_validate():
    quick, full = load_case("quick"), load_case("full")
    assert (full.t2a.count, full.tl.count) == (38, 22)  # the paper's experiment
    assert quick.engines == ("mujoco", "exudyn") and quick.t2a.count * 2 + quick.tl.count * 2 < 15
    for c in (quick, full):   # the report's videos: the big snap at sigma = 30 deg, TL on the symmetric opening
        assert (c.video, c.video_t2a_sigma_deg, c.video_tl_sigma_deg) == (True, 30.0, -90.0)
    with pytest.raises(CaseError, match="unknown validation case 'nope'; available: full, quick"):
        load_case("nope")


def test_bad_input_fails_before_any_work(tmp_path, tiny_case, capsys):
    out = tmp_path / "o"
    assert main(["validate", "--case", "nope", "--out", str(out)]) == 2
    assert "unknown validation case" in capsys.readouterr().err and not out.exists()
    bad_robot = tmp_path / "bad.toml"
    bad_robot.write_text(packaged("robots", "rfrfr_prototype").read_text().replace("diameter_m = 0.002",
                                                                                   "diameter_m = -1"))
    case = tmp_path / "c.toml"
    case.write_text(tiny_case.read_text().replace('robot = "rfrfr_prototype"', 'robot = "bad.toml"'))  # beside it
    assert main(["validate", "--case", str(case), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "diameter_m: must be > 0" in err and err.count("\n") == 1 and not out.exists()
    case.write_text(tiny_case.read_text().replace('engines = ["mujoco", "exudyn"]', 'engines = ["drake"]'))
    assert main(["validate", "--case", str(case), "--out", str(out)]) == 2
    assert "engines must be a non-empty subset" in capsys.readouterr().err and not out.exists()


def test_interrupted_run_resumes_without_recomputing(tmp_path, tiny_case, fake_tasks, monkeypatch):
    out = tmp_path / "run"
    case = load_case(tiny_case)

    def killer(*a, **k):  # the run is killed while the first stable point runs
        raise KeyboardInterrupt

    monkeypatch.setitem(runner._TASKS, "stable", killer)
    with pytest.raises(KeyboardInterrupt):
        runner.run_validation(case, out, jobs=1, progress=False)
    results = lambda: sorted(p.relative_to(out).as_posix() for p in out.glob("*/*.json"))  # noqa: E731
    done_first = results()
    assert "cases/T2a_00_mujoco.json" in done_first and not any(k.startswith("stable/") for k in done_first)
    mtimes = {k: (out / k).stat().st_mtime_ns for k in done_first}
    n_before = len(fake_tasks)
    monkeypatch.setitem(runner._TASKS, "stable", lambda c, o, cv, a: _stable_point(a, 1.0))
    summary = runner.run_validation(case, out, jobs=1, progress=False).to_json()
    rerun = [a for _, a in fake_tasks[n_before:]]
    # nothing finished was recomputed: the finished files (and the traced curves) are untouched,
    # and only the unfinished tasks ran
    assert all((out / k).stat().st_mtime_ns == t for k, t in mtimes.items())
    assert "reference/curves.json" in mtimes
    assert not [a for a in rerun if "curve" in a
                and f"cases/{a['curve']}_{a['index']:02d}_{a['engine']}.json" in done_first]
    assert set(results()) > set(done_first)
    assert summary["tables"]["T2a"]["mujoco"]["cases"] == 2 and summary["stable_points"]["exudyn"]["n"] == 1


def test_report_command_rebuilds_from_cache(tmp_path, tiny_case, fake_tasks, capsys):
    out = tmp_path / "run"
    runner.run_validation(load_case(tiny_case), out, jobs=1, progress=False)
    n = len(fake_tasks)
    (out / "summary.json").unlink()
    assert main(["report", str(out)]) == 0
    assert len(fake_tasks) == n  # nothing recomputed
    s = json.loads((out / "summary.json").read_text())
    assert s["tables"]["TL"]["exudyn"]["e_q_deg"]["mean"] == 0.5
    assert s["confusion"]["mujoco"]["spatial"]["agreement"] == 1.0
    assert (out / "report.html").is_file() and (out / "report.md").is_file()
    assert main(["report", str(tmp_path)]) == 2
    assert "not a validation folder" in capsys.readouterr().err


def test_report_of_an_unfinished_run_says_so_instead_of_shrinking_the_goals(tmp_path, tiny_case, fake_tasks,
                                                                             capsys):
    """A task file missing (an interrupted run): the report would count the cases it has; it is refused in one
    line naming the missing task and how to finish the run. Without the reference curves, the same."""
    out = tmp_path / "run"
    runner.run_validation(load_case(tiny_case), out, jobs=1, progress=False)
    assert runner.unfinished_tasks(load_case(tiny_case), out)[1] == []
    (out / "cases" / "TL_00_mujoco.json").unlink()
    capsys.readouterr()
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "not finished" in err and "cases/TL_00_mujoco.json" in err and "validate --case" in err
    assert main(["validate", "--case", str(tiny_case), "--out", str(out), "--quiet"]) == 0      # finishes it
    assert main(["report", str(out)]) == 0
    man = json.loads((out / "manifest.json").read_text())
    (out / "reference" / "curves.json").unlink()
    assert main(["report", str(out)]) == 2
    assert "reference curves were not traced" in capsys.readouterr().err
    # a run of another cpr_sim version: its tasks may have been planned otherwise, so it is not checked (a note)
    man["fingerprint"]["digest"] = "another version"
    (out / "manifest.json").write_text(json.dumps(man))
    assert main(["report", str(out)]) == 0
    assert "whether every one of its tasks finished is not checked" in capsys.readouterr().err


def test_tasks_run_on_a_dask_cluster(tmp_path, tiny_case, fake_tasks):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, processes=False, threads_per_worker=2, dashboard_address=None) as cluster:
        summary = runner.run_validation(load_case(tiny_case), tmp_path / "d", scheduler=cluster.scheduler_address,
                                        progress=False).to_json()
    assert summary["tables"]["T2a"]["exudyn"]["cases"] == 2
    assert len({(k, json.dumps(a, sort_keys=True)) for k, a in fake_tasks}) == len(fake_tasks)


@pytest.mark.slow
def test_quick_case_end_to_end(tmp_path):
    """The README's main job: every engine produces events near the predicted curves."""
    out = tmp_path / "quick"
    assert main(["validate", "--case", "quick", "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    for eng in ("mujoco", "exudyn"):
        assert s["tables"]["T2a"][eng]["events"] >= 2
        assert s["tables"]["T2a"][eng]["e_q_deg"]["mean"] < 2.0
        assert s["tables"]["TL"][eng]["e_q_deg"]["mean"] < 8.0
        assert s["stable_points"][eng]["mean_mm"] < 3.0
    assert (out / "report.html").stat().st_size > 100_000


def test_results_are_keyed_by_their_inputs(tmp_path, tiny_case, fake_tasks, caplog):
    """A folder of another robot is refused (--force recomputes); a truncated or `{}` task file is recomputed."""
    from cpr_sim.io import StaleResultError

    out = tmp_path / "run"
    runner.run_validation(load_case(tiny_case), out, jobs=1, progress=False)
    n = len(fake_tasks)
    # partial files: truncated JSON and an empty object are detected (and named), then recomputed
    (out / "cases" / "T2a_00_mujoco.json").write_text('{"curve": "T2a", "ind')
    (out / "stable" / "00_exudyn.json").write_text("{}")
    summary = runner.run_validation(load_case(tiny_case), out, jobs=1, progress=False).to_json()
    assert len(fake_tasks) == n + 2
    notes = caplog.text
    assert "T2a_00_mujoco.json: not valid JSON" in notes and "00_exudyn.json: incomplete task result" in notes
    assert summary["stable_points"]["exudyn"]["n"] == 1 and summary["tables"]["T2a"]["mujoco"]["cases"] == 2
    # the same case on another robot (n_b = 16): refused before any work, naming the robot parameters
    nb16 = tmp_path / "nb16.toml"
    nb16.write_text(packaged("robots", "rfrfr_prototype").read_text().replace("connecting_constraints = 8",
                                                                            "connecting_constraints = 16"))
    other = tmp_path / "other.toml"
    other.write_text(tiny_case.read_text().replace('robot = "rfrfr_prototype"', f'robot = "{nb16}"'))
    with pytest.raises(StaleResultError, match=r"holds results of another robot parameters .*n_b = 8, .*there, .*"
                                               r"n_b = 16, .*now.*use another --out or --force"):
        runner.run_validation(load_case(other), out, jobs=1, progress=False)
    assert len(fake_tasks) == n + 2
    # the former inputs' report files (figures in any format, CSVs) go with their results
    (out / "figures").mkdir(exist_ok=True)
    (out / "figures" / "curve_errors.svg").write_text("<svg/>")
    (out / "t2a_cases.csv").write_text("old\n")
    summary = runner.run_validation(load_case(other), out, jobs=1, progress=False, force=True)
    assert not (out / "figures" / "curve_errors.svg").exists() and not (out / "t2a_cases.csv").exists()
    man = json.loads((out / "manifest.json").read_text())
    assert man["robot"]["path"] == str(nb16) and len(fake_tasks) > n + 2
    files = list(out.glob("*/*.json"))                       # everything recomputed for the new robot
    assert files and all(json.loads(p.read_text())["fingerprint"] == man["fingerprint"]["digest"] for p in files)


def test_a_case_loads_again_from_its_ref_in_any_directory(tmp_path, tiny_case, monkeypatch):
    """Worker processes (and Dask workers, in other working directories) reload the case from ``case.ref``:
    the packaged case by its name, a case file by its absolute path. (The packaged quick case once reached the
    workers as the label 'quick (packaged case)' and every task failed.)"""
    for name in ("quick", "full"):
        c = load_case(name)
        assert c.ref == name and load_case(c.ref) == c
    c = load_case(tiny_case)
    monkeypatch.chdir(tmp_path)
    assert Path(c.ref).is_absolute() and load_case(c.ref) == c


def test_a_curve_case_reports_the_linearised_event_and_keeps_the_dynamic_one(tmp_path, tiny_case, monkeypatch):
    """An engine whose history holds a dynamic snap and a linearised limit point (MuJoCo since issue 11): the
    case's event is the limit point; the snap is kept as the dynamic event, with its signed lag along the
    ramp (1 deg of delta past the fold = sqrt(2) deg of motor angles) and its own e_q against the curve."""
    import math

    import numpy as np

    from cpr_sim.energy.curves import CurvePoint
    from cpr_sim.paths import sd_to_q
    from cpr_sim.ramps import History
    from cpr_sim.validation.records import ReferenceCurves

    case = load_case(tiny_case)
    fold = 20.0                                   # the made-up T2a at sigma = -45 deg: delta = 20 deg
    pts = [CurvePoint(s, fold, sd_to_q(s, fold), (0.3, -0.3, 0.0), "fold") for s in (-45.0, 0.0)]
    curves = ReferenceCurves.from_traced({r: {"T2a": pts, "TL": []} for r in ("with_rod_torsion", "literal")})

    class Engine:
        def run_ramp(self, robot, ramp, *, approach=None, checkpoint=None):
            h = History("mujoco", ramp)
            for k, d in enumerate((28.0, 20.0, 19.0)):   # rows at delta = 28, 20 (the fold), 19 (the snap)
                h.append(time_s=float(k), q_a_rad=np.radians(sd_to_q(-45.0, d)), ee_position_m=(0.3, -0.3, 0.0))
            h.add_event("snap", 2, "kinetic energy took off")
            h.add_event("limit_point", 1, "fold")
            return h

    monkeypatch.setattr(runner, "engine", lambda name: Engine())
    (tmp_path / "cases").mkdir()
    res = runner._TASKS["curve"](case, tmp_path, curves, {"curve": "T2a", "index": 0, "sigma": -45.0,
                                                           "engine": "mujoco"})
    assert res.status is Status.EVENT and res.event.kind == "limit_point"
    assert res.e_q_deg == pytest.approx(0.0, abs=1e-9)
    assert res.dynamic_event.kind == "snap" and res.dynamic_lag_deg == pytest.approx(math.sqrt(2))
    assert res.e_q_dynamic_deg == pytest.approx(math.sqrt(2), rel=1e-6)
    back = RampCase.from_json(json.loads(json.dumps(res.to_json())))
    assert back.dynamic_event == res.dynamic_event and back.dynamic_lag_deg == res.dynamic_lag_deg


def test_e_q_is_measured_from_the_engines_interpolated_crossing(tmp_path, tiny_case, monkeypatch):
    """A bifurcation whose eigenvalue crosses zero between rows at delta = 19 and 21 deg, linearly at 20 deg
    (the predicted TL): e_q is 0 from the crossing, where the last stable row alone would give sqrt(2) deg."""
    import math

    import numpy as np

    from cpr_sim.energy.curves import CurvePoint
    from cpr_sim.paths import sd_to_q
    from cpr_sim.ramps import History, Mode
    from cpr_sim.validation.records import ReferenceCurves

    case = load_case(tiny_case)
    tl = 150.0
    pts = [CurvePoint(s, tl, sd_to_q(s, tl), (0.3, -0.3, 0.0), "TL") for s in (-90.0, -45.0)]
    curves = ReferenceCurves.from_traced({r: {"T2a": [], "TL": pts} for r in ("with_rod_torsion", "literal")})

    class Engine:
        def run_ramp(self, robot, ramp, *, approach=None, checkpoint=None):
            h = History("exudyn", ramp)
            for k, d in enumerate((140.0, tl - 1.0, tl + 1.0)):
                h.append(time_s=float(k), q_a_rad=np.radians(sd_to_q(-90.0, d)), ee_position_m=(0.3, -0.3, 0.0))
            h.add_event("bifurcation", 1, "out of plane", Mode.OUT_OF_PLANE,
                        q_crossing_rad=tuple(np.radians(sd_to_q(-90.0, tl))))
            return h

    monkeypatch.setattr(runner, "engine", lambda name: Engine())
    (tmp_path / "cases").mkdir()
    res = runner._TASKS["curve"](case, tmp_path, curves, {"curve": "TL", "index": 0, "sigma": -90.0,
                                                           "engine": "exudyn"})
    assert res.status is Status.EVENT and res.event.q_crossing_deg == pytest.approx(sd_to_q(-90.0, tl))
    assert res.e_q_deg == pytest.approx(0.0, abs=1e-9)
    assert math.dist(res.event.q_exp_deg, sd_to_q(-90.0, tl)) == pytest.approx(math.sqrt(2.0))


def test_tasks_are_handed_out_longest_first():
    """The full case's plan sorted by the cost estimate: the stiffness identification at n_b = 50 and the design
    sweep's MuJoCo parts at n_b = 32 come first, the MuJoCo ramps before Exudyn's (a long task started last idles a core); the
    MuJoCo ramp at n_b = 32 (206 s in one task before, a fifth of the run) runs in parts."""
    from cpr_sim.validation.records import ReferenceCurves
    from cpr_sim.energy.curves import CurvePoint

    case = load_case("full")
    tl = {Curve.TL: tuple(CurvePoint(s, 150.0, (s + 150.0, s - 150.0), (0.0, 0.0, 0.0), "TL")
                          for s in case.confusion_sigma_deg)}
    tasks = runner.plan_tasks(case, ReferenceCurves({case.torsion_reading: tl, case.paper_reading: tl}))
    order = sorted(tasks, key=lambda t: -runner.estimated_cost_s(case, t))
    head = [(t.kind, t.args.get("n_b"), t.args.get("engine")) for t in order[:4]]
    assert ("stiffness_part", 50, None) in head and ("design_stable", 32, "mujoco") in head
    assert ("design_ramp", 32, "mujoco") in head
    parts = [t for t in tasks if t.kind == "design_ramp" and (t.args["n_b"], t.args["engine"]) == (32, "mujoco")]
    assert len(parts) == runner.design_segments(case, "mujoco", 32) >= 3
    assert max(runner.estimated_cost_s(case, t) for t in parts) <= runner.DESIGN_PART_TARGET_S
    kinds = [t.kind for t in order]
    assert kinds.index("stiffness_part") < kinds.index("curve")
    assert sum(k == "stiffness_part" for k in kinds) == len(case.stiffness_nb)
    curve = [t for t in order if t.kind == "curve"]
    assert curve[0].args["engine"] == "mujoco" and curve[0].args["curve"] == "TL"
    assert len(order) == len(tasks) and {t.key for t in order} == {t.key for t in tasks}


def _with_video(case_text: str, table: str) -> str:
    return case_text.replace("video = false\n", "").replace("[thresholds]", table + "[thresholds]")


def test_video_tasks_follow_the_case(tmp_path, tiny_case, fake_tasks, monkeypatch):
    """A T2a and a TL video task at the [video] sigmas (traced with the curves); without the table, T2a at the
    case's widest predicted fold and TL at -90 deg; `video = false` plans none."""
    from cpr_sim.ramps import Event
    from cpr_sim.validation.records import VideoRender

    calls = []

    def fake_video(case, out, curves, a):
        calls.append(dict(a))
        assert curves.delta_at(case.torsion_reading, Curve(a["curve"]), a["sigma"]) is not None
        ev = Event("snap", 1, 1.0, (0.0, 0.0), (0.0, 0.0, 0.0), "fake")
        return VideoRender(f"videos/{a['curve']}.mp4", (), 1, (ev,), curve=a["curve"])

    monkeypatch.setitem(runner._TASKS, "video", fake_video)
    p = tmp_path / "v.toml"
    p.write_text(_with_video(tiny_case.read_text(), "[video]\nt2a_sigma_deg = 10.0\n"))
    case = load_case(p)
    assert (case.video, case.video_t2a_sigma_deg, case.video_tl_sigma_deg) == (True, 10.0, None)
    runner.run_validation(case, tmp_path / "a", jobs=1, progress=False)
    assert sorted(calls, key=lambda a: a["curve"]) == [{"curve": "T2a", "sigma": 10.0},
                                                       {"curve": "TL", "sigma": -90.0}]
    assert {p.name for p in (tmp_path / "a" / "videos").glob("*.json")} == {"snap_t2a.json", "buckle_tl.json"}
    # no table: the T2a sigma of the case (-45, 0) whose predicted fold is widest
    calls.clear()
    p.write_text(_with_video(tiny_case.read_text(), ""))
    case = load_case(p)
    curves = ReferenceCurves.from_json(json.loads((tmp_path / "a" / "reference" / "curves.json").read_text()))
    widest = max((curves.delta_at("with_rod_torsion", Curve.T2A, s), s) for s in case.t2a.sigmas_deg())[1]
    assert widest == 0.0 and runner.video_sigma(case, curves, Curve.T2A) == widest
    assert runner.video_sigma(case, curves, Curve.TL) == -90.0
    assert not [t for t in runner.plan_tasks(load_case(tiny_case), curves) if t.kind == "video"]


@pytest.mark.parametrize("table, message", [
    ("[video]\nt2a_sigmas = 1.0\n", "[video] unknown key(s) t2a_sigmas"),
    ("[video]\ntl_sigma_deg = 120.0\n", "tl_sigma_deg must be in [-90, 90] deg"),
    ("[video]\nt2a_sigma_deg = \"x\"\n", "t2a_sigma_deg must be"),
])
def test_bad_video_table_is_refused(tmp_path, tiny_case, table, message):
    p = tmp_path / "v.toml"
    p.write_text(_with_video(tiny_case.read_text(), table))
    with pytest.raises(CaseError, match=re.escape(message)):
        load_case(p)


def test_the_stiffness_study_runs_one_task_per_n_b_and_is_merged(tmp_path):
    """The study's identifications are one task per n_b (n_b = 50 took 40 s of its 71 s in one task); once all
    have finished, stiffness.json holds every row, Eq. 15 beside it, the reference's TL with each reading and
    with the identified stiffness, and the parts' time. A missing part leaves it unwritten."""
    from cpr_sim.chains import chain_stiffness
    from cpr_sim.validation.records import read_record

    case = load_case("full")
    robot = case.robot()
    tasks = runner.stiffness_part_tasks(case)
    assert [t.args["n_b"] for t in tasks] == list(case.stiffness_nb)
    digest = "s" * 16
    assert not runner.merge_stiffness_study(case, tmp_path, digest)
    for t in tasks:
        rows = []
        for chain, rods in (("inner", robot.chains.inner_rods), ("outer", robot.chains.outer_rods)):
            k = chain_stiffness(robot.rods.youngs_modulus_pa, robot.rods.diameter_m, rods, t.args["n_b"],
                                robot.chains.rod_spacing_m, robot.geometry.flexible_length_m, "with_rod_torsion",
                                robot.rods.poisson_ratio).as_tuple()
            rows.append({"chain": chain, "n_b": t.args["n_b"], "K_x": k[0], "K_y": k[1], "K_z": k[2]})
        part = runner.StiffnessPart(t.args["n_b"], tuple(rows), 2.0)
        (tmp_path / t.key).parent.mkdir(parents=True, exist_ok=True)
        if t is not tasks[-1]:
            (tmp_path / t.key).write_text(json.dumps({**part.to_json(), "fingerprint": digest}))
    assert not runner.merge_stiffness_study(case, tmp_path, digest)          # n_b = 50 still missing
    (tmp_path / tasks[-1].key).write_text(json.dumps({**part.to_json(), "fingerprint": digest}))
    assert runner.merge_stiffness_study(case, tmp_path, digest)
    study = read_record(tmp_path / "stiffness.json", "stiffness")
    assert sorted({r.n_b for r in study.rows}) == list(case.stiffness_nb) and len(study.rows) == 10
    # the "identified" stiffness here is Eq. 15 with rod torsion: the same TL
    assert study.tl_delta_deg["identified"] == pytest.approx(study.tl_delta_deg["with_rod_torsion"], abs=1e-6)
    assert study.wall_s >= 10.0


@pytest.mark.parametrize("extra", [["--jobs", "0"], ["--convergence", "no_such_study"]])
def test_a_refused_validate_makes_no_output_folder(tmp_path, extra, capsys):
    out = tmp_path / "never"
    assert main(["validate", "--case", "quick", "--out", str(out), "--quiet", *extra]) == 2
    assert not out.exists()
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_a_task_file_edited_by_hand_or_a_damaged_history_is_recomputed(tmp_path, tiny_case, fake_tasks, monkeypatch,
                                                                      caplog):
    """Each task file records its own digest and the SHA-256 of the files it names (a ramp's history): a number
    changed by hand, a history changed or removed since, makes that task run again; untouched ones are reused."""
    def curve(case, out, curves, a):
        fake_tasks.append(("curve", dict(a)))
        stem = f"{a['curve']}_{a['index']:02d}_{a['engine']}"
        (out / "cases" / f"{stem}.npz").write_bytes(f"history of {stem}".encode())
        return RampCase(Curve(a["curve"]), a["index"], a["engine"], a["sigma"], Status.EVENT, "fake", e_q_deg=0.5,
                        e_p_mm=1.0, e_m_mm=2.0, e_q_paper_deg=30.0, history=f"cases/{stem}.npz")

    monkeypatch.setitem(runner._TASKS, "curve", curve)
    out = tmp_path / "run"
    case = load_case(tiny_case)
    runner.run_validation(case, out, jobs=1, progress=False)
    n = len(fake_tasks)
    runner.run_validation(case, out, jobs=1, progress=False)
    assert len(fake_tasks) == n                                    # nothing changed: everything reused
    stable = out / "stable" / "00_exudyn.json"
    d = json.loads(stable.read_text())
    assert d["error_mm"] == 1.5
    stable.write_text(json.dumps({**d, "error_mm": 40.5}))         # a result edited by hand
    (out / "cases" / "T2a_00_mujoco.npz").write_bytes(b"junk")     # a history damaged
    (out / "cases" / "T2a_01_exudyn.npz").unlink()                # a history removed
    summary = runner.run_validation(case, out, jobs=1, progress=False).to_json()
    again = fake_tasks[n:]
    assert sorted((k, a["engine"], a["index"]) for k, a in again) == [("curve", "exudyn", 1), ("curve", "mujoco", 0),
                                                                      ("stable", "exudyn", 0)]
    assert "00_exudyn.json: changed since it was written" in caplog.text
    assert "its file cases/T2a_00_mujoco.npz changed" in caplog.text and "T2a_01_exudyn.npz is missing" in caplog.text
    assert summary["stable_points"]["exudyn"]["max_mm"] == 1.5
