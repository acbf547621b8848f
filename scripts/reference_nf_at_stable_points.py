"""The reference model's N_f at a validation run's stable points: how far N_f = 4 and 6 lie from N_f = 8.

    .venv/bin/python scripts/reference_nf_at_stable_points.py VALIDATION_DIR [--modes 4 6 8]

Reads ``stable_points.csv`` of a ``cpr-sim validate`` folder, solves the default robot's spatial reference
model at each configuration along the default approach path with each N_f, and prints per configuration the
distance (mm, in the motion plane) of every N_f from the finest and each engine's EE from the finest, then
the mean and the max. This is what chose the default robot's N_f = 6 (README "Convergence").
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from cpr_sim.energy import build_model, solve_fgsp
from cpr_sim.params import load_robot
from cpr_sim.paths import approach_waypoints


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a cpr-sim validate output folder")
    ap.add_argument("--modes", type=int, nargs="+", default=[4, 6, 8], help="N_f levels, the last the finest")
    args = ap.parse_args(argv)
    rows = list(csv.DictReader((args.run / "stable_points.csv").open()))
    robot = load_robot()
    models = {n: build_model(robot, variant="spatial", modes=n) for n in args.modes}
    finest = args.modes[-1]
    ee: dict[tuple[float, float], dict[int, np.ndarray]] = {}
    diffs: dict[str, list[float]] = {}
    for r in rows:
        q = (float(r["q_deg_0"]), float(r["q_deg_1"]))
        if q not in ee:
            wp = approach_waypoints(float(r["sigma_deg"]))
            ee[q] = {n: solve_fgsp(m, np.radians(q), waypoints=wp).ee_position[:2] for n, m in models.items()}
            for n in args.modes[:-1]:
                diffs.setdefault(f"N_f {n} - N_f {finest}", []).append(1e3 * float(np.linalg.norm(ee[q][n] - ee[q][finest])))
        eng = np.array([float(r["ee_engine_m_0"]), float(r["ee_engine_m_1"])])
        d = 1e3 * float(np.linalg.norm(eng - ee[q][finest]))
        diffs.setdefault(f"{r['engine']} - N_f {finest}", []).append(d)
        print(f"{r['engine']:7s} q = ({q[0]:7.1f}, {q[1]:7.1f}) deg: engine - N_f {finest} {d:.3f} mm, "
              + ", ".join(f"N_f {n} - {finest}: {1e3 * np.linalg.norm(ee[q][n] - ee[q][finest]):.4f}"
                          for n in args.modes[:-1]) + " mm")
    for k, v in diffs.items():
        print(f"{k}: mean {np.mean(v):.3f} mm, max {np.max(v):.3f} mm (n = {len(v)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
