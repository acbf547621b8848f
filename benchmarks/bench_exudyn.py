"""Benchmark of the Exudyn backend: one static ramp step and one stability evaluation, new code against old.

Run (from a checkout; ``--old`` is a checkout of the code to compare with, e.g. a ``git worktree``)::

    .venv/bin/python benchmarks/bench_exudyn.py [--old ../old_checkout] [--rounds 3] [--repeat 12]
        [--step-deg 1.0] [--out benchmarks/exudyn.json]

Each round starts one process per code version (old, then new, alternating, so that both see the
same machine load), builds the default robot at its default discretisation, reaches
(-60, -120) deg and then takes ``--repeat`` static ramp steps of ``--step-deg`` on each motor
(q1 up, q2 down), each followed by the stability evaluation a ramp row makes (the code version's
own ``run_ramp`` call: ``n_modes=RAMP_MODES`` where the version has it, else the default 12).
Printed: medians of the step and of the evaluation (wall and process CPU time, over all steps of
all rounds), the ratio evaluation / step of each version and the new / old ratios, the Newton
iterations per step, the largest relative difference of the lowest, lowest in-plane and lowest
out-of-plane ω² between the versions at the same configurations (and whether every sign agrees),
with the core count and the load average before and after. One JSON record goes to ``--out``.

Children run with ``OPENBLAS_NUM_THREADS=1`` unless it is set: OpenBLAS threads on these small
matrices are 10-100x slower than one thread when other processes load the cores.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


def child(repeat: int, step_deg: float) -> dict:
    """Measure in this process (the cpr_sim on sys.path); returns the raw record."""
    import exudyn
    import numpy as np

    import cpr_sim
    import cpr_sim.exudyn.ramp as ramp_module
    from cpr_sim.exudyn import ExudynSettings, build_model, stability_eigenvalues
    from cpr_sim.exudyn.ramp import reach
    from cpr_sim.params import load_robot

    settings = ExudynSettings()
    n_modes = int(getattr(ramp_module, "RAMP_MODES", 12))
    model = build_model(load_robot(), settings)
    q = [math.radians(-60.0), math.radians(-120.0)]
    solver, ok, msg = reach(model, tuple(q))
    if not ok:
        raise SystemExit(f"bench_exudyn: could not reach the start: {msg}")
    mask = model.out_of_plane_mask()

    def eig():
        # as a ramp row: with the residual the static solve left, where the version records it
        known = ({"residual_norm": solver.accepted_residual_norm} if hasattr(solver, "accepted_residual_norm")
                 else {})
        return stability_eigenvalues(model.mbs, out_of_plane_mask=mask, fd_step=settings.fd_step,
                                     out_of_plane_fraction=settings.out_of_plane_fraction, n_modes=n_modes,
                                     **known)

    eig()  # cold start (per-system structures)
    rows = []
    for _ in range(repeat):
        q = [q[0] + math.radians(step_deg), q[1] - math.radians(step_deg)]
        t, c = time.perf_counter(), time.process_time()
        res = solver.solve(tuple(q))
        step_wall, step_cpu = time.perf_counter() - t, time.process_time() - c
        if not res.success:
            raise SystemExit(f"bench_exudyn: step to {np.degrees(q)} deg failed: {res.message}")
        t, c = time.perf_counter(), time.process_time()
        st = eig()
        eig_wall, eig_cpu = time.perf_counter() - t, time.process_time() - c
        rows.append({"q_deg": [math.degrees(v) for v in q], "step_wall_s": step_wall, "step_cpu_s": step_cpu,
                     "eig_wall_s": eig_wall, "eig_cpu_s": eig_cpu, "newton_iterations": res.newton_iterations,
                     "lowest": st.lowest, "lowest_in_plane": st.lowest_in_plane,
                     "lowest_out_of_plane": st.lowest_out_of_plane})
    return {"rows": rows, "code": str(Path(cpr_sim.__file__).resolve().parent.parent), "model": model.describe(),
            "n_modes": n_modes,
            "elements_per_segment": settings.elements_per_segment, "exudyn": exudyn.__version__,
            "numpy": np.__version__}


def _run_child(code: Path, repeat: int, step_deg: float) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(code)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", "--repeat", str(repeat),
                          "--step-deg", str(step_deg)], env=env, cwd=str(code), capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"bench_exudyn: the child for {code} failed:\n{out.stderr.strip()[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(rows: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def _summary(rows: list[dict]) -> dict:
    s = {k: 1e3 * _median(rows, k) for k in ("step_wall_s", "step_cpu_s", "eig_wall_s", "eig_cpu_s")}
    out = {"step_ms": s["step_wall_s"], "step_cpu_ms": s["step_cpu_s"], "stability_ms": s["eig_wall_s"],
           "stability_cpu_ms": s["eig_cpu_s"]}
    out["stability_over_step"] = out["stability_ms"] / out["step_ms"]
    out["stability_over_step_cpu"] = out["stability_cpu_ms"] / out["step_cpu_ms"]
    out["newton_iterations"] = sorted({r["newton_iterations"] for r in rows})
    out["newton_iterations_median"] = _median(rows, "newton_iterations")
    return out


def _compare(old: list[dict], new: list[dict]) -> dict:
    out = {}
    for key in ("lowest", "lowest_in_plane", "lowest_out_of_plane"):
        rel, same_sign = 0.0, True
        for a, b in zip(old, new):
            if a["q_deg"] != b["q_deg"]:
                raise SystemExit("bench_exudyn: the versions stepped through different configurations")
            x, y = a[key], b[key]
            rel = max(rel, abs(y - x) / abs(x))
            same_sign &= (x > 0) == (y > 0)
        out[key] = {"max_rel_diff": rel, "same_sign": same_sign}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old", type=Path, help="checkout of the code to compare with (its repository root)")
    ap.add_argument("--rounds", type=int, default=3, help="processes per code version")
    ap.add_argument("--repeat", type=int, default=12, help="ramp steps per process")
    ap.add_argument("--step-deg", type=float, default=1.0, help="motor increment of one ramp step (deg)")
    ap.add_argument("--out", type=Path, help="write the JSON record here")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.repeat, args.step_deg)))
        return 0
    versions = {"new": REPO} | ({"old": args.old.resolve()} if args.old else {})
    load_before = os.getloadavg()
    raw: dict[str, list[dict]] = {k: [] for k in versions}
    meta: dict[str, dict] = {}
    t0 = time.perf_counter()
    for _ in range(args.rounds):
        for name in sorted(versions, key=lambda k: k != "old"):   # old first in each round
            rec = _run_child(versions[name], args.repeat, args.step_deg)
            raw[name].append(rec)
            meta[name] = {k: v for k, v in rec.items() if k != "rows"}
    record = {"command": " ".join([Path(sys.executable).name, *sys.argv]), "cpus": os.cpu_count(),
              "load_average_before": load_before, "load_average_after": os.getloadavg(),
              "wall_s": time.perf_counter() - t0, "machine": platform.machine(), "python": platform.python_version(),
              "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "1 (set for the children)"),
              "rounds": args.rounds, "repeat": args.repeat, "step_deg": args.step_deg,
              "versions": {k: str(v) for k, v in versions.items()}}
    rows = {k: [r for rec in v for r in rec["rows"]] for k, v in raw.items()}
    for name in versions:
        record[name] = {**meta[name], **_summary(rows[name])}
    if "old" in versions:
        o, n = record["old"], record["new"]
        record["new_over_old"] = {"step": n["step_ms"] / o["step_ms"], "step_cpu": n["step_cpu_ms"] / o["step_cpu_ms"],
                                  "stability": n["stability_ms"] / o["stability_ms"],
                                  "stability_cpu": n["stability_cpu_ms"] / o["stability_cpu_ms"],
                                  "step_plus_stability": (n["step_ms"] + n["stability_ms"])
                                  / (o["step_ms"] + o["stability_ms"])}
        record["eigenvalues_new_vs_old"] = _compare(rows["old"], rows["new"])
    text = json.dumps(record, indent=2)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
