"""Motor ramps, their histories and event detection, shared by every engine.

A :class:`Ramp` is a straight path in joint space (start and end motor
angles) run at a rate (dynamic engines) or in a number of steps (static
continuation). Running it in an engine fills a :class:`History`: one row per
recorded sample with the motor angles, the EE pose, the out-of-plane
displacement, the kinetic energy and the constraint violation, plus
engine-specific columns (e.g. the lowest stability eigenvalue). Event
detectors turn a history into :class:`Event` records carrying the motor
angles ``q_exp`` and EE position ``p_exp`` at the last state before the
event, as in the paper's Section 5.

Angles are radians internally; ``Ramp.from_degrees`` and the CLI take
degrees. Histories save to ``.npz`` (arrays + JSON metadata) and ``.csv``
(every ``*_rad`` column followed by its ``*_deg`` twin, phases by name).
The engine state of each sample (``engine_state``: MuJoCo ``qpos``, Exudyn
ODE2 coordinates) and the rods' centre-lines (``rod_centrelines_m``, shape
``(rods, points, 3)``, rod names in ``metadata["rods"]``) are kept in the
``.npz`` only, so that a saved history can be re-rendered or re-plotted.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from .io import atomic_write
from .paths import MOTOR_RANGE_DEG, motor_pair

__all__ = [
    "SettledState",
    "RampError",
    "Ramp",
    "History",
    "Event",
    "EventKind",
    "Mode",
    "detect_snap",
    "detect_out_of_plane",
    "detect_sign_change",
    "NPZ_ONLY_COLUMNS",
]

#: History columns too wide for the CSV: written to the ``.npz`` only.
NPZ_ONLY_COLUMNS = ("engine_state", "rod_centrelines_m")


@dataclass(frozen=True)
class SettledState:
    """An engine's state brought to rest at fixed motor angles (stable-point comparison)."""

    engine: str
    q_a_rad: tuple[float, float]
    ee_position_m: tuple[float, float, float]
    ee_rotation: tuple[tuple[float, float, float], ...]
    converged: bool
    message: str = ""
    residual: float = float("nan")  # engine-specific: kinetic energy (J) or static residual norm
    stable: bool | None = None      # the engine's own stability verdict where it has one (None: not assessed)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _real(x: Any) -> float:
    """``x`` as a float, NaN if it is not a real number (a string, None, a bool, a complex)."""
    if isinstance(x, (bool, str)) or x is None:
        return math.nan
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


class RampError(ValueError):
    """A ramp is ill-defined (non-finite angles, non-positive rate, outside joint limits)."""


