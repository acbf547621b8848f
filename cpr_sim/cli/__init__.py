"""``cpr-sim``: the command-line interface.

The CLI is thin: every command parses its arguments and calls an importable
function. Each concern registers its commands from its own module
(``cpr_sim/cli/<concern>_cmds.py`` with ``register(subparsers)``), which
imports heavy libraries (MuJoCo, Exudyn) only inside the command handlers,
so ``cpr-sim --help`` stays fast. ``main(argv)`` is testable and returns the
exit code; errors a user can fix print one line to stderr and exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["main", "build_parser", "CliError"]

# Modules that contribute commands, in --help order.
_COMMAND_MODULES = (
    "cpr_sim.cli.energy_cmds",
    "cpr_sim.cli.calibrate_cmds",
    "cpr_sim.cli.maps_cmds",
    "cpr_sim.cli.mujoco_cmds",
    "cpr_sim.cli.exudyn_cmds",
    "cpr_sim.cli.ramp_cmds",
    "cpr_sim.cli.validate_cmds",
)


class CliError(Exception):
    """An error the user can fix: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cpr-sim",
        description=(
            "Continuum parallel robots: energy-based reference model (statics, stability, singularities), "
            "generated MuJoCo and Exudyn models, quasi-static motor ramps, and cross-model validation. "
            "Motor angles are given and shown in degrees, lengths in metres unless a flag says otherwise. "
            "The default robot is the packaged rfrfr_prototype (--robot FILE for your own); outputs go to the "
            "current directory unless -o/--out says otherwise."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``cpr-sim`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from ..params import ParameterError

    try:
        return int(args.func(args) or 0)
    except (CliError, ParameterError, ValueError, FileNotFoundError) as exc:
        # ValueError covers the library's validation errors (RampError, ...):
        # they carry a message that says what is wrong and what to do.
        print(f"cpr-sim {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cpr-sim {args.command}: interrupted; results saved so far are kept", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
