"""``cpr-sim workspace`` / ``cpr-sim sweep`` and the n_b sweep (local processes and a Dask LocalCluster)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.maps.sweep import member_dir, run_sweep


def test_workspace_cli_writes_data_summary_and_figure_and_resumes(tmp_path, capsys):
    out = tmp_path / "ws"
    argv = ["workspace", "--space", "ws", "--model", "planar", "--grid", "13", "--out", str(out), "--quiet",
            "--workers", "1", "--figure-format", "svg"]
    assert main(argv) == 0
    for f in ("flood.npz", "flood.json", "curves.npz", "curves.json", "summary.json", "ws_planar.png",
              "ws_planar.svg"):
        assert (out / f).exists(), f
    s = json.loads((out / "summary.json").read_text())
    assert s["model_variant"] == "planar" and s["space"] == "ws" and s["grid"]["shape"] == [13, 13]
    assert "T1a" in s["curves"] and s["curves"]["T1a"]["points"] > 10
    assert s["areas"]["stable"] > 0.5
    first = capsys.readouterr().out
    assert main(argv) == 0                        # resumes: the saved flood is reused
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["timings_s"]["flood"] < 0.5 and s2["areas"] == s["areas"]
    assert "T1a" in first


@pytest.mark.parametrize("argv, message", [
    (["--grid", "0"], "--grid must be at least 2"),
    (["--seed", "0", "2.0"], "outside the WS grid"),
    (["--seed", "0", "0.595", "--grid", "41"], "does not converge"),
    (["--zoom-sigma", "-150"], "use it with --space js"),
])
def test_workspace_cli_bad_input_is_one_clear_line(tmp_path, capsys, argv, message):
    rc = main(["workspace", "--space", "ws", "--model", "planar", "--grid", "9", "--out", str(tmp_path / "x"),
               "--quiet", "--workers", "1", *argv])
    err = capsys.readouterr().err
    assert rc == 2 and message in err, err
    assert not (tmp_path / "x" / "flood.npz").exists()


def test_workspace_cli_js_with_the_magnified_t2a_window(tmp_path, capsys, monkeypatch):
    out = tmp_path / "js"
    assert main(["workspace", "--space", "js", "--model", "planar", "--grid", "21", "--out", str(out), "--quiet",
                 "--workers", "1", "--zoom-sigma", "-150"]) == 0
    text = capsys.readouterr().out
    assert "region (2)" in text and (out / "js_planar_region2.png").exists()
    w = json.loads((out / "t2a_window" / "summary.json").read_text())
    assert {"T1a", "T2a"} <= set(w["curves"])
    meta = json.loads((out / "t2a_window" / "flood.json").read_text())
    # the traced fold (see test_flooding) of the planar model at the default N_f = 6: 8.50 deg (8.37 at the
    # paper's N_f = 4, 8.30 with the spacer mass smeared and no outer tip body)
    assert abs(meta["t2a_window"]["delta_deg"] - 8.50) < 0.01
    assert main(["workspace", "--space", "js", "--model", "planar", "--grid", "21", "--out", str(out), "--quiet",
                 "--workers", "1", "--zoom-sigma", "-90"]) == 2
    assert "no T2a fold at sigma = -90" in capsys.readouterr().err
    # Figs. 6/7 redrawn from the saved data alone, with the window as a panel beside the JS panel
    from cpr_sim.plots import maps as plots_maps

    drawn = []
    real_panel = plots_maps._window_panel
    monkeypatch.setattr(plots_maps, "_window_panel",
                        lambda ax, js_ax, w, k: (drawn.append(None if w is None else w.grid.shape),
                                                 real_panel(ax, js_ax, w, k))[1])
    assert main(["workspace", "--redraw", str(out), "--out", str(tmp_path / "fig.svg")]) == 0
    assert (tmp_path / "fig.svg").stat().st_size > 10_000 and drawn == [(51, 51)]
    assert main(["workspace", "--redraw", str(tmp_path / "nothing"), "--out", str(tmp_path / "f2.png")]) == 2
    assert "no saved map" in capsys.readouterr().err


def test_sweep_cli_local_processes_and_reuse(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = ["sweep", "--nb", "8", "16", "--grid", "9", "--model", "planar", "--workers", "2", "--out", str(out),
            "--quiet", "--figure-format", "pdf"]
    assert main(argv) == 0
    sw = json.loads((out / "sweep.json").read_text())
    assert [m["n_b"] for m in sw["members"]] == [8, 16] and (out / "sweep.png").exists()
    assert (out / "sweep.pdf").read_bytes().startswith(b"%PDF-")
    assert (member_dir(out, 8) / "summary.json").exists()
    # planar: n_b leaves the in-plane stiffness alone and changes the loads only through the spacers' point
    # masses (n_b x 2 g per chain against the 218 g EE), so the planar maps differ by a few nodes of the 81
    a8, a16 = (m["areas"] for m in sw["members"])
    assert set(a8) == set(a16)
    assert max(abs(a8[k] - a16[k]) for k in a8) <= 3 / 81 + 1e-9
    assert main(argv) == 0
    assert "reused" not in capsys.readouterr().err
    # a reused member's areas come from its stored map, not from its summary (written perhaps by a version
    # whose area rule differed)
    member = member_dir(out, 8) / "summary.json"
    stale = json.loads(member.read_text())
    stale["areas"] = {k: 99.0 for k in stale["areas"]}
    member.write_text(json.dumps(stale))
    assert main(argv) == 0
    again = json.loads((out / "sweep.json").read_text())["members"]
    assert all(m["reused"] for m in again) and again[0]["areas"] == a8
    assert json.loads(member.read_text())["areas"] == a8          # and the member's summary brought up to date
    assert main(["sweep", "--nb", "0", "--out", str(out), "--quiet"]) == 2


def test_nb_sweep_on_a_dask_local_cluster_unstable_area_shrinks(tmp_path):
    """Spatial WS on a coarse grid (15 x 15, 0.086 m cells) for n_b = 8, 24, 64 on a 2-worker LocalCluster:
    the unstable area (TL region (4)) shrinks as n_b grows and nearly vanishes at 64 (paper Fig. 15)."""
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        rows = run_sweep([8, 24, 64], tmp_path, grid_n=15, scheduler=client, progress=False,
                         robot_file="rfrfr_paper_eq15")   # the paper's Fig. 15 is drawn with its literal Eq. 15
    un = [r["areas"]["unstable"] for r in rows]
    st = [r["areas"]["stable"] for r in rows]
    assert un[0] > un[1] > un[2], un
    total = np.array(un) + np.array(st)
    assert un[2] < 0.1 * total[2], (un, st)
    assert st[0] < st[1] < st[2] + 1e-12
    sw = json.loads((tmp_path / "sweep.json").read_text())
    assert sw["ran_on"].startswith("dask")
