"""Saved maps as a user meets them: loading, unfinished maps, redrawing, replacing with --force, early refusals,
and the Grid's own checks. Small planar WS maps (9 x 9, a few seconds each)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.maps.boundaries import region_areas, region_map
from cpr_sim.maps.flood import FloodError, Grid, default_grid
from cpr_sim.maps.pipeline import load_map

WS9 = ["workspace", "--space", "ws", "--grid", "9", "--quiet", "--workers", "1"]


@pytest.fixture(scope="module")
def planar_ws(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("maps") / "planar_ws"
    assert main(WS9 + ["--model", "planar", "--out", str(out)]) == 0
    return out


def _last_error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_loaded_map_says_what_it_is_and_gives_its_areas_from_the_map_or_its_state(planar_ws):
    m = load_map(planar_ws)
    assert m.variant == "planar" and m.complete
    assert "planar model" in repr(m) and "UNFINISHED" not in repr(m)
    assert region_areas(m) == region_areas(m.state) == m.areas()
    assert np.array_equal(region_map(m), m.regions)
    with pytest.raises(TypeError, match="region_areas takes a WorkspaceMap"):
        region_areas("map")


def test_load_map_wants_the_folder_not_a_file_and_a_folder_with_a_map(planar_ws, tmp_path):
    with pytest.raises(FloodError, match="takes the map's folder"):
        load_map(planar_ws / "flood.npz")
    with pytest.raises(FloodError, match="no saved map"):
        load_map(tmp_path)


def test_an_unfinished_map_loads_as_unfinished_and_is_not_redrawn(planar_ws, tmp_path, capsys):
    d = tmp_path / "cut"
    shutil.copytree(planar_ws, d)
    (d / "curves.npz").unlink()                  # as an interrupt before the boundaries leaves it
    m = load_map(d)
    assert not m.complete and "UNFINISHED" in repr(m)
    assert main(["workspace", "--redraw", str(d), "--out", str(tmp_path / "fig.png")]) == 2
    assert "unfinished" in _last_error(capsys)
    assert not (tmp_path / "fig.png").exists()


def test_redraw_refuses_two_maps_of_one_model_and_space(planar_ws, tmp_path, capsys):
    assert main(["workspace", "--redraw", str(planar_ws), str(planar_ws), "--out", str(tmp_path / "f.png")]) == 2
    assert "both planar WS maps" in _last_error(capsys)


def test_force_replacing_a_map_removes_the_old_maps_figures(planar_ws, tmp_path, capsys):
    d = tmp_path / "m"
    shutil.copytree(planar_ws, d)
    assert (d / "ws_planar.png").exists()
    assert main(WS9 + ["--model", "spatial", "--out", str(d)]) == 2          # other inputs: refused
    assert "--force" in _last_error(capsys)
    assert main(WS9 + ["--model", "spatial", "--out", str(d), "--force"]) == 0
    assert (d / "ws_spatial.png").exists() and not (d / "ws_planar.png").exists()
    assert load_map(d).variant == "spatial"


def test_a_zoom_sigma_without_a_fold_is_refused_before_the_map_is_flooded(tmp_path, capsys):
    out = tmp_path / "z"
    argv = ["workspace", "--space", "js", "--grid", "5", "--model", "planar", "--zoom-sigma", "-90", "--quiet",
            "--out", str(out)]
    assert main(argv) == 2
    assert "no T2a fold at sigma = -90" in _last_error(capsys)
    assert not (out / "flood.npz").exists()


def test_a_seed_a_coarse_grid_moved_is_named_as_such(tmp_path, capsys):
    """On 2 nodes per axis the default WS seed (0, -0.45) m moves to a corner outside the workspace: the error
    says the grid moved it (the former message advised the default seed, which was the one used)."""
    assert main(["workspace", "--space", "ws", "--grid", "2", "--model", "planar", "--quiet", "--no-plot",
                 "--out", str(tmp_path / "g")]) == 2
    msg = _last_error(capsys)
    assert "between the nodes of this coarse grid" in msg and "finer grid" in msg


def test_grids_compare_and_hash_by_their_nodes():
    a, b = default_grid("ws", 5), default_grid("ws", 5)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != default_grid("ws", 6) and a != default_grid("js", 5) and a != "grid"


@pytest.mark.parametrize("make, text", [
    (lambda: Grid("ws", [[0.0, 0.1], [0.2, 0.3]], [0.0, 0.2]), "must be one row of node coordinates"),
    (lambda: Grid("ws", "ab", [0.0, 0.2]), "must be a sequence of numbers"),
    (lambda: default_grid("ws", 5.7), "whole number"),
    (lambda: default_grid("ws", True), "whole number"),
    (lambda: Grid.uniform("ws", (0, 0), (1, 1), (2, 3, 4)), "a pair (n0, n1)"),
])
def test_bad_grids_are_refused_in_one_line(make, text):
    with pytest.raises(FloodError) as info:
        make()
    assert text in str(info.value) and "\n" not in str(info.value)
    assert default_grid("ws", 5.0).shape == (5, 5)
