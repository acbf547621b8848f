"""A family of robot files for testing every model beyond the default one.

Each member is the default robot file with a few dotted-key changes (n_b, masses, lengths, rod diameter,
rod counts); the reference model reads the chains' torsion ``with_rod_torsion`` (the equivalent beam of the
detailed models). Used by ``tests/exudyn/test_robot_family.py`` and ``scripts/robot_family_settle.py``.
"""

from __future__ import annotations

from typing import Any

from ..params import RobotParams, load_robot

__all__ = ["ROBOT_FAMILY", "family_member"]

#: member name -> dotted-key changes of the default robot file
ROBOT_FAMILY: dict[str, dict[str, Any]] = {
    **{f"nb{n}": {"chains.connecting_constraints": n} for n in (4, 8, 12, 16, 24, 32, 50, 64)},
    "ee_0.10kg": {"end_effector.mass_kg": 0.10},
    "ee_0.35kg": {"end_effector.mass_kg": 0.35},
    "spacer_0.5g": {"spacers.mass_kg": 0.0005},
    "spacer_6g": {"spacers.mass_kg": 0.006},
    "L_0.45m": {"geometry.flexible_length_m": 0.45},
    "L_0.65m": {"geometry.flexible_length_m": 0.65},
    "d_1.6mm": {"rods.diameter_m": 0.0016},
    "d_2.5mm": {"rods.diameter_m": 0.0025},
    "inner_2": {"chains.inner_rods": 2},
    "inner_6": {"chains.inner_rods": 6, "chains.outer_chain_offset_m": 0.035},
    "outer_1": {"chains.outer_rods": 1},
    "outer_3": {"chains.outer_rods": 3, "chains.outer_chain_offset_m": 0.03},
}


def family_member(name: str) -> RobotParams:
    """The robot of family member ``name`` (a key of :data:`ROBOT_FAMILY`)."""
    return load_robot("rfrfr_prototype").replace({**ROBOT_FAMILY[name], "chains.torsion_reading": "with_rod_torsion"})
