"""Chains of parallel rods: equivalent-beam stiffness (paper Appendix A) and layout.

A chain is a bundle of ``n`` rods stacked along z (normal to the motion
plane) at spacing ``h`` and tied by ``n_b`` rigid connecting constraints
(spacers). The reference model represents it by one equivalent beam with

    K = diag(K_x, K_y, K_z)  =  (in-plane bending, out-of-plane bending, torsion).

Paper, Eq. 15 / Appendix A (rods clamped-clamped between spacers, springs in
series and parallel), with I = pi d^4 / 64 of one rod:

    inner chain (4 rods):      K = E I diag(4, 48 n_b^2, 60 n_b^2 h^2)
    one outer chain (2 rods):  K = E I diag(2, 24 n_b^2, 12 n_b^2 h^2)

The torsion entry is not a torsional stiffness as printed. Appendix A finds
the segment stiffness k_zs = 60 E I h^2 / L_s^3 (N m/rad), sums n_b of them
in series to k_z = 60 n_b^2 h^2 E I / L^3 and then "normalises over L^3",
which leaves E I h^2 (N m^4), not N m^2. Two readings are offered:

``"literal"`` (the packaged robot ``rfrfr_paper_eq15``)
    K_z = 60 n_b^2 h^2 E I with h in metres, exactly as printed. With h = 10 mm
    the inner chain's K_z / K_x = 15 n_b^2 h^2 = 0.096 at n_b = 8, for which
    the out-of-plane (TL) instability appears near the motor axis and
    disappears between n_b = 32 and 50, as the paper's Fig. 15 shows. This is
    evidently what the paper's code computed, so it reproduces the paper.
``"consistent"``
    K_z = 60 n_b^2 (h / L)^2 E I: multiply the segment-series stiffness by L
    instead of L^3, which is a torsional stiffness in N m^2. With the same h
    the ratio is ~3x larger and TL is lost before n_b = 32.
``"with_rod_torsion"``
    The consistent term plus the rods' own Saint-Venant torsion, n G J
    (G = E / (2 (1 + nu)), J = pi d^4 / 32), which Appendix A neglects
    ("we neglect the torsion that acts on each beam"). With nu = 0.3 this is
    0.77 E I per rod, larger than the spacer term at n_b = 8: it is the
    equivalent beam of the detailed MuJoCo/Exudyn models, which twist every
    rod about its own axis. It is the default (packaged robot
    ``rfrfr_prototype``) because the detailed models confirm it: on the
    symmetric opening their TL lies within a few degrees of this reading's,
    and ~45 deg from the literal one (README, validation report).

The in-plane bending entry (n E I) and the out-of-plane one are common to
all readings.

The bending entries are dimensionally sound; only K_x (in-plane, 4 E I and
2 E I: rods in parallel, no coupling since they are stacked along z) is
independent of n_b. The detailed MuJoCo/Exudyn models do not use these
formulas: they model rods and spacers one by one, which is how the
validation tests whether the equivalent beam is right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import ParameterError, RobotParams

__all__ = [
    "TORSION_READINGS",
    "ChainStiffness",
    "chain_stiffness",
    "inner_chain_stiffness",
    "outer_chain_stiffness",
    "leg_stiffnesses",
    "outer_tip_mass_kg",
    "rod_z_offsets",
    "spacer_arclengths",
]

TORSION_READINGS = ("literal", "consistent", "with_rod_torsion")

# Eq. 15 coefficients per rod count: (in-plane, out-of-plane, torsion).
# The paper derives 4 and 2 rods; the torsion coefficient is the sum over the
# rods of 12 (d_i / h)^2 with d_i the rod's distance from the chain centreline
# in units of h -- 2 * 12 * (1/4 + 9/4) = 60 for 4 rods -- except that the
# paper prints 12 (not 6 = 2 * 12 / 4) for the 2-rod outer chain; we keep the
# printed values for n = 2, 4 (the paper's model) and use the general sum for
# other counts.
_PAPER_COEFFS = {4: (4.0, 48.0, 60.0), 2: (2.0, 24.0, 12.0)}


@dataclass(frozen=True)
class ChainStiffness:
    """Equivalent-beam stiffness of one chain, in the paper's order (N m^2)."""

    in_plane_nm2: float       # K_x: bending about the axis normal to the motion plane
    out_of_plane_nm2: float   # K_y
    torsion_nm2: float        # K_z

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.in_plane_nm2, self.out_of_plane_nm2, self.torsion_nm2)

    def scaled(self, factor: float) -> "ChainStiffness":
        return ChainStiffness(factor * self.in_plane_nm2, factor * self.out_of_plane_nm2, factor * self.torsion_nm2)

    @property
    def torsion_to_bending(self) -> float:
        """K_z / K_x: the ratio that governs the TL instability (see SPEC.md)."""
        return self.torsion_nm2 / self.in_plane_nm2


def _coefficients(n_rods: int) -> tuple[float, float, float]:
    if n_rods in _PAPER_COEFFS:
        return _PAPER_COEFFS[n_rods]
    # General rule of Appendix A: parallel rods, clamped-clamped segments.
    offsets = (np.arange(n_rods) - 0.5 * (n_rods - 1))  # in units of h
    return (float(n_rods), 12.0 * n_rods, float(12.0 * np.sum(offsets**2)))


