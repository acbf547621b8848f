"""The reference model's ramps: events where an independent bisection puts them, saved histories."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.energy import analyse, build_model, solve_fgsp
from cpr_sim.energy.ramp import ReferenceRampSettings, run_ramp
from cpr_sim.params import load_robot
from cpr_sim.ramps import History, Ramp

ROBOT = load_robot()


def test_tl_bifurcation_on_a_symmetric_opening():
    """The event equals a direct bisection of lambda_min(H_r) along the same path, to the bisection tolerance."""
    ramp = Ramp.from_degrees([-50, -130], [90, -270], steps=28)   # TL at delta ~ 174 deg on the default robot
    h = run_ramp(ROBOT, ramp, progress=False)
    ev = h.event("bifurcation")
    assert h.status == "completed" and ev is not None and ev.detail.startswith("TL")
    # independent: march in 0.25 deg and bisect the sign change of the lowest eigenvalue
    m = build_model(ROBOT, variant="spatial")
    eq, d, lo, hi = None, 150.0, None, None
    while d < 185:
        eq = solve_fgsp(m, np.radians([-90 + d, -90 - d]), initial=eq)
        if not analyse(eq).stable:
            hi = d
            break
        lo, d = d, d + 0.25
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        e = solve_fgsp(m, np.radians([-90 + mid, -90 - mid]), initial=eq)
        lo, hi = (mid, hi) if analyse(e).stable else (lo, mid)
    assert abs((ev.q_exp_deg[0] + 90) - lo) < 1e-4
    assert ev.p_exp_m[2] == pytest.approx(0.0, abs=1e-12)
    # the planar model sees nothing on the same ramp
    hp = run_ramp(ROBOT, ramp, settings=ReferenceRampSettings(variant="planar"), progress=False)
    assert hp.status == "completed" and not hp.events


def test_fold_is_a_limit_point_with_vanishing_eigenvalue(tmp_path):
    ramp = Ramp.from_degrees([-20, -90], [-20, 60], steps=30)
    h = run_ramp(ROBOT, ramp, settings=ReferenceRampSettings(variant="planar", angle_tol_rad=1e-9),
                 progress=False, checkpoint=tmp_path / "h.npz")
    ev = h.event("limit_point")
    assert h.status == "limit_point" and ev is not None
    lam = h["lowest_eigenvalue"]
    # H_r singular at the fold: near a fold lambda_min ~ sqrt(distance), so 1e-9 rad gives ~1e-4
    assert lam[-1] < 3e-4 * lam[0]
    assert h["inverse_condition_T2"][-1] < 1e-3 * h["inverse_condition_T2"][0]
    saved = History.load(tmp_path / "h.npz")
    assert saved.events == h.events and len(saved) == len(h)


def test_ramp_cli_reference(tmp_path, capsys):
    out = tmp_path / "r"
    rc = main(["ramp", "--from", "-20", "-90", "--to", "-20", "60", "--steps", "30", "--model", "planar",
               "--out", str(out), "--quiet", "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert rc == 0 and rep["status"] == "limit_point" and rep["events"][0]["kind"] == "limit_point"
    assert {"history.npz", "history.csv", "events.json", "history.png"} <= {p.name for p in out.iterdir()}
    assert main(["ramp", "--from", "0", "0", "--to", "1", "1", "--via", "3"]) == 2
    assert "--via takes pairs" in capsys.readouterr().err
