"""Robot parameters: frozen, self-validating dataclasses loaded from TOML.

One TOML file is the single source of truth for a robot (the packaged
default ``cpr_sim/data/robots/rfrfr_prototype.toml``, or any file of the same
form); the reference model, the MuJoCo generator
and the Exudyn builder all read it through :func:`load_robot`.

Every key carries its unit in its name (``length_m``, ``mass_kg``). Every
parameter must also have an entry in the file's ``[sources]`` table saying
whether it is *given* (by the paper) or *assumed* (here), so that reports can
state which numbers are ours.

Errors are :class:`ParameterError` and name the file, the key and the fix::

    >>> robot = load_robot()            # the packaged RFRFR prototype
    >>> robot.rods.bending_stiffness_nm2  # E I of one rod
    0.0283...
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "DEFAULT_ROBOT_NAME",
    "ParameterError",
    "Geometry",
    "RodMaterial",
    "ChainLayout",
    "Spacers",
    "EndEffector",
    "ModelSettings",
    "RobotParams",
    "load_robot",
    "robot_names",
    "robot_to_toml",
    "robot_from_dict",
]

#: The packaged default robot (the RFRFR prototype of the paper): ``cpr_sim/data/robots/<name>.toml``.
DEFAULT_ROBOT_NAME = "rfrfr_prototype"


class ParameterError(ValueError):
    """A robot parameter is missing, unknown, of the wrong type or non-physical."""


# --------------------------------------------------------------------------- #
# Field metadata helpers: each physical field states its admissible range.
# --------------------------------------------------------------------------- #
def _num(*, lo: float | None = 0.0, lo_open: bool = True, hi: float | None = None,
         hi_open: bool = True, doc: str = "") -> Any:
    return field(metadata={"kind": "float", "lo": lo, "lo_open": lo_open,
                           "hi": hi, "hi_open": hi_open, "doc": doc})


def _int(*, lo: int = 1, hi: int | None = None, doc: str = "") -> Any:
    return field(metadata={"kind": "int", "lo": lo, "hi": hi, "doc": doc})


#: the most assumed modes per strain component a model takes (N_f; the kernels' Legendre tables)
MAX_MODES = 32


def _vec3(*, doc: str = "", positive: bool = False) -> Any:
    return field(metadata={"kind": "vec3", "positive": positive, "doc": doc})


def _choice(options: tuple[str, ...], *, doc: str = "") -> Any:
    return field(metadata={"kind": "choice", "options": options, "doc": doc})


def _check_value(where: str, meta: Mapping[str, Any], value: Any) -> Any:
    """Validate one value against its field metadata; return the normalised value."""
    kind = meta["kind"]
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{where}: expected a number, got {value!r} ({type(value).__name__})")
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f"{where}: must be finite, got {value!r}")
        lo, hi = meta["lo"], meta["hi"]
        if lo is not None and (value <= lo if meta["lo_open"] else value < lo):
            rel = ">" if meta["lo_open"] else ">="
            raise ParameterError(f"{where}: must be {rel} {lo:g}, got {value:g}; "
                                 "a physical quantity cannot take this value")
        if hi is not None and (value >= hi if meta["hi_open"] else value > hi):
            rel = "<" if meta["hi_open"] else "<="
            raise ParameterError(f"{where}: must be {rel} {hi:g}, got {value:g}")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{where}: expected an integer, got {value!r} ({type(value).__name__})")
        if value < meta["lo"]:
            raise ParameterError(f"{where}: must be >= {meta['lo']}, got {value}")
        if meta.get("hi") is not None and value > meta["hi"]:
            raise ParameterError(f"{where}: must be <= {meta['hi']}, got {value}")
        return value
    if kind == "vec3":
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise ParameterError(f"{where}: expected a list of 3 numbers, got {value!r}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"{where}[{i}]: expected a finite number, got {v!r}")
            if meta["positive"] and v <= 0:
                raise ParameterError(f"{where}[{i}]: must be > 0, got {v!r}")
            out.append(float(v))
        return tuple(out)
    if kind == "choice":
        if value not in meta["options"]:
            raise ParameterError(f"{where}: expected one of {', '.join(map(repr, meta['options']))}, got {value!r}")
        return value
    raise AssertionError(kind)  # pragma: no cover


class _Section:
    """Mixin: validate every field on construction (dataclasses are frozen)."""

    _section: str = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            where = f"[{self._section}] {f.name}"
            object.__setattr__(self, f.name, _check_value(where, f.metadata, getattr(self, f.name)))
        self._check()

    def _check(self) -> None:
        """Cross-field checks (override)."""


@dataclass(frozen=True)
class Geometry(_Section):
    """Link geometry. The link runs clamp -> rigid base -> flexible part -> rigid tip -> joint axis."""

    _section = "geometry"
    flexible_length_m: float = _num(doc="flexible length L of each chain")
    rigid_base_length_m: float = _num(lo_open=False, doc="rigid part from the motor axis to the flexible part")
    rigid_tip_length_m: float = _num(lo_open=False, doc="rigid part from the flexible tip to the EE joint axis")
    motor_distance_m: float = _num(lo_open=False, doc="distance l_AB between the motor axes (0: coaxial)")

    @property
    def link_length_m(self) -> float:
        """Clamp-to-joint length (0.564 m on the prototype)."""
        return self.rigid_base_length_m + self.flexible_length_m + self.rigid_tip_length_m


@dataclass(frozen=True)
class RodMaterial(_Section):
    """One fibreglass rod: circular section, linear elastic, isotropic."""

    _section = "rods"
    diameter_m: float = _num()
    youngs_modulus_pa: float = _num()
    density_kg_per_m3: float = _num()
    poisson_ratio: float = _num(lo=-1.0, hi=0.5, doc="isotropic range (-1, 0.5)")
    strain_limit: float = _num(hi=1.0, doc="largest admissible bending strain (fraction, 0.0275 = 2.75 %)")

    @property
    def radius_m(self) -> float:
        return 0.5 * self.diameter_m

    @property
    def area_m2(self) -> float:
        return math.pi * self.diameter_m**2 / 4.0

    @property
    def second_moment_m4(self) -> float:
        """I = pi d^4 / 64 of one rod."""
        return math.pi * self.diameter_m**4 / 64.0

    @property
    def polar_moment_m4(self) -> float:
        """J = pi d^4 / 32 of one rod (circular section: torsion constant = polar moment)."""
        return math.pi * self.diameter_m**4 / 32.0

    @property
    def shear_modulus_pa(self) -> float:
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def bending_stiffness_nm2(self) -> float:
        """E I of one rod."""
        return self.youngs_modulus_pa * self.second_moment_m4

    @property
    def torsional_stiffness_nm2(self) -> float:
        """G J of one rod."""
        return self.shear_modulus_pa * self.polar_moment_m4

    @property
    def linear_density_kg_per_m(self) -> float:
        return self.density_kg_per_m3 * self.area_m2


@dataclass(frozen=True)
class ChainLayout(_Section):
    """How the rods form chains: counts, spacing along z, spacers (connecting constraints)."""

    _section = "chains"
    inner_rods: int = _int()
    outer_rods: int = _int(doc="rods in EACH outer chain")
    connecting_constraints: int = _int(doc="n_b")
    rod_spacing_m: float = _num(doc="h: centre distance between neighbouring rods of a chain, along z")
    outer_chain_offset_m: float = _num(lo_open=False, doc="z_o: z of the centre of each outer chain")
    torsion_reading: str = _choice(("literal", "consistent", "with_rod_torsion"),
                                   doc="reading of the torsion entry of Eq. 15 (see cpr_sim.chains)")


@dataclass(frozen=True)
class Spacers(_Section):
    """Rigid connecting constraints tying the rods of one chain (detailed models only)."""

    _section = "spacers"
    mass_kg: float = _num()
    length_along_rod_m: float = _num()
    width_m: float = _num()


@dataclass(frozen=True)
class EndEffector(_Section):
    _section = "end_effector"
    mass_kg: float = _num()
    com_offset_m: tuple[float, float, float] = _vec3(doc="centre of mass in the EE frame")
    inertia_kg_m2: tuple[float, float, float] = _vec3(positive=True, doc="principal moments about the centre of mass")


@dataclass(frozen=True)
class ModelSettings(_Section):
    _section = "model"
    modes_per_strain: int = _int(hi=MAX_MODES, doc="N_f, assumed modes per strain component")
    singularity_threshold: float = _num(hi=1.0, doc="inverse condition number below which a matrix is singular")
    gravity_m_per_s2: tuple[float, float, float] = _vec3()
    outer_legs: str = _choice(("lumped", "separate"),
                              doc="'lumped': one outer leg with 2 K_out on the mid-plane; 'separate': two legs at +-z_o")


_SECTIONS: dict[str, type] = {
    "geometry": Geometry,
    "rods": RodMaterial,
    "chains": ChainLayout,
    "spacers": Spacers,
    "end_effector": EndEffector,
    "model": ModelSettings,
}


@dataclass(frozen=True)
class RobotParams:
    """All parameters of one robot, validated.

    Build it with :func:`load_robot`; derive variants with :meth:`replace`
    (``robot.replace({"chains.connecting_constraints": 16})``), which
    validates again. ``path`` names the file the parameters came from;
    ``changes`` holds the dotted keys a :meth:`replace` changed since
    (empty for a robot read from a file), so a derived robot is never taken
    for the file: write it with :func:`robot_to_toml`.
    """

    name: str
    geometry: Geometry
    rods: RodMaterial
    chains: ChainLayout
    spacers: Spacers
    end_effector: EndEffector
    model: ModelSettings
    sources: Mapping[str, str] = field(default_factory=dict)
    path: str = "<memory>"
    changes: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        h, d = self.chains.rod_spacing_m, self.rods.diameter_m
        if h <= d:
            raise ParameterError(
                f"{self.path}: [chains] rod_spacing_m = {h:g} must exceed rods.diameter_m = {d:g}, "
                "otherwise neighbouring rods of a chain overlap; increase the spacing")
        nb, ls, L = self.chains.connecting_constraints, self.spacers.length_along_rod_m, \
            self.geometry.flexible_length_m
        if ls >= L / (nb + 1):
            n_max = max(0, math.ceil(L / ls * (1 - 1e-12)) - 2)
            raise ParameterError(
                f"{self.path}: [chains] connecting_constraints = {nb}: {nb} spacers of spacers.length_along_rod_m "
                f"= {ls:g} m do not fit on the {L:g} m rods (each span L/(n_b+1) = {L / (nb + 1):.3g} m must exceed "
                f"the spacer length); use at most {n_max} or shorter spacers")
        inner_half = 0.5 * (self.chains.inner_rods - 1) * h + 0.5 * d
        outer_half = 0.5 * (self.chains.outer_rods - 1) * h + 0.5 * d
        if self.chains.outer_chain_offset_m - outer_half < inner_half:
            raise ParameterError(
                f"{self.path}: [chains] outer_chain_offset_m = {self.chains.outer_chain_offset_m:g} puts the outer "
                f"rods inside the inner chain (which spans |z| <= {inner_half:g} m); use at least "
                f"{inner_half + outer_half:g} m")

    # -- derived quantities ------------------------------------------------
    @property
    def is_derived(self) -> bool:
        """True if :meth:`replace` changed a parameter since the robot was read from ``path``."""
        return bool(self.changes)

    @property
    def origin(self) -> str:
        """Where the parameters come from: the file, plus the changes of a derived robot."""
        if not self.changes:
            return self.path
        changed = ", ".join(f"{k} = {v!r}" for k, v in self.changes.items())
        return f"{self.path} with {changed}"

    def is_assumed(self, key: str) -> bool:
        """True if the [sources] entry of dotted ``key`` marks it as assumed."""
        return self.sources.get(key, "").strip().lower().startswith("assumed")

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Parameters as plain nested dicts (TOML/JSON friendly)."""
        out: dict[str, dict[str, Any]] = {"robot": {"name": self.name}}
        for sec in _SECTIONS:
            obj = getattr(self, sec)
            out[sec] = {f.name: (list(v) if isinstance(v := getattr(obj, f.name), tuple) else v)
                        for f in dataclasses.fields(obj)}
        return out

    def parameter_table(self) -> list[tuple[str, Any, str]]:
        """(dotted key, value, source) for every parameter: what reports print."""
        rows = [("robot.name", self.name, self.sources.get("robot.name", ""))]
        for sec, values in self.as_dict().items():
            if sec == "robot":
                continue
            for key, value in values.items():
                rows.append((f"{sec}.{key}", value, self.sources.get(f"{sec}.{key}", "")))
        return rows

    def replace(self, changes: Mapping[str, Any]) -> "RobotParams":
        """A validated copy with dotted keys changed, e.g. ``{"chains.rod_spacing_m": 0.012}``."""
        if not isinstance(changes, Mapping):
            raise ParameterError(f"RobotParams.replace takes a dict of dotted keys, e.g. "
                                 f"{{'chains.connecting_constraints': 16}}, got {type(changes).__name__}")
        data = self.as_dict()
        changed = dict(self.changes)
        for key, value in changes.items():
            value = _plain(value)
            sec, _, name = key.partition(".")
            if sec not in data or name not in data[sec]:
                raise ParameterError(f"{self.path}: cannot replace unknown parameter {key!r}; "
                                     f"known: {', '.join(k for k, _, _ in self.parameter_table())}")
            old = data[sec][name]
            if value != old:
                changed[key] = list(value) if isinstance(value, tuple) else value
            data[sec][name] = value
        data["sources"] = dict(self.sources)
        try:
            new = _from_dict(data, self.path)
        except ParameterError as exc:    # the file is fine: the replaced value is not
            raise ParameterError(f"RobotParams.replace({dict(changes)!r}): "
                                 f"{str(exc).removeprefix(f'{self.path}: ')}") from None
        return dataclasses.replace(new, changes=changed) if changed else new


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as the Python numbers and lists a TOML file would give."""
    if hasattr(value, "tolist") and type(value).__module__ == "numpy":
        return value.tolist()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def require_coaxial(robot: RobotParams) -> None:
    """Refuse ``geometry.motor_distance_m > 0``: no engine models non-coaxial motors (l_AB > 0).

    The reference model, the MuJoCo generator and the Exudyn builder all
    call this, so the three refuse the same robots with the same message.
    """
    d = robot.geometry.motor_distance_m
    if d != 0.0:
        raise ParameterError(f"{robot.path}: [geometry] motor_distance_m = {d:g}: non-coaxial motors (l_AB > 0) "
                             "are not modelled by any cpr_sim engine (reference, MuJoCo, Exudyn); set it to 0")


def _from_dict(data: Mapping[str, Any], path: str) -> RobotParams:
    def fail(msg: str) -> ParameterError:
        return ParameterError(f"{path}: {msg}")

    known = set(_SECTIONS) | {"robot", "sources"}
    for sec in data:
        if sec not in known:
            raise fail(f"unknown section [{sec}]; expected one of {', '.join(sorted(known))}")
    robot_sec = data.get("robot")
    if not isinstance(robot_sec, Mapping) or "name" not in robot_sec:
        raise fail("missing [robot] name; add a [robot] section with name = \"...\"")
    extra = set(robot_sec) - {"name"}
    if extra:
        raise fail(f"unknown key(s) in [robot]: {', '.join(sorted(extra))}")
    sections: dict[str, Any] = {}
    all_keys: list[str] = ["robot.name"]
    for sec, cls in _SECTIONS.items():
        raw = data.get(sec)
        if not isinstance(raw, Mapping):
            raise fail(f"missing section [{sec}]")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = set(raw) - set(names)
        if unknown:
            raise fail(f"unknown key(s) in [{sec}]: {', '.join(sorted(unknown))}; "
                       f"expected: {', '.join(names)} (units belong in the key name)")
        missing = [n for n in names if n not in raw]
        if missing:
            raise fail(f"[{sec}] missing key(s): {', '.join(missing)}")
        try:
            sections[sec] = cls(**{n: raw[n] for n in names})
        except ParameterError as exc:
            raise fail(str(exc)) from None
        all_keys += [f"{sec}.{n}" for n in names]
    sources = data.get("sources", {})
    if not isinstance(sources, Mapping):
        raise fail("[sources] must be a table of \"section.key\" = \"given: ...\" | \"assumed: ...\"")
    bad = set(sources) - set(all_keys)
    if bad:
        raise fail(f"[sources] names unknown parameter(s): {', '.join(sorted(bad))}")
    lacking = [k for k in all_keys if k not in sources]
    if lacking:
        raise fail(f"[sources] has no entry for: {', '.join(lacking)}; say \"given: ...\" or \"assumed: ...\"")
    for k, v in sources.items():
        if not isinstance(v, str) or not v.strip().lower().startswith(("given", "assumed")):
            raise fail(f"[sources] \"{k}\" must start with 'given' or 'assumed', got {v!r}")
    name = robot_sec["name"]
    if not isinstance(name, str) or not name.strip():
        raise fail("[robot] name must be a non-empty string")
    try:
        return RobotParams(name=name, sources=dict(sources), path=path, **sections)
    except ParameterError as exc:
        msg = str(exc)
        raise (exc if msg.startswith(path) else fail(msg)) from None


def robot_from_dict(data: Mapping[str, Any], *, label: str = "<memory>") -> RobotParams:
    """A validated robot from nested dicts of the TOML's shape (``as_dict()`` plus a ``sources`` table)."""
    return _from_dict(data, label)


