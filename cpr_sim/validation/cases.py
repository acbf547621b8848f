"""Validation cases: which robot, which engines, how many configurations, rates and thresholds (TOML).

The packaged cases live in ``cpr_sim/data/validation/<name>.toml``
(``quick``: the README's main job; ``full``: the paper's 38 + 22
configurations), read with :mod:`importlib.resources`. :func:`load_case`
accepts a case name or a path to a user's case file and validates every
field before any work starts. A case names its robot as a packaged robot
(``robot = "rfrfr_prototype"``) or a TOML path, relative to the case file.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..data import packaged, packaged_names
from ..params import ParameterError, RobotParams, load_robot, robot_names

__all__ = ["CaseError", "CurveSpec", "DesignSweepSpec", "ValidationCase", "load_case", "case_names", "ENGINES"]

ENGINES = ("mujoco", "exudyn")


class CaseError(ValueError):
    """A validation case is unknown or ill-formed."""


@dataclass(frozen=True)
class CurveSpec:
    """How the configurations of one predicted curve are sampled and approached."""

    count: int
    sigma_range_deg: tuple[float, float]
    start_offset_deg: float
    end_offset_deg: float
    rate_deg_per_s: float
    steps_per_deg: float

    def sigmas_deg(self) -> list[float]:
        lo, hi = self.sigma_range_deg
        if self.count == 1:
            return [0.5 * (lo + hi)]
        return [lo + (hi - lo) * k / (self.count - 1) for k in range(self.count)]


@dataclass(frozen=True)
class DesignSweepSpec:
    """The design sweep (paper Fig. 15) checked by the engines: TL on an opening at ``sigma_deg`` per n_b.

    Each engine ramps delta from 8 deg before the reference's TL to 10 deg past it (or over
    ``[no_tl_from_deg, 179.5]`` where the reference predicts none), ``steps_per_deg`` states per degree;
    ``max_nb`` limits an engine to n_b up to its value (MuJoCo's settling time grows steeply with n_b).
    """

    nb: tuple[int, ...] = ()
    sigma_deg: float = -90.0
    steps_per_deg: float = 1.0
    no_tl_from_deg: float = 150.0
    max_nb: dict = field(default_factory=dict)

    def engines_at(self, engines: tuple[str, ...], n_b: int) -> list[str]:
        """The engines that run at ``n_b``."""
        return [e for e in engines if n_b <= self.max_nb.get(e, n_b)]


@dataclass(frozen=True)
class ValidationCase:
    name: str
    robot_path: str   # a robot TOML path or a packaged robot's name (load_robot reads both)
    engines: tuple[str, ...]
    variant: str
    torsion_reading: str
    paper_reading: str
    curve_step_deg: float
    t2a: CurveSpec
    tl: CurveSpec
    stable_sigma_deg: tuple[float, ...]
    stable_delta_deg: tuple[float, ...]
    confusion_sigma_deg: tuple[float, ...]
    confusion_margin_deg: float
    stiffness_nb: tuple[int, ...]
    out_of_plane_threshold_m: float
    video: bool = True
    design: DesignSweepSpec = field(default_factory=DesignSweepSpec)
    #: sigma of the video ramps (None: the T2a ramp of the case with the widest predicted fold, TL at -90 deg)
    video_t2a_sigma_deg: float | None = None
    video_tl_sigma_deg: float | None = None
    source: str = ""
    extra: dict = field(default_factory=dict)
    #: what :func:`load_case` takes to load this case again in another process: the packaged case's name, or
    #: the case file's absolute path (Dask workers and process pools run in other working directories)
    ref: str = field(default="", compare=False)

    def robot(self) -> RobotParams:
        """The robot with the case's primary torsion reading."""
        return load_robot(self.robot_path).replace({"chains.torsion_reading": self.torsion_reading})

    def robot_paper(self) -> RobotParams:
        return load_robot(self.robot_path).replace({"chains.torsion_reading": self.paper_reading})

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["robot_path"] = str(self.robot_path)
        return d


def case_names() -> list[str]:
    """Names of the packaged validation cases (``load_case(NAME)``, ``--case NAME``)."""
    return packaged_names("validation")


def _need(d: dict, key: str, where: str, kind, path: str):
    if key not in d:
        raise CaseError(f"{path}: missing {where}{key}")
    v = d[key]
    ok = isinstance(v, kind) and not isinstance(v, bool) if kind is not bool else isinstance(v, bool)
    if not ok:
        raise CaseError(f"{path}: {where}{key} must be {getattr(kind, '__name__', kind)}, got {v!r}")
    return v


def _num(d, key, where, path, *, positive=True, allow_zero=False):
    v = _need(d, key, where, (int, float), path)
    if not math.isfinite(v) or (positive and (v < 0 or (v == 0 and not allow_zero))):
        raise CaseError(f"{path}: {where}{key} must be a finite {'positive ' if positive else ''}number, got {v!r}")
    return float(v)


#: the keys of each section of a case file (a misspelt key would otherwise leave its setting at nothing or a default)
_SECTION_KEYS = {
    "reference": ("variant", "torsion_reading", "paper_reading", "curve_step_deg"),
    "t2a": ("count", "sigma_range_deg", "start_offset_deg", "end_offset_deg", "rate_deg_per_s", "steps_per_deg"),
    "tl": ("count", "sigma_range_deg", "start_offset_deg", "end_offset_deg", "rate_deg_per_s", "steps_per_deg"),
    "stable_points": ("sigma_deg", "delta_deg"),
    "confusion": ("sigma_deg", "margin_deg"),
    "stiffness": ("nb",),
    "thresholds": ("out_of_plane_m",),
}


def _section(d: dict, name: str, path: str) -> dict:
    """Section ``[name]`` of the case (empty if absent): a table holding only its known keys."""
    s = d.get(name, {})
    if not isinstance(s, dict):
        raise CaseError(f"{path}: {name} must be a [{name}] table, got {s!r}")
    unknown = set(s) - set(_SECTION_KEYS[name])
    if unknown:
        raise CaseError(f"{path}: [{name}] unknown key(s) {', '.join(sorted(unknown))}; expected "
                        f"{', '.join(_SECTION_KEYS[name])}")
    return s


def _angles(d: dict, key: str, where: str, path: str, lo: float, hi: float) -> tuple[float, ...]:
    """A list of angles in degrees, each a finite number in [lo, hi] (an empty list is allowed)."""
    v = _need(d, key, where, list, path)
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and lo <= x <= hi
               for x in v):
        raise CaseError(f"{path}: {where}{key} must be a list of angles in degrees within [{lo:g}, {hi:g}], "
                        f"got {v!r}")
    return tuple(float(x) for x in v)


