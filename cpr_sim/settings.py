"""One way to declare and validate numerical settings (solvers, engines, floods).

Settings are frozen dataclasses whose fields carry their own rule::

    @dataclass(frozen=True)
    class MySettings:
        steps: int = setting(10, integer(minimum=1))
        tol: float = setting(1e-8, positive())

        def __post_init__(self) -> None:
            validate(self)              # then any rule that ties fields together

:func:`validate` checks every field that has a rule and raises
:class:`SettingsError` naming the class, the field, the value and what is
expected (``MySettings.tol = -1: must be > 0``). Physical robot parameters
are not settings: they come from the robot file (:mod:`cpr_sim.params`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["SettingsError", "setting", "validate", "positive", "non_negative", "finite", "integer", "choice",
           "flag", "interval", "replace_settings"]

#: a rule returns None when the value is fine, else what is expected ("must be > 0")
Rule = Callable[[Any], "str | None"]


class SettingsError(ValueError):
    """A numerical setting is out of range (the message names the class and the field)."""


def setting(default: Any = dataclasses.MISSING, rule: Rule | None = None, *,
            default_factory: Callable[[], Any] | Any = dataclasses.MISSING) -> Any:
    """A dataclass field with a validation rule (see :func:`validate`)."""
    meta = {"rule": rule} if rule is not None else {}
    if default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def validate(obj: Any) -> None:
    """Check every field of the dataclass ``obj`` that carries a rule; raise :class:`SettingsError`."""
    cls = type(obj).__name__
    for f in dataclasses.fields(obj):
        rule = f.metadata.get("rule")
        if rule is None:
            continue
        value = getattr(obj, f.name)
        why = rule(value)
        if why is not None:
            raise SettingsError(f"{cls}.{f.name} = {value!r}: {why}")


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def finite() -> Rule:
    """A finite number (any sign)."""
    return lambda v: None if _is_number(v) else "must be a finite number"


def positive() -> Rule:
    """A finite number > 0."""
    return lambda v: ("must be a finite number" if not _is_number(v) else None if v > 0 else "must be > 0")


def non_negative() -> Rule:
    """A finite number >= 0."""
    return lambda v: ("must be a finite number" if not _is_number(v) else None if v >= 0 else "must be >= 0")


def interval(low: float, high: float, *, closed: bool = False) -> Rule:
    """A finite number in (low, high), or [low, high] with ``closed``."""
    text = f"must be in [{low:g}, {high:g}]" if closed else f"must be in ({low:g}, {high:g})"

    def rule(v: Any) -> str | None:
        if not _is_number(v):
            return "must be a finite number"
        ok = low <= v <= high if closed else low < v < high
        return None if ok else text
    return rule


def integer(*, minimum: int = 1) -> Rule:
    """An integer (not a bool, not a float) >= ``minimum``."""
    return lambda v: (None if isinstance(v, int) and not isinstance(v, bool) and v >= minimum
                      else f"must be an integer >= {minimum}")


def optional(rule: Rule) -> Rule:
    """None (the default chosen elsewhere) or what ``rule`` accepts."""
    def check(v: Any) -> str | None:
        why = None if v is None else rule(v)
        return None if why is None else f"{why} (or None)"
    return check


def choice(options: Sequence[Any]) -> Rule:
    """One of ``options``."""
    opts = tuple(options)
    return lambda v: None if v in opts else f"expected one of {', '.join(map(str, opts))}"


def flag() -> Rule:
    """True or False."""
    return lambda v: None if isinstance(v, bool) else "must be True or False"


def replace_settings(obj: Any, **changes: Any) -> Any:
    """A validated copy of the settings dataclass ``obj`` with some fields changed (unknown names refused)."""
    names = {f.name for f in dataclasses.fields(obj)}
    unknown = sorted(set(changes) - names)
    if unknown:
        raise SettingsError(f"unknown {type(obj).__name__} field(s) {unknown}; known: {sorted(names)}")
    return dataclasses.replace(obj, **changes)
