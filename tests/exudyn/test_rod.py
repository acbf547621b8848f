"""A single rod built by the Exudyn builder against the elastica and T L / G J.

Truth: tests/reference/elastica.py (independent shooting solver, checked
against Mattiasson's elliptic-integral table). Tolerance 0.5 % of the tip
deflection at the default element count (the issue's requirement); measured
~0.07 %. Convergence: the error falls like (element size)^2, checked by the
observed order between 9, 18 and 36 elements.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpr_sim.exudyn import ExudynSettings, build_rod
from cpr_sim.exudyn.statics import solve_static
from cpr_sim.params import load_robot
from cpr_sim.oracles.elastica import cantilever_tip

ROBOT = load_robot()
L = ROBOT.geometry.flexible_length_m
EI = ROBOT.rods.bending_stiffness_nm2
GJ = ROBOT.rods.torsional_stiffness_nm2


def _tip_error(alpha: float, n_elements: int | None = None) -> float:
    """|tip position error| / |tip deflection| for a vertical dead tip load P L^2 / EI = alpha."""
    rod = build_rod(ROBOT, n_elements=n_elements)
    p = alpha * EI / L**2
    rod.set_tip_load(force_n=(0.0, -p, 0.0))
    solve_static(rod.mbs, load_steps=10)
    x, y, _ = cantilever_tip(L, EI, tip_force_n=(0.0, -p))
    tip = rod.tip_position()
    return float(np.hypot(tip[0] - x, tip[1] - y) / np.hypot(L - x, y))


def test_default_element_count_is_shared_with_robot():
    rod = build_rod(ROBOT)
    assert len(rod.elements) == (ROBOT.chains.connecting_constraints + 1) * ExudynSettings().elements_per_segment


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0])
def test_tip_load_matches_elastica(alpha):
    err = _tip_error(alpha)
    assert err < 5e-3, f"alpha = {alpha}: tip error {err:.2e} of the deflection"


def test_torsion_matches_TL_over_GJ():
    rod = build_rod(ROBOT)
    t = 0.3 * GJ / L  # 0.3 rad of twist: linear in T for a straight circular rod
    rod.set_tip_load(torque_nm=(t, 0.0, 0.0))
    solve_static(rod.mbs, load_steps=1)
    r = rod.tip_rotation()
    twist = math.atan2(r[2, 1], r[1, 1])
    assert twist == pytest.approx(t * L / GJ, rel=5e-3)
    # and the tip does not move (no coupling of twist into bending for a circular rod)
    assert np.linalg.norm(rod.tip_position() - [L, 0, 0]) < 1e-9


def test_error_converges_quadratically_with_element_count():
    errs = {n: _tip_error(2.0, n) for n in (9, 18, 36)}
    orders = [math.log2(errs[9] / errs[18]), math.log2(errs[18] / errs[36])]
    # second-order element: observed order 2 +- 0.3 (loose: FD-free, but the error also
    # contains the elastica reference's ~1e-11 and Newton's 1e-8 tolerance)
    for o in orders:
        assert 1.7 < o < 2.3, f"observed orders {orders}, errors {errs}"


def test_bad_element_count_is_rejected_with_its_name():
    with pytest.raises(ValueError, match="n_elements"):
        build_rod(ROBOT, n_elements=0)
