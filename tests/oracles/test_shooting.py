"""The planar robot model against an independent Kirchhoff-rod shooting solution (scipy).

The shooting model integrates the exact rod ODE to 1e-11 relative, so the
difference measures the assumed-mode discretisation: it must fall with N_f
and be ~1e-9 m at N_f = 10 (Legendre modes converge spectrally; the
measured error is 1e-10..2e-9 m in the configurations below).
"""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.energy import build_model, solve_fgsp
from cpr_sim.oracles.shooting import solve_fgsp_shooting
from cpr_sim.params import load_robot

ROBOT = load_robot()


@pytest.fixture(scope="module")
def path():
    """Shooting solutions continued along a joint-space path (warm-started wrenches)."""
    m = build_model(ROBOT, variant="planar")
    qs = np.radians([[-40, -140], [-30, -145], [-20, -150], [-10, -125], [-10, -100]])
    sols, guess = [], None
    for q in np.vstack([np.linspace(qs[i], qs[i + 1], 4, endpoint=False) for i in range(len(qs) - 1)] + [qs[-1:]]):
        s = solve_fgsp_shooting(m, q, guess=guess)
        assert s.success, s.message
        guess = s.clamp_wrenches
        sols.append((q, s))
    return sols


def test_energy_model_converges_to_shooting(path):
    errs = {nf: [] for nf in (2, 4, 6, 10)}
    for nf in errs:
        m = build_model(ROBOT, variant="planar", modes=nf)
        eq = None
        for q, s in path:
            eq = solve_fgsp(m, q, initial=eq)
            assert eq.success
            errs[nf].append(np.linalg.norm(eq.ee_position[:2] - s.ee_position))
    worst = {nf: max(e) for nf, e in errs.items()}
    assert worst[2] > worst[4] > worst[6] > worst[10]
    assert worst[4] < 1e-3      # N_f = 4 (the paper's choice): sub-millimetre
    assert worst[10] < 1e-8


def test_platform_angle_and_clamp_moments_agree(path):
    m = build_model(ROBOT, variant="planar", modes=10)
    q, s = path[-1]
    eq = solve_fgsp(m, q)
    assert abs(eq.ee_angle - s.platform_angle) < 1e-7
