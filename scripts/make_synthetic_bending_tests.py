"""Regenerate ``cpr_sim/data/calibration/bending_tests_synthetic.csv`` (packaged): synthetic cantilever bending tests.

The data stand in for the paper's bending tests (Section 4.1): a 2 mm
fibreglass rod (ρ = 1900 kg/m³, E = 36.1 GPa) clamped horizontally along +x,
gravity −y, loaded at the tip by hung weights (F_y = −m g) and, in two cases,
by a string pulling outwards and downwards at 60° below the horizontal.
Four free lengths 0.2–0.5 m, five loads each, α = P L² / (E I) from ≈ 0.5
to ≈ 5 (large deflection).  The tip positions come from the planar rod model
with its own weight, with N_f = 12 modes (the calibration defaults to 8, so
the data are not produced by exactly the fitted discretisation; the
difference is ≲ 1e-6 m), plus independent Gaussian noise σ = 0.5 mm on each
coordinate, then rounded to 1 µm.  Deterministic: fixed seed.

Run from the repository root::

    .venv/bin/python scripts/make_synthetic_bending_tests.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cpr_sim.calibration import CSV_COLUMNS, STANDARD_GRAVITY, BendingTest, predict_tip_positions

SEED = 20240361
YOUNGS_MODULUS_PA = 36.1e9
DIAMETER_M = 0.002
DENSITY_KG_PER_M3 = 1900.0
NOISE_SIGMA_M = 0.5e-3
GENERATION_MODES = 12
LENGTHS_M = (0.2, 0.3, 0.4, 0.5)
ALPHAS = (0.5, 1.0, 2.0, 3.5, 5.0)
#: (length index, load index) of the cases loaded by an inclined string
INCLINED = {(1, 2), (3, 3)}
INCLINED_DIRECTION = (math.cos(math.radians(-60.0)), math.sin(math.radians(-60.0)))
OUT = Path(__file__).resolve().parents[1] / "cpr_sim" / "data" / "calibration" / "bending_tests_synthetic.csv"


def load_cases() -> list[BendingTest]:
    """The loads: masses rounded to 5 g so that the file reads like a bench log."""
    ei = YOUNGS_MODULUS_PA * math.pi * DIAMETER_M ** 4 / 64.0
    cases = []
    for i, L in enumerate(LENGTHS_M):
        for j, a in enumerate(ALPHAS):
            mass_g = max(5.0, 5.0 * round(a * ei / L ** 2 / STANDARD_GRAVITY * 1000.0 / 5.0))
            P = mass_g * 1e-3 * STANDARD_GRAVITY
            if (i, j) in INCLINED:
                f = (P * INCLINED_DIRECTION[0], P * INCLINED_DIRECTION[1])
            else:
                f = (0.0, -P)
            cases.append(BendingTest(L, f, (L, 0.0)))
    return cases


def main() -> None:
    cases = load_cases()
    p = predict_tip_positions(cases, YOUNGS_MODULUS_PA, diameter_m=DIAMETER_M,
                              density_kg_per_m3=DENSITY_KG_PER_M3, modes=GENERATION_MODES)
    rng = np.random.default_rng(SEED)
    p_noisy = p + rng.normal(0.0, NOISE_SIGMA_M, size=p.shape)
    lines = [
        "# Synthetic cantilever bending tests, written by make_synthetic.py (do not edit by hand).",
        f"# Model: planar rod, N_f = {GENERATION_MODES}, E = {YOUNGS_MODULUS_PA:.4g} Pa, d = {DIAMETER_M} m, "
        f"rho = {DENSITY_KG_PER_M3} kg/m3, self weight with g = {STANDARD_GRAVITY} m/s2 along -y.",
        f"# Noise: N(0, ({NOISE_SIGMA_M} m)^2) on each tip coordinate, numpy default_rng seed {SEED}.",
        "# Rod clamped at the origin along +x; forces in N, positions in m (y up).",
        ",".join(CSV_COLUMNS),
    ]
    for c, q in zip(cases, p_noisy):
        lines.append(f"{c.rod_length_m:.3f},{c.tip_force_n[0]:.9f},{c.tip_force_n[1]:.9f},{q[0]:.6f},{q[1]:.6f}")
    OUT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {OUT} ({len(cases)} load cases)")


if __name__ == "__main__":
    main()
