"""Shared ramp/history types and event detection on synthetic histories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.ramps import (EventKind, History, Mode, Ramp, RampError, detect_out_of_plane, detect_sign_change,
                           detect_snap)


def synthetic(n=400, jump_at=300):
    r = Ramp.from_degrees([0, 0], [40, -20], rate_deg_per_s=4.0, hold_s=1.0, dwell_s=0.0)
    h = History("synthetic", r)
    t = np.linspace(0, r.duration_s, n)
    rng = np.random.default_rng(0)
    for i, ti in enumerate(t):
        ke = 1e-6 * (1 + 0.3 * rng.random()) if i < jump_at else 1e-2
        h.append(time_s=ti, q_a_rad=r.angles_at(ti), ee_position_m=[0.3, 0.1, 1e-5 * math.exp(i / 40)],
                 kinetic_energy_j=ke, lowest_eigenvalue=1.0 - i / 200)
    return r, h


def test_ramp_geometry():
    r = Ramp.from_degrees([0, 10], [30, -50], rate_deg_per_s=6.0, hold_s=2.0, dwell_s=1.0)
    assert math.isclose(r.travel_s, 10.0) and math.isclose(r.duration_s, 13.0)
    assert np.allclose(np.degrees(r.angles_at(0.0)), [0, 10])
    assert np.allclose(np.degrees(r.angles_at(7.0)), [15, -20])
    assert np.allclose(np.degrees(r.angles_at(99.0)), [30, -50])
    assert r.static_path().shape == (r.steps + 1, 2)


@pytest.mark.parametrize("kw,msg", [
    (dict(start_rad=(float("nan"), 0.0)), "two finite motor angles"),
    (dict(rate_rad_per_s=0.0), "rate must be finite and > 0"),
    (dict(steps=0), "steps must be an integer >= 1"),
])
def test_bad_ramps(kw, msg):
    args = dict(start_rad=(0.0, 0.0), end_rad=(1.0, 0.0))
    args.update(kw)
    with pytest.raises(RampError, match=msg):
        Ramp(**args)


def test_joint_limits():
    r = Ramp.from_degrees([0, 0], [200, 0])
    with pytest.raises(RampError, match="motor 1 = 200.00 deg is outside the joint limits"):
        r.check_limits(np.radians([-180, -180]), np.radians([180, 180]))


def test_events_found_where_they_are():
    r, h = synthetic()
    snap = detect_snap(h)
    assert snap is not None and snap.index == 299
    oop = detect_out_of_plane(h, threshold_m=1e-3)
    i_expected = int(np.ceil(40 * math.log(1e-3 / 1e-5))) - 1
    assert oop is not None and oop.index == i_expected
    bif = detect_sign_change(h, "lowest_eigenvalue")
    assert bif is not None and bif.index == 199
    assert np.allclose(bif.q_exp_rad, h["q_a_rad"][199])


def test_no_false_snap_on_noise():
    _, h = synthetic(jump_at=10**9)
    assert detect_snap(h) is None


def test_history_roundtrip(tmp_path):
    _, h = synthetic()
    detect_snap(h)
    h.save(tmp_path / "run")
    g = History.load(tmp_path / "run.npz")
    assert len(g) == len(h) and g.events == h.events
    assert np.array_equal(g["lowest_eigenvalue"], h["lowest_eigenvalue"])
    assert (tmp_path / "run.csv").read_text().startswith("time_s,q_a_rad[0]")


def test_event_kind_and_mode_survive_a_save(tmp_path):
    """Kinds are str-Enums with today's strings; a bifurcation's mode tells TL apart without parsing its detail."""
    h = History("synthetic")
    for k in range(3):
        h.append(time_s=float(k), q_a_rad=(0.1 * k, -0.1 * k), ee_position_m=(0.0, -0.3, 0.0))
    h.add_event("bifurcation", 1, "lowest eigenvalue changed sign", Mode.OUT_OF_PLANE)
    h.add_event("bifurcation", 2, "in plane: out of plane in the words only")
    h.add_event("snap", 2)
    out_of_plane = [e.out_of_plane for e in h.events]
    assert out_of_plane == [True, False, False]
    assert h.events[0].kind is EventKind.BIFURCATION and h.events[0].kind == "bifurcation"
    assert h.events[0].to_dict()["mode"] == "out_of_plane" and "mode" not in h.events[1].to_dict()
    h.save(tmp_path / "h.npz")
    back = History.load(tmp_path / "h.npz")
    assert [e.out_of_plane for e in back.events] == out_of_plane and back.events == h.events
    with pytest.raises(ValueError):
        h.add_event("explosion", 1)


def test_the_crossing_of_an_event_survives_a_save_and_is_its_critical_angle(tmp_path):
    """An event with an interpolated eigenvalue crossing keeps it through the history file and the validation
    record; its critical angles are the crossing, and an event without one falls back to q_exp."""
    from cpr_sim.validation.records import RampEvent

    h = History("synthetic")
    for k in range(3):
        h.append(time_s=float(k), q_a_rad=(0.1 * k, -0.1 * k), ee_position_m=(0.0, -0.3, 0.0))
    ev = h.add_event("bifurcation", 1, "crossing", Mode.OUT_OF_PLANE, q_crossing_rad=(0.13, -0.13))
    plain = h.add_event("limit_point", 2)
    assert ev.q_critical_rad == (0.13, -0.13) and plain.q_critical_rad == plain.q_exp_rad
    assert "q_crossing_rad" not in plain.to_dict()
    h.save(tmp_path / "h.npz")
    back = History.load(tmp_path / "h.npz")
    assert back.events == h.events and back.events[0].q_crossing_rad == (0.13, -0.13)
    rec = RampEvent.from_json(RampEvent.from_event(ev).to_json())
    assert rec.q_critical_deg == pytest.approx((math.degrees(0.13), -math.degrees(0.13)))
    assert rec.q_exp_deg == pytest.approx((math.degrees(0.1), -math.degrees(0.1)))
    old = RampEvent.from_event(plain).to_json()          # files of earlier versions have no crossing key
    assert "q_crossing_deg" not in old and RampEvent.from_json(old).q_critical_deg == RampEvent.from_json(old).q_exp_deg


def test_ramp_cli_says_which_robot_and_leaves_no_figure_of_an_earlier_ramp(tmp_path):
    """A second ramp into the same folder: the first one's figure in a format not asked for again is gone, and
    events.json names the robot (file, name, content digest) that made it."""
    import json

    from cpr_sim.cli import main
    from cpr_sim.io import fingerprint
    from cpr_sim.params import load_robot

    out = tmp_path / "r"
    base = ["ramp", "--engine", "reference", "--from", "-60", "-120", "--to", "-55", "-125", "--steps", "2",
            "--quiet", "--out", str(out)]
    assert main(base + ["--figure-format", "svg"]) == 0 and (out / "history.svg").exists()
    assert main(base) == 0
    assert (out / "history.png").exists() and not (out / "history.svg").exists()
    ev = json.loads((out / "events.json").read_text())
    robot = load_robot()
    assert ev["robot"] == str(robot.path) and ev["robot_name"] == robot.name
    assert ev["robot_digest"] == fingerprint(robot=robot, code=False)["parts"]["robot"]
