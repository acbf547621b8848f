"""One progress display for every long phase: a tqdm bar on a terminal, a few plain lines in a log.

On a terminal (stderr is a TTY) :func:`progress_bar` is a tqdm bar with an
integer total and a steady unit. When stderr is a pipe or a file (CI, a log,
``nohup``) no carriage-return updates are written: one plain line at most
every :data:`LOG_INTERVAL_S` seconds and one at the end, e.g.
``mujoco ramp: 412/770 steps (54 %), 31 s``. ``enabled=False`` prints
nothing. The object has tqdm's ``update``, ``close``, ``n``/``refresh`` and
works as a context manager.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["progress_bar", "LOG_INTERVAL_S", "LogProgress"]

#: seconds between two progress lines when stderr is not a terminal
LOG_INTERVAL_S = 10.0


class LogProgress:
    """Progress as plain lines (for logs and pipes): at most one every ``interval_s`` seconds, one at the end."""

    def __init__(self, total: int | None, desc: str, unit: str, *, initial: int = 0, interval_s: float = LOG_INTERVAL_S,
                 file: TextIO | None = None):
        self.total = None if total is None else int(total)
        self.desc, self.unit, self.n = desc, unit, int(initial)
        self.interval_s = interval_s
        self.file = file if file is not None else sys.stderr
        self._t0 = self._last = time.monotonic()
        self._closed = False

    def _line(self) -> str:
        done = f"{self.n}/{self.total} {self.unit}" if self.total else f"{self.n} {self.unit}"
        pct = f" ({100 * self.n / self.total:.0f} %)" if self.total else ""
        return f"{self.desc}: {done}{pct}, {time.monotonic() - self._t0:.0f} s"

    def refresh(self) -> None:
        now = time.monotonic()
        if now - self._last >= self.interval_s:
            self._last = now
            print(self._line(), file=self.file, flush=True)

    def update(self, n: int = 1) -> None:
        self.n += int(n)
        self.refresh()

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            print(self._line() + " (done)" if self.total is None or self.n >= self.total else self._line(),
                  file=self.file, flush=True)

    def __enter__(self) -> "LogProgress":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class _Silent:
    n = 0

    def update(self, n: int = 1) -> None:
        self.n += int(n)

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> "_Silent":
        return self

    def __exit__(self, *exc: Any) -> None:
        pass


def progress_bar(total: int | None, desc: str, unit: str, *, enabled: bool = True, initial: int = 0,
             leave: bool = False) -> Any:
    """A progress display for ``total`` units of work (integer; None if unknown); see the module docstring."""
    if not enabled:
        return _Silent()
    total = None if total is None else int(round(total))
    if sys.stderr.isatty():
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, initial=initial, leave=leave, mininterval=0.5,
                    dynamic_ncols=True)
    return LogProgress(total, desc, unit, initial=initial)
