"""Joint-space paths every engine uses: the assembly pose, σ/δ coordinates and the approach path.

Every engine (reference, MuJoCo, Exudyn) assembles the robot at the
unstressed hanging pose, both motors at :data:`ASSEMBLY_ANGLE_RAD`, and
reaches a configuration from there along waypoints (:func:`motor_path`).

The validation describes joint space by σ = (q₁ + q₂)/2 (direction of the
chains' bisector, roughly the EE direction) and δ = (q₁ − q₂)/2 (half the
angle between the clamps), and reaches every configuration from the hanging
pose (σ, δ) = (−90°, 0) through (−90°, 40°) and then (σ, 40°)
(:func:`approach_waypoints`): a path that stays in the stable region (1) of
every model on the default robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["ASSEMBLY_ANGLE_RAD", "ASSEMBLY_Q_RAD", "APPROACH_DELTA_DEG", "sd_to_q", "approach_waypoints",
           "motor_path"]

#: Motor angle at which every engine assembles the robot (each motor): both
#: clamps at -90 deg, i.e. all rods straight and hanging along gravity (-y).
#: This is the unstressed state, stable under the EE weight, and the cold
#: start of the reference model's continuation.
ASSEMBLY_ANGLE_RAD = -math.pi / 2

#: The two-motor assembly pose (q_a1, q_a2) of the RFRFR robot.
ASSEMBLY_Q_RAD = (ASSEMBLY_ANGLE_RAD, ASSEMBLY_ANGLE_RAD)

#: Half-opening δ (deg) of the validation's approach path.
APPROACH_DELTA_DEG = 40.0


def sd_to_q(sigma_deg: float, delta_deg: float) -> tuple[float, float]:
    """(σ, δ) → motor angles (q₁, q₂) in degrees."""
    return (sigma_deg + delta_deg, sigma_deg - delta_deg)


def approach_waypoints(sigma_deg: float) -> list[tuple[float, float]]:
    """Waypoints (rad) from the assembly pose to (σ, 40°), through (−90°, 40°)."""
    pts = [sd_to_q(-90.0, APPROACH_DELTA_DEG)]
    if abs(sigma_deg + 90.0) > 1e-9:
        pts.append(sd_to_q(sigma_deg, APPROACH_DELTA_DEG))
    return [(math.radians(a), math.radians(b)) for a, b in pts]


def motor_path(q_target_rad: Sequence[float], approach: Sequence[Sequence[float]] | None) -> list[tuple[float, float]]:
    """Waypoints (rad) from the assembly pose through ``approach`` to ``q_target_rad``."""
    pts = [ASSEMBLY_Q_RAD]
    for i, w in enumerate(approach or ()):
        w = tuple(float(v) for v in w)
        if len(w) != 2 or not all(math.isfinite(v) for v in w):
            raise ValueError(f"approach[{i}] must be two finite motor angles in rad, got {w!r}")
        pts.append(w)
    q = tuple(float(v) for v in q_target_rad)
    if len(q) != 2 or not all(math.isfinite(v) for v in q):
        raise ValueError(f"q_a_rad must be two finite motor angles in rad, got {q_target_rad!r}")
    pts.append(q)
    return pts
