"""Equivalent chain stiffness (paper Eq. 15 / Appendix A) and the shared layout helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.chains import (chain_stiffness, inner_chain_stiffness, leg_stiffnesses, outer_chain_stiffness,
                            rod_z_offsets, spacer_arclengths)
from cpr_sim.params import ParameterError, load_robot

E, D, L = 36.1e9, 0.002, 0.56
EI = E * math.pi * D**4 / 64


def test_eq15_as_printed():
    k = chain_stiffness(E, D, 4, 8, 0.01, L, "literal")
    assert np.allclose(k.as_tuple(), (4 * EI, 48 * 64 * EI, 60 * 64 * 1e-4 * EI), rtol=1e-14)
    k = chain_stiffness(E, D, 2, 8, 0.01, L, "literal")
    assert np.allclose(k.as_tuple(), (2 * EI, 24 * 64 * EI, 12 * 64 * 1e-4 * EI), rtol=1e-14)


def test_consistent_reading_divides_h_by_L():
    lit = chain_stiffness(E, D, 4, 8, 0.01, L, "literal")
    con = chain_stiffness(E, D, 4, 8, 0.01, L, "consistent")
    assert con.in_plane_nm2 == lit.in_plane_nm2 and con.out_of_plane_nm2 == lit.out_of_plane_nm2
    assert math.isclose(con.torsion_nm2, lit.torsion_nm2 / L**2)


def test_spec_ratio_of_the_paper_reading():
    # SPEC.md: with the literal Eq. 15 and h ~ 10 mm the inner ratio is 15 n_b^2 h^2 ~ 0.1 at n_b = 8
    assert math.isclose(inner_chain_stiffness(load_robot("rfrfr_paper_eq15")).torsion_to_bending, 15 * 64 * 1e-4)


def test_default_robot_carries_the_rods_own_torsion():
    # with_rod_torsion: 60 n_b^2 (h/L)^2 EI + 4 G J, G J = EI / (1 + nu) for a round rod
    r = load_robot()
    ei = r.rods.bending_stiffness_nm2
    expected = 60 * 64 * (0.01 / 0.56) ** 2 * ei + 4 * ei / (1 + r.rods.poisson_ratio)
    assert math.isclose(inner_chain_stiffness(r).torsion_nm2, expected, rel_tol=1e-12)


def test_general_rule_reproduces_appendix_derivation_for_four_rods():
    # Appendix A: two rods at h/2 and two at 3h/2, 12 E I x^2 each -> 12 (2 (1/4) + 2 (9/4)) = 60
    offsets = rod_z_offsets(4, 1.0)
    assert math.isclose(12 * np.sum(offsets**2), 60.0)
    k3 = chain_stiffness(E, D, 3, 1, 0.01, L, "literal")
    assert np.allclose(k3.as_tuple(), (3 * EI, 36 * EI, 24 * 1e-4 * EI))


def test_legs_lumped_and_separate():
    r = load_robot()
    lumped = leg_stiffnesses(r)
    assert set(lumped) == {"inner", "outer"}
    assert np.allclose(lumped["outer"].as_tuple(), 2 * np.array(outer_chain_stiffness(r).as_tuple()))
    sep = leg_stiffnesses(r.replace({"model.outer_legs": "separate"}))
    assert set(sep) == {"inner", "outer_pos", "outer_neg"}


def test_layout_helpers():
    assert np.allclose(rod_z_offsets(4, 0.01), [-0.015, -0.005, 0.005, 0.015])
    assert np.allclose(rod_z_offsets(2, 0.01, 0.025), [0.02, 0.03])
    s = spacer_arclengths(0.56, 8)
    assert s.shape == (8,) and np.allclose(np.diff(s), 0.56 / 9) and math.isclose(s[0], 0.56 / 9)


@pytest.mark.parametrize("kw,msg", [
    (dict(youngs_modulus_pa=-1.0), "youngs_modulus_pa"),
    (dict(rod_spacing_m=float("nan")), "rod_spacing_m"),
    (dict(n_rods=0), "n_rods"),
    (dict(torsion_reading="x"), "torsion_reading"),
])
def test_bad_input(kw, msg):
    args = dict(youngs_modulus_pa=E, diameter_m=D, n_rods=4, connecting_constraints=8, rod_spacing_m=0.01,
                flexible_length_m=L)
    args.update(kw)
    with pytest.raises(ParameterError, match=msg):
        chain_stiffness(**args)


def test_with_rod_torsion_adds_saint_venant_torsion_of_every_rod():
    con = chain_stiffness(E, D, 4, 8, 0.01, L, "consistent")
    full = chain_stiffness(E, D, 4, 8, 0.01, L, "with_rod_torsion", poisson_ratio=0.3)
    gj = E / 2.6 * math.pi * D**4 / 32
    assert math.isclose(full.torsion_nm2 - con.torsion_nm2, 4 * gj)
    assert math.isclose(gj / EI, 1 / 1.3)  # G J = E I / (1 + nu) for a circular rod
    r = load_robot().replace({"chains.torsion_reading": "with_rod_torsion"})
    assert inner_chain_stiffness(r).torsion_to_bending > 0.9
