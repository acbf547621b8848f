"""The bad-input corpus: one table of what a user can get wrong, and the one-line error each must give.

Every row is run and must end with the stated exit status, one line on
stderr that contains the stated text (which names the problem) and no
traceback. CLI rows run in-process through ``cpr_sim.cli.main(argv)``
(fast); API rows call the function and check the exception type and
message. Rows cover parameter files, command-line arguments, API calls,
corrupt and foreign result folders, and OS errors (paths that cannot be
written: the tests may run as root, so they use paths below a regular
file, which even root cannot create).

A row: (id, setup, expected status, expected text). ``setup(ctx)`` returns
the argv list (CLI) or a zero-argument callable (API; status 2 means "it
raised", the text is matched against the exception message).
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from cpr_sim.cli import main
from cpr_sim.params import load_robot

DEFAULT_ROBOT = Path(load_robot().path)   # the packaged default robot file

ROBOT_TEXT = DEFAULT_ROBOT.read_text()


class Ctx:
    """Files for one row, in its own temporary folder; ``mapdir``: a real small saved map (planar WS 9 x 9)."""

    def __init__(self, tmp: Path, mapdir: Path) -> None:
        self.tmp = tmp
        self._mapdir = mapdir

    def robot(self, old: str | None = None, new: str = "", *, text: str | None = None, name: str = "r.toml") -> str:
        p = self.tmp / name
        body = ROBOT_TEXT if text is None else text
        if old is not None:
            assert old in body, old
            body = body.replace(old, new)
        p.write_text(body)
        return str(p)

    def file(self, name: str = "plain.txt", data: bytes = b"x") -> str:
        p = self.tmp / name
        p.write_bytes(data)
        return str(p)

    def quick_case(self, old: str, new: str) -> str:
        """The packaged quick case with ``old`` replaced by ``new`` (its robot named by its packaged name)."""
        from cpr_sim.data import packaged

        body = packaged("validation", "quick").read_text()
        assert old in body, old
        p = self.tmp / "case.toml"
        p.write_text(body.replace(old, new, 1))
        return str(p)

    def mapcopy(self) -> str:
        d = self.tmp / "map"
        shutil.copytree(self._mapdir, d)
        return str(d)

    def map_with(self, name: str, data: bytes) -> str:
        d = Path(self.mapcopy())
        (d / name).write_bytes(data)
        return str(d)

    def truncated_map(self) -> str:
        d = Path(self.mapcopy())
        raw = (d / "flood.npz").read_bytes()
        (d / "flood.npz").write_bytes(raw[: len(raw) // 2])
        return str(d)

    def validation_dir(self, edit=None) -> str:
        from tests.validation.conftest import make_results_dir

        d = make_results_dir(self.tmp / "val")
        if edit is not None:
            edit(d)
        return str(d)

    def validate_out_with_manifest(self, manifest: dict) -> str:
        d = self.tmp / "val_out"
        d.mkdir()
        (d / "manifest.json").write_text(json.dumps(manifest))
        return str(d)

    def sweep_out_with_member_of_grid(self, grid: int) -> str:
        d = self.tmp / "sweep"
        shutil.copytree(self._mapdir, d / "nb_008")
        return str(d)

    def under_file(self, *parts: str) -> str:
        """A path below a regular file: cannot be created by anyone."""
        return str(Path(self.file("blocker")).joinpath(*parts))


def _q(model="planar"):
    from cpr_sim import load_robot
    from cpr_sim.energy import build_model

    return build_model(load_robot(), variant=model)


def _api_analyse_failed():
    from cpr_sim.energy import analyse, solve_fgsp

    return analyse(solve_fgsp(_q(), [math.nan, 0.0]))


def _api_analyse_stalled_igsp():
    from cpr_sim.energy import analyse, solve_igsp

    return analyse(solve_igsp(_q(), [5.0, 5.0]))


def _api_complex_q():
    from cpr_sim.energy import solve_fgsp

    eq = solve_fgsp(_q(), np.array([1.0 + 2.0j, -2.0]))
    assert not eq.success
    raise ValueError(eq.message)


def _api_js_grid_beyond_a_turn():
    from cpr_sim.maps.flood import Grid

    return Grid.uniform("js", np.radians([-400.0, -400.0]), np.radians([100.0, 100.0]), 5)


def _api_ramp_beyond_a_turn():
    from cpr_sim.ramps import Ramp

    return Ramp.from_degrees((-50.0, -310.0), (10.0, -370.0), steps=30)


def _api_ramp_in_degrees():
    from cpr_sim.ramps import Ramp

    return Ramp((-50.0, -130.0), (90.0, -270.0))


def _api_measures_of_a_failed_solve():
    from cpr_sim.energy import build_model, solve_fgsp
    from cpr_sim.energy.stability import measures

    return measures(solve_fgsp(build_model(load_robot(), variant="planar"), [float("nan"), 0.0]))


def _api_waypoints_flat():
    from cpr_sim.energy import build_model, solve_fgsp

    eq = solve_fgsp(build_model(load_robot(), variant="planar"), np.radians([-40.0, -140.0]),
                    waypoints=np.radians([-50.0, -130.0]))
    raise ValueError(eq.message)      # a BAD_INPUT result, not a raise: its message is what is checked


def _api_mujoco_settle_in_degrees():
    from cpr_sim.mujoco import settle

    return settle(load_robot(), [-40.0, -140.0])


def _api_q_e_unknown_leg():
    from cpr_sim.energy import build_model, solve_fgsp

    return solve_fgsp(build_model(load_robot(), variant="planar"), np.radians([-40.0, -140.0])).q_e("outer_pos")


def _api_flood_progress_not_a_flag():
    from cpr_sim.maps import FloodSettings

    return FloodSettings(progress="no")


def _api_fgsp_beyond_a_turn():
    """BAD_INPUT at once (the continuation from the assembly pose would step on for ever)."""
    from cpr_sim.energy import solve_fgsp
    from cpr_sim.energy.statics import Status

    eq = solve_fgsp(_q(), [2.5e9, -2.0])
    assert eq.status == Status.BAD_INPUT
    raise ValueError(eq.message)


def _api_modes(m):
    from cpr_sim import load_robot
    from cpr_sim.energy import build_model

    return lambda: build_model(load_robot(), modes=m)


SOLVE = ["solve", "--q-a", "-40", "-140", "--model", "planar", "--robot"]
WS = ["workspace", "--space", "ws", "--model", "planar", "--grid", "9", "--workers", "1", "--quiet", "--no-plot"]

# fmt: off
CASES = [
    # ---------------------------------------------------------------- parameter files
    ("robot-missing", lambda c: SOLVE + [str(c.tmp / "nope.toml")], 2, "nope.toml: robot file not found"),
    ("robot-binary", lambda c: SOLVE + [c.file("bin.toml", bytes(range(256)))], 2,
     "bin.toml: not a text file (binary content)"),
    ("robot-empty", lambda c: SOLVE + [c.file("empty.toml", b"")], 2,
     'empty.toml: missing [robot] name; add a [robot] section with name = "..."'),
    ("robot-directory", lambda c: SOLVE + [str(c.tmp)], 2, "robot file not found"),
    ("robot-toml-syntax", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", "flexible_length_m = = 1")], 2,
     "not valid TOML"),
    ("robot-unknown-section", lambda c: SOLVE + [c.robot(text=ROBOT_TEXT + "\n[extra]\nx = 1\n")], 2,
     "unknown section [extra]"),
    ("robot-unknown-key", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", "flexible_length = 0.560")], 2,
     "unknown key(s) in [geometry]: flexible_length"),
    ("robot-negative", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", "flexible_length_m = -0.5")], 2,
     "flexible_length_m"),
    ("robot-nan", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", "flexible_length_m = nan")], 2,
     "flexible_length_m"),
    ("robot-inf", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", "flexible_length_m = inf")], 2,
     "flexible_length_m"),
    ("robot-string-number", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560", 'flexible_length_m = "long"')],
     2, "flexible_length_m"),
    ("robot-float-count", lambda c: SOLVE + [c.robot("connecting_constraints = 8", "connecting_constraints = 8.5")],
     2, "connecting_constraints"),
    ("robot-nb-million", lambda c: SOLVE + [c.robot("connecting_constraints = 8",
                                                      "connecting_constraints = 1000000")], 2,
     "connecting_constraints = 1000000: 1000000 spacers"),
    ("robot-source-missing", lambda c: SOLVE + [c.robot('"geometry.flexible_length_m" = "given: paper Section 2 and '
                                                          'Fig. 1"\n', "")], 2,
     "[sources] has no entry for: geometry.flexible_length_m"),
    ("robot-source-unmarked", lambda c: SOLVE + [c.robot('"chains.connecting_constraints" = "given: n_b = 8"',
                                                           '"chains.connecting_constraints" = "n_b = 8"')], 2,
     "must start with 'given' or 'assumed'"),
    ("robot-motor-distance-reference", lambda c: SOLVE + [c.robot("motor_distance_m = 0.0", "motor_distance_m = 0.1")],
     2, "motor_distance_m = 0.1: non-coaxial motors (l_AB > 0) are not modelled by any cpr_sim engine"),
    ("robot-motor-distance-mujoco", lambda c: ["export-mjcf", "--robot", c.robot("motor_distance_m = 0.0",
                                                                                 "motor_distance_m = 5"),
                                               "-o", str(c.tmp / "m.xml")], 2,
     "motor_distance_m = 5: non-coaxial motors (l_AB > 0) are not modelled by any cpr_sim engine"),
    ("robot-motor-distance-exudyn", lambda c: ["export-exudyn", "--robot", c.robot("motor_distance_m = 0.0",
                                                                                   "motor_distance_m = 0.1"),
                                               "--out", str(c.tmp / "exu")], 2,
     "motor_distance_m = 0.1: non-coaxial motors (l_AB > 0) are not modelled by any cpr_sim engine"),
    ("robot-rods-overlap", lambda c: SOLVE + [c.robot("rod_spacing_m = 0.010", "rod_spacing_m = 0.001")], 2,
     "rod_spacing_m"),
    # ---------------------------------------------------------------- command-line arguments
    ("cli-unknown-command", lambda c: ["frobnicate"], 2, "invalid choice: 'frobnicate'"),
    ("cli-jobs-zero", lambda c: ["validate", "--jobs", "0", "--out", str(c.tmp / "v")], 2, "--jobs must be >= 1"),
    ("cli-jobs-negative", lambda c: ["validate", "--jobs", "-2", "--out", str(c.tmp / "v")], 2,
     "--jobs must be >= 1"),
    ("cli-jobs-float", lambda c: ["validate", "--jobs", "1.5"], 2, "argument --jobs: invalid int value: '1.5'"),
    ("cli-workspace-workers-zero", lambda c: WS[:-4] + ["--workers", "0", "--out", str(c.tmp / "w")], 2,
     "--workers must be >= 1"),
    ("cli-sweep-workers-negative", lambda c: ["sweep", "--workers", "-1", "--out", str(c.tmp / "s")], 2,
     "--workers must be >= 1"),
    ("cli-grid-one", lambda c: ["workspace", "--space", "js", "--grid", "1", "--out", str(c.tmp / "w")], 2,
     "--grid must be at least 2"),
    ("cli-grid-float", lambda c: ["sweep", "--grid", "2.5", "--out", str(c.tmp / "s")], 2,
     "argument --grid: invalid int value: '2.5'"),
    ("cli-sweep-grid-one", lambda c: ["sweep", "--grid", "1", "--out", str(c.tmp / "s")], 2, "--grid must be >= 2"),
    ("cli-modes-float", lambda c: SOLVE + [str(DEFAULT_ROBOT), "--modes", "2.5"], 2,
     "argument --modes: invalid int value: '2.5'"),
    ("cli-modes-zero", lambda c: SOLVE + [str(DEFAULT_ROBOT), "--modes", "0"], 2, "--modes must be >= 1, got 0"),
    ("cli-modes-huge", lambda c: SOLVE + [str(DEFAULT_ROBOT), "--modes", "100"], 2,
     "modes (N_f) must be between 1 and 32, got 100"),
    ("cli-space-missing", lambda c: ["workspace", "--out", str(c.tmp / "w")], 2, "--space js|ws is required"),
    ("cli-space-bad", lambda c: ["workspace", "--space", "xy", "--out", str(c.tmp / "w")], 2,
     "argument --space: invalid choice: 'xy'"),
    ("cli-zoom-on-ws", lambda c: ["workspace", "--space", "ws", "--zoom-sigma", "-150", "--out", str(c.tmp / "w")],
     2, "--zoom-sigma magnifies the T2a fold of the JS map"),
    ("cli-redraw-with-grid", lambda c: ["workspace", "--redraw", c.mapcopy(), "--grid", "50",
                                        "--out", str(c.tmp / "f.png")], 2, "--grid would be ignored"),
    ("cli-redraw-with-seed", lambda c: ["workspace", "--redraw", c.mapcopy(), "--seed", "0", "-0.4",
                                        "--out", str(c.tmp / "f.png")], 2, "--seed would be ignored"),
    ("cli-redraw-no-map", lambda c: ["workspace", "--redraw", str(c.tmp), "--out", str(c.tmp / "f.png")], 2,
     "no saved map (flood.npz) there"),
    ("cli-seed-outside", lambda c: WS + ["--seed", "3", "3", "--out", str(c.tmp / "w")], 2, "seed"),
    ("cli-sweep-nb-zero", lambda c: ["sweep", "--nb", "0", "--out", str(c.tmp / "s")], 2, "n_b must be >= 1"),
    ("cli-sweep-nb-too-many", lambda c: ["sweep", "--nb", "8", "500", "--out", str(c.tmp / "s")], 2,
     "connecting_constraints = 500"),
    ("cli-sweep-nb-empty", lambda c: ["sweep", "--nb", "--out", str(c.tmp / "s")], 2,
     "argument --nb: expected at least one argument"),
    ("cli-case-unknown", lambda c: ["validate", "--case", "nope", "--out", str(c.tmp / "v")], 2,
     "unknown validation case 'nope'"),
    ("cli-case-bad-toml", lambda c: ["validate", "--case", c.file("c.toml", b"name = = 1"), "--out",
                                     str(c.tmp / "v")], 2, "not valid TOML"),
    # a case file's sections hold only their keys (a misspelt one would leave its setting silently at nothing)
    ("cli-case-misspelt-key", lambda c: ["validate", "--case", c.quick_case("count = 3", "count = 3\ncuont = 5"),
                                         "--out", str(c.tmp / "v")], 2,
     "[t2a] unknown key(s) cuont; expected count, sigma_range_deg"),
    ("cli-case-thresholds-key", lambda c: ["validate", "--case", c.quick_case("[thresholds]", "[thresholds]\nbogus = 3"),
                                           "--out", str(c.tmp / "v")], 2, "[thresholds] unknown key(s) bogus"),
    ("cli-case-angle-text", lambda c: ["validate", "--case", c.quick_case("delta_deg = [40.0, 90.0]",
                                                                          'delta_deg = ["forty", 90.0]'),
                                       "--out", str(c.tmp / "v")], 2,
     "[stable_points] delta_deg must be a list of angles in degrees within [0.5, 179.5], got ['forty', 90.0]"),
    ("cli-case-angle-nan", lambda c: ["validate", "--case", c.quick_case("delta_deg = [40.0, 90.0]",
                                                                         "delta_deg = [nan, 90.0]"),
                                      "--out", str(c.tmp / "v")], 2, "[stable_points] delta_deg must be a list of"),
    ("cli-case-stiffness-bool", lambda c: ["validate", "--case", c.quick_case("nb = []", "nb = [true]"),
                                           "--out", str(c.tmp / "v")], 2,
     "[stiffness] nb must be a list of integers >= 1, got [True]"),
    ("cli-scheduler-malformed", lambda c: ["validate", "--scheduler", "localhost", "--out", str(c.tmp / "v")], 2,
     "--scheduler 'localhost': expected an address like tcp://HOST:PORT"),
    ("cli-scheduler-timeout-negative", lambda c: ["sweep", "--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout",
                                                  "-1", "--out", str(c.tmp / "s")], 2,
     "--scheduler-timeout must be a positive number of seconds"),
    ("cli-ramp-steps-zero", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to", "90", "-270",
                                       "--steps", "0", "--out", str(c.tmp / "r")], 2,
     "--steps must be an integer >= 1 (static increments of the ramp), got 0"),
    ("cli-ramp-to-beyond-a-turn", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to", "900",
                                             "-270", "--out", str(c.tmp / "r")], 2, "--to must lie within ±360 deg"),
    ("cli-export-mjcf-segments-zero", lambda c: ["export-mjcf", "--segments-per-span", "0", "--output",
                                                 str(c.tmp / "m.xml")], 2, "--segments-per-span 0: must be an integer"),
    ("cli-branches-sigma-nan", lambda c: ["branches", "--sigma", "nan", "--delta", "5", "--out", str(c.tmp / "b")], 2,
     "--sigma takes finite angles in degrees within ±360, got nan"),
    ("cli-ramp-rate-zero", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to", "90", "-270",
                                      "--rate", "0", "--out", str(c.tmp / "r")], 2, "rate"),
    ("cli-ramp-nan", lambda c: ["ramp", "--engine", "reference", "--from", "nan", "-130", "--to", "90", "-270",
                                "--out", str(c.tmp / "r")], 2,
     "--from must be finite motor angles in degrees, got nan -130"),
    ("cli-ramp-rate-negative-degrees", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to",
                                                  "90", "-270", "--rate", "-1", "--out", str(c.tmp / "r")], 2,
     "ramp rate must be finite and > 0 deg/s, got -1.0 deg/s"),
    ("cli-range-reversed-degrees", lambda c: ["workspace", "--space", "js", "--range", "100", "50", "--grid", "5",
                                              "--out", str(c.tmp / "w")], 2,
     "--range LO HI must be finite motor angles in degrees with LO < HI, got 100 50"),
    ("cli-range-ws-negative", lambda c: ["workspace", "--space", "ws", "--range", "0", "-1", "--grid", "5",
                                         "--out", str(c.tmp / "w")], 2, "WS half-size HI must be a finite length > 0"),
    ("cli-ramp-via-odd", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to", "90", "-270",
                                    "--via", "1", "--out", str(c.tmp / "r")], 2, "--via takes pairs"),
    ("cli-mujoco-settle-nan", lambda c: ["mujoco-settle", "nan", "0"], 2,
     "Q1 Q2 must be finite motor angles in degrees, got nan 0"),
    ("cli-solve-inf-exponent", lambda c: ["solve", "--q-a", "1e-3", "-1e400", "--model", "planar"], 2,
     "--q-a must be finite motor angles in degrees, got 0.001 -inf"),
    # angles no motor reaches: refused at once (the continuation from the assembly pose would step for ever)
    ("cli-solve-beyond-a-turn", lambda c: ["solve", "--q-a", "1e10", "-140", "--model", "planar"], 2,
     "--q-a must lie within ±360 deg (one turn of the motors), got 1e+10 -140"),
    ("cli-solve-via-beyond-a-turn", lambda c: ["solve", "--q-a", "-40", "-140", "--via", "400", "0"], 2,
     "--via must lie within ±360 deg"),
    ("cli-mujoco-settle-beyond-a-turn", lambda c: ["mujoco-settle", "1e9", "0"], 2, "Q1 Q2 must lie within ±360 deg"),
    ("cli-exudyn-settle-beyond-a-turn", lambda c: ["exudyn-settle", "-361", "0"], 2, "Q1 Q2 must lie within ±360"),
    ("cli-js-range-beyond-a-turn", lambda c: ["workspace", "--space", "js", "--grid", "5", "--range", "-400", "100",
                                              "--out", str(c.tmp / "w")], 2,
     "--range LO HI must lie within ±360 deg (one turn of the motors), got -400 100"),
    ("cli-zoom-sigma-off-the-map", lambda c: ["workspace", "--space", "js", "--grid", "5", "--range", "-100", "50",
                                              "--zoom-sigma", "-150", "--out", str(c.tmp / "w")], 2,
     "--zoom-sigma -150 deg lies outside the map's sigma = (q_a1 + q_a2)/2 range -100 .. 50 deg"),
    ("cli-zoom-sigma-nan", lambda c: ["workspace", "--space", "js", "--grid", "5", "--zoom-sigma", "nan", "--out",
                                      str(c.tmp / "w")], 2, "--zoom-sigma must be a finite sigma"),
    ("cli-zoom-sigma-beyond-a-turn", lambda c: ["workspace", "--space", "js", "--grid", "5", "--zoom-sigma", "400",
                                                "--out", str(c.tmp / "w")], 2, "within ±360 deg, e.g. -150, got 400"),
    ("cli-workspace-seed-nan", lambda c: ["workspace", "--space", "js", "--grid", "5", "--seed", "nan", "0", "--out",
                                          str(c.tmp / "w")], 2,
     "--seed must be two finite numbers (motor angles in deg), got nan 0"),
    ("cli-calibrate-e0-zero", lambda c: ["calibrate", c.file("cal.csv", b"rod_length_m,tip_force_x_n,tip_force_y_n,"
                                                                        b"tip_x_m,tip_y_m\n0.3,0,-0.29,0.28,-0.09\n"),
                                         "--e0-gpa", "0"], 2,
     "--e0-gpa must be a positive finite Young's modulus in GPa, got 0"),
    ("cli-calibrate-tip-beyond-the-rod", lambda c: ["calibrate", c.file("cal.csv", b"rod_length_m,tip_force_x_n,"
                                                                                b"tip_force_y_n,tip_x_m,tip_y_m\n"
                                                                                b"0.3,0,-0.29,2.0,-3.0\n")], 2,
     "line 2: the tip (2, -3) m lies 3.60555 m from the clamp, beyond the rod's length 0.3 m; are the positions in "
     "metres"),
    ("cli-planar-out-of-plane-gravity", lambda c: ["solve", "--q-a", "-40", "-140", "--model", "planar", "--robot",
                                                   c.robot("gravity_m_per_s2 = [0.0, -9.81, 0.0]",
                                                           "gravity_m_per_s2 = [0.0, 0.0, -9.81]")],
     2, "has an out-of-plane (z) component, which the planar model cannot take; use the spatial model"),
    ("cli-solve-modes-beyond-the-kernels", lambda c: SOLVE + [c.robot("modes_per_strain = 6", "modes_per_strain = 100")],
     2, "r.toml: [model] modes_per_strain: must be <= 32, got 100"),
    # a length typed in millimetres: no equilibrium can be followed, and the message says what is odd
    ("cli-solve-length-in-millimetres", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560",
                                                                   "flexible_length_m = 560")], 1,
     "stalled at its start (the hanging assembly pose, [-90.0, -90.0] deg): Newton failed"),
    ("cli-solve-length-in-millimetres-names-it", lambda c: SOLVE + [c.robot("flexible_length_m = 0.560",
                                                                            "flexible_length_m = 560")], 1,
     "The rods' weight is 3.6e+08 times their bending stiffness (rho A g L^3 / EI, L = 560 m; a continuum robot's "
     "is of order 1): the robot file's lengths are in metres"),
    ("cli-solve-ee-nan", lambda c: ["solve", "--ee", "nan", "0", "--model", "planar"], 2,
     "--ee must be finite coordinates in metres, got [nan, 0.0]"),
    ("cli-report-not-validation", lambda c: ["report", str(c.tmp)], 2, "is not a validation folder"),
    # ---------------------------------------------------------------- API calls
    ("api-ramp-beyond-a-turn", lambda c: _api_ramp_beyond_a_turn, 2,
     "ramp end must lie within ±360 deg (one turn), got (10, -370) deg"),
    ("api-ramp-in-degrees", lambda c: _api_ramp_in_degrees, 2,
     "Ramp.start_rad must lie within ±360 deg (one turn), got [-2864.79, -7448.45] deg; the motor angles are in radians "
     "(Ramp.from_degrees takes degrees)"),
    ("api-measures-of-a-failed-solve", lambda c: _api_measures_of_a_failed_solve, 2,
     "measures() needs a converged equilibrium; this FGSP failed (bad_input"),
    ("api-waypoints-flat", lambda c: _api_waypoints_flat, 2,
     "approach waypoints[0] must be two finite motor angles in rad (waypoints: a sequence of such pairs)"),
    ("api-mujoco-settle-in-degrees", lambda c: _api_mujoco_settle_in_degrees, 2,
     "the target motor angles must lie within ±360 deg (one turn), got [-2291.83, -8021.41] deg; the motor angles "
     "are in radians"),
    ("api-q-e-unknown-leg", lambda c: _api_q_e_unknown_leg, 2,
     "q_e(leg): leg must be an index 0..1 or a name (inner, outer), got 'outer_pos'"),
    ("api-flood-progress-not-a-flag", lambda c: _api_flood_progress_not_a_flag, 2,
     "FloodSettings.progress = 'no': must be True or False"),
    ("api-js-grid-beyond-a-turn", lambda c: _api_js_grid_beyond_a_turn, 2,
     "JS motor angles must lie within ±360 deg (one turn), got -400 .. 100 deg"),
    ("api-fgsp-beyond-a-turn", lambda c: _api_fgsp_beyond_a_turn, 2,
     "q_a must lie within ±360 deg (one turn), got [1.43239e+11, -114.592] deg; the motor angles are in radians"),
    ("api-analyse-failed-fgsp", lambda c: _api_analyse_failed, 2, "analyse() needs a converged equilibrium"),
    ("api-analyse-stalled-igsp", lambda c: _api_analyse_stalled_igsp, 2,
     "analyse() needs a converged equilibrium; this IGSP failed (continuation_stalled"),
    ("api-complex-motor-angles", lambda c: _api_complex_q, 2, "complex values"),
    ("api-modes-fraction", lambda c: _api_modes(2.5), 2, "modes (N_f) must be a whole number, got 2.5"),
    ("api-modes-too-many", lambda c: _api_modes(100), 2, "modes (N_f) must be between 1 and 32"),
    ("api-worker-count-zero", lambda c: (lambda: __import__("cpr_sim.parallel").parallel.worker_count(0)), 2,
     "--jobs must be >= 1"),
    ("api-read-json-truncated", lambda c: (lambda: __import__("cpr_sim.io").io.read_json(
        c.file("t.json", b'{"a": [1, 2'))), 2, "t.json: not valid JSON"),
    ("api-load-flood-foreign", lambda c: (lambda: __import__("cpr_sim.maps.files").maps.files
                                          .load_flood(c.map_with("flood.npz", _foreign_npz()))), 2,
     "missing array(s) meta_json"),
    ("api-history-load-garbage", lambda c: (lambda: __import__("cpr_sim.ramps").ramps.History.load(
        c.file("h.npz", b"garbage" * 10))), 2, "h.npz: corrupt or truncated npz file"),
    # ---------------------------------------------------------------- corrupt and foreign result folders
    ("map-flood-empty-redraw", lambda c: ["workspace", "--redraw", c.map_with("flood.npz", b""),
                                          "--out", str(c.tmp / "f.png")], 2, "flood.npz: empty npz file"),
    ("map-flood-garbage-redraw", lambda c: ["workspace", "--redraw", c.map_with("flood.npz", b"not an npz at all"),
                                            "--out", str(c.tmp / "f.png")], 2,
     "flood.npz: corrupt or truncated npz file"),
    ("map-flood-truncated-redraw", lambda c: ["workspace", "--redraw", c.truncated_map(),
                                              "--out", str(c.tmp / "f.png")], 2, "flood.npz: corrupt or truncated"),
    ("map-other-grid", lambda c: WS[:6] + ["11"] + WS[7:] + ["--out", c.mapcopy()], 2,
     "holds results of another grid (grid: WS 9x9 there, WS 11x11 now); use another --out or --force"),
    ("map-other-robot", lambda c: WS + ["--out", c.mapcopy(), "--robot",
                                        c.robot("connecting_constraints = 8", "connecting_constraints = 50")], 2,
     "holds results of another robot parameters"),
    ("map-other-modes", lambda c: WS + ["--modes", "4", "--out", c.mapcopy()], 2,
     "holds results of another number of modes (number of modes: modes = 6 there, modes = 4 now)"),
    ("map-other-seed", lambda c: WS + ["--seed", "0", "-0.3", "--out", c.mapcopy()], 2,
     "holds results of another seed (seed: seed = (0.0000, -0.4500) m there, seed = (0.0000, -0.3000) m now)"),
    # two inputs changed: the headline names the one it details, the other follows
    ("map-other-seed-and-robot", lambda c: WS + ["--seed", "0", "-0.3", "--out", c.mapcopy(), "--robot",
                                                 c.robot("connecting_constraints = 8", "connecting_constraints = 50")],
     2, "n_b = 50, torsion with_rod_torsion) now; seed: seed = (0.0000, -0.4500) m there, seed = (0.0000, -0.3000) m "
        "now); use another --out or --force"),
    ("map-other-variant", lambda c: ["workspace", "--space", "ws", "--model", "spatial", "--grid", "9",
                                     "--workers", "1", "--quiet", "--no-plot", "--out", c.mapcopy()], 2,
     "holds results of another"),
    ("sweep-member-of-other-grid", lambda c: ["sweep", "--nb", "8", "--grid", "11", "--model", "planar", "--workers",
                                              "1", "--quiet", "--no-plot", "--out", c.sweep_out_with_member_of_grid(9)],
     2, "nb_008 holds results of another"),
    ("validate-other-case", lambda c: ["validate", "--case", "quick", "--quiet", "--out",
                                       c.validate_out_with_manifest({"fingerprint": _fp_of_other_case()})], 2,
     "holds results of another validation case"),
    ("validate-no-fingerprint", lambda c: ["validate", "--case", "quick", "--quiet", "--out",
                                           c.validate_out_with_manifest({"case": {"name": "quick"}})], 2,
     "holds results with no fingerprint (written by an older cpr_sim or another program); use another --out or "
     "--force"),
    ("report-truncated-task", lambda c: ["report", c.validation_dir(
        lambda d: (d / "cases" / "T2a_00_mujoco.json").write_text('{"curve": "T2a", '))], 2,
     "T2a_00_mujoco.json: not valid JSON"),
    ("report-empty-task", lambda c: ["report", c.validation_dir(
        lambda d: (d / "cases" / "T2a_00_mujoco.json").write_text("{}"))], 2,
     "T2a_00_mujoco.json: incomplete task result"),
    ("report-empty-file-task", lambda c: ["report", c.validation_dir(
        lambda d: (d / "stable" / next(p.name for p in (d / "stable").glob("*.json"))).write_text(""))], 2,
     "empty file"),
    ("report-manifest-corrupt", lambda c: ["report", c.validation_dir(
        lambda d: (d / "manifest.json").write_text("[1, 2"))], 2, "manifest.json: not valid JSON"),
    ("report-manifest-list", lambda c: ["report", c.validation_dir(
        lambda d: (d / "manifest.json").write_text("[1, 2]"))], 2, "manifest.json: expected a JSON dict"),
    # ---------------------------------------------------------------- OS errors
    ("os-workspace-out-is-file", lambda c: WS + ["--out", c.file()], 2, "exists and is not a folder"),
    ("os-workspace-out-uncreatable", lambda c: WS + ["--out", c.under_file("w")], 2, "cannot create the folder"),
    ("os-validate-out-is-file", lambda c: ["validate", "--out", c.file()], 2, "exists and is not a folder"),
    ("os-sweep-out-uncreatable", lambda c: ["sweep", "--out", c.under_file("s")], 2, "cannot create the folder"),
    ("os-ramp-out-is-file", lambda c: ["ramp", "--engine", "reference", "--from", "-50", "-130", "--to", "90", "-270",
                                       "--out", c.file()], 2, "exists and is not a folder"),
    ("os-export-exudyn-out-is-file", lambda c: ["export-exudyn", "--out", c.file()], 2, "exists and is not a folder"),
    ("os-export-mjcf-out-is-dir", lambda c: ["export-mjcf", "-o", str(c.tmp)], 2, "is a folder; give a file name"),
    ("os-export-mjcf-uncreatable", lambda c: ["export-mjcf", "-o", c.under_file("m.xml")], 2, "is not a folder"),
    ("os-solve-plot-uncreatable", lambda c: SOLVE + [str(DEFAULT_ROBOT), "--plot", c.under_file("p.png")], 2,
     "--plot"),
    ("os-redraw-out-uncreatable", lambda c: ["workspace", "--redraw", c.mapcopy(), "--out",
                                             c.under_file("f.png")], 2, "is not a folder"),
    ("os-render-out-is-dir", lambda c: ["render", "--from", "44", "-44", "--to", "56", "-56", "-o", str(c.tmp)], 2,
     "is a folder; give a file name"),
    ("render-negative-event-seconds", lambda c: ["render", "--from", "44", "-44", "--to", "56", "-56",
                                                 "--event-seconds", "-1", "-o", str(c.tmp / "v.mp4")], 2,
     "--event-seconds must be >= 0"),
    ("render-unknown-view", lambda c: ["render", "--history", "h.npz", "--views", "top"], 2, "invalid choice: 'top'"),
    ("render-lines-without-history", lambda c: ["render", "--from", "44", "-44", "--to", "56", "-56", "--lines",
                                                "-o", str(c.tmp / "v.mp4")], 2, "--lines draws a saved history"),
    ("os-demo-out-is-file", lambda c: ["demo", "--out", c.file()], 2, "exists and is not a folder"),
]
# fmt: on


def _foreign_npz() -> bytes:
    import io

    buf = io.BytesIO()
    np.savez(buf, x=np.arange(3))
    return buf.getvalue()


def _fp_of_other_case() -> dict:
    from cpr_sim.io import fingerprint

    return fingerprint(case={"name": "another"})


@pytest.fixture(scope="module")
def small_map(tmp_path_factory) -> Path:
    """A real saved map (planar WS, 9 x 9 nodes) made by the command the rows misuse."""
    d = tmp_path_factory.mktemp("map")
    assert main(WS + ["--out", str(d)]) == 0
    return d


def test_corpus_is_large_and_ids_unique():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids)) and len(ids) >= 60


@pytest.mark.parametrize("case_id,setup,status,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input(case_id, setup, status, text, tmp_path, small_map, capsys):
    target = setup(Ctx(tmp_path, small_map))
    if callable(target):
        with pytest.raises(Exception) as info:  # noqa: PT011 - the message is what is checked
            target()
        msg = str(info.value)
        assert isinstance(info.value, ValueError), f"{type(info.value).__name__}: {msg}"
        assert "\n" not in msg.strip() and text in msg, msg
        return
    code = main(target)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == status, err
    assert "Traceback" not in err
    assert len(lines) == 1, err
    assert text in lines[0], lines[0]


def test_an_interrupt_wrapped_by_a_compiled_kernel_stops_in_one_line(monkeypatch, capsys):
    """SIGTERM arriving while a numba kernel calls back into Python surfaces as a SystemError chained to the
    interrupt: still the one-line stop (no traceback); a command without --out promises no saved results."""
    import cpr_sim.cli as cli
    import cpr_sim.cli.energy_cmds as E

    def wrapped(args):
        try:
            raise cli._Terminated()
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(<function newton_kernel>) returned a result with an exception set") \
                from exc

    monkeypatch.setattr(E, "_solve", wrapped)
    assert main(["solve", "--q-a", "-40", "-140"]) == 143
    assert capsys.readouterr().err.strip() == "cpr-sim solve: terminated"

    def broken(args):
        raise SystemError("a real bug")

    monkeypatch.setattr(E, "_solve", broken)
    with pytest.raises(SystemError, match="a real bug"):
        main(["solve", "--q-a", "-40", "-140"])


def test_the_default_seed_given_explicitly_reuses_the_map(small_map, tmp_path, capsys):
    """The inputs are the same: the saved map is reused, not refused as "another seed"."""
    out = tmp_path / "m"
    shutil.copytree(small_map, out)
    before = (out / "flood.npz").stat().st_mtime_ns
    assert main(WS + ["--seed", "0", "-0.45", "--out", str(out)]) == 0, capsys.readouterr().err
    assert (out / "flood.npz").stat().st_mtime_ns == before


def test_output_into_a_closed_pipe_stops_quietly(tmp_path):
    """`cpr-sim solve --json | head -c 1`: the reader went away; no error line (exit 141, as for SIGPIPE)."""
    import os
    import subprocess
    import sys

    repo = Path(__file__).resolve().parents[1]
    proc = subprocess.Popen([sys.executable, "-m", "cpr_sim", "solve", "--q-a", "-40", "-140", "--model", "planar",
                             "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
                            env={**os.environ, "PYTHONPATH": str(repo)})
    proc.stdout.close()             # before the command writes (it takes a second to import)
    err = proc.stderr.read().decode()
    assert proc.wait() == 141 and err == "", err


@pytest.mark.parametrize("call, text", [
    (lambda M, R: __import__("cpr_sim.energy", fromlist=["x"]).build_model("rfrfr_prototype"),
     "build_model takes a RobotParams (cpr_sim.params.load_robot(name or file)), got str"),
    (lambda M, R: load_robot(R), "load_robot takes a robot file's path or a packaged robot's name, got RobotParams"),
    (lambda M, R: __import__("cpr_sim.energy", fromlist=["x"]).solve_fgsp(R, [0.0, 0.0]),
     "solve_fgsp takes the reference model"),
    (lambda M, R: __import__("cpr_sim.energy", fromlist=["x"]).solve_fgsp(M, [0.0, 0.0], initial=np.zeros(2)),
     "solve_fgsp(initial=) takes a solved Equilibrium"),
    (lambda M, R: __import__("cpr_sim.energy.stability", fromlist=["x"]).analyse(M),
     "analyse() takes an Equilibrium (from solve_fgsp or solve_igsp), got CprModel"),
    (lambda M, R: __import__("cpr_sim.maps.pipeline", fromlist=["x"]).compute_map(M, (9, 9)),
     "compute_map takes a Grid"),
    (lambda M, R: __import__("cpr_sim.energy.ramp", fromlist=["x"]).run_ramp(M, ((-0.8, -2.2), (1.5, -4.7))),
     "run_ramp takes a Ramp"),
    (lambda M, R: __import__("cpr_sim.energy", fromlist=["x"]).solve_fgsp(M, [-0.7, -2.4], approach=(),
                                                                           waypoints=()),
     "solve_fgsp: give the path as approach= (waypoints= is its former name), not both"),
])
def test_api_calls_with_the_wrong_kind_of_object_say_which_in_one_line(call, text):
    R = load_robot()
    M = __import__("cpr_sim.energy", fromlist=["x"]).build_model(R, variant="planar")
    with pytest.raises(TypeError) as info:
        call(M, R)
    msg = str(info.value)
    assert "\n" not in msg and text in msg, msg
