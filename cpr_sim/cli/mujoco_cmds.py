"""``cpr-sim export-mjcf``, ``cpr-sim render`` and ``cpr-sim mujoco-settle`` (MuJoCo backend).

MuJoCo is imported inside the handlers only. ``cpr-sim ramp --engine mujoco``
lives in ``ramp_cmds.py`` and calls :func:`cpr_sim.mujoco.run_ramp`. ``render --history``
also draws other engines' saved histories (:func:`cpr_sim.video.render_history`, no MuJoCo).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..mujoco.settings import MujocoSettings
from .common import (HelpFormatter, SettingSpec, add_robot_argument, add_settings_arguments, add_settle_arguments,
                     add_via_argument, motor_angles_rad, robot_from_args, settings_from_args, waypoints_from_degrees)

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


def _history_robot(h, args: argparse.Namespace):
    """The robot whose predicted curves a composite of history ``h`` shows: --robot, else the one the history
    records (MuJoCo: its parameters; Exudyn: its file or name), else the default robot."""
    from ..params import load_robot, robot_from_dict

    md = h.metadata
    if args.robot is not None:
        return robot_from_args(args)
    if isinstance(md.get("robot"), dict) and "robot_sources" in md:
        return robot_from_dict({**md["robot"], "sources": md["robot_sources"]}, label=md.get("robot_origin", "history"))
    if isinstance(md.get("robot"), str):
        try:
            return load_robot(md["robot"])
        except (OSError, ValueError):
            pass
    return robot_from_args(args)


def _curves(robot, ramp_sigmas, args: argparse.Namespace):
    import time

    from ..video import predicted_curves

    t0 = time.perf_counter()
    curves = predicted_curves(robot, step_deg=args.curve_step, extra_sigmas_deg=ramp_sigmas, progress=not args.quiet)
    print(f"predicted curves: reference model (spatial) of {robot.name}, sigma every {args.curve_step:g} deg, "
          f"traced in {time.perf_counter() - t0:.1f} s")
    return curves


def _report_video(res, source: str) -> None:
    print(f"wrote {res.video_path} ({res.n_frames} frames{source}, {res.wall_time_s:.1f} s wall)")
    for w in res.windows:
        print(f"  {w.label}: t = {w.start_s:.2f} .. {w.end_s:.2f} s at {w.playback:g}x real time")
    for st in res.stills:
        print(f"wrote {st.path}  ({st.caption})")


def _render(args: argparse.Namespace) -> int:
    from ..io import check_writable_file
    from ..paths import q_to_sd
    from ..ramps import History, Ramp
    from ..video import VideoOptions

    if not args.event_seconds >= 0:
        raise ValueError(f"render: --event-seconds must be >= 0 (0: no slow motion), got {args.event_seconds:g}")
    if not args.curve_step > 0:
        raise ValueError(f"render: --curve-step must be > 0 deg, got {args.curve_step:g}")
    opt = VideoOptions(width=args.width, height=args.height, fps=args.fps, playback=args.playback,
                       event_video_s=args.event_seconds, views=tuple(args.views), stills=not args.no_stills,
                       composite=args.composite)
    if args.history is not None:
        if args.from_deg is not None or args.to_deg is not None:
            raise ValueError("render: give either --history FILE (a saved run) or --from/--to (a new run), not both")
        if not Path(args.history).with_suffix(".npz").is_file():
            raise ValueError(f"render: {args.history}: no such history (.npz); save one with "
                             "`cpr-sim ramp --engine ENGINE --out DIR` or `render ... --save-history FILE`")
        check_writable_file(args.output, "-o")
        h = History.load(args.history)
        curves = None
        if args.composite:
            ends = [h.ramp.to_dict()[k] for k in ("start_deg", "end_deg")] if h.ramp is not None else []
            curves = _curves(_history_robot(h, args), [q_to_sd(*q)[0] for q in ends], args)
        if h.engine == "mujoco" and "engine_state" in h.columns and not args.lines:
            from ..mujoco import render_history

            res = render_history(h, args.output, opt, curves)
        else:
            from ..video import render_history

            res = render_history(h, args.output, opt, curves)
        _report_video(res, f" from {args.history}")
        return 0
    if args.from_deg is None or args.to_deg is None:
        raise ValueError("render: give --from Q1 Q2 and --to Q1 Q2 (a new run) or --history FILE (a saved run)")
    if args.lines:
        raise ValueError("render: --lines draws a saved history (--history FILE); a new run renders with MuJoCo")
    from ..mujoco import render_ramp

    ramp = Ramp.from_degrees(args.from_deg, args.to_deg, args.rate, hold_s=args.hold, dwell_s=args.dwell)
    check_writable_file(args.output, "-o")
    robot = robot_from_args(args)
    curves = _curves(robot, [q_to_sd(*args.from_deg)[0], q_to_sd(*args.to_deg)[0]], args) if args.composite else None
    res = render_ramp(robot, ramp, args.output, approach=waypoints_from_degrees(args.via), settings=_settings(args),
                      options=opt, curves=curves, progress=not args.quiet)
    h = res.history
    _report_video(res, "")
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

    st = settle(robot_from_args(args), motor_angles_rad(args.q_deg, "Q1 Q2"),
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

    p = subparsers.add_parser("render", help="MP4 video of a ramp (MuJoCo, off-screen), or of any engine's saved "
                                             "history",
                              description="Simulate a motor ramp in MuJoCo (--from/--to) and write an MP4: a front "
                                          "and a side view side by side, each framed to the robot over the whole "
                                          "ramp, under a band with the time, motor angles and EE; around each "
                                          "detected event (T2a snap, TL buckling, limit point, bifurcation) the "
                                          "video slows down and a banner names the event and the rate; PNG "
                                          "stills before the event, at the EE's fastest motion and after it. "
                                          "With --history FILE, render a saved history without simulating: a "
                                          "MuJoCo history with MuJoCo, any other engine's (ramp --engine "
                                          "exudyn|reference --out DIR) drawn from its rod centre-lines. "
                                          "--composite adds the joint-space map with the reference model's "
                                          "predicted T2a/TL curves and the moving operating point, over the "
                                          "lowest stability eigenvalue (or the EE's out-of-plane displacement "
                                          "where the engine has none) against the motor angle.",
                              formatter_class=HelpFormatter)
    add_robot_argument(p)
    p.add_argument("--history", type=Path, default=None, metavar="FILE",
                   help="render this saved history (.npz from `ramp --engine ENGINE --out DIR` or --save-history) "
                        "instead of simulating")
    p.add_argument("--from", dest="from_deg", type=float, nargs=2, default=None, metavar=("Q1", "Q2"),
                   help="ramp start motor angles (deg)")
    p.add_argument("--to", dest="to_deg", type=float, nargs=2, default=None, metavar=("Q1", "Q2"),
                   help="ramp end motor angles (deg)")
    p.add_argument("--rate", type=float, default=2.0, metavar="DEG_PER_S", help="ramp rate")
    add_via_argument(p, "--from")
    p.add_argument("--hold", type=float, default=1.0, help="settling time at the start (s)")
    p.add_argument("--dwell", type=float, default=2.0, help="time at the end (s)")
    p.add_argument("-o", "--output", type=Path, default=Path("snap.mp4"), help="MP4 file (stills beside it)")
    p.add_argument("--composite", action="store_true",
                   help="add the joint-space map (predicted T2a/TL, operating point) and the stability trace")
    p.add_argument("--views", nargs="+", choices=("front", "side", "oblique"), default=["front", "side"],
                   metavar="VIEW", help="views side by side: front (motion plane), side (out-of-plane axis to "
                                        "the right), oblique")
    p.add_argument("--width", type=int, default=None,
                   help="frame width in pixels (default 960, 1440 with --composite; rounded down to a multiple of 8)")
    p.add_argument("--height", type=int, default=540, help="frame height in pixels")
    p.add_argument("--fps", type=int, default=30, help="frames per second of the MP4")
    p.add_argument("--playback", type=float, default=4.0, help="video speed / real time away from events")
    p.add_argument("--event-seconds", type=float, default=6.0, metavar="S",
                   help="video seconds each event window takes (slow motion); 0: no slow motion")
    p.add_argument("--curve-step", type=float, default=10.0, metavar="DEG",
                   help="--composite: sigma spacing of the predicted curves the reference model traces")
    p.add_argument("--lines", action="store_true",
                   help="--history: draw the rods' centre-lines (no OpenGL) even for a MuJoCo history")
    p.add_argument("--no-stills", action="store_true", help="no PNG stills")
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
