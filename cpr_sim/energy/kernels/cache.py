"""Keep numba's on-disk cache consistent across kernels that call each other.

numba's ``cache=True`` keys a compiled function on its own source file only.
``assembly`` and ``newton`` compile the rod kernels
(``planar``, ``spatial``) into themselves, so after an
edit of a rod kernel their cached machine code would silently keep the old
one. :func:`invalidate_if_changed` stores a hash of all kernel sources beside
the cache and deletes the dependent cache entries when it changes. It runs
at import, before any cached function is loaded.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_SOURCES = (_HERE.parent / "basis.py", _HERE / "planar.py", _HERE / "spatial.py", _HERE / "assembly.py",
            _HERE / "newton.py")
_DEPENDENT = ("assembly", "newton")


def invalidate_if_changed() -> None:
    cache = _HERE / "__pycache__"
    h = hashlib.sha256()
    for p in _SOURCES:
        if p.is_file():
            h.update(p.read_bytes())
    digest = h.hexdigest()
    stamp = cache / "kernels.sha256"
    try:
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return
        if cache.is_dir():
            for mod in _DEPENDENT:
                for f in list(cache.glob(f"{mod}.*.nbi")) + list(cache.glob(f"{mod}.*.nbc")):
                    f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest + "\n")
    except OSError:  # a read-only install: numba then cannot cache either
        pass
