"""Spatial rods under 3-D dead point forces against an independent Kirchhoff-rod shooting solution.

The oracle (:mod:`cpr_sim.oracles.kirchhoff`) integrates the exact rod
equations with DOP853 at rtol 1e-12, so the difference measures the model's
assumed-mode discretisation. A point force makes the curvature's derivative
jump at s_k, which Legendre modes resolve only algebraically: measured over
the six seeded load sets below (tip deflections 0.03–0.34 L), the worst tip
error is 5.6e-5 L at N_f = 4, 7.2e-6 L at N_f = 8, 2.0e-6 L at N_f = 12
(about N_f⁻³). The tolerance 1e-5 L at N_f = 8 is therefore the issue's
target with a margin of 1.4 over the measured worst case; the test also
requires the error to fall from N_f = 4 to 8 to 12.
"""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.energy import Rod, RodLoads, solve_rod
from cpr_sim.oracles.kirchhoff import solve_cantilever

L = 0.56
K = (0.05, 0.04, 0.03)  # (K_x in-plane bending, K_y out-of-plane bending, K_z torsion) [N m²]
SECTION = (K[2], K[1], K[0])  # the oracle's (C_1 twist, C_2 about e_2, C_3 about e_3)


def _load_sets(count=6, seed=2026):
    """Three point forces at random arc lengths plus a tip force; each force α = |F| L²/K_x in [0.5, 1]."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        s = np.sort(rng.uniform(0.1, 1.0, 3)) * L
        dirs = rng.normal(size=(3, 3))
        dirs /= np.linalg.norm(dirs, axis=1)[:, None]
        f = dirs * K[0] / L**2 * rng.uniform(0.5, 1.0, (3, 1))
        out.append((tuple((float(a), tuple(b)) for a, b in zip(s, f)), tuple(0.5 * K[0] / L**2 * dirs[0])))
    return out


def test_oracle_matches_linear_beam_theory():
    """Small loads: tip deflection F a² (3L − a) / (6 EI) for a force at s = a (Euler–Bernoulli), to 1e-3 relative."""
    f = 1e-4 * K[0] / L**2
    a = 0.4 * L
    sol = solve_cantilever(L, SECTION, ((a, (0.0, f, 0.0)),), increments=1)
    assert sol.success
    assert abs(sol.tip_position[1] / (f * a**2 * (3 * L - a) / (6 * K[0])) - 1.0) < 1e-3
    sol = solve_cantilever(L, SECTION, ((L, (0.0, 0.0, f)),), increments=1)
    assert abs(sol.tip_position[2] / (f * L**3 / (3 * K[1])) - 1.0) < 1e-3


def test_spatial_rod_tip_agrees_with_kirchhoff_shooting():
    errors = {4: [], 8: [], 12: []}
    for forces, tip in _load_sets():
        ref = solve_cantilever(L, SECTION, forces, tip_force_n=tip)
        assert ref.success, ref.message
        for nf in errors:
            res = solve_rod(Rod(L, K, modes=nf, planar=False), RodLoads(tip_force_n=tip, point_forces=forces))
            assert res.success, res.message
            errors[nf].append(float(np.max(np.abs(res.tip_position - ref.tip_position))) / L)
    worst = {nf: max(e) for nf, e in errors.items()}
    assert worst[8] < 1e-5, worst
    assert worst[4] > worst[8] > worst[12], worst


def test_oracle_refuses_loads_outside_the_rod():
    with pytest.raises(ValueError, match="outside"):
        solve_cantilever(L, SECTION, ((1.2 * L, (0.0, 1.0, 0.0)),))
