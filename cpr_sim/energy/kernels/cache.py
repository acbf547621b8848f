"""Where the compiled numba kernels are cached, and keeping that cache consistent.

**Location.** The kernels are compiled once per installation and Python
version and cached on disk, outside the package tree (which may be read only,
and which library code must not write into): in ``$CPR_SIM_CACHE_DIR`` if set,
otherwise in the user cache directory (``$XDG_CACHE_HOME/cpr_sim/numba`` or
``~/.cache/cpr_sim/numba``; ``%LOCALAPPDATA%\\cpr_sim\\numba`` on Windows,
``~/Library/Caches/cpr_sim/numba`` on macOS). numba keeps one sub-directory
per source directory there, so checkouts and installs do not share entries. A
``NUMBA_CACHE_DIR`` set by the user wins. The directory is chosen only while
the kernel modules are imported (:func:`kernel_cache_dir`), so other numba
code in the same process keeps numba's own default.

**Consistency.** numba's ``cache=True`` keys a compiled function on its own
source file only. ``assembly``, ``newton`` and ``node`` compile the rod
kernels (``planar``, ``spatial``) and each other into themselves, so
after an edit of a rod kernel their cached machine code would silently keep
the old one. :func:`invalidate_if_changed` stores a hash of all kernel
sources beside the cache and deletes the dependent cache entries when it
changes. It runs at import, before any cached function is loaded.

**Notice.** The first time a kernel of this package misses the cache and
numba starts compiling it (numba's ``numba:compile`` event, which a cache
hit never raises), one line goes to stderr: the kernels compile for about a
minute on two cores. ``./scripts/setup.sh`` compiles them up front
(:func:`main`).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from collections.abc import Iterator
from pathlib import Path

__all__ = ["cache_root", "module_cache_dir", "kernel_cache_dir", "invalidate_if_changed", "is_warm",
           "notice_if_cold", "install_compile_notice", "compile_kernels", "main"]

_HERE = Path(__file__).resolve().parent
_SOURCES = (_HERE.parent / "basis.py", _HERE / "planar.py", _HERE / "spatial.py", _HERE / "assembly.py",
            _HERE / "newton.py", _HERE / "stability.py", _HERE / "node.py")
_DEPENDENT = ("assembly", "newton", "node")
#: Kernel modules with cached functions; every one must have an index for the cache to be warm.
_CACHED = ("planar", "spatial", "assembly", "newton", "stability", "node", "flood")
_NOTICED = False


def cache_root() -> Path:
    """The directory numba caches the kernels under (see the module docstring)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    if os.environ.get("CPR_SIM_CACHE_DIR"):
        return Path(os.environ["CPR_SIM_CACHE_DIR"])
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA", Path.home() / "AppData" / "Local"))
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "cpr_sim" / "numba"


def module_cache_dir() -> Path:
    """Where numba writes the entries of this directory's kernels (its UserProvidedCacheLocator rule)."""
    from numba.core.caching import UserProvidedCacheLocator

    return cache_root() / UserProvidedCacheLocator.get_suitable_cache_subpath(str(_HERE / "planar.py"))


@contextlib.contextmanager
def kernel_cache_dir() -> Iterator[Path]:
    """While active, numba functions decorated with ``cache=True`` cache under :func:`cache_root`.

    Falls back to numba's default (the source tree's ``__pycache__``, else
    numba's user-wide directory) if the directory cannot be created.
    """
    from numba.core import config

    root = cache_root()
    try:
        root.mkdir(parents=True, exist_ok=True)
        usable = os.access(root, os.W_OK)
    except OSError:
        usable = False
    old = config.CACHE_DIR
    if usable:
        config.CACHE_DIR = str(root)
    try:
        yield root
    finally:
        config.CACHE_DIR = old


def _digest() -> str:
    h = hashlib.sha256()
    for p in _SOURCES:
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


def invalidate_if_changed() -> None:
    """Delete the dependent kernels' cache entries if any kernel source changed since they were cached."""
    cache = module_cache_dir()
    digest = _digest()
    stamp = cache / "kernels.sha256"
    try:
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return
        if cache.is_dir():
            for mod in _DEPENDENT:
                for f in list(cache.glob(f"{mod}.*.nbi")) + list(cache.glob(f"{mod}.*.nbc")):
                    f.unlink(missing_ok=True)
        cache.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest + "\n")
    except OSError:  # an unwritable cache: numba then cannot cache either (it compiles in memory)
        pass


def is_warm() -> bool:
    """True if every kernel module has cache entries and the sources match the stamp."""
    cache = module_cache_dir()
    stamp = cache / "kernels.sha256"
    if not stamp.is_file() or stamp.read_text().strip() != _digest():
        return False
    return all(any(cache.glob(f"{mod}.*.nbi")) for mod in _CACHED)


def notice_if_cold(*, force: bool = False) -> None:
    """Print one line to stderr (once per process) if the kernels are about to be compiled."""
    global _NOTICED
    if _NOTICED or (not force and is_warm()):
        return
    _NOTICED = True
    print(f"cpr_sim: compiling numerical kernels (once, about a minute; cached in {cache_root()})",
          file=sys.stderr, flush=True)


def install_compile_notice() -> None:
    """Print the notice (once) when numba starts compiling a kernel of this package (a cache miss)."""
    from numba.core import event

    class _Notice(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            disp = (ev.data or {}).get("dispatcher")
            if getattr(getattr(disp, "py_func", None), "__module__", "").startswith("cpr_sim."):
                notice_if_cold(force=True)

        def on_end(self, ev: event.Event) -> None:
            pass

    global _LISTENER
    if _LISTENER is None:
        _LISTENER = _Notice()
        event.register("numba:compile", _LISTENER)


_LISTENER = None


def compile_kernels() -> None:
    """Compile (or load) every cached kernel: the planar and spatial statics, stability and flood measures, the
    flood's predictions and task comparison."""
    import numpy as np

    from ...params import load_robot
    from .. import build_model, solve_fgsp
    from ..stability import analyse, measures
    from .flood import compile_flood_kernels

    robot = load_robot()
    for variant in ("planar", "spatial"):
        model = build_model(robot, variant=variant)
        eq = solve_fgsp(model, np.radians([-40.0, -140.0]))
        analyse(eq)
        measures(eq)
    compile_flood_kernels()


def main() -> None:
    """What ``scripts/setup.sh`` runs: compile the kernels once, saying so, or report the warm cache."""
    import time

    if is_warm():
        print(f"setup: numerical kernels already compiled (cached in {cache_root()})", file=sys.stderr)
        return
    notice_if_cold(force=True)   # "compiling numerical kernels (once, about a minute; ...)", unless import said it
    t0 = time.perf_counter()
    compile_kernels()
    print(f"setup: numerical kernels compiled in {time.perf_counter() - t0:.0f} s (cached in {cache_root()})",
          file=sys.stderr)
