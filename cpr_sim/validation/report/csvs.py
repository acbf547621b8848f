"""The report's CSVs, one row per result file, with columns derived from the record types.

A record field becomes one column (scalars), ``name_0 .. name_{n-1}``
(fixed-length vectors), ``name_<key>`` (mappings: every key found) or the
columns of a nested record prefixed by ``name_`` (the event of a ramp:
``event_kind``, ``event_q_exp_deg_0``, ...). A task that raised fills the
columns its arguments name, its ``status`` and its ``message`` (columns
every CSV has). The first column is always the file the row comes from.
"""

from __future__ import annotations

import csv
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import fields, is_dataclass
from enum import Enum
from pathlib import Path
from typing import Any

from ..metrics import agrees
from ..records import Curve, PerturbedConfiguration, RampCase, StablePoint, TaskFailure
from .results import Results

__all__ = ["record_columns", "record_rows", "write_csv", "write_csvs"]


def _strip_optional(tp):
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    if typing.get_origin(tp) in (typing.Union, types.UnionType) and len(args) == 1:
        return args[0]
    return tp


def _columns_of(name: str, tp, values: list) -> list[str]:
    """Columns of one field of type ``tp`` whose non-None values are ``values``."""
    tp = _strip_optional(tp)
    if is_dataclass(tp):
        hints = typing.get_type_hints(tp)
        return [c for f in fields(tp) if f.name != "file"
                for c in _columns_of(f"{name}_{f.name}", hints[f.name], [getattr(v, f.name) for v in values])]
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is tuple and args and Ellipsis not in args:
        return [f"{name}_{k}" for k in range(len(args))]
    if origin in (Mapping, dict, typing.Mapping) or (tp is Any and any(isinstance(v, Mapping) for v in values)):
        sub = args[1] if len(args) == 2 else Any
        keys = list(dict.fromkeys(k for v in values if isinstance(v, Mapping) for k in v))
        return [c for k in keys for c in _columns_of(f"{name}_{_plain(k)}", sub,
                                                     [v[k] for v in values if isinstance(v, Mapping) and k in v])]
    if tp is Any and any(isinstance(v, (list, tuple)) for v in values):
        width = max(len(v) for v in values if isinstance(v, (list, tuple)))
        return [f"{name}_{k}" for k in range(width)]
    return [name]


def _plain(v):
    return v.value if isinstance(v, Enum) else v


def _flat(name: str, v, out: dict) -> None:
    """The values of ``v`` under the column names :func:`_columns_of` gives."""
    if v is None:
        return
    if is_dataclass(v):
        for f in fields(v):
            if f.name != "file":
                _flat(f"{name}_{f.name}", getattr(v, f.name), out)
    elif isinstance(v, Mapping):
        for k, x in v.items():
            _flat(f"{name}_{_plain(k)}", x, out)
    elif isinstance(v, (list, tuple)):
        for k, x in enumerate(v):
            _flat(f"{name}_{k}", x, out)
    else:
        out[name] = _plain(v)


def record_columns(cls: type, records: Sequence[Any]) -> list[str]:
    """The CSV columns of the records of type ``cls`` (``file`` first)."""
    hints = typing.get_type_hints(cls)
    mine = [r for r in records if isinstance(r, cls)]
    cols = ["file"] + [c for f in fields(cls) if f.name != "file"
                       for c in _columns_of(f.name, hints[f.name], [getattr(r, f.name) for r in mine
                                                                    if getattr(r, f.name) is not None])]
    return cols + [c for c in ("status", "message") if c not in cols]  # what a task that raised fills


def record_rows(records: Sequence[Any]) -> list[dict[str, Any]]:
    """One flat dict per record (a task that raised: its arguments, status and message)."""
    rows = []
    for r in records:
        row: dict[str, Any] = {"file": r.file}
        if isinstance(r, TaskFailure):
            row.update({k: _plain(v) for k, v in r.to_json().items() if not isinstance(v, (list, dict))})
        else:
            for f in fields(r):
                if f.name != "file":
                    _flat(f.name, getattr(r, f.name), row)
        rows.append(row)
    return rows


def _csv_val(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def write_csv(path: Path, rows: list[dict], columns: list[str]) -> Path:
    """Write ``rows`` with ``columns`` (missing values empty, floats at full precision)."""
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: _csv_val(row.get(k)) for k in columns})
    return path


def _confusion_rows(r: Results) -> tuple[list[dict], list[str]]:
    variants = r.confusion_variants()
    rows = record_rows(r.confusion)
    for row, c in zip(rows, r.confusion):
        for v in variants:
            row[f"agrees_{v}"] = agrees(c, v) if isinstance(c, PerturbedConfiguration) else None
    return rows, record_columns(PerturbedConfiguration, r.confusion) + [f"agrees_{v}" for v in variants]


def write_csvs(r: Results) -> dict[str, Path]:
    """``t2a_cases.csv``, ``tl_cases.csv``, ``stable_points.csv``, ``confusion.csv`` in the output folder."""
    out = {}
    for curve, name in ((Curve.T2A, "t2a_cases"), (Curve.TL, "tl_cases")):
        cases = r.cases_for(curve)
        out[name] = write_csv(r.out_dir / f"{name}.csv", record_rows(cases), record_columns(RampCase, cases))
    out["stable_points"] = write_csv(r.out_dir / "stable_points.csv", record_rows(r.stable),
                                     record_columns(StablePoint, r.stable))
    rows, cols = _confusion_rows(r)
    out["confusion"] = write_csv(r.out_dir / "confusion.csv", rows, cols)
    return out
