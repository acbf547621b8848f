"""Load the records of a validation output folder (see :mod:`cpr_sim.validation.records`).

:func:`load_results` never raises on a bad file: an unreadable or
ill-formed result file is listed in :attr:`Results.load_errors` (and then
as a failure in the report); missing parts stay empty.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from ..metrics import Summary, summarize_records, variants_present
from ..records import (Curve, DesignPoint, Manifest, PerturbedConfiguration, RampCase, RecordError, ReferenceCurves, StablePoint,
                       StiffnessStudy, TaskFailure, Variant, VideoRender, read_record, task_record_from_json)

__all__ = ["Results", "load_results", "check_result_files"]


@dataclass(frozen=True)
class Results:
    """The records of one validation run, as read from its output folder."""

    out_dir: Path
    manifest: Manifest | None = None
    curves: ReferenceCurves = field(default_factory=lambda: ReferenceCurves({}))
    cases: tuple[RampCase | TaskFailure, ...] = ()
    stable: tuple[StablePoint | TaskFailure, ...] = ()
    confusion: tuple[PerturbedConfiguration | TaskFailure, ...] = ()
    stiffness: StiffnessStudy | TaskFailure | None = None
    wall_time_s: float | None = None                  # from summary.json (the only thing read from it)
    videos: tuple[str, ...] = ()                      # relative paths of videos/*.mp4
    stills: tuple[str, ...] = ()                      # relative paths of the video stills (PNG)
    video_tasks: tuple[VideoRender | TaskFailure, ...] = ()
    design: tuple[DesignPoint | TaskFailure, ...] = ()      # the design sweep (TL against n_b), by n_b
    load_errors: tuple[tuple[str, str], ...] = ()     # (relative path, message)

    @cached_property
    def summary(self) -> Summary:
        """The statistics of these records (:func:`cpr_sim.validation.metrics.summarize_records`)."""
        return summarize_records(self.cases, self.stable, self.confusion, self.design)

    @property
    def robot_name(self) -> str:
        return self.manifest.robot_name if self.manifest else "unknown robot"

    @property
    def primary_reading(self) -> str | None:
        if self.manifest:
            return self.manifest.torsion_reading
        return next(iter(self.curves.readings), None)

    @property
    def paper_reading(self) -> str | None:
        return self.manifest.paper_reading if self.manifest else None

    @property
    def engines(self) -> list[str]:
        """Engines the run was asked for (manifest), then any others found in the result files."""
        out = list(self.manifest.engines) if self.manifest else []
        found = self.engines_in_cases() + sorted({s.engine for s in self.stable + self.confusion if s.engine})
        return out + [e for e in dict.fromkeys(found) if e not in out]

    def engines_in_cases(self) -> list[str]:
        return sorted({c.engine for c in self.cases if c.engine})

    def cases_for(self, curve: Curve | str, engine: str | None = None) -> list[RampCase | TaskFailure]:
        return [c for c in self.cases if c.curve == curve and (engine is None or c.engine == engine)]

    def confusion_variants(self) -> list[Variant]:
        return variants_present(self.confusion)


#: the task folders of a validation run and the record kind of their files
TASK_FOLDERS = (("cases", "curve"), ("stable", "stable"), ("confusion", "confusion"), ("videos", "video"),
                ("design", "design"))


def check_result_files(out_dir: str | Path) -> None:
    """Raise :class:`~cpr_sim.io.ResultFileError` naming the first unusable task file of ``out_dir``.

    Unusable: empty, truncated or not JSON, or a JSON object that is not a
    complete task result (e.g. ``{}``). ``cpr-sim report`` refuses such a
    folder instead of writing a report with silently missing cases; ``cpr-sim
    validate`` on the same folder recomputes exactly those tasks.
    """
    from ...io import ResultFileError, read_json

    out_dir = Path(out_dir)
    for sub, kind in TASK_FOLDERS:
        for p in sorted((out_dir / sub).glob("*.json")) if (out_dir / sub).is_dir() else []:
            data = read_json(p, expect=dict)
            try:
                task_record_from_json(kind, data)
            except RecordError as exc:
                raise ResultFileError(f"{p}: incomplete task result ({exc}); rerun cpr-sim validate on this "
                                      "folder to recompute it") from None


def _read_dir(out_dir: Path, sub: str, kind: str, errors: list) -> list:
    d = out_dir / sub
    if not d.is_dir():
        return []
    rows = []
    for p in sorted(d.glob("*.json")):
        rel = f"{sub}/{p.name}"
        try:
            rows.append(read_record(p, kind, rel))
        except (OSError, RecordError) as exc:
            errors.append((rel, str(exc)))
    return rows


def _read_one(path: Path, rel: str, reader, errors: list):
    if not path.is_file():
        return None
    try:
        return reader(path)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        errors.append((rel, f"unreadable result file: {exc}"))
        return None


def _case_key(c: RampCase | TaskFailure):
    curve = c.curve
    return (list(Curve).index(curve) if curve is not None else 9, str(curve),
            c.index if isinstance(c.index, int) else 10**9, str(c.engine), c.file)


def _index_key(s):
    return (str(s.engine), s.index if isinstance(s.index, int) else 0)


def _videos(out_dir: Path, errors: list) -> tuple[tuple[str, ...], tuple[str, ...], list]:
    vd = out_dir / "videos"
    if not vd.is_dir():
        return (), (), []
    videos = sorted(p.relative_to(out_dir).as_posix() for p in vd.rglob("*.mp4"))
    stills = sorted(p.relative_to(out_dir).as_posix() for p in vd.rglob("*.png"))
    tasks = _read_dir(out_dir, "videos", "video", errors)
    for v in tasks:  # stills a render task lists elsewhere in out_dir
        for s in (v.stills if isinstance(v, VideoRender) else ()):
            if s not in stills and s.endswith(".png") and (out_dir / s).is_file():
                stills.append(s)
    return tuple(videos), tuple(stills), tasks


def load_results(out_dir: str | Path) -> Results:
    """The records in the output folder ``out_dir``; missing parts stay empty."""
    out_dir = Path(out_dir)
    errors: list = []

    def read_json(p: Path):
        return json.loads(p.read_text())

    manifest = _read_one(out_dir / "manifest.json", "manifest.json", lambda p: Manifest.from_json(read_json(p)),
                         errors)
    curves = _read_one(out_dir / "reference" / "curves.json", "reference/curves.json",
                       lambda p: ReferenceCurves.from_json(read_json(p)), errors)
    summary = _read_one(out_dir / "summary.json", "summary.json", read_json, errors) or {}
    wall = summary.get("wall_time_s", summary.get("wall_time_s_this_run")) if isinstance(summary, dict) else None
    stiffness = None
    if (out_dir / "stiffness.json").is_file():
        try:
            stiffness = read_record(out_dir / "stiffness.json", "stiffness", "stiffness.json")
        except (OSError, RecordError) as exc:
            errors.append(("stiffness.json", str(exc)))
    cases = sorted(_read_dir(out_dir, "cases", "curve", errors), key=_case_key)
    stable = sorted(_read_dir(out_dir, "stable", "stable", errors), key=_index_key)
    confusion = sorted(_read_dir(out_dir, "confusion", "confusion", errors), key=_index_key)
    videos, stills, video_tasks = _videos(out_dir, errors)
    design = sorted(_read_dir(out_dir, "design", "design", errors), key=lambda d: (d.index or 0, str(d.engine)))
    return Results(out_dir, manifest, curves or ReferenceCurves({}), tuple(cases), tuple(stable), tuple(confusion),
                   stiffness, wall, videos, stills, tuple(video_tasks), tuple(design), tuple(errors))
