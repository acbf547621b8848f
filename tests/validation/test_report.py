"""The validation report: files, content, CSVs, missing parts, and a real browser rendering the page."""

from __future__ import annotations

import csv
import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cpr_sim.validation.metrics import PAPER_TABLES
from cpr_sim.validation.records import StiffnessStudy, TaskFailure
from cpr_sim.validation.report import Results, load_results, write_report

from .conftest import FAILED_MESSAGE, NO_EVENT_MESSAGE, STABLE_FAILED_MESSAGE, make_results_dir

TITLE = "cpr_sim cross-model validation — rfrfr_prototype (test data)"


def _csv_rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _section(page: str, number: int) -> str:
    """The HTML between the heading of section ``number`` and the next h2."""
    m = re.search(rf"<h2[^>]*>{number}\. .*?(?=<h2|</body>)", page, re.S)
    assert m, f"section {number} missing"
    return m.group(0)


def test_load_results(results_dir):
    r = load_results(results_dir)
    assert isinstance(r, Results)
    assert r.robot_name == "rfrfr_prototype (test data)"
    assert r.engines == ["mujoco", "exudyn"]
    assert r.primary_reading == "with_rod_torsion" and r.paper_reading == "literal"
    assert len(r.cases) == 11 and len(r.cases_for("T2a")) == 7 and len(r.cases_for("TL", "mujoco")) == 2
    assert len(r.stable) == 7 and len(r.confusion) == 2 and r.stiffness is not None
    assert r.confusion_variants() == ["planar", "spatial", "spatial_paper"]
    assert isinstance(r.stiffness, StiffnessStudy) and sum(isinstance(s, TaskFailure) for s in r.stable) == 1
    assert r.videos == ("videos/buckle_tl.mp4", "videos/snap_t2a.mp4") and len(r.stills) == 6
    assert r.load_errors == ()


def test_write_report_files_and_html(results_dir):
    out = write_report(results_dir, command="cpr-sim validate --report-only (test)")
    for key in ("html", "markdown", "t2a_cases", "tl_cases", "stable_points", "confusion", "figure_js_map",
                "figure_ws_map", "figure_stable_points", "figure_confusion"):
        assert out[key].is_file() and out[key].stat().st_size > 0, key
        assert out[key].parent in (results_dir, results_dir / "figures")
    page = out["html"].read_text()
    assert f"<title>{TITLE}</title>" in page and f"<h1>{TITLE}</h1>" in page
    # self-contained: no scripts, no external resources, images inlined
    assert "<script" not in page and "<link" not in page
    assert not re.search(r'src="(?!data:)', page)
    n_img = page.count('<img src="data:image/png;base64,')
    assert n_img == len(list((results_dir / "figures").glob("*.png"))) + 6  # + the videos' stills
    # provenance
    s1 = _section(page, 1)
    for text in ("cpr-sim validate --case quick", "cpr-sim validate --report-only (test)", "2025-01-01",
                 "numpy", "2.4.6", "t2a.sigma_range_deg"):
        assert text in s1, text
    # assumed parameters flagged, given ones not
    rows = re.findall(r"<tr[^>]*>.*?</tr>", _section(page, 2), re.S)
    flagged = [r for r in rows if 'class="assumed"' in r]
    assert len(flagged) == 2 and all("ASSUMED" in r for r in flagged)
    assert any("material.density_kg_per_m3" in r for r in flagged)
    assert not any("youngs_modulus" in r for r in flagged)
    # both tables with the paper's numbers beside ours
    s4 = _section(page, 4)
    assert "Table 1" in s4 and "Table 2" in s4 and "context, not targets" in s4
    for curve in ("T2a", "TL"):
        for metric in ("e_q_deg", "e_p_mm", "e_m_mm"):
            for key, v in PAPER_TABLES[curve][metric].items():
                assert f'<td class="paper">{v:.2f}</td>' in s4, (curve, metric, key, v)
    summary = json.loads((results_dir / "summary.json").read_text())
    for curve in ("T2a", "TL"):
        for e in ("mujoco", "exudyn"):
            st = summary["tables"][curve][e]
            for m in ("e_q_deg", "e_p_mm", "e_m_mm", "e_q_paper_deg"):
                assert f"{st[m]['mean']:.2f}</td>" in s4
    assert "against the paper-reading curve (literal)" in s4
    assert s4.count("<table") >= 4
    # stable points, confusion (from the files: exudyn vs planar 1 of 2), stiffness, failures, videos, notes
    assert "12.81" in _section(page, 5) and "0.90" in _section(page, 5)
    s6 = _section(page, 6)
    assert "agreement 50.0 % (1 of 2)" in s6 and "agreement 100.0 % (2 of 2)" in s6 and "spatial_paper" in s6
    assert "mujoco" not in s6 or "not run" in s6
    s7 = _section(page, 7)
    assert "Eq. 15 literal" in s7 and "0.917" in s7
    s10f = _section(page, 10)
    assert FAILED_MESSAGE in s10f and NO_EVENT_MESSAGE in s10f and "cases/T2a_03_mujoco.json" in s10f
    assert STABLE_FAILED_MESSAGE in s10f and "stable/03_mujoco.json" in s10f and "<summary>traceback</summary>" in s10f
    s11 = _section(page, 11)
    assert 'href="videos/snap_t2a.mp4"' in s11 and 'href="videos/buckle_tl.mp4"' in s11 and "240 frames" in s11
    # the T2a video first, then TL; each video's stills in the order they were taken, with their captions
    assert s11.index("snap_t2a.mp4") < s11.index("buckle_tl.mp4")
    for curve in ("T2a", "TL"):
        caps = [s11.index(f"TEST DATA: {tag} the {curve} event") for tag in ("before", "at", "after")]
        assert caps == sorted(caps), curve
    assert "TEST DATA: TL window at 0.5x real time" in s11 and "Simulated and rendered in 12 s" in s11
    # the notes are the summary's (metrics): a TL ramp without event, a failed T2a ramp
    s12 = _section(page, 12)
    assert "TL/exudyn: 1 of 2 ramps produced no TL event" in s12 and "T2a/mujoco: 1 of 4 ramps" in s12


