"""Files shipped with the package: robots, validation cases, calibration data.

Read with :mod:`importlib.resources`, so they are found wherever the package
is installed (a checkout, a wheel in any virtual environment)::

    robots/<name>.toml        robot parameter files (``load_robot()`` loads ``rfrfr_prototype``)
    validation/<name>.toml    validation cases (``quick``, ``full``)
    calibration/<name>.csv    bending-test data (``bending_tests_synthetic``)
    convergence/<name>.json   a measured convergence study of a packaged robot (``cpr-sim convergence``), read
                              by the validation's error budget where its fingerprints match

User files are passed as paths instead (``--robot FILE``, ``--case FILE``).
Nothing writes here: every output of the package goes to the current
directory or to the path the caller gives.
"""

from __future__ import annotations

from importlib.resources import files
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

__all__ = ["packaged", "packaged_names"]

_KINDS = {"robots": ".toml", "validation": ".toml", "calibration": ".csv", "convergence": ".json"}


def _folder(kind: str) -> Traversable:
    if kind not in _KINDS:
        raise ValueError(f"unknown kind of packaged file {kind!r}; expected one of {', '.join(_KINDS)}")
    return files(__name__) / kind


def packaged_names(kind: str) -> list[str]:
    """Names (file stems) of the packaged files of ``kind`` (``robots``, ``validation``, ``calibration``)."""
    suffix = _KINDS[kind] if kind in _KINDS else ""
    return sorted(f.name[: -len(suffix)] for f in _folder(kind).iterdir() if f.name.endswith(suffix))


def packaged(kind: str, name: str) -> Traversable | None:
    """The packaged file ``<kind>/<name><suffix>``, or None if there is none of that name."""
    f = _folder(kind) / f"{name}{_KINDS[kind]}"
    return f if f.is_file() else None
