"""Wall time of a validation case's video tasks (simulate the MuJoCo ramp, render the video and its stills).

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_video_tasks.py [--case quick] [--out DIR]

Traces the case's reference curves (the primary reading only: all the video tasks read), plans the
case's tasks and runs each ``video`` task in this process, as the validation runner does
(:func:`cpr_sim.validation.runner.execute`), printing each task's wall time beside the core count and
the load average. Uses only functions that exist since the records (commit beabfe7), so that the same
script measures an older checkout (``PYTHONPATH=/path/to/old/checkout``) side by side with this one.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="quick")
    ap.add_argument("--out", type=Path, default=None, help="scratch folder (default: a temporary one)")
    args = ap.parse_args()

    import cpr_sim
    from cpr_sim.energy.curves import trace_curves
    from cpr_sim.io import write_json
    from cpr_sim.validation import runner
    from cpr_sim.validation.cases import load_case
    from cpr_sim.validation.records import ReferenceCurves

    src = Path(cpr_sim.__file__).resolve().parent.parent
    rev = subprocess.run(["git", "-C", str(src), "rev-parse", "--short", "HEAD"], capture_output=True,
                         text=True).stdout.strip()
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_video_"))
    case = load_case(args.case)
    sig = set(np.round(np.arange(-90.0, 90.0 + 1e-9, case.curve_step_deg), 9).tolist())
    sig |= set(case.t2a.sigmas_deg()) | set(case.tl.sigmas_deg())
    sig |= {s for s in (getattr(case, "video_t2a_sigma_deg", None), getattr(case, "video_tl_sigma_deg", None))
            if s is not None}
    curves = ReferenceCurves.from_traced({case.torsion_reading: trace_curves(case.robot(), case.variant,
                                                                             sorted(sig))})
    digest = "bench"
    write_json(out / "reference" / "curves.json", {**curves.to_json(), "fingerprint": digest})
    print(f"cpr_sim {rev} ({src}); {os.cpu_count()} cores; case {case.name}; scratch {out}")
    for task in (t for t in runner.plan_tasks(case, curves) if t.kind == "video"):
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        runner.execute(case.ref or case.source, str(out), task, digest)
        wall = time.perf_counter() - t0
        rec = json.loads((out / task.key).read_text())
        video = out / rec.get("video", "?")
        size = video.stat().st_size / 1e6 if video.is_file() else float("nan")
        status = rec.get("status", "ok") if "frames" not in rec else f"{rec['frames']} frames, {size:.1f} MB"
        print(f"{task.key:24s} wall {wall:6.1f} s  ({status}; {len(rec.get('stills', []))} stills)  "
              f"load average {load0:.1f} -> {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
