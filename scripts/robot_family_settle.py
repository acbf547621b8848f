"""Settle a family of robot files in the reference model, MuJoCo and Exudyn and tabulate the EE positions.

Each member is the default robot file with a few parameters changed (n_b, masses, lengths, rod diameter,
rod counts) and the reference's ``with_rod_torsion`` reading; each configuration is reached along the
validation's approach path (:func:`cpr_sim.paths.approach_waypoints`). One JSON line per (member,
configuration, model) goes to ``--out`` as it finishes (a rerun skips what is there), then a Markdown
table of the positions and the differences is printed.

    python scripts/robot_family_settle.py --out family.jsonl [--models reference,mujoco,exudyn] [NAME ...]

MuJoCo's settle grows steeply with n_b (measured on a loaded 2-core machine: 2 s at n_b = 4, 160 s at
32, 1400 s at 64); Exudyn's from 1 to 130 s.
"""

from __future__ import annotations

import argparse
import importlib
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from cpr_sim.validation.robot_family import ROBOT_FAMILY, family_member

FAMILY = ROBOT_FAMILY
CONFIGURATIONS_DEG = [(30.0, -150.0), (-50.0, -130.0)]
MODELS = ("reference", "mujoco", "exudyn")


member = family_member


def settle_one(name: str, q_deg: tuple[float, float], model: str) -> dict[str, Any]:
    """EE position (mm), success, message and wall time of one model at one configuration."""
    from cpr_sim.paths import approach_waypoints

    robot, q = member(name), np.radians(q_deg)
    approach = approach_waypoints(0.5 * (q_deg[0] + q_deg[1]))
    t = time.perf_counter()
    if model == "reference":
        from cpr_sim.energy import build_model, solve_fgsp

        eq = solve_fgsp(build_model(robot, variant="spatial"), q, waypoints=approach)
        p, ok, msg = eq.ee_position, bool(eq.success), eq.message
    else:
        st = importlib.import_module(f"cpr_sim.{model}").settle(robot, q, approach=approach)
        p, ok, msg = st.ee_position_m, bool(st.converged), st.message
    return {"robot": name, "q_deg": list(q_deg), "model": model, "ok": ok, "p_mm": [1e3 * float(v) for v in p],
            "wall_s": time.perf_counter() - t, "message": msg}


def table(records: list[dict[str, Any]], names: list[str]) -> str:
    """Markdown table: positions per model, pairwise distances (mm), settle times (s)."""
    by = {(r["robot"], tuple(r["q_deg"]), r["model"]): r for r in records}

    def dist(a, b) -> str:
        if a is None or b is None or not (a["ok"] and b["ok"]):
            return "—"
        return f"{np.linalg.norm(np.subtract(a['p_mm'], b['p_mm'])):.2f}"

    def pos(r) -> str:
        return "—" if r is None else (f"{r['p_mm'][0]:.2f} / {r['p_mm'][1]:.2f}" if r["ok"] else "FAILED")

    lines = ["| robot | q (deg) | reference x / y (mm) | MuJoCo | Exudyn | Exudyn−ref | MuJoCo−ref | Exudyn−MuJoCo "
             "| Exudyn (s) | MuJoCo (s) |", "|---" * 10 + "|"]
    for name in names:
        for q in CONFIGURATIONS_DEG:
            ref, mj, ex = (by.get((name, q, m)) for m in MODELS)
            times = ["—" if r is None else f"{r['wall_s']:.1f}" for r in (ex, mj)]
            lines.append(f"| {name} | ({q[0]:g}, {q[1]:g}) | {pos(ref)} | {pos(mj)} | {pos(ex)} | {dist(ex, ref)} "
                         f"| {dist(mj, ref)} | {dist(ex, mj)} | {times[0]} | {times[1]} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"members (default: all): {', '.join(FAMILY)}")
    ap.add_argument("--out", type=Path, required=True, help="JSON-lines file (appended; reruns skip what is there)")
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated subset of " + ", ".join(MODELS))
    args = ap.parse_args(argv)
    names = args.names or list(FAMILY)
    unknown = [n for n in names if n not in FAMILY] + [m for m in args.models.split(",") if m not in MODELS]
    if unknown:
        ap.error(f"unknown member or model: {', '.join(unknown)}")
    done = [json.loads(line) for line in args.out.read_text().splitlines()] if args.out.is_file() else []
    have = {(r["robot"], tuple(r["q_deg"]), r["model"]) for r in done}
    with args.out.open("a") as f:
        for name in names:
            for q in CONFIGURATIONS_DEG:
                for model in args.models.split(","):
                    if (name, q, model) not in have:
                        rec = settle_one(name, q, model)
                        f.write(json.dumps(rec) + "\n")
                        f.flush()
                        done.append(rec)
    print(table(done, names))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