def _curve(d: dict, name: str, path: str) -> CurveSpec:
    if name not in d:
        raise CaseError(f"{path}: missing section [{name}]")
    s = _section(d, name, path)
    w = f"[{name}] "
    count = _need(s, "count", w, int, path)
    if count < 1:
        raise CaseError(f"{path}: {w}count must be >= 1, got {count}")
    rng = _need(s, "sigma_range_deg", w, list, path)
    if len(rng) != 2 or not all(isinstance(x, (int, float)) for x in rng) or rng[0] > rng[1]:
        raise CaseError(f"{path}: {w}sigma_range_deg must be [low, high] in degrees, got {rng!r}")
    return CurveSpec(count, (float(rng[0]), float(rng[1])), _num(s, "start_offset_deg", w, path),
                     _num(s, "end_offset_deg", w, path), _num(s, "rate_deg_per_s", w, path),
                     _num(s, "steps_per_deg", w, path))


def _design(s: dict, engines: tuple[str, ...], path: str) -> DesignSweepSpec:
    w = "[design_sweep] "
    if not s:
        return DesignSweepSpec()
    unknown = set(s) - {"nb", "sigma_deg", "steps_per_deg", "no_tl_from_deg", "max_nb"}
    if unknown:
        raise CaseError(f"{path}: {w}unknown key(s) {', '.join(sorted(unknown))}; expected nb, sigma_deg, "
                        "steps_per_deg, no_tl_from_deg, max_nb")
    nb = tuple(_need(s, "nb", w, list, path))
    if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in nb):
        raise CaseError(f"{path}: {w}nb must be a list of integers >= 1, got {list(nb)}")
    sigma = float(s.get("sigma_deg", -90.0))
    if not (isinstance(s.get("sigma_deg", -90.0), (int, float)) and -90.0 <= sigma <= 90.0):
        raise CaseError(f"{path}: {w}sigma_deg must be a number in [-90, 90], got {s.get('sigma_deg')!r}")
    spd = _num(s, "steps_per_deg", w, path) if "steps_per_deg" in s else 1.0
    lo = _num(s, "no_tl_from_deg", w, path) if "no_tl_from_deg" in s else 150.0
    if not 0.0 < lo < 179.5:
        raise CaseError(f"{path}: {w}no_tl_from_deg must lie in (0, 179.5), got {lo!r}")
    mx = s.get("max_nb", {})
    if not isinstance(mx, dict) or any(k not in engines or not isinstance(v, int) or isinstance(v, bool) or v < 1
                                       for k, v in mx.items()):
        raise CaseError(f"{path}: {w}max_nb must map engines of the case ({', '.join(engines)}) to integers >= 1, "
                        f"got {mx!r}")
    return DesignSweepSpec(nb, sigma, spd, lo, dict(mx))


