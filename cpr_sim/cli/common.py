"""Argument helpers shared by the command modules."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..params import DEFAULT_ROBOT, RobotParams, load_robot


def add_robot_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", type=Path, default=DEFAULT_ROBOT, metavar="FILE",
                   help=f"robot parameter file (TOML); default {DEFAULT_ROBOT.name}")


def robot_from_args(args: argparse.Namespace) -> RobotParams:
    return load_robot(args.robot)
