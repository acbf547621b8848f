"""Equivalent-beam stiffness identified from one chain of the detailed Exudyn model.

Truth: beam theory. A single rod must give (EI, EI, GJ); a chain's in-plane
K_x must be n EI (rods in parallel, offset along the bending axis); its K_y
under a pure moment the composite section E A sum z^2 + n E I; its torsion
n G J + 12 E I sum z^2 N^2 / L^2 with N = n_b + 1 clamped-clamped segments
(:func:`torsion_segment_model`). The last holds only with enough elements per
segment: the Exudyn beam (linear interpolation) over-stiffens the S-shaped
segment bending by 1 + 1/(N_e^2 - 1) -- 33 % at the default 2 elements per
segment, 6.4 % at 4, 1.3 % at 8 (measured, printed with -s).

Found (not forced): the paper's "with_rod_torsion" reading (n G J + 60 n_b^2
(h/L)^2 E I) undercounts the spacer term by (n_b / (n_b + 1))^2 and, for the
2-rod outer chain, by its printed coefficient 12 where the general rule gives
12 sum (z_i/h)^2 = 6; the identified outer K_z follows 6.
"""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.exudyn import ExudynSettings
from cpr_sim.exudyn.identify import (build_chain, identified_robot_stiffness_table, identify_chain_stiffness,
                                     torsion_segment_model)
from cpr_sim.params import load_robot

pytest.importorskip("exudyn")

ROBOT = load_robot()
EI = ROBOT.rods.bending_stiffness_nm2
GJ = ROBOT.rods.torsional_stiffness_nm2
EA = ROBOT.rods.youngs_modulus_pa * ROBOT.rods.area_m2
L = ROBOT.geometry.flexible_length_m
H = ROBOT.chains.rod_spacing_m


def test_single_rod_gives_EI_and_GJ():
    r = identify_chain_stiffness(ROBOT, "inner", n_rods=1)
    assert r.n_rods == 1
    assert r.identified.in_plane_nm2 == pytest.approx(EI, rel=5e-3)
    assert r.identified.out_of_plane_nm2 == pytest.approx(EI, rel=5e-3)
    assert r.identified.torsion_nm2 == pytest.approx(GJ, rel=5e-3)
    # tip force: F L^3 / (3 delta) = EI up to shear (Timoshenko, ~0.1 %) and discretisation
    assert r.force_in_plane_nm2 == pytest.approx(EI, rel=5e-3)
    assert r.force_out_of_plane_nm2 == pytest.approx(EI, rel=5e-3)
    assert max(r.linearity.values()) < 1e-4


@pytest.mark.parametrize("chain", ["inner", "outer"])
def test_chain_in_plane_is_rods_in_parallel_and_out_of_plane_is_composite(chain):
    r = identify_chain_stiffness(ROBOT, chain)
    n = ROBOT.chains.inner_rods if chain == "inner" else ROBOT.chains.outer_rods
    assert r.n_rods == n and r.connecting_constraints == ROBOT.chains.connecting_constraints
    assert r.identified.in_plane_nm2 == pytest.approx(n * EI, rel=1e-2)
    assert r.ratios["literal"][0] == pytest.approx(1.0, rel=1e-2)  # Eq. 15's K_x = n EI is right
    z = (np.arange(n) - 0.5 * (n - 1)) * H
    assert r.identified.out_of_plane_nm2 == pytest.approx(EA * np.sum(z**2) + n * EI, rel=1e-2)
    assert r.force_out_of_plane_nm2 < r.identified.out_of_plane_nm2  # + Vierendeel shear flexibility
    assert max(r.linearity.values()) < 1e-3 and r.coupling < 1e-3
    # torsion: stiffer than the rods alone, within the discretisation band of the segment model
    assert r.identified.torsion_nm2 > n * GJ
    assert 1.0 < r.identified.torsion_nm2 / r.torsion_model_nm2 < 1.0 + (1 / 3) * (1 - n * GJ / r.torsion_model_nm2) + 1e-3


def test_outer_chain_torsion_follows_the_general_two_rod_coefficient_6_not_the_printed_12():
    s = ExudynSettings(elements_per_segment=4)
    r = identify_chain_stiffness(ROBOT, "outer", settings=s, forces=False)
    spacer_term = r.identified.torsion_nm2 - 2 * GJ
    n_seg = ROBOT.chains.connecting_constraints + 1
    coeff = spacer_term / ((H / L) ** 2 * EI * n_seg**2)
    print(f"outer chain: identified spacer-torsion coefficient {coeff:.3f} (4 elements/segment; "
          f"general rule 6 x (1 + 1/15) = 6.40, paper prints 12)")
    assert coeff == pytest.approx(6.0 * (1 + 1 / 15), rel=1e-2)


def test_default_table_rows_and_validation():
    rows = identified_robot_stiffness_table(ROBOT, nb_values=(4,), chains=("outer",), forces=False)
    assert len(rows) == 1 and rows[0]["n_b"] == 4 and rows[0]["chain"] == "outer"
    for key in ("K_x", "K_y", "K_z", "K_z_literal", "K_z_consistent", "K_z_with_rod_torsion", "K_z_model"):
        assert np.isfinite(rows[0][key])
    with pytest.raises(ValueError, match="chain"):
        build_chain(ROBOT, "middle")
    with pytest.raises(ValueError, match="load_fraction"):
        identify_chain_stiffness(ROBOT, load_fraction=0.5)


@pytest.mark.slow
@pytest.mark.parametrize("chain", ["inner", "outer"])
def test_torsion_converges_to_segment_model_with_elements_per_segment(chain):
    n = ROBOT.chains.inner_rods if chain == "inner" else ROBOT.chains.outer_rods
    excess = {}
    for e in (2, 4, 8):
        r = identify_chain_stiffness(ROBOT, chain, settings=ExudynSettings(elements_per_segment=e), forces=False)
        excess[e] = (r.identified.torsion_nm2 - n * GJ) / (r.torsion_model_nm2 - n * GJ) - 1
    print(f"{chain}: spacer-term excess over the segment model by elements/segment {excess}")
    for e, ex in excess.items():
        assert ex == pytest.approx(1 / (e * e - 1), rel=0.1, abs=3e-3)  # linear elements; shear -0.2 %


@pytest.mark.slow
def test_torsion_trend_with_nb_against_with_rod_torsion_reading():
    """K_z(n_b) of the inner chain: identified (4 elements/segment) vs Eq. 15 with rod torsion.

    The identified spacer term grows like (n_b + 1)^2, the formula's like n_b^2 -- the ratio of
    spacer terms tends to 1 from above as n_b grows, times the element over-stiffening (6.4 %)
    and minus the segments' shear flexibility at large n_b (short, 11 mm segments at n_b = 50).
    """
    s = ExudynSettings(elements_per_segment=4)
    ratios = {}
    for nb in (8, 16, 32):
        rb = ROBOT.replace({"chains.connecting_constraints": nb})
        r = identify_chain_stiffness(rb, "inner", settings=s, forces=False)
        f = r.formulas["with_rod_torsion"].torsion_nm2
        spacer_id, spacer_f = r.identified.torsion_nm2 - 4 * GJ, f - 4 * GJ
        ratios[nb] = spacer_id / spacer_f
        assert r.identified.torsion_nm2 > f  # never below the formula with rod torsion
        model = torsion_segment_model(rb, 4)
        assert r.identified.torsion_nm2 == pytest.approx(model, rel=0.07)
    print(f"inner chain: identified / with_rod_torsion spacer term by n_b: {ratios}")
    assert ratios[8] > ratios[16] > ratios[32] > 1.0