def robot_names() -> list[str]:
    """Names of the packaged robots (``load_robot(NAME)`` / ``--robot NAME``)."""
    from .data import packaged_names

    return packaged_names("robots")


def load_robot(path: str | Path | None = None) -> RobotParams:
    """Load and validate a robot: a TOML file, a packaged robot's name, or (None) the packaged default.

    A path that is an existing file is read; otherwise a bare name (no
    suffix, no directory) is looked up among the packaged robots
    (:func:`robot_names`). Raises :class:`ParameterError` naming the file and
    the key for a missing file, a TOML syntax error, missing/unknown keys,
    wrong types, non-finite or non-physical values, or a missing
    ``[sources]`` entry.
    """
    from .data import packaged

    if path is None:
        path = DEFAULT_ROBOT_NAME
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"load_robot takes a robot file's path or a packaged robot's name, got {type(path).__name__}"
                        + (" (already a loaded robot: use it as it is)" if isinstance(path, RobotParams) else ""))
    p = Path(path)
    if p.is_file():
        try:
            text, label = p.read_text(), str(p)
        except UnicodeDecodeError:
            raise ParameterError(f"{p}: not a text file (binary content); a robot file is TOML text") from None
    else:
        res = packaged("robots", str(path)) if p.suffix == "" and p.name == str(path) else None
        if res is None:
            raise ParameterError(f"{p}: robot file not found; give a robot TOML file or a packaged robot "
                                 f"({', '.join(robot_names())}; the default is {DEFAULT_ROBOT_NAME})")
        text, label = res.read_text(), str(res)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ParameterError(f"{label}: not a text file (binary content); a robot file is TOML text") from None
    return _from_dict(data, label)


def robot_to_toml(robot: RobotParams) -> str:
    """The robot's parameters and sources as a TOML document that :func:`load_robot` reads back equal.

    Written from the object (a derived robot's changed values included), never
    copied from its file; a header comment names where it came from.
    """
    import tomli_w

    data: dict[str, Any] = robot.as_dict()
    data["sources"] = dict(robot.sources)
    origin = robot.origin.replace(robot.path, Path(robot.path).name)
    head = (f"# Robot parameters of {robot.name!r}, written by cpr_sim from {origin}.\n"
            "# SI units in the key names; [sources] says which values are given (paper) or assumed.\n\n")
    return head + tomli_w.dumps(data)
