"""Argument helpers shared by the command modules."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

from ..params import DEFAULT_ROBOT, RobotParams, load_robot


def add_robot_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", type=Path, default=DEFAULT_ROBOT, metavar="FILE",
                   help=f"robot parameter file (TOML); default {DEFAULT_ROBOT.name}")


def robot_from_args(args: argparse.Namespace) -> RobotParams:
    return load_robot(args.robot)


def waypoints_from_degrees(values: Sequence[float] | None) -> list[tuple[float, float]] | None:
    """``--via Q1 Q2 [Q1 Q2 ...]`` (degrees) -> motor-angle waypoints in radians, or None."""
    if not values:
        return None
    if len(values) % 2:
        raise ValueError("--via takes pairs of motor angles in degrees: --via Q1 Q2 [Q1 Q2 ...]")
    return [(math.radians(values[i]), math.radians(values[i + 1])) for i in range(0, len(values), 2)]
