"""Joint-space paths every engine uses: the assembly pose, σ/δ coordinates and the approach path.

Every engine (reference, MuJoCo, Exudyn) assembles the robot at the
unstressed hanging pose, both motors at :data:`ASSEMBLY_ANGLE_RAD`, and
reaches a configuration from there along waypoints (:func:`motor_path`).

Joint space is described by σ = (q₁ + q₂)/2 (direction of the chains'
bisector, roughly the EE direction) and δ = (q₁ − q₂)/2 (half the angle
between the clamps). Every command and the validation reach a configuration
(σ, δ) from the hanging pose (σ, δ) = (−90°, 0) through (−90°, ±40°) and
then (σ, ±40°), the sign of δ's (:func:`default_approach`): a path that
stays in the stable region (1) of every model on the default robot, so that
the reference and both engines land on the same equilibrium branch. A caller
passes ``approach=None`` for this default, an explicit list of waypoints for
another path, and ``()`` for the straight segment from the assembly pose.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["ASSEMBLY_ANGLE_RAD", "ASSEMBLY_Q_RAD", "MOTOR_RANGE_DEG", "motor_range_error", "motor_pair",
           "APPROACH_DELTA_DEG", "sd_to_q", "q_to_sd", "approach_waypoints", "default_approach", "resolve_approach",
           "motor_path", "describe_approach"]

Waypoints = Sequence[Sequence[float]]

#: Motor angle at which every engine assembles the robot (each motor): both
#: clamps at -90 deg, i.e. all rods straight and hanging along gravity (-y).
#: This is the unstressed state, stable under the EE weight, and the cold
#: start of the reference model's continuation.
ASSEMBLY_ANGLE_RAD = -math.pi / 2

#: The motor angles every engine takes: within one turn of zero (the servos' range in the exported MJCF);
#: beyond it a continuation from the assembly pose would step on for ever (|q| = 1e10 rad).
MOTOR_RANGE_DEG = 360.0


def motor_range_error(q_rad: Sequence[float], what: str) -> str:
    """"" if every angle of ``q_rad`` (radians, finite) lies within ±:data:`MOTOR_RANGE_DEG`, else a sentence saying
    what is wrong, in degrees, for an error message about ``what`` (e.g. "q_a")."""
    q = [float(x) for x in q_rad]
    if max((abs(x) for x in q), default=0.0) <= math.radians(MOTOR_RANGE_DEG):
        return ""
    deg = ", ".join(f"{math.degrees(x):.6g}" for x in q)
    return (f"{what} must lie within ±{MOTOR_RANGE_DEG:g} deg (one turn), got [{deg}] deg; the motor angles are in "
            "radians")


#: The two-motor assembly pose (q_a1, q_a2) of the RFRFR robot.
ASSEMBLY_Q_RAD = (ASSEMBLY_ANGLE_RAD, ASSEMBLY_ANGLE_RAD)

#: Half-opening δ (deg) of the validation's approach path.
APPROACH_DELTA_DEG = 40.0


def sd_to_q(sigma_deg: float, delta_deg: float) -> tuple[float, float]:
    """(σ, δ) → motor angles (q₁, q₂) in degrees."""
    return (sigma_deg + delta_deg, sigma_deg - delta_deg)


def q_to_sd(q1_deg: float, q2_deg: float) -> tuple[float, float]:
    """Motor angles (q₁, q₂) in degrees → (σ, δ)."""
    return (0.5 * (q1_deg + q2_deg), 0.5 * (q1_deg - q2_deg))


def approach_waypoints(sigma_deg: float, delta_sign: float = 1.0) -> list[tuple[float, float]]:
    """Waypoints (rad) from the assembly pose to (σ, ±40°), through (−90°, ±40°) (the sign of ``delta_sign``)."""
    d = math.copysign(APPROACH_DELTA_DEG, delta_sign)
    pts = [sd_to_q(-90.0, d)]
    if abs(sigma_deg + 90.0) > 1e-9:
        pts.append(sd_to_q(sigma_deg, d))
    return [(math.radians(a), math.radians(b)) for a, b in pts]


def default_approach(q_target_rad: Sequence[float]) -> list[tuple[float, float]]:
    """The default approach waypoints (rad) to ``q_target_rad``: through (−90°, ±40°) and (σ, ±40°) of the target.

    δ keeps the target's sign, so the path never closes the clamps through
    δ = 0 on its way, where the two chains' lens snaps (T2a). A target on the
    stretched line δ = 0 (the assembly pose included) is reached straight,
    along that line: opening to ±40° and closing again would cross the fold.
    """
    q = motor_pair(q_target_rad, "the target motor angles")
    sigma, delta = q_to_sd(math.degrees(q[0]), math.degrees(q[1]))
    if abs(delta) < 1e-9:
        return []
    return approach_waypoints(sigma, -1.0 if delta < 0 else 1.0)


def resolve_approach(q_target_rad: Sequence[float], approach: Waypoints | None) -> list[tuple[float, float]]:
    """``approach`` as a list of waypoints (rad): ``None`` → :func:`default_approach`; ``()`` → straight.
    ValueError (one line) if the target or a waypoint is not two finite angles within one turn."""
    q = motor_pair(q_target_rad, "the target motor angles")
    if approach is None:
        return default_approach(q)
    try:
        points = list(approach)
    except TypeError:
        raise ValueError(f"the approach waypoints must be a sequence of (q1, q2) pairs in rad, got {approach!r}") from None
    return [motor_pair(w, f"approach waypoints[{i}]", " (waypoints: a sequence of such pairs)")
            for i, w in enumerate(points)]


def describe_approach(waypoints: Waypoints) -> str:
    """A one-line description of the path through ``waypoints`` (rad), for messages."""
    if not waypoints:
        return "straight from the assembly pose (-90, -90) deg"
    pts = ", ".join(f"({math.degrees(a):.4g}, {math.degrees(b):.4g})" for a, b in waypoints)
    return f"from the assembly pose (-90, -90) deg via {pts} deg"


def motor_pair(w: Sequence[float], what: str, hint: str = "") -> tuple[float, float]:
    """``w`` as two motor angles (rad, finite, within ±:data:`MOTOR_RANGE_DEG`), or a one-line ValueError about
    ``what`` (``hint`` added to it, e.g. " (waypoints: a sequence of such pairs)")."""
    try:
        t = tuple(float(v) for v in w)
    except (TypeError, ValueError):      # a number (a flat list of waypoints), a string
        t = ()
    if len(t) != 2 or not all(math.isfinite(v) for v in t):
        raise ValueError(f"{what} must be two finite motor angles in rad{hint}, got {w!r}")
    err = motor_range_error(t, what)
    if err:
        raise ValueError(err + hint)
    return t


def motor_path(q_target_rad: Sequence[float], approach: Waypoints | None) -> list[tuple[float, float]]:
    """Points (rad) from the assembly pose through ``approach`` (:func:`resolve_approach`) to ``q_target_rad``."""
    q = motor_pair(q_target_rad, "the target motor angles")
    return [ASSEMBLY_Q_RAD, *resolve_approach(q, approach), q]
