"""``cpr-sim solve`` / ``demo``: outputs for machines and people, one-line errors for bad input."""

from __future__ import annotations

import dataclasses
import json

import numpy as np

import pytest

from cpr_sim.cli import main


def run_json(capsys, *argv):
    rc = main(["solve", *argv, "--json"])
    return rc, json.loads(capsys.readouterr().out)


def test_solve_fgsp_json_has_the_documented_keys(capsys):
    rc, rep = run_json(capsys, "--q-a", "-40", "-140")
    assert rc == 0 and rep["success"]
    for key in ("success", "message", "q_a_deg", "ee_position_m", "stable", "hessian_eigenvalues",
                "inverse_condition", "max_strain"):
        assert key in rep
    assert set(rep["inverse_condition"]) == {"T1", "T2", "U"}
    assert np.allclose(rep["q_a_deg"], [-40, -140])
    assert rep["stable"] is True and rep["hessian_eigenvalues"] == sorted(rep["hessian_eigenvalues"])


def test_solve_igsp_round_trip_and_planar_model(capsys):
    rc, f = run_json(capsys, "--q-a", "-30", "-160", "--model", "planar", "--modes", "5")
    assert rc == 0 and f["modes"] == 5
    x, y = f["ee_position_m"][:2]
    rc, i = run_json(capsys, "--ee", repr(x), repr(y), "--model", "planar", "--modes", "5")
    assert rc == 0 and np.allclose(i["q_a_deg"], f["q_a_deg"], atol=1e-7)


def test_spatial_model_reports_tl_instability_the_planar_does_not(capsys):
    # beyond TL of the default robot (delta = 173.7 deg on the symmetric opening)
    _, s = run_json(capsys, "--q-a", "88", "-268")
    _, p = run_json(capsys, "--q-a", "88", "-268", "--model", "planar")
    assert s["stable"] is False and p["stable"] is True
    assert s["lowest_mode_out_of_plane_fraction"] > 0.9


def test_unreachable_target_fails_with_message(capsys):
    rc = main(["solve", "--ee", "1.0", "0.0", "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert rc == 1 and rep["success"] is False and "outside the workspace" in rep["message"]


def test_bad_input_is_a_one_line_error(capsys):
    assert main(["solve", "--q-a", "nan", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "finite" in err
    assert main(["solve", "--q-a", "0", "0", "--modes", "0"]) == 2
    assert "--modes must be >= 1" in capsys.readouterr().err
    assert main(["solve", "--q-a", "0", "0", "--robot", "/nonexistent.toml"]) == 2
    assert "robot file not found" in capsys.readouterr().err


def test_plot_and_demo_write_files(tmp_path, capsys):
    assert main(["solve", "--q-a", "-40", "-140", "--plot", str(tmp_path / "c.png"), "--figure-format", "pdf"]) == 0
    assert (tmp_path / "c.png").stat().st_size > 10_000
    assert (tmp_path / "c.pdf").read_bytes().startswith(b"%PDF-")
    assert main(["demo", "--out", str(tmp_path / "demo"), "--figure-format", "svg"]) == 0
    summary = json.loads((tmp_path / "demo" / "summary.json").read_text())
    assert 165 <= summary["spatial_stability_lost_at_d_deg"] <= 180 and summary["planar_stable_everywhere"]
    names = {p.name for p in (tmp_path / "demo").iterdir()}
    assert {f"{n}.{f}" for n in ("cantilevers", "opening_path", "shapes") for f in ("png", "svg")} <= names
    # the elastica beside the model: tips within 1e-6 L (8 modes reproduce it to ~1e-7 L; Mattiasson 5 digits)
    assert all(r["tip_error_over_L"] < 1e-6 for r in summary["cantilevers"])


@pytest.mark.parametrize("argv, message", [
    (["solve", "--q-a", "-40", "-140", "--figure-format", "svg"], "give --plot FILE too"),
    (["solve", "--q-a", "-40", "-140", "--plot", "c.jpg"], "use one of png, svg, pdf"),
    (["demo", "--figure-format", "eps"], "invalid choice: 'eps'"),
    (["workspace", "--redraw", ".", "--out", "fig.tiff"], "use one of png, svg, pdf"),
])
def test_figure_format_errors_are_one_line(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and (message is None or message in err), err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("command", ["solve", "ramp", "workspace", "sweep", "calibrate", "demo", "export-mjcf",
                                     "render", "mujoco-settle", "export-exudyn", "exudyn-settle", "validate", "report"])
def test_every_command_has_working_help(command, capsys):
    from cpr_sim.cli import main as cli_main

    assert cli_main([command, "--help"]) == 0      # main() returns the status; it does not exit
    assert "usage: cpr-sim " + command in capsys.readouterr().out


def test_engine_setting_defaults_in_the_help_are_the_settings_defaults(capsys):
    """The engine options' help states the settings dataclasses' own defaults, read without importing an engine."""
    import subprocess
    import sys

    from cpr_sim.cli import main as cli_main
    from cpr_sim.exudyn import ExudynSettings
    from cpr_sim.mujoco import MujocoSettings

    for command, cls, flag, field_name in (("export-mjcf", MujocoSettings, "--timestep", "timestep_s"),
                                           ("export-exudyn", ExudynSettings, "--elements-per-segment",
                                            "elements_per_segment")):
        try:
            code = cli_main([command, "--help"])
        except SystemExit as exc:      # argparse's own exit for --help
            code = exc.code
        assert code == 0
        text = " ".join(capsys.readouterr().out.split())
        default = {f.name: f.default for f in dataclasses.fields(cls)}[field_name]
        assert f"(default {default:g})" in text.rsplit(flag, 1)[1][:200], (command, flag)
    # building the parser imports neither engine
    code = ("import sys; from cpr_sim.cli import build_parser; build_parser(); "
            "print(any(m in sys.modules for m in ('mujoco', 'exudyn')))")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
