"""Result files, once: an atomic writer, the JSON encoder, library versions and input fingerprints.

Every file cpr_sim writes as a result (JSON, npz, CSV, text) goes through
:func:`atomic_write`: the data is written to a temporary file in the target
folder and renamed over the target, so a run killed mid-write leaves the
previous file (or none), never half a file. Files get the usual permissions
(``0666`` minus the umask), not the ``0600`` of a bare temporary file.

Readers (:func:`read_json`, :func:`load_npz`) turn an empty, truncated or
foreign file into a :class:`ResultFileError` that names the file.

**Fingerprints.** A cached or resumable result (flood checkpoint, sweep
member, validation task, reference curves) records :func:`fingerprint` of
what made it: the robot parameters' *content* (not the file name), the
grid, the model variant, the number of modes, engine settings, the case and
the package version. It is reused only when the fingerprint matches. When
it does not, the commands *refuse* ("DIR holds results of another robot;
use another --out or --force") rather than silently recompute: an output
folder is often the only copy of an hour of computation, and ``--force``
says explicitly that it may be replaced. Unreadable or partial files
(detected by :func:`read_json` / :func:`load_npz`) are different: they hold
nothing worth keeping and are recomputed.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import platform
import tempfile
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ResultFileError", "StaleResultError", "atomic_write", "write_json", "write_text", "write_npz",
           "read_json", "load_npz", "json_default", "versions", "fingerprint", "check_fingerprint",
           "fingerprint_differences", "check_writable_dir", "check_writable_file", "remove_temporaries"]


class ResultFileError(ValueError):
    """A result file that cannot be used (empty, truncated, not cpr_sim's); the message names the file."""


class StaleResultError(ResultFileError):
    """A folder holds results made from other inputs (a fingerprint mismatch)."""


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


_FILE_MODE = 0o666 & ~_umask()


def atomic_write(path: str | Path, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` and rename the temporary file over ``path`` (same folder, so atomic).

    The parent folder is created. On any error the temporary file is removed
    and ``path`` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def remove_temporaries(folder: str | Path) -> int:
    """Delete the temporary files :func:`atomic_write` left in ``folder`` (and one level below) when its process was
    killed mid-write; returns how many. Call it at the start of a run, not while another run writes there."""
    import re

    pattern = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp$")      # mkstemp(prefix=".NAME.", suffix=".tmp")
    n = 0
    folder = Path(folder)
    for p in list(folder.glob(".*.tmp")) + list(folder.glob("*/.*.tmp")):
        if p.is_file() and pattern.match(p.name):
            p.unlink()
            n += 1
    return n


def json_default(o: Any) -> Any:
    """The one JSON encoder hook: numpy scalars and arrays, paths; anything else is an error."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    if isinstance(o, (set, frozenset, tuple)):
        return list(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def dumps(data: Any, *, indent: int | None = 2) -> str:
    """``json.dumps`` with :func:`json_default`."""
    return json.dumps(data, indent=indent, default=json_default)


def write_json(path: str | Path, data: Any) -> Path:
    """Atomic JSON write (indented, newline at the end)."""
    text = dumps(data) + "\n"

    def w(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)
    return atomic_write(path, w)


def write_text(path: str | Path, text: str) -> Path:
    """Atomic text write."""
    def w(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)
    return atomic_write(path, w)


def write_npz(path: str | Path, *, compressed: bool = True, **arrays: Any) -> Path:
    """Atomic ``numpy.savez[_compressed]`` of ``arrays`` to exactly ``path``."""
    save = np.savez_compressed if compressed else np.savez

    def w(tmp: str) -> None:
        with open(tmp, "wb") as f:
            save(f, **arrays)
    return atomic_write(path, w)


def read_json(path: str | Path, *, expect: type | None = None) -> Any:
    """Read a JSON file; an empty, truncated or non-JSON file raises :class:`ResultFileError` naming it.

    ``expect``: the type the top level must have (e.g. ``dict``).
    """
    path = Path(path)
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise ResultFileError(f"{path}: not a text file (binary content); delete it or rerun to recompute") from None
    if not text.strip():
        raise ResultFileError(f"{path}: empty file (an interrupted write?); delete it or rerun to recompute")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultFileError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}; truncated?); "
                              "delete it or rerun to recompute") from None
    if expect is not None and not isinstance(data, expect):
        raise ResultFileError(f"{path}: expected a JSON {expect.__name__}, found {type(data).__name__}")
    return data


def load_npz(path: str | Path, *, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """All arrays of an npz file (no pickles); a corrupt or foreign file raises :class:`ResultFileError`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as d:
            if not hasattr(d, "files"):
                raise ResultFileError(f"{path}: not an npz archive (a single .npy array)")
            out = {k: d[k] for k in d.files}
    except ResultFileError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        if isinstance(exc, (FileNotFoundError, PermissionError, IsADirectoryError)):
            raise
        what = "empty" if path.is_file() and path.stat().st_size == 0 else "corrupt or truncated"
        raise ResultFileError(f"{path}: {what} npz file ({type(exc).__name__}); delete it or rerun to "
                              "recompute") from None
    missing = [k for k in required if k not in out]
    if missing:
        raise ResultFileError(f"{path}: not a cpr_sim file of this kind (missing array(s) {', '.join(missing)})")
    return out


_VERSION_MODULES = ("numpy", "scipy", "numba", "mujoco", "exudyn", "matplotlib", "dask", "distributed")


def versions(modules: tuple[str, ...] = _VERSION_MODULES) -> dict[str, str]:
    """Python, platform, cpr_sim and library versions (a library that fails to import is recorded as such)."""
    from . import __version__

    out = {"cpr_sim": __version__, "python": platform.python_version(), "platform": platform.platform()}
    for mod in modules:
        try:
            out[mod] = __import__(mod).__version__
        except Exception as exc:  # noqa: BLE001 - recorded, not fatal
            out[mod] = f"unavailable ({type(exc).__name__})"
    return out


def _canonical(value: Any) -> Any:
    """JSON-friendly canonical form: floats rounded to 12 significant digits, arrays as lists."""
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_canonical(v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if not math.isfinite(value) else float(f"{value:.12g}")
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "__dataclass_fields__"):
        import dataclasses

        return _canonical({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    return value


def _digest(value: Any) -> str:
    return hashlib.sha256(json.dumps(_canonical(value), sort_keys=True).encode()).hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def source_digest() -> str:
    """Digest of the package's own code (every ``.py`` file of ``cpr_sim``, by relative path and content).

    Part of every result's fingerprint, so that a result computed by other code — another release, an
    edited checkout — is never taken for one of this code: a cache folder of results of other code is
    refused (or recomputed with ``--force``) instead of silently mixed with new results.
    """
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def fingerprint(*, robot: Any = None, grid: Any = None, variant: str | None = None, modes: int | None = None,
                settings: Any = None, case: Any = None, code: bool = True, labels_of: Mapping[str, str] | None = None,
                **extra: Any) -> dict[str, Any]:
    """The fingerprint of a result's inputs: ``{"parts": {name: digest}, "digest": ..., "labels": {...}}``.

    ``robot``: a :class:`~cpr_sim.params.RobotParams` (its parameter values,
    not its path), ``grid``: a :class:`~cpr_sim.maps.flood.Grid` or any
    JSON-able description, ``settings``: a dataclass or mapping, ``case``: a
    mapping; ``extra``: further named inputs (seed, n_b, ...), ``labels_of`` their readable labels (default
    ``name = value``). The package
    version and the digest of its code (:func:`source_digest`) are part of it
    unless ``code`` is False (for a fingerprint of the inputs alone, e.g. the
    one a packaged study is matched by). ``labels`` keeps a readable
    description of each part for messages.
    """
    from . import __version__

    parts: dict[str, Any] = {}
    labels: dict[str, str] = {}
    if code:
        parts["cpr_sim"] = f"{__version__}+{source_digest()}"
        labels["cpr_sim"] = f"cpr_sim {__version__} (code {source_digest()})"
    if robot is not None:
        d = robot.as_dict()
        parts["robot"] = d
        labels["robot"] = (f"{getattr(robot, 'path', '?')} (n_b = {robot.chains.connecting_constraints}, "
                           f"torsion {robot.chains.torsion_reading})")
    if grid is not None:
        if hasattr(grid, "axis0"):
            g = {"space": grid.space, "shape": list(grid.shape), "lower": [grid.axis0[0], grid.axis1[0]],
                 "upper": [grid.axis0[-1], grid.axis1[-1]]}
            labels["grid"] = f"{grid.space.upper()} {grid.shape[0]}x{grid.shape[1]}"
        else:
            g = grid
            labels["grid"] = str(grid)
        parts["grid"] = g
    if variant is not None:
        parts["variant"] = variant
        labels["variant"] = f"the {variant} model"
    if modes is not None:
        parts["modes"] = int(modes)
        labels["modes"] = f"modes = {int(modes)}"
    if settings is not None:
        parts["settings"] = settings
        labels["settings"] = "engine settings"
    if case is not None:
        parts["case"] = case
        labels["case"] = f"case {case.get('name', '?') if isinstance(case, Mapping) else case}"
    for k, v in extra.items():
        parts[k] = v
        labels[k] = (labels_of or {}).get(k, f"{k} = {v}")
    digests = {k: _digest(v) for k, v in parts.items()}
    return {"digest": _digest(digests), "parts": digests, "labels": labels}


_PART_NAMES = {"robot": "robot parameters", "grid": "grid", "variant": "model variant", "modes": "number of modes",
               "settings": "engine settings", "case": "validation case", "cpr_sim": "cpr_sim version and code"}


def fingerprint_differences(stored: Mapping[str, Any] | None, expected: Mapping[str, Any]) -> list[str]:
    """Readable names of the parts in which two fingerprints differ ([] if they match)."""
    if not isinstance(stored, Mapping) or "parts" not in stored:
        return ["no fingerprint (written by an older cpr_sim or another program)"]
    if stored.get("digest") == expected["digest"]:
        return []
    sp, ep = stored["parts"], expected["parts"]
    sl, el = stored.get("labels", {}), expected.get("labels", {})
    out = []
    for k in sorted(set(sp) | set(ep)):
        if sp.get(k) != ep.get(k):
            name = _PART_NAMES.get(k, k)
            if k in sl and k in el and sl[k] != el[k]:
                out.append(f"{name}: {sl[k]} there, {el[k]} now")
            else:
                out.append(name)
    return out or ["inputs"]


def check_fingerprint(stored: Mapping[str, Any] | None, expected: Mapping[str, Any], folder: str | Path,
                      what: str = "inputs") -> None:
    """Raise :class:`StaleResultError` unless ``stored`` matches ``expected`` (the message names the parts)."""
    diff = fingerprint_differences(stored, expected)
    if diff:
        first = diff[0].split(":")[0]
        if first.startswith("no fingerprint"):
            raise StaleResultError(f"{folder} holds results with {first}; use another --out or --force")
        detail = [d for d in diff if ":" in d]
        head = (detail[0] if detail else diff[0]).split(":")[0]     # the headline names a part it details
        rest = [d for d in diff if ":" not in d and d != head]
        raise StaleResultError(f"{folder} holds results of another {head if what == 'inputs' else what}"
                               + (f" ({'; '.join(detail)})" if detail else "")
                               + (f"; also differs: {', '.join(rest)}" if rest else "")
                               + "; use another --out or --force")


def check_writable_dir(path: str | Path, option: str = "--out") -> Path:
    """Create folder ``path`` if needed and check it is writable; raise a one-line ``OSError`` otherwise.

    Called by the commands before any computation, so a bad ``--out`` fails at once.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(f"{option} {path}: exists and is not a folder; give a folder path")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise type(exc)(f"{option} {path}: cannot create the folder ({exc.strerror}); give a writable path") \
            from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise PermissionError(f"{option} {path}: folder is not writable; give a writable path")
    return path


def check_writable_file(path: str | Path, option: str = "--out") -> Path:
    """Check that file ``path`` can be written (its folder exists or can be made, it is not a folder)."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{option} {path}: is a folder; give a file name")
    parent = path.parent if str(path.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise NotADirectoryError(f"{option} {path}: {parent} is not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise type(exc)(f"{option} {path}: cannot create {parent} ({exc.strerror}); give a writable path") \
            from None
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise PermissionError(f"{option} {path}: not writable; give a writable path")
    return path
