"""``cpr-sim export-mjcf``, ``cpr-sim render`` and ``cpr-sim mujoco-settle`` (MuJoCo backend).

MuJoCo is imported inside the handlers only. ``cpr-sim ramp --engine mujoco``
lives in ``ramp_cmds.py`` and calls :func:`cpr_sim.mujoco.run_ramp`.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..mujoco.settings import MujocoSettings
from .common import (SettingSpec, add_robot_argument, add_settings_arguments, add_settle_arguments, robot_from_args,
                     add_via_argument, settings_from_args, waypoints_from_degrees)

__all__ = ["register"]


_SETTINGS: list[SettingSpec] = [
    ("--segments-per-span", "segments_per_span", int, "N", "rod nodes between two spacers"),
    ("--timestep", "timestep_s", float, "S", "MuJoCo timestep in s"),
    ("--imperfection", "imperfection_force_n", float, "F", "out-of-plane (z) force on the EE in N"),
]


def _settings_args(p: argparse.ArgumentParser, *, export: bool = False) -> None:
    # the imperfection is a run-time force (xfrc_applied), not part of the model: export-mjcf has no flag for it
    add_settings_arguments(p, MujocoSettings, [s for s in _SETTINGS if not (export and s[1] == "imperfection_force_n")])


def _settings(args: argparse.Namespace):
    extra = {"record_interval_s": max(args.timestep_s, 0.01)} if args.timestep_s is not None else {}
    return settings_from_args(MujocoSettings, args, _SETTINGS, **extra)


def _export(args: argparse.Namespace) -> int:
    from ..io import check_writable_file
    from ..mujoco import export_mjcf

    if args.output is not None:
        check_writable_file(args.output, "-o")
    path = export_mjcf(robot_from_args(args), args.output, _settings(args))
    print(f"wrote {path}  (view: python -m mujoco.viewer --mjcf {path})")
    return 0


def _render(args: argparse.Namespace) -> int:
    from ..mujoco import render_history, render_ramp
    from ..ramps import History, Ramp

    from ..io import check_writable_file

    if args.history is not None:
        if args.from_deg is not None or args.to_deg is not None:
            raise ValueError("render: give either --history FILE (a saved run) or --from/--to (a new run), not both")
        if not Path(args.history).with_suffix(".npz").is_file():
            raise ValueError(f"render: {args.history}: no such history (.npz); save one with "
                             "`cpr-sim ramp --engine mujoco --out DIR` or `render ... --save-history FILE`")
        check_writable_file(args.output, "-o")
        res = render_history(History.load(args.history), args.output, width=args.width, height=args.height,
                             fps=args.fps, playback=args.playback, camera=args.camera)
        print(f"wrote {res.video_path} ({res.n_frames} frames from {args.history}, {res.wall_time_s:.1f} s wall)")
        return 0
    if args.from_deg is None or args.to_deg is None:
        raise ValueError("render: give --from Q1 Q2 and --to Q1 Q2 (a new run) or --history FILE (a saved run)")
    ramp = Ramp.from_degrees(args.from_deg, args.to_deg, args.rate, hold_s=args.hold, dwell_s=args.dwell)
    check_writable_file(args.output, "-o")
    res = render_ramp(robot_from_args(args), ramp, args.output, approach=waypoints_from_degrees(args.via),
                      settings=_settings(args), width=args.width, height=args.height, fps=args.fps,
                      playback=args.playback, camera=args.camera, progress=not args.quiet)
    h = res.history
    print(f"wrote {res.video_path} ({res.n_frames} frames, {res.wall_time_s:.1f} s wall)")
    for still in res.stills:
        print(f"wrote {still}")
    for ev in h.events:
        print(f"{ev.kind}: q_exp = ({ev.q_exp_deg[0]:.2f}, {ev.q_exp_deg[1]:.2f}) deg, "
              f"p_exp = ({ev.p_exp_m[0] * 1e3:.1f}, {ev.p_exp_m[1] * 1e3:.1f}, {ev.p_exp_m[2] * 1e3:.2f}) mm  "
              f"[{ev.detail}]")
    if not h.events:
        print("no event detected on this ramp")
    if args.save_history:
        print(f"wrote {h.save(args.save_history)}")
    if h.status == "failed":
        print(h.message)
        return 1
    return 0


def _settle(args: argparse.Namespace) -> int:
    from ..mujoco import settle

    st = settle(robot_from_args(args), tuple(math.radians(q) for q in args.q_deg),
                approach=waypoints_from_degrees(args.via), settings=_settings(args))
    print(json.dumps(st.to_dict(), indent=2))
    return 0 if st.converged else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("export-mjcf", help="write the generated MuJoCo model (MJCF) of the robot",
                              description="Generate the detailed MuJoCo model (every rod, spacer, clamp, the EE "
                                          "joint) from the robot file and write it as MJCF. Reset to its keyframe "
                                          "'assembly' to start at rest (motors at -90 deg). The out-of-plane "
                                          "imperfection force of the ramps is applied at run time "
                                          "(xfrc_applied) and is not in the file.")
    add_robot_argument(p)
    p.add_argument("-o", "--output", type=Path, default=None,
                   help="output file (default ./<robot>.xml in the current directory)")
    _settings_args(p, export=True)
    p.set_defaults(func=_export)

    p = subparsers.add_parser("render", help="MP4 video (off-screen, MUJOCO_GL=egl) of a MuJoCo ramp",
                              description="Simulate a motor ramp in MuJoCo and write an MP4 with the time and "
                                          "motor angles overlaid, plus PNG stills before/after a detected event; "
                                          "or, with --history FILE, render a saved MuJoCo history without "
                                          "simulating again.")
    add_robot_argument(p)
    p.add_argument("--history", type=Path, default=None, metavar="FILE",
                   help="render this saved MuJoCo history (.npz from `ramp --engine mujoco` or --save-history) "
                        "instead of simulating")
    p.add_argument("--from", dest="from_deg", type=float, nargs=2, default=None, metavar=("Q1", "Q2"),
                   help="ramp start motor angles (deg)")
    p.add_argument("--to", dest="to_deg", type=float, nargs=2, default=None, metavar=("Q1", "Q2"),
                   help="ramp end motor angles (deg)")
    p.add_argument("--rate", type=float, default=2.0, metavar="DEG_PER_S", help="ramp rate (default 2 deg/s)")
    add_via_argument(p, "--from")
    p.add_argument("--hold", type=float, default=1.0, help="settling time at the start (s)")
    p.add_argument("--dwell", type=float, default=2.0, help="time at the end (s)")
    p.add_argument("-o", "--output", type=Path, default=Path("snap.mp4"), help="MP4 file")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--fps", type=int, default=30)
    p.add_argument("--playback", type=float, default=4.0, help="video speed / real time (default 4x)")
    p.add_argument("--camera", choices=("front", "oblique"), default="front")
    p.add_argument("--save-history", type=Path, default=None, metavar="FILE",
                   help="also save the simulated ramp's history (.npz + .csv)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    _settings_args(p)
    p.set_defaults(func=_render)

    p = subparsers.add_parser("mujoco-settle", help="bring the MuJoCo model to rest at given motor angles",
                              description="Settle the MuJoCo model at motor angles (deg), reached from the "
                                          "assembly pose along the default approach path or --via; print the EE pose as JSON.")
    add_robot_argument(p)
    add_settle_arguments(p)
    _settings_args(p)
    p.set_defaults(func=_settle)
