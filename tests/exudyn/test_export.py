"""The exported Exudyn script stands on its own and rebuilds the package's model; the exported TOML is the object."""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from cpr_sim.exudyn import ExudynSettings, build_model
from cpr_sim.exudyn.export import export_model
from cpr_sim.exudyn.ramp import reach
from cpr_sim.params import load_robot

ROBOT = load_robot()
CONFIGS_DEG = [(-70.0, -110.0), (-40.0, -140.0)]
#: Run the script with cpr_sim made unimportable: any import of it (direct or indirect) fails.
_BLOCKED = "import sys; sys.modules['cpr_sim'] = None; sys.argv = [{path!r}, *{args!r}]; " \
           "exec(compile(open({path!r}).read(), {path!r}, 'exec'))"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    return export_model(ROBOT, tmp_path_factory.mktemp("exudyn"))


def _run(script, *args: str) -> dict:
    code = _BLOCKED.format(path=str(script), args=list(args) + ["--json"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_script_imports_only_exudyn_numpy_and_the_standard_library(exported):
    _, py = exported
    tree = ast.parse(py.read_text())
    mods = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    mods |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert mods <= {"exudyn", "numpy", "math", "sys", "argparse", "json"}, mods


def test_script_rebuilds_the_same_model_and_statics(exported):
    """Same ODE2/AE counts and, at two configurations, the same static EE as build_model + reach.

    Tolerance 1e-9 m: the script repeats the builder's arithmetic and the same warm-started march, so
    the two Newton solutions agree to round-off, far inside the solver's tolerance (measured: bitwise
    equal, 0.0 m, at both configurations)."""
    _, py = exported
    _check_rebuild(py, ROBOT, CONFIGS_DEG)


def test_script_of_a_derived_robot_solves_where_the_package_does(tmp_path):
    """n_b = 12: the smallest spacer count whose residual round-off floor (1.5e-8 N) exceeded the former
    fixed 1e-8 N tolerance; the script carries the package's model-scaled tolerance and solves (1e-9 m as
    above)."""
    robot = ROBOT.replace({"chains.connecting_constraints": 12})
    _, py = export_model(robot, tmp_path)
    _check_rebuild(py, robot, CONFIGS_DEG[:1])


def _check_rebuild(py, robot, configs_deg) -> None:
    for q_deg in configs_deg:
        res = _run(py, *(str(v) for v in q_deg))
        model = build_model(robot, ExudynSettings())
        _, ok, msg = reach(model, np.radians(q_deg))
        assert ok and res["converged"], (msg, res["message"])
        d = model.describe()
        assert (res["ode2_coordinates"], res["algebraic_equations"]) == (d["ode2_coordinates"],
                                                                          d["algebraic_equations"])
        assert np.linalg.norm(np.asarray(res["ee_position_m"]) - model.ee_position()) < 1e-9


def test_script_has_a_viewer_flag_off_by_default(exported):
    _, py = exported
    text = py.read_text()
    assert '"--view"' in text and "renderer.Start()" in text
    assert "if args.view:" in text   # only behind the flag


def test_export_writes_the_objects_parameters_not_the_source_file(tmp_path):
    """A derived robot (n_b = 16) is exported as it is: its TOML loads back to equal parameters."""
    robot = ROBOT.replace({"chains.connecting_constraints": 16})
    assert robot.is_derived and robot.changes == {"chains.connecting_constraints": 16}
    toml_path, py = export_model(robot, tmp_path, settings=ExudynSettings(elements_per_segment=1))
    back = load_robot(toml_path)
    assert back.as_dict() == robot.as_dict() and dict(back.sources) == dict(robot.sources)
    assert back.chains.connecting_constraints == 16 and not back.is_derived
    assert "with chains.connecting_constraints = 16" in toml_path.read_text().splitlines()[0]
    assert "'segments': 17" in py.read_text()


def test_cli_exports_to_the_current_directory(tmp_path, monkeypatch, capsys):
    from cpr_sim.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["export-exudyn", "--elements-per-segment", "1"]) == 0
    assert (tmp_path / "rfrfr_exudyn.py").is_file() and (tmp_path / "rfrfr_exudyn.toml").is_file()
    assert main(["export-mjcf"]) == 0
    assert (tmp_path / "rfrfr_prototype.xml").is_file()
    assert math.isfinite(load_robot(tmp_path / "rfrfr_exudyn.toml").rods.youngs_modulus_pa)