def test_markdown_report(results_dir):
    out = write_report(results_dir)
    md = out["markdown"].read_text()
    assert md.startswith(f"# {TITLE}\n")
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert any(link.startswith("figures/") for link in links)
    for link in links:
        assert not link.startswith(("http", "/", "data:")) and (results_dir / link).is_file(), link
    assert "| paper, experiment (n = 38) — context e_q [deg] |" in md or "paper, experiment (n = 38)" in md
    assert "67.53" in md and "44.77" in md and FAILED_MESSAGE in md and "**ASSUMED**" in md
    assert "[videos/snap_t2a.mp4](videos/snap_t2a.mp4)" in md and "[videos/buckle_tl.mp4](videos/buckle_tl.mp4)" in md
    # every table row has as many cells as the header
    for block in re.findall(r"(?:^\|.*\|\n)+", md, re.M):
        lines = block.strip().split("\n")
        n = [len(re.findall(r"(?<!\\)\|", ln)) for ln in lines]
        assert len(set(n)) == 1, block


def test_csvs_one_row_per_case_file(results_dir):
    out = write_report(results_dir)
    t2a = _csv_rows(out["t2a_cases"])
    assert len(t2a) == len(list((results_dir / "cases").glob("T2a_*.json"))) == 7
    assert len(_csv_rows(out["tl_cases"])) == len(list((results_dir / "cases").glob("TL_*.json"))) == 4
    assert len(_csv_rows(out["stable_points"])) == len(list((results_dir / "stable").glob("*.json"))) == 7
    conf = _csv_rows(out["confusion"])
    assert len(conf) == 2
    failed = [r for r in t2a if r["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["message"] == FAILED_MESSAGE and failed[0]["e_q_deg"] == ""
    ok = [r for r in t2a if r["status"] == "event"]
    assert all(float(r["e_q_deg"]) > 0 and r["event_kind"] == "snap" for r in ok)
    by_index = {r["index"]: r for r in conf}
    assert by_index["0"]["agrees_planar"] == "False" and by_index["0"]["agrees_spatial"] == "True"


def test_missing_parts_say_not_run(tmp_path):
    d = make_results_dir(tmp_path / "run", engines=("mujoco",), stiffness=False, confusion=False, stable=False,
                         videos=False)
    (d / "summary.json").unlink()  # the report needs only the task files
    # the manifest asked for exudyn too, but it left no results
    man = json.loads((d / "manifest.json").read_text())
    man["engines"] = ["mujoco", "exudyn"]
    (d / "manifest.json").write_text(json.dumps(man))
    out = write_report(d)
    page = out["html"].read_text()
    for k in (5, 6, 7, 8, 11):
        assert "not run in this case" in _section(page, k), k
    s4 = _section(page, 4)
    assert "exudyn on T2a: not run in this case" in s4 and "exudyn on TL: not run in this case" in s4
    # the statistics (computed from the case files by metrics) match a direct computation
    eq = [json.loads(p.read_text())["e_q_deg"] for p in sorted((d / "cases").glob("T2a_*_mujoco.json"))]
    eq = np.array([v for v in eq if v is not None])
    assert f"<td>{eq.mean():.2f}</td>" in s4 and f"<td>{eq.std(ddof=1):.2f}</td>" in s4
    assert "figure_confusion" not in out and "figure_stable_points" not in out
    assert len(_csv_rows(out["confusion"])) == 0 and len(_csv_rows(out["stable_points"])) == 0
    assert "not run in this case" in out["markdown"].read_text()


def test_empty_and_broken_results(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    out = write_report(empty)
    page = out["html"].read_text()
    assert "cpr_sim cross-model validation — unknown robot" in page and page.count("not run in this case") >= 5
    d = make_results_dir(tmp_path / "run")
    (d / "cases" / "TL_00_mujoco.json").write_text("{ truncated")
    page = write_report(d)["html"].read_text()
    s10f = _section(page, 10)
    assert "cases/TL_00_mujoco.json" in s10f and "unreadable result file" in s10f
    # a stiffness task that raised (the runner's failure record) and a confusion case without reference label
    (d / "stiffness.json").write_text(json.dumps(TaskFailure(
        {"nb": [8]}, "TEST DATA: ImportError: no identify module", "Traceback ...", 0.1).to_json()))
    c = json.loads((d / "confusion" / "00_exudyn.json").read_text())
    c["reference_stable"]["planar"] = None
    (d / "confusion" / "00_exudyn.json").write_text(json.dumps(c))
    page = write_report(d)["html"].read_text()
    assert "TEST DATA: ImportError: no identify module" in _section(page, 7)
    assert "stiffness.json" in _section(page, 10)
    assert "agreement 100.0 % (1 of 1); 1 without a reference label" in _section(page, 6)
    with pytest.raises(FileNotFoundError):
        write_report(tmp_path / "nowhere")


_CHECK_SCRIPT = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  var d = document.createElement('div');
  d.id = 'render-check';
  d.textContent = 'images=' + imgs.length + ' decoded=' + ok.length + ' tables=' +
    document.querySelectorAll('table').length + ' h1=' + document.querySelector('h1').textContent;
  document.body.appendChild(d);
  var vids = Array.prototype.slice.call(document.querySelectorAll('video'));
  var v = document.createElement('div');
  v.id = 'video-check';
  document.body.appendChild(v);
  function report() { v.textContent = 'videos=' + vids.length + ' durations=' +
    vids.map(function (x) { return x.duration; }).join(','); }
  vids.forEach(function (x) { x.addEventListener('loadedmetadata', report); x.load(); });
  report();
});
</script>"""


def _chromium(exe: str, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--disable-dev-shm-usage", "--hide-scrollbars", f"--user-data-dir={tmp_path / 'chromium-profile'}",
           *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=90)


def test_chromium_renders_report(results_dir, chromium, tmp_path):
    out = write_report(results_dir)
    page = out["html"].read_text()
    # a copy with a probe script (the report itself has none) that writes what the browser decoded into the DOM
    probe = results_dir / "render_probe.html"
    probe.write_text(page.replace("</body>", _CHECK_SCRIPT + "</body>"))
    res = _chromium(chromium, tmp_path, "--run-all-compositor-stages-before-draw", "--virtual-time-budget=5000",
                    "--dump-dom", probe.as_uri())
    assert res.returncode == 0, res.stderr[-2000:]
    dom = res.stdout
    m = re.search(r'id="render-check">images=(\d+) decoded=(\d+) tables=(\d+) h1=([^<]*)<', dom)
    assert m, dom[-2000:]
    n_img, n_ok, n_tab = (int(m.group(k)) for k in (1, 2, 3))
    assert n_img >= 5 and n_ok == n_img, f"{n_ok} of {n_img} images decoded"
    assert n_tab >= 15
    assert m.group(4) == TITLE and f"<title>{TITLE}</title>" in dom
    # the embedded video (a data URI: the page works when shared alone) loads in the browser
    v = re.search(r'id="video-check">videos=(\d+) durations=([^<]*)<', dom)
    assert v and int(v.group(1)) == 2, dom[-2000:]      # the T2a snap and the TL buckling
    assert all(float(x) > 0 for x in v.group(2).split(",")), v.group(0)
    assert 'src="data:video/mp4;base64,' in page
    # the page itself (no probe) renders to a non-blank screenshot
    shot = tmp_path / "report.png"
    res = _chromium(chromium, tmp_path, "--window-size=1200,3000", f"--screenshot={shot}", out["html"].as_uri())
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    import matplotlib.image as mpimg

    img = mpimg.imread(shot)
    assert img.shape[0] == 3000 and img.shape[1] == 1200
    ink = (img[..., :3] < 0.9).any(axis=2)
    assert ink.mean() > 0.02  # text, tables and figures, not a blank page
    assert ink[2000:].mean() > 0.005  # content well down the page (figures decoded), not only a header


def test_verdict_first_in_words_and_in_the_summary(results_dir):
    """The report opens with the verdict (met / missed in words, colour second), provenance collapsed after it;
    summary.json carries the same verdict lines the terminal prints."""
    from cpr_sim.validation.metrics import GOALS, Verdict, verdicts
    from cpr_sim.validation.report.results import load_results

    r = load_results(results_dir)
    vs = verdicts(r.summary)
    assert vs and {v.word for v in vs} <= {"met", "missed", "not measured"}
    for v in vs:   # each verdict follows from its numbers and the goal
        if v.measured is not None:
            assert v.met == (v.measured <= v.target if v.at_most else v.measured >= v.target)
    eq = [v for v in vs if v.goal.endswith("e_q mean")]
    assert eq and all(v.target == GOALS["e_q_deg"] for v in eq)
    page = write_report(results_dir)["html"].read_text()
    top = page.index('id="verdict"')
    assert top < page.index('id="provenance"') and top < page.index("Table 1")
    assert "MET" in page[top:top + 20000] or "MISSED" in page[top:top + 20000]
    assert page.index("<details>") < page.index('id="provenance"')       # provenance is collapsed
    line = vs[0].line()
    assert line.split()[0] in ("MET", "MISSED", "NOT") and vs[0].goal in line and "goal" in line
    assert Verdict.from_json(vs[0].to_json()) == vs[0]


def test_strict_exits_1_when_a_goal_is_missed(results_dir, capsys, monkeypatch):
    """`cpr-sim validate --strict`: status 1 when the verdict has a missed goal, and the verdict lines printed."""
    from cpr_sim.cli import validate_cmds
    from cpr_sim.validation.report.results import load_results

    summary = load_results(results_dir).summary
    monkeypatch.setattr("cpr_sim.validation.runner.run_validation", lambda *a, **k: summary)
    monkeypatch.setattr("cpr_sim.io.check_writable_dir", lambda *a, **k: None)
    import argparse

    args = argparse.Namespace(case="quick", out=results_dir, jobs=1, scheduler=None, quiet=True, force=False,
                              scheduler_timeout=1.0, strict=True, figure_formats=[], convergence=None)
    missed = any(v["verdict"] == "missed" for v in summary.to_json()["verdict"])
    assert validate_cmds._validate(args) == (1 if missed else 0)
    out = capsys.readouterr().out
    assert "verdict:" in out and ("MISSED" in out) == missed
    args.strict = False
    assert validate_cmds._validate(args) == 0
