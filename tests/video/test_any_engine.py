"""`cpr-sim render --history` for an engine other than MuJoCo: a reference-model ramp through TL, drawn from the
leg centre-lines its history now records, with the composite panel's eigenvalue trace."""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.energy import build_model, solve_fgsp
from cpr_sim.energy.ramp import CENTRELINE_POINTS, run_ramp
from cpr_sim.params import load_robot
from cpr_sim.ramps import History, Ramp
from cpr_sim.video import HistoryClip, stability_trace


@pytest.fixture(scope="module")
def tl_history(tmp_path_factory):
    """The reference model's TL on the symmetric opening, crossed in 8 steps (sigma = -90 deg, delta 170 -> 178)."""
    ramp = Ramp.from_degrees((80.0, -260.0), (88.0, -268.0), 2.0, steps=8)
    h = run_ramp(load_robot(), ramp, progress=False)
    return h, h.save(tmp_path_factory.mktemp("ref") / "history.npz")


def test_reference_history_records_leg_centrelines(tl_history):
    h, path = tl_history
    g = History.load(path)
    lines = g["rod_centrelines_m"]
    assert g.metadata["rods"] == ["inner", "outer"] and lines.shape == (len(g), 2, CENTRELINE_POINTS, 3)
    # each leg runs from the motor axis to the EE: its first point on the axis, its last at the EE joint
    assert np.allclose(lines[:, :, 0, :2], 0.0, atol=1e-12)
    eq = solve_fgsp(build_model(load_robot(), variant="spatial"), g["q_a_rad"][0])
    assert np.linalg.norm(lines[0, 0, -1] - eq.ee_position) < 1e-6
    assert g.event("bifurcation") is not None


def test_render_any_engine_history_with_the_composite(tl_history, tmp_path, capsys):
    h, path = tl_history
    out = tmp_path / "ref.mp4"
    assert main(["render", "--history", str(path), "--composite", "--width", "480", "--height", "200", "--fps", "5",
                 "--curve-step", "45", "-o", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert "predicted curves: reference model (spatial)" in text and "TL bifurcation: t = " in text
    # a quasi-static ramp's EE moves at the ramp's pace: its fastest motion is at the window's end, so the
    # stills are before and after the bifurcation only
    assert out.is_file() and sorted(p.name for p in tmp_path.glob("ref_still*.png")) == [
        "ref_still1_before.png", "ref_still2_after.png"]
    y, label = stability_trace(HistoryClip(History.load(path)))
    assert label == "lowest eigenvalue [EI_ref / L]" and y[0] > 0 > y[-1]     # the trace crosses zero at TL
