"""Parameter file loading: the default robot, and every kind of bad input names key and file."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from cpr_sim.data import packaged
from cpr_sim.params import ParameterError, load_robot

TEXT = packaged("robots", "rfrfr_prototype").read_text()


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "robot.toml"
    p.write_text(text)
    return p


def test_default_robot_has_the_papers_values():
    r = load_robot()
    assert r.geometry.flexible_length_m == 0.560
    assert math.isclose(r.geometry.link_length_m, 0.564)
    assert r.rods.diameter_m == 0.002 and r.rods.youngs_modulus_pa == 36.1e9
    assert r.rods.strain_limit == 0.0275
    assert (r.chains.inner_rods, r.chains.outer_rods, r.chains.connecting_constraints) == (4, 2, 8)
    assert r.end_effector.mass_kg == 0.218
    assert r.model.singularity_threshold == 1e-5
    # N_f: the paper's 4 in its robot; the default takes 6, converged (an assumption, marked as one)
    assert r.model.modes_per_strain == 6 and r.is_assumed("model.modes_per_strain")
    assert load_robot("rfrfr_paper_eq15").model.modes_per_strain == 4
    # I = pi d^4 / 64 for d = 2 mm
    assert math.isclose(r.rods.second_moment_m4, math.pi * 16e-12 / 64)


def test_assumed_values_are_marked():
    r = load_robot()
    for key in ("rods.density_kg_per_m3", "rods.poisson_ratio", "chains.rod_spacing_m",
                "chains.outer_chain_offset_m", "spacers.mass_kg"):
        assert r.is_assumed(key), key
    for key in ("geometry.flexible_length_m", "rods.youngs_modulus_pa", "end_effector.mass_kg"):
        assert not r.is_assumed(key), key
    assert len(r.parameter_table()) == len(r.sources)


@pytest.mark.parametrize("old,new,pattern", [
    ("flexible_length_m = 0.560", "flexible_length_m = -0.560", r"\[geometry\] flexible_length_m: must be > 0"),
    ("flexible_length_m = 0.560", "flexible_length_m = 0.0", r"flexible_length_m: must be > 0"),
    ("flexible_length_m = 0.560", "flexible_length_m = nan", r"flexible_length_m: must be finite"),
    ("flexible_length_m = 0.560", "flexible_length_m = inf", r"flexible_length_m: must be finite"),
    ("flexible_length_m = 0.560", 'flexible_length_m = "long"', r"flexible_length_m: expected a number"),
    ("inner_rods = 4", "inner_rods = 4.0", r"inner_rods: expected an integer"),
    ("connecting_constraints = 8", "connecting_constraints = 0", r"connecting_constraints: must be >= 1"),
    ("poisson_ratio = 0.3", "poisson_ratio = 0.6", r"poisson_ratio: must be < 0.5"),
    ('torsion_reading = "with_rod_torsion"', 'torsion_reading = "other"', r"torsion_reading: expected one of"),
    ("mass_kg = 0.218", "mass_kg = true", r"mass_kg: expected a number"),
    ("com_offset_m = [0.0, 0.0, 0.0]", "com_offset_m = [0.0, 0.0]", r"com_offset_m: expected a list of 3"),
    ("rod_spacing_m = 0.010", "rod_spacing_m = 0.001", r"rod_spacing_m = 0.001 must exceed rods.diameter_m"),
    ("outer_chain_offset_m = 0.025", "outer_chain_offset_m = 0.01", r"outer_chain_offset_m = 0.01 puts the outer"),
    ("strain_limit = 0.0275", "strain_limit = 0.0275\nstrain_limit_pct = 2.75", r"unknown key\(s\) in \[rods\]: strain_limit_pct"),
    ("strain_limit = 0.0275 ", "# ", r"\[rods\] missing key\(s\): strain_limit"),
])
def test_bad_values_name_the_key_and_file(tmp_path, old, new, pattern):
    assert old in TEXT
    p = write(tmp_path, TEXT.replace(old, new, 1))
    with pytest.raises(ParameterError, match=pattern) as info:
        load_robot(p)
    assert str(p) in str(info.value)


def test_missing_source_entry_is_refused(tmp_path):
    line = next(l for l in TEXT.splitlines() if l.startswith('"rods.density_kg_per_m3"'))
    p = write(tmp_path, TEXT.replace(line + "\n", ""))
    with pytest.raises(ParameterError, match=r"\[sources\] has no entry for: rods.density_kg_per_m3"):
        load_robot(p)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ParameterError, match="robot file not found"):
        load_robot(tmp_path / "nope.toml")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_robot(write(tmp_path, "[geometry\n"))


def test_replace_revalidates():
    r = load_robot()
    r16 = r.replace({"chains.connecting_constraints": 16})
    assert r16.chains.connecting_constraints == 16 and r.chains.connecting_constraints == 8
    with pytest.raises(ParameterError, match="connecting_constraints: must be >= 1"):
        r.replace({"chains.connecting_constraints": 0})
    with pytest.raises(ParameterError, match=re.escape("unknown parameter 'chains.spacing'")):
        r.replace({"chains.spacing": 1.0})


def test_replace_takes_numpy_values_and_names_itself_in_errors():
    import numpy as np

    r = load_robot()
    assert r.replace({"chains.connecting_constraints": np.int64(16)}).as_dict() == \
        r.replace({"chains.connecting_constraints": 16}).as_dict()
    assert r.replace({"model.gravity_m_per_s2": np.array([0.0, -9.0, 0.0])}).model.gravity_m_per_s2 == (0.0, -9.0, 0.0)
    with pytest.raises(ParameterError, match=re.escape("RobotParams.replace({'rods.diameter_m': -1}): [rods] "
                                                       "diameter_m: must be > 0")):
        r.replace({"rods.diameter_m": -1})
    with pytest.raises(ParameterError, match="replace takes a dict of dotted keys"):
        r.replace([("rods.diameter_m", 0.003)])


def test_packaged_robot_by_name_and_a_helpful_error_for_a_missing_one(tmp_path):
    from cpr_sim.params import robot_names

    assert robot_names() == ["rfrfr_paper_eq15", "rfrfr_prototype"]
    assert load_robot("rfrfr_prototype").as_dict() == load_robot().as_dict()
    with pytest.raises(ParameterError, match=r"robot file not found; give a robot TOML file or a packaged robot "
                                             r"\(rfrfr_paper_eq15, rfrfr_prototype; the default is rfrfr_prototype\)"):
        load_robot(tmp_path / "nope.toml")


def test_replace_marks_the_robot_derived_and_toml_writes_the_object(tmp_path):
    from cpr_sim.params import robot_to_toml

    r = load_robot()
    assert not r.is_derived and r.origin == r.path
    same = r.replace({"chains.connecting_constraints": 8})      # no actual change: not derived
    assert not same.is_derived
    d = r.replace({"chains.connecting_constraints": 16}).replace({"rods.diameter_m": 0.0021})
    assert d.changes == {"chains.connecting_constraints": 16, "rods.diameter_m": 0.0021}
    assert d.origin.endswith("with chains.connecting_constraints = 16, rods.diameter_m = 0.0021")
    p = tmp_path / "derived.toml"
    p.write_text(robot_to_toml(d))
    back = load_robot(p)
    assert back.as_dict() == d.as_dict() and dict(back.sources) == dict(d.sources)
    assert (back.chains.connecting_constraints, back.rods.diameter_m) == (16, 0.0021)