def _video(d: dict, path: str) -> tuple[bool, tuple[float | None, float | None]]:
    """``video = true|false``, or a ``[video]`` table with ``t2a_sigma_deg`` and/or ``tl_sigma_deg``."""
    v = d.get("video", True)
    if isinstance(v, bool):
        return v, (None, None)
    if not isinstance(v, dict):
        raise CaseError(f"{path}: video must be true, false or a [video] table (t2a_sigma_deg, tl_sigma_deg), "
                        f"got {v!r}")
    unknown = set(v) - {"t2a_sigma_deg", "tl_sigma_deg"}
    if unknown:
        raise CaseError(f"{path}: [video] unknown key(s) {', '.join(sorted(unknown))}; expected t2a_sigma_deg, "
                        "tl_sigma_deg")
    out = []
    for key in ("t2a_sigma_deg", "tl_sigma_deg"):
        if key not in v:
            out.append(None)
            continue
        x = _num(v, key, "[video] ", path, positive=False)
        if not -90.0 <= x <= 90.0:
            raise CaseError(f"{path}: [video] {key} must be in [-90, 90] deg, got {x!r}")
        out.append(x)
    return True, (out[0], out[1])


def load_case(name_or_path: str | Path) -> ValidationCase:
    """Load a case by name (``quick``, ``full``) or path; raise :class:`CaseError` with the fix."""
    p = Path(name_or_path)
    base: Path | None = None          # where a relative robot path in the case is resolved
    if p.suffix == ".toml":
        if not p.is_file():
            raise CaseError(f"{p}: validation case file not found; give an existing .toml or a packaged case "
                            f"({', '.join(case_names())})")
        text, path, base = p.read_text(), str(p), p.resolve().parent
        case_ref = str(p.resolve())
    else:
        res = packaged("validation", str(name_or_path))
        if res is None:
            raise CaseError(f"unknown validation case {str(name_or_path)!r}; available: {', '.join(case_names())}, "
                            "or give a path to a case .toml")
        text, path = res.read_text(), f"{name_or_path} (packaged case)"
        case_ref = str(name_or_path)
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML: {exc}") from None
    known = {"name", "robot", "engines", "reference", "t2a", "tl", "stable_points", "confusion", "stiffness",
             "thresholds", "video", "design_sweep"}
    unknown = set(d) - known
    if unknown:
        raise CaseError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}; expected {', '.join(sorted(known))}")
    name = _need(d, "name", "", str, path)
    robot_ref = _need(d, "robot", "", str, path)
    if Path(robot_ref).suffix == "" and Path(robot_ref).name == robot_ref:
        if robot_ref not in robot_names():
            raise CaseError(f"{path}: robot {robot_ref!r} is not a packaged robot ({', '.join(robot_names())}); "
                            "give its name or a path to a robot .toml")
        robot = robot_ref
    else:
        rp = Path(robot_ref)
        if not rp.is_absolute():
            if base is None:
                raise CaseError(f"{path}: a packaged case must name a packaged robot, got {robot_ref!r}")
            rp = base / rp
        robot = str(rp)
    try:
        load_robot(robot)  # a robot file that fails validation fails here, before any work
    except ParameterError as exc:
        raise CaseError(f"{path}: robot: {exc}") from None
    engines = tuple(_need(d, "engines", "", list, path))
    bad = [e for e in engines if e not in ENGINES]
    if bad or not engines:
        raise CaseError(f"{path}: engines must be a non-empty subset of {list(ENGINES)}, got {list(engines)}")
    ref = _section(d, "reference", path)
    variant = _need(ref, "variant", "[reference] ", str, path)
    if variant not in ("planar", "spatial"):
        raise CaseError(f"{path}: [reference] variant must be 'planar' or 'spatial', got {variant!r}")
    from ..chains import TORSION_READINGS

    readings = []
    for key in ("torsion_reading", "paper_reading"):
        r = _need(ref, key, "[reference] ", str, path)
        if r not in TORSION_READINGS:
            raise CaseError(f"{path}: [reference] {key} must be one of {TORSION_READINGS}, got {r!r}")
        readings.append(r)
    sp, cf, st, th = (_section(d, k, path) for k in ("stable_points", "confusion", "stiffness", "thresholds"))
    video, video_sigmas = _video(d, path)
    nb = tuple(st.get("nb", []))
    if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in nb):
        raise CaseError(f"{path}: [stiffness] nb must be a list of integers >= 1, got {list(nb)}")
    design = _design(d.get("design_sweep", {}), engines, path)
    return ValidationCase(
        design=design, name=name, robot_path=robot, engines=engines, variant=variant, torsion_reading=readings[0],
        paper_reading=readings[1], curve_step_deg=_num(ref, "curve_step_deg", "[reference] ", path),
        t2a=_curve(d, "t2a", path), tl=_curve(d, "tl", path),
        stable_sigma_deg=_angles(sp, "sigma_deg", "[stable_points] ", path, -90.0, 90.0),
        stable_delta_deg=_angles(sp, "delta_deg", "[stable_points] ", path, 0.5, 179.5),
        confusion_sigma_deg=_angles(cf, "sigma_deg", "[confusion] ", path, -90.0, 90.0),
        confusion_margin_deg=_num(cf, "margin_deg", "[confusion] ", path),
        stiffness_nb=nb, out_of_plane_threshold_m=_num(th, "out_of_plane_m", "[thresholds] ", path),
        video=video, video_t2a_sigma_deg=video_sigmas[0], video_tl_sigma_deg=video_sigmas[1], source=path,
        ref=case_ref)
