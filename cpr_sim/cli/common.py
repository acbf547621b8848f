"""Argument helpers shared by the command modules."""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..params import DEFAULT_ROBOT_NAME, RobotParams, load_robot


def add_robot_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default=None, metavar="FILE",
                   help=f"robot parameter file (TOML) or the name of a packaged robot; default the packaged "
                        f"{DEFAULT_ROBOT_NAME}")


def add_figure_format_argument(p: argparse.ArgumentParser) -> None:
    """``--figure-format FMT [FMT ...]``: also write every figure of the command as SVG and/or PDF beside its PNG."""
    from ..plots import FIGURE_FORMATS   # no matplotlib import: --help stays fast

    p.add_argument("--figure-format", dest="figure_formats", nargs="+", choices=FIGURE_FORMATS, default=[],
                   metavar="FMT", help="also write each figure in these formats beside the PNG, same name: "
                                       f"{', '.join(FIGURE_FORMATS)} (e.g. --figure-format svg pdf)")


def robot_from_args(args: argparse.Namespace) -> RobotParams:
    return load_robot(args.robot)


VIA_HELP = ("the path from the assembly pose (-90, -90) deg to {target}: waypoints Q1 Q2 [Q1 Q2 ...] in "
            "degrees, or 'straight' for the straight segment; default the path every engine and the validation "
            "take, through (sigma, delta) = (-90, +-40) and (sigma_target, +-40) deg (sigma = (Q1 + Q2)/2, "
            "delta = (Q1 - Q2)/2, the sign of the target's delta)")


def add_via_argument(p: argparse.ArgumentParser, target: str = "the target") -> None:
    """``--via``: the approach path from the assembly pose (see :func:`approach_from_args`)."""
    p.add_argument("--via", nargs="+", default=None, metavar="DEG", help=VIA_HELP.format(target=target))


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with each option's default appended once: not where its text already says its default, not for
    flags and options without one (None)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if ("default" in text or not action.option_strings or action.default in (None, False, argparse.SUPPRESS)
                or isinstance(action, argparse._HelpAction)):
            return text
        return text + " (default: %(default)s)"


def motor_angles_rad(values: Sequence[float], option: str) -> tuple[float, ...]:
    """The motor angles (degrees) given with ``option`` in radians, or a one-line ValueError: finite, within
    ±1 turn (:data:`~cpr_sim.energy.statics.MOTOR_RANGE_DEG`; beyond it no engine can get there)."""
    from ..paths import MOTOR_RANGE_DEG

    deg = [float(v) for v in values]
    if not all(math.isfinite(v) for v in deg):
        raise ValueError(f"{option} must be finite motor angles in degrees, got {' '.join(map(str, values))}")
    if max(abs(v) for v in deg) > MOTOR_RANGE_DEG:
        raise ValueError(f"{option} must lie within ±{MOTOR_RANGE_DEG:g} deg (one turn of the motors), got "
                         f"{' '.join(f'{v:g}' for v in deg)}")
    return tuple(math.radians(v) for v in deg)


def waypoints_from_degrees(values: Sequence[str | float] | None) -> list[tuple[float, float]] | None:
    """``--via`` values -> waypoints in radians: None (not given: the default approach), ``[]`` for
    ``straight``, else pairs of motor angles in degrees."""
    if not values:
        return None
    if len(values) == 1 and str(values[0]).lower() == "straight":
        return []
    try:
        deg = [float(v) for v in values]
    except ValueError:
        raise ValueError(f"--via takes pairs of motor angles in degrees (--via Q1 Q2 [Q1 Q2 ...]) or 'straight', "
                         f"got {' '.join(map(str, values))}") from None
    if len(deg) % 2 or not all(math.isfinite(v) for v in deg):
        raise ValueError("--via takes pairs of finite motor angles in degrees: --via Q1 Q2 [Q1 Q2 ...] "
                         "(or 'straight')")
    rad = motor_angles_rad(deg, "--via")
    return [(rad[i], rad[i + 1]) for i in range(0, len(rad), 2)]


# (flag, settings field, type, metavar, help): one command-line option per engine setting; the default
# shown in --help is the settings dataclass's own (the settings modules import no engine).
SettingSpec = tuple[str, str, type, str, str]


def add_settings_arguments(p: argparse.ArgumentParser, cls: type, spec: Sequence[SettingSpec]) -> None:
    """Options for fields of the engine settings dataclass ``cls``; each help text ends with the field's default."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    for flag, name, typ, metavar, text in spec:
        p.add_argument(flag, dest=name, type=typ, default=None, metavar=metavar,
                       help=f"{text} (default {defaults[name]:g})")


def settings_from_args(cls: type, args: argparse.Namespace, spec: Sequence[SettingSpec], **extra: Any):
    """``cls`` with the fields given on the command line (others at their defaults) and ``extra``."""
    kw = {name: getattr(args, name) for _, name, *_ in spec if getattr(args, name, None) is not None}
    try:
        return cls(**{**kw, **extra})
    except ValueError as exc:       # "MujocoSettings.segments_per_span = 0: ..." -> "--segments-per-span 0: ..."
        text = str(exc)
        for flag, name, *_ in spec:
            prefix = f"{cls.__name__}.{name} = "
            if text.startswith(prefix) and name in kw:
                raise ValueError(f"{flag} {text[len(prefix):]}") from None
        raise


def add_settle_arguments(p: argparse.ArgumentParser) -> None:
    """The motor angles to settle at and the approach waypoints, in degrees (``*-settle`` commands)."""
    # a tuple metavar on a positional breaks --help in Python 3.11 (argparse), hence "Q"
    p.add_argument("q_deg", type=float, nargs=2, metavar="Q", help="the two motor angles Q1 Q2 (deg)")
    add_via_argument(p, "Q1 Q2")
