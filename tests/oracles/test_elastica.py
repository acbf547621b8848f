"""The independent elastica reference agrees with classical tables and closed forms."""

import math
import warnings

import numpy as np
import pytest

from cpr_sim.oracles.elastica import (MATTIASSON_TIP_LOAD_TABLE, cantilever, cantilever_tip,
                                      tip_load_elliptic)


@pytest.mark.parametrize("alpha", sorted(MATTIASSON_TIP_LOAD_TABLE))
def test_tip_load_matches_mattiasson_table(alpha):
    # Table values are printed to 5 digits: tolerance 6e-6 (half a unit + slack).
    x_ref, d_ref, th_ref = MATTIASSON_TIP_LOAD_TABLE[alpha]
    x, y, th = cantilever_tip(1.0, 1.0, (0.0, -alpha))
    assert abs(x - x_ref) < 6e-6 and abs(-y - d_ref) < 6e-6 and abs(-th - th_ref) < 6e-6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        xe, ye, the = tip_load_elliptic(alpha)
    # two independent methods, both ~1e-12 accurate
    assert abs(x - xe) < 1e-9 and abs(-y - ye) < 1e-9 and abs(-th - the) < 1e-9


def test_scaling_and_pure_moment_arc():
    # pure moment: circular arc of curvature M/EI
    length, ei, m = 2.0, 3.0, 1.5
    x, y, th = cantilever_tip(length, ei, (0.0, 0.0), m)
    k = m / ei
    assert abs(x - math.sin(k * length) / k) < 1e-10
    assert abs(y - (1 - math.cos(k * length)) / k) < 1e-10
    assert abs(th - k * length) < 1e-10
    # dimensional scaling: same α on a longer, stiffer rod
    x1, y1, _ = cantilever_tip(1.0, 1.0, (0.3, 2.0))
    x2, y2, _ = cantilever_tip(0.5, 4.0, (0.3 * 16, 2.0 * 16))
    assert abs(x2 - 0.5 * x1) < 1e-10 and abs(y2 - 0.5 * y1) < 1e-10


def test_distributed_load_small_deflection_and_shape():
    # small uniform load: Euler-Bernoulli w L^4 / (8 EI)
    w = 1e-4
    _, y, th = cantilever_tip(1.0, 1.0, distributed_force_n_per_m=(0.0, -w))
    assert abs(-y - w / 8) < 1e-10 and abs(-th - w / 6) < 1e-10
    sol = cantilever(1.0, 1.0, (0, -1), 0.0, (0, -1), num_points=51)
    arc = np.sum(np.hypot(np.diff(sol.x), np.diff(sol.y)))
    assert abs(arc - 1.0) < 1e-3  # inextensible (chord sum slightly below L)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="length_m"):
        cantilever_tip(-1.0, 1.0)
    with pytest.raises(ValueError, match="tip_force_n"):
        cantilever_tip(1.0, 1.0, (1.0, 2.0, 3.0))
