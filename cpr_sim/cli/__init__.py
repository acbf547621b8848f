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
import logging
import os
import signal
import sys
import threading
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
    "cpr_sim.cli.convergence_cmds",
)


class CliError(Exception):
    """An error the user can fix: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``cpr-sim CMD: error: ... (see cpr-sim CMD --help)``, exit status 2."""

    def error(self, message: str):  # noqa: D102 - argparse API
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="cpr-sim",
        description=(
            "Continuum parallel robots: energy-based reference model (statics, stability, singularities), "
            "generated MuJoCo and Exudyn models, quasi-static motor ramps, and cross-model validation. "
            "Motor angles are given and shown in degrees, lengths in metres unless a flag says otherwise. "
            "The default robot is the packaged rfrfr_prototype, whose reference model the detailed engines "
            "confirm; --robot rfrfr_paper_eq15 is the paper's literal Eq. 15 (its Figs. 6, 7, 15), --robot FILE "
            "your own. Every engine reaches a configuration from the hanging pose (-90, -90) deg along the same "
            "default path (--via to change it). Outputs go to the current directory unless -o/--out says "
            "otherwise."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


class _Terminated(KeyboardInterrupt):
    """SIGTERM, delivered as an interrupt so that every long command stops the same way."""


def _on_sigterm(signum, frame) -> None:  # noqa: ARG001 - signal handler signature
    raise _Terminated()


class _OneLine(logging.Handler):
    """Library notes (``cpr_sim`` logger, warnings and above) as one line each on stderr."""

    def __init__(self, command: str) -> None:
        super().__init__(logging.WARNING)
        self.command = command

    def emit(self, record: logging.LogRecord) -> None:
        print(f"cpr-sim {self.command}: note: {record.getMessage()}", file=sys.stderr)


def _os_message(exc: OSError) -> str:
    """One line for an OS error: our own messages as they are, the system's with the file named."""
    if exc.strerror and exc.filename:
        what = f"{exc.filename}: {exc.strerror}"
        if exc.filename2:
            what += f" ({exc.filename2})"
        return what + "; check the path and its permissions"
    return str(exc) or type(exc).__name__


def _parse_negative(argv: list[str]) -> list[str]:
    """Protect negative numbers in exponent form (``-1e6``): argparse takes only ``-1``/``-1.5`` for numbers."""
    out = []
    for a in argv:
        if a.startswith("-") and len(a) > 1 and a[1] != "-" and _looks_numeric(a):
            out.append(" " + a)    # a leading space: argparse sees a value; float() strips it
        else:
            out.append(a)
    return out


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``cpr-sim`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Errors the user can fix (bad parameters or arguments, unreadable or
    foreign result files, OS errors such as an unwritable ``--out``, an
    unreachable Dask scheduler) print one line to stderr and return 2.
    Ctrl-C (SIGINT) and SIGTERM stop the command, keep the results saved so
    far and return 130 / 143.
    """
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(_parse_negative(argv))
    except SystemExit as exc:      # --help (0) or a usage error (2, one line printed)
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from ..params import ParameterError
    from ..parallel import WorkerDied

    old_term = None
    if threading.current_thread() is threading.main_thread():
        old_term = signal.signal(signal.SIGTERM, _on_sigterm)
    logger = logging.getLogger("cpr_sim")
    handler = _OneLine(args.command)
    logger.addHandler(handler)
    try:
        return int(args.func(args) or 0)
    except (CliError, ParameterError, ValueError, FileNotFoundError, WorkerDied) as exc:
        # ValueError covers the library's validation errors (RampError, ResultFileError, ...):
        # they carry a message that says what is wrong and what to do.
        print(f"cpr-sim {args.command}: error: {_first_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError as exc:
        if _stdout_closed():        # the reader of the output went away (`cpr-sim ... | head`): stop quietly
            return 141
        print(f"cpr-sim {args.command}: error: {_first_line(_os_message(exc))}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"cpr-sim {args.command}: error: {_first_line(_os_message(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _stopped(args, exc)
    except SystemError as exc:
        # a signal that arrived inside a compiled kernel's call back into Python: numba wraps the interrupt
        stop = _interrupt_in(exc)
        if stop is None:
            raise
        return _stopped(args, stop)
    finally:
        logger.removeHandler(handler)
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


def _stdout_closed() -> bool:
    """Is standard output a pipe nobody reads any more (poll says POLLERR)? Then it is pointed at /dev/null, so
    that the interpreter's own flush at exit does not fail again."""
    try:
        import select

        fd = sys.stdout.fileno()
        poll = select.poll()
        poll.register(fd, select.POLLOUT)
        if not any(ev & select.POLLERR for _, ev in poll.poll(0)):
            return False
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        return True
    except (AttributeError, OSError, ValueError):   # no poll (Windows), no file descriptor (captured output)
        return False


def _interrupt_in(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt (Ctrl-C or SIGTERM) that ``exc`` was raised from, if any (its cause or context chain)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _stopped(args: argparse.Namespace, exc: KeyboardInterrupt) -> int:
    """One line for a command stopped by Ctrl-C (130) or SIGTERM (143)."""
    what = "terminated" if isinstance(exc, _Terminated) else "interrupted"
    if getattr(args, "out", None) is not None:         # the commands that write results as they go
        what += "; results saved so far are kept (rerun the same command to resume)"
    print(f"cpr-sim {args.command}: {what}", file=sys.stderr)
    return 143 if isinstance(exc, _Terminated) else 130


def _first_line(exc: object) -> str:
    text = str(exc).strip() or type(exc).__name__
    return " ".join(text.split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