@dataclass(frozen=True)
class Ramp:
    """A straight joint-space path ``start -> end`` (radians).

    ``rate_rad_per_s`` is the speed of the motor that moves most (dynamic
    engines); ``steps`` the number of equal static increments (static
    engines). ``hold_s`` is a settling time at the start angles before the
    motors move, and ``dwell_s`` one at the end.
    """

    start_rad: tuple[float, float]
    end_rad: tuple[float, float]
    rate_rad_per_s: float = math.radians(2.0)
    steps: int = 100
    hold_s: float = 1.0
    dwell_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ("start_rad", "end_rad"):
            try:
                v = motor_pair(getattr(self, name), f"Ramp.{name}", " (Ramp.from_degrees takes degrees)")
            except ValueError as exc:
                raise RampError(str(exc)) from None
            object.__setattr__(self, name, v)
        rate = _real(self.rate_rad_per_s)
        if not (math.isfinite(rate) and rate > 0):
            raise RampError(f"Ramp.rate must be finite and > 0, got {self.rate_rad_per_s!r} rad/s")
        object.__setattr__(self, "rate_rad_per_s", rate)
        steps = _real(self.steps)
        if not (math.isfinite(steps) and steps.is_integer() and steps >= 1):
            raise RampError(f"Ramp.steps must be an integer >= 1, got {self.steps!r}")
        object.__setattr__(self, "steps", int(steps))
        for name in ("hold_s", "dwell_s"):
            v = _real(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise RampError(f"Ramp.{name} must be finite and >= 0 s, got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)

    @classmethod
    def from_degrees(cls, start_deg: Sequence[float], end_deg: Sequence[float],
                     rate_deg_per_s: float = 2.0, **kw: Any) -> "Ramp":
        """Build a ramp from angles in degrees and a rate in deg/s (errors quote the degrees given)."""
        def fmt(v) -> str:
            try:
                return "(" + ", ".join(f"{float(x):g}" for x in v) + ")"
            except (TypeError, ValueError):
                return repr(v)

        for name, v in (("start", start_deg), ("end", end_deg)):
            try:
                ok = len(v) == 2 and all(math.isfinite(float(x)) for x in v)
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise RampError(f"ramp {name} must be two finite motor angles in degrees, got {fmt(v)}")
            if max(abs(float(x)) for x in v) > MOTOR_RANGE_DEG:
                raise RampError(f"ramp {name} must lie within ±{MOTOR_RANGE_DEG:g} deg (one turn), got {fmt(v)} deg")
        rate = _real(rate_deg_per_s)
        if not (math.isfinite(rate) and rate > 0):
            raise RampError(f"ramp rate must be finite and > 0 deg/s, got {rate_deg_per_s!r} deg/s")
        return cls(tuple(map(math.radians, start_deg)), tuple(map(math.radians, end_deg)),  # type: ignore[arg-type]
                   math.radians(rate), **kw)

    @property
    def delta_rad(self) -> np.ndarray:
        return np.asarray(self.end_rad) - np.asarray(self.start_rad)

    @property
    def travel_s(self) -> float:
        """Time the motors move (largest motor travel / rate)."""
        return float(np.max(np.abs(self.delta_rad))) / self.rate_rad_per_s

    @property
    def duration_s(self) -> float:
        return self.hold_s + self.travel_s + self.dwell_s

    def angles_at(self, t: float | np.ndarray) -> np.ndarray:
        """Motor angles (rad) at time ``t`` (s); shape (2,) or (len(t), 2)."""
        t = np.asarray(t, dtype=float)
        travel = self.travel_s
        frac = np.clip((t - self.hold_s) / travel, 0.0, 1.0) if travel > 0 else np.ones_like(t)
        return np.asarray(self.start_rad) + frac[..., None] * self.delta_rad

    def static_path(self) -> np.ndarray:
        """The ``steps + 1`` motor-angle points of a static continuation, shape (steps + 1, 2)."""
        f = np.linspace(0.0, 1.0, self.steps + 1)
        return np.asarray(self.start_rad) + f[:, None] * self.delta_rad

    def check_limits(self, lower_rad: Sequence[float], upper_rad: Sequence[float]) -> None:
        """Raise :class:`RampError` if the path leaves the box ``[lower, upper]`` (the path is straight)."""
        lo, hi = np.asarray(lower_rad, float), np.asarray(upper_rad, float)
        for name, q in (("start", np.asarray(self.start_rad)), ("end", np.asarray(self.end_rad))):
            bad = np.nonzero((q < lo) | (q > hi))[0]
            if bad.size:
                i = int(bad[0])
                raise RampError(
                    f"ramp {name} angle of motor {i + 1} = {math.degrees(q[i]):.2f} deg is outside the joint "
                    f"limits [{math.degrees(lo[i]):.1f}, {math.degrees(hi[i]):.1f}] deg; choose a path inside them")

    def to_dict(self) -> dict[str, Any]:
        return {"start_deg": [math.degrees(x) for x in self.start_rad],
                "end_deg": [math.degrees(x) for x in self.end_rad],
                "rate_deg_per_s": math.degrees(self.rate_rad_per_s), "steps": self.steps,
                "hold_s": self.hold_s, "dwell_s": self.dwell_s}


class EventKind(str, Enum):
    """What happened during a ramp (the value is the string stored in histories and result files)."""

    SNAP = "snap"                  # in-plane dynamic jump (kinetic energy takes off)
    OUT_OF_PLANE = "out_of_plane"  # |dp_z| departure beyond a threshold
    LIMIT_POINT = "limit_point"    # the static continuation cannot proceed (fold)
    BIFURCATION = "bifurcation"    # a stability eigenvalue changed sign
    FAILURE = "failure"            # the engine failed

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


class Mode(str, Enum):
    """The plane of the mode that loses stability at a bifurcation."""

    IN_PLANE = "in_plane"
    OUT_OF_PLANE = "out_of_plane"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


@dataclass(frozen=True)
class Event:
    """Something that happened during a ramp.

    ``kind``: an :class:`EventKind` (``"snap"``, ``"out_of_plane"``,
    ``"limit_point"``, ``"bifurcation"``, ``"failure"``; plain strings are
    converted). ``index`` is the history row of the last state BEFORE the
    event; ``q_exp_rad`` and ``p_exp_m`` are taken there. ``mode``: for a
    bifurcation, the plane of the mode that loses stability (None when the
    engine does not tell or the kind implies it). ``q_crossing_rad``: where an engine brackets the
    event more finely than its rows (the linear zero crossing of the stability eigenvalue between
    the last stable and the first unstable state), its estimate of the critical motor angles; None
    when ``q_exp_rad`` is the estimate (:attr:`q_critical_rad`).
    """

    kind: EventKind
    index: int
    time_s: float
    q_exp_rad: tuple[float, float]
    p_exp_m: tuple[float, float, float]
    detail: str = ""
    mode: Mode | None = None
    q_crossing_rad: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", EventKind(self.kind))
        if self.mode is not None:
            object.__setattr__(self, "mode", Mode(self.mode))
        if self.q_crossing_rad is not None:
            object.__setattr__(self, "q_crossing_rad", (float(self.q_crossing_rad[0]), float(self.q_crossing_rad[1])))

    @property
    def q_exp_deg(self) -> tuple[float, float]:
        return (math.degrees(self.q_exp_rad[0]), math.degrees(self.q_exp_rad[1]))

    @property
    def q_critical_rad(self) -> tuple[float, float]:
        """The engine's best estimate of the critical motor angles: the crossing where it has one, else q_exp."""
        return self.q_exp_rad if self.q_crossing_rad is None else self.q_crossing_rad

    @property
    def q_critical_deg(self) -> tuple[float, float]:
        q = self.q_critical_rad
        return (math.degrees(q[0]), math.degrees(q[1]))

    @property
    def out_of_plane(self) -> bool:
        """An out-of-plane departure, or a bifurcation whose mode is out of plane (TL)."""
        return self.kind is EventKind.OUT_OF_PLANE or self.mode is Mode.OUT_OF_PLANE

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["kind"] = self.kind.value
        if self.mode is None:
            del d["mode"]
        else:
            d["mode"] = self.mode.value
        if self.q_crossing_rad is None:
            del d["q_crossing_rad"]
        else:
            d["q_crossing_rad"] = list(self.q_crossing_rad)
        d["q_exp_deg"] = list(self.q_exp_deg)
        return d

    @classmethod
    def from_dict(cls, e: Mapping[str, Any]) -> "Event":
        """The event of :meth:`to_dict` (histories and result files of older versions lack the optional keys)."""
        qc = e.get("q_crossing_rad")
        return cls(e["kind"], int(e["index"]), float(e["time_s"]), tuple(e["q_exp_rad"]), tuple(e["p_exp_m"]),
                   e.get("detail", ""), e.get("mode"), None if qc is None else tuple(qc))


# Columns every engine fills; engines may add their own (``History.extra``).
_CORE = {
    "time_s": (),
    "q_a_rad": (2,),
    "ee_position_m": (3,),
    "ee_rotation": (3, 3),
    "kinetic_energy_j": (),
    "constraint_violation_m": (),
    "constraint_violation_rad": (),
}


@dataclass(repr=False)
class History:
    """Recorded samples of one ramp (columnar, growable, savable).

    ``delta_pz_m`` (out-of-plane EE displacement) is derived from the EE
    position and the reference plane ``z = plane_z_m``. ``phase_names``
    names the codes of an integer ``phase`` column (index = code), for the
    CSV and for readers of the saved file.
    """

    engine: str
    ramp: Ramp | None = None
    plane_z_m: float = 0.0
    metadata: dict[str, Any] = field(default_factory=dict)
    status: str = "running"
    message: str = ""
    events: list[Event] = field(default_factory=list)
    phase_names: tuple[str, ...] = ()
    _rows: dict[str, list[np.ndarray]] = field(default_factory=dict, repr=False)

    def append(self, *, time_s: float, q_a_rad: Sequence[float], ee_position_m: Sequence[float],
               ee_rotation: np.ndarray | None = None, kinetic_energy_j: float = float("nan"),
               constraint_violation_m: float = float("nan"), constraint_violation_rad: float = float("nan"),
               **extra: float | np.ndarray) -> None:
        """Add one sample. Extra keyword columns (scalars or arrays) are kept too."""
        row = {"time_s": time_s, "q_a_rad": q_a_rad, "ee_position_m": ee_position_m,
               "ee_rotation": np.eye(3) if ee_rotation is None else ee_rotation,
               "kinetic_energy_j": kinetic_energy_j, "constraint_violation_m": constraint_violation_m,
               "constraint_violation_rad": constraint_violation_rad, **extra}
        n = len(self)
        for key, value in row.items():
            arr = np.array(value, dtype=float)
            if key in _CORE and arr.shape != _CORE[key]:
                raise ValueError(f"History.append: {key} must have shape {_CORE[key]}, got {arr.shape}")
            col = self._rows.setdefault(key, [])
            if len(col) != n:
                if n and key not in _CORE:
                    col.extend([np.full(arr.shape, np.nan)] * (n - len(col)))
            col.append(arr)
        for key, col in self._rows.items():  # a column not given this time gets NaN
            if len(col) == n:
                col.append(np.full(col[-1].shape, np.nan))

    def __len__(self) -> int:
        col = self._rows.get("time_s")
        return 0 if col is None else len(col)

    def __repr__(self) -> str:
        span = ""
        if len(self):
            t = self["time_s"]
            span = f", {t[0]:.3g}-{t[-1]:.3g} s"
        events = "; ".join(f"{e.kind} at ({e.q_exp_deg[0]:.2f}, {e.q_exp_deg[1]:.2f}) deg" for e in self.events)
        return (f"History({self.engine}, {self.status}, {len(self)} samples{span}"
                f"{', events: ' + events if events else ''}: {self.message})")

    def __getitem__(self, key: str) -> np.ndarray:
        if key == "delta_pz_m":
            return self["ee_position_m"][:, 2] - self.plane_z_m
        if key not in self._rows:
            raise KeyError(f"history has no column {key!r}; columns: {', '.join(self.columns)}")
        return np.array(self._rows[key])

    @property
    def columns(self) -> list[str]:
        return list(self._rows) + ["delta_pz_m"]

    def event(self, kind: str) -> Event | None:
        """The first event of ``kind``, or None."""
        return next((e for e in self.events if e.kind == kind), None)

    def add_event(self, kind: EventKind | str, index: int, detail: str = "", mode: Mode | None = None,
                  q_crossing_rad: Sequence[float] | None = None) -> Event:
        """Record an event at history row ``index`` (the last state before it); ``q_crossing_rad``: see
        :class:`Event`."""
        q = self["q_a_rad"][index]
        p = self["ee_position_m"][index]
        ev = Event(kind, int(index), float(self["time_s"][index]), (float(q[0]), float(q[1])),
                   (float(p[0]), float(p[1]), float(p[2])), detail, mode,
                   None if q_crossing_rad is None else tuple(q_crossing_rad))
        self.events.append(ev)
        return ev

    # -- persistence ----------------------------------------------------------
    def _meta(self) -> dict[str, Any]:
        return {"engine": self.engine, "ramp": None if self.ramp is None else self.ramp.to_dict(),
                "plane_z_m": self.plane_z_m, "status": self.status, "message": self.message,
                "events": [e.to_dict() for e in self.events], "metadata": self.metadata,
                "phase_names": list(self.phase_names)}

    def save(self, path: str | Path) -> Path:
        """Write ``.npz`` (arrays + JSON metadata); also a ``.csv`` beside it. Safe to call repeatedly."""
        from .io import dumps, write_npz

        path = Path(path).with_suffix(".npz")
        arrays = {k: self[k] for k in self._rows}
        write_npz(path, __meta__=np.array(dumps(self._meta(), indent=None)), **arrays)
        self.to_csv(path.with_suffix(".csv"))
        return path

    def to_csv(self, path: str | Path) -> None:
        """One row per sample: every scalar and small-array column (``q_a_rad[0]``, ...), each ``*_rad``
        column followed by its ``*_deg`` twin, ``phase`` by name when ``phase_names`` is set; the
        :data:`NPZ_ONLY_COLUMNS` are left to the ``.npz``."""
        cols: list[tuple[str, np.ndarray]] = []
        for k in self._rows:
            if k in NPZ_ONLY_COLUMNS:
                continue
            a = self[k].reshape(len(self), -1)
            names = [k] if a.shape[1] == 1 else [f"{k}[{j}]" for j in range(a.shape[1])]
            cols += [(n, a[:, j]) for j, n in enumerate(names)]
            if k.endswith("_rad"):
                dk = k[:-4] + "_deg"
                cols += [(n.replace(k, dk, 1), np.degrees(a[:, j])) for j, n in enumerate(names)]
        cols.append(("delta_pz_m", self["delta_pz_m"] if len(self) else np.zeros(0)))
        lines = [",".join(c for c, _ in cols)]
        named = bool(self.phase_names)
        for i in range(len(self)):
            cells = []
            for name, col in cols:
                v = col[i]
                if named and name == "phase" and np.isfinite(v) and 0 <= int(v) < len(self.phase_names):
                    cells.append(self.phase_names[int(v)])
                else:
                    cells.append(f"{v:.10g}")
            lines.append(",".join(cells))
        text = "\n".join(lines) + "\n"
        atomic_write(path, lambda tmp: Path(tmp).write_text(text))

    @classmethod
    def load(cls, path: str | Path) -> "History":
        from .io import load_npz

        z = load_npz(Path(path).with_suffix(".npz"), required=("__meta__",))
        meta = json.loads(str(z["__meta__"]))
        rows = {k: list(v) for k, v in z.items() if k != "__meta__"}
        ramp = None
        if meta["ramp"] is not None:
            r = meta["ramp"]
            ramp = Ramp.from_degrees(r["start_deg"], r["end_deg"], r["rate_deg_per_s"], steps=r["steps"],
                                     hold_s=r["hold_s"], dwell_s=r["dwell_s"])
        h = cls(meta["engine"], ramp, meta["plane_z_m"], meta["metadata"], meta["status"], meta["message"],
                phase_names=tuple(meta.get("phase_names", ())))
        h._rows = rows
        for e in meta["events"]:
            h.events.append(Event.from_dict(e))
        return h


# --------------------------------------------------------------------------- #
# Event detection
# --------------------------------------------------------------------------- #
def detect_snap(history: History, *, factor: float = 100.0, window: int = 50, floor_j: float = 1e-9,
                column: str = "kinetic_energy_j", start_index: int = 0) -> Event | None:
    """Find a snap: the kinetic energy jumping ``factor`` times above its running level.

    The running level is the median of the previous ``window`` samples (and
    at least ``floor_j``, so numerical noise near zero does not trigger).
    The event is recorded at the last sample before the jump started (the
    sample where the energy first exceeded ``sqrt(factor)`` times the level,
    minus one), which is where ``q_exp`` / ``p_exp`` are read.
    Returns the event (also appended to ``history.events``) or None.
    """
    ke = history[column]
    n = len(ke)
    for i in range(max(start_index, 1), n):
        lo = max(start_index, i - window)
        win = ke[lo:i]
        win = win[np.isfinite(win)]     # static steps record no kinetic energy (NaN): no running level yet
        if not win.size:
            continue
        level = max(float(np.median(win)), floor_j)
        if ke[i] > factor * level:
            j = i
            onset = math.sqrt(factor) * level
            while j > lo and ke[j - 1] > onset:
                j -= 1
            idx = max(j - 1, 0)
            return history.add_event("snap", idx, f"kinetic energy {ke[i]:.3g} J > {factor:g} x running level "
                                                  f"{level:.3g} J at t = {history['time_s'][i]:.3f} s")
    return None


def detect_out_of_plane(history: History, *, threshold_m: float = 2e-3, start_index: int = 0) -> Event | None:
    """Find the out-of-plane departure: |Δp_z| exceeding ``threshold_m`` (recorded one sample before)."""
    dz = np.abs(history["delta_pz_m"])
    hits = np.nonzero(dz[start_index:] > threshold_m)[0]
    if hits.size == 0:
        return None
    i = int(hits[0]) + start_index
    return history.add_event("out_of_plane", max(i - 1, 0),
                             f"|dp_z| = {dz[i] * 1e3:.3f} mm > {threshold_m * 1e3:.3f} mm at t = "
                             f"{history['time_s'][i]:.3f} s")


def detect_sign_change(history: History, column: str, *, kind: str = "bifurcation",
                       start_index: int = 0) -> Event | None:
    """Find where ``column`` (e.g. the lowest stability eigenvalue) first goes from > 0 to <= 0."""
    v = history[column]
    for i in range(max(start_index, 1), len(v)):
        if v[i - 1] > 0 and v[i] <= 0:
            return history.add_event(kind, i - 1, f"{column} changed sign: {v[i - 1]:.4g} -> {v[i]:.4g}")
    return None