def chain_stiffness(
    youngs_modulus_pa: float,
    diameter_m: float,
    n_rods: int,
    connecting_constraints: int,
    rod_spacing_m: float,
    flexible_length_m: float,
    torsion_reading: str = "with_rod_torsion",
    poisson_ratio: float = 0.3,
) -> ChainStiffness:
    """Equivalent stiffness of a chain of ``n_rods`` rods (paper Eq. 15).

    Parameters are SI; ``torsion_reading`` is one of :data:`TORSION_READINGS`
    (module docstring); ``poisson_ratio`` only enters ``"with_rod_torsion"``.
    Raises :class:`ParameterError` for non-physical input.
    """
    for name, v in (("youngs_modulus_pa", youngs_modulus_pa), ("diameter_m", diameter_m),
                    ("rod_spacing_m", rod_spacing_m), ("flexible_length_m", flexible_length_m)):
        if not np.isfinite(v) or v <= 0:
            raise ParameterError(f"chain_stiffness: {name} must be finite and > 0, got {v!r}")
    if n_rods < 1 or connecting_constraints < 1:
        raise ParameterError(f"chain_stiffness: n_rods and connecting_constraints must be >= 1, "
                             f"got {n_rods}, {connecting_constraints}")
    if torsion_reading not in TORSION_READINGS:
        raise ParameterError(f"chain_stiffness: torsion_reading must be one of {TORSION_READINGS}, "
                             f"got {torsion_reading!r}")
    ei = youngs_modulus_pa * np.pi * diameter_m**4 / 64.0
    nb = float(connecting_constraints)
    cx, cy, cz = _coefficients(n_rods)
    h_eff = rod_spacing_m if torsion_reading == "literal" else rod_spacing_m / flexible_length_m
    kz = cz * nb**2 * h_eff**2 * ei
    if torsion_reading == "with_rod_torsion":
        gj = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio)) * np.pi * diameter_m**4 / 32.0
        kz += n_rods * gj
    return ChainStiffness(cx * ei, cy * nb**2 * ei, kz)


def inner_chain_stiffness(robot: RobotParams) -> ChainStiffness:
    """K of the inner chain of ``robot`` (4 rods on the prototype)."""
    return chain_stiffness(robot.rods.youngs_modulus_pa, robot.rods.diameter_m, robot.chains.inner_rods,
                           robot.chains.connecting_constraints, robot.chains.rod_spacing_m,
                           robot.geometry.flexible_length_m, robot.chains.torsion_reading,
                           robot.rods.poisson_ratio)


def outer_chain_stiffness(robot: RobotParams) -> ChainStiffness:
    """K of ONE outer chain (2 rods on the prototype)."""
    return chain_stiffness(robot.rods.youngs_modulus_pa, robot.rods.diameter_m, robot.chains.outer_rods,
                           robot.chains.connecting_constraints, robot.chains.rod_spacing_m,
                           robot.geometry.flexible_length_m, robot.chains.torsion_reading,
                           robot.rods.poisson_ratio)


def leg_stiffnesses(robot: RobotParams) -> dict[str, ChainStiffness]:
    """Stiffness of each leg of the reference model, by leg name.

    ``outer_legs = "lumped"``: ``{"inner", "outer"}`` with outer = 2 K_out on the
    mid-plane (the paper's spatial model); ``"separate"``: ``{"inner",
    "outer_pos", "outer_neg"}`` with K_out each at z = +-z_o.
    """
    k_in, k_out = inner_chain_stiffness(robot), outer_chain_stiffness(robot)
    if robot.model.outer_legs == "lumped":
        return {"inner": k_in, "outer": k_out.scaled(2.0)}
    return {"inner": k_in, "outer_pos": k_out, "outer_neg": k_out}


def rod_z_offsets(n_rods: int, rod_spacing_m: float, centre_z_m: float = 0.0) -> np.ndarray:
    """z of each rod of a chain centred at ``centre_z_m``: symmetric, spacing h. Shape (n_rods,)."""
    return centre_z_m + (np.arange(n_rods) - 0.5 * (n_rods - 1)) * rod_spacing_m


def spacer_arclengths(flexible_length_m: float, connecting_constraints: int) -> np.ndarray:
    """Arc length of each spacer along the flexible part: s_k = k L / (n_b + 1), k = 1..n_b.

    The detailed models place n_b spacers evenly, which with the two clamps
    divides the chain into n_b + 1 equal segments. (Appendix A counts n_b
    segments; the difference is one segment and is part of what the
    equivalent-stiffness check of the validation measures.) Shape (n_b,).
    """
    nb = connecting_constraints
    if nb < 1:
        raise ParameterError(f"spacer_arclengths: connecting_constraints must be >= 1, got {nb}")
    return flexible_length_m * np.arange(1, nb + 1) / (nb + 1)


def outer_tip_mass_kg(robot) -> float:
    """Mass of the outer tip body (E_B + E_C, turning together about the EE joint axis) [kg].

    It carries the tips of both outer chains: two spacers' worth of mass, its
    centre of mass on the joint axis. The one definition the reference model
    (``spacer_mass="bodies"``), MuJoCo and Exudyn use.
    """
    return 2.0 * robot.spacers.mass_kg
