"""A small, schema-true validation results directory built from plain numbers (TEST DATA, not physics).

:func:`make_results_dir` writes what the runner would write (manifest, predicted curves, case files per
curve and engine with one failed and one no-event case, stable points, two confusion files, a
stiffness.json, summary.json, a tiny PNG video still). Options drop parts to test the "not run" paths.
"""

from __future__ import annotations

import json
import math
import shutil
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest

ENGINES = ("mujoco", "exudyn")
FAILED_MESSAGE = "TEST DATA: Newton did not converge at load step 17 (residual 3.2e-04)"
NO_EVENT_MESSAGE = "TEST DATA: ramp ended without a detected event"
STABLE_FAILED_MESSAGE = "TEST DATA: RuntimeError: settle did not converge in 2000 steps"


def _tiny_png(width: int = 8, height: int = 6) -> bytes:
    """A valid RGB PNG (red/blue stripes) written by hand."""
    raw = b"".join(b"\x00" + b"".join(bytes((200, 30, 30)) if (x // 2) % 2 == 0 else bytes((30, 30, 200))
                                      for x in range(width)) for _ in range(height))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def _curve(kind: str, shift_deg: float = 0.0) -> list[dict]:
    """Made-up curves: T2a an arc far out, TL a short arc near the axis (test data)."""
    pts = []
    for s in np.linspace(-60.0, 60.0, 25):
        if kind == "T2a":
            q = [s - 40.0, s + 40.0]
            rad = 0.45
        else:
            q = [s - 100.0 - shift_deg, s + 100.0 + shift_deg]
            rad = 0.25 - 0.002 * shift_deg
        ang = math.radians(s + 90.0)
        pts.append({"sigma_deg": float(s), "q_deg": [float(q[0]), float(q[1])],
                    "p_m": [rad * math.cos(ang), rad * math.sin(ang), 0.0]})
    return pts


def _stats(values) -> dict:
    a = np.asarray([v for v in values if v is not None], dtype=float)
    if a.size == 0:
        return {"mean": None, "median": None, "max": None, "std": None, "n": 0}
    return {"mean": float(a.mean()), "median": float(np.median(a)), "max": float(a.max()),
            "std": float(a.std(ddof=1)) if a.size > 1 else 0.0, "n": int(a.size)}


def make_results_dir(root: Path, *, engines=ENGINES, stiffness: bool = True, confusion: bool = True,
                     stable: bool = True, videos: bool = True, summary_tables: bool = True) -> Path:
    root = Path(root)
    for sub in ("reference", "cases", "stable", "confusion", "videos"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    manifest = {
        "command": "cpr-sim validate --case quick --out " + str(root),
        "date": "2025-01-01T12:00:00+00:00",
        "case": {"name": "quick", "engines": list(engines), "variant": "spatial",
                 "t2a": {"count": 3, "sigma_range_deg": [-40.0, 40.0], "rate_deg_per_s": 0.5},
                 "tl": {"count": 2, "sigma_range_deg": [-20.0, 20.0], "rate_deg_per_s": 0.5}},
        "robot": {"name": "rfrfr_prototype (test data)", "path": "models/rfrfr_prototype.toml",
                  "parameters": [["geometry.flexible_length_m", 0.56, "given: paper Section 2"],
                                 ["material.youngs_modulus_pa", 36.1e9, "given: calibrated (paper Sec. 2)"],
                                 ["material.density_kg_per_m3", 1900.0,
                                  "assumed: pultruded fibreglass 1800-2100"],
                                 ["chains.rod_spacing_m", 0.010, "assumed: chosen to reproduce TL at n_b = 8"]]},
        "versions": {"python": "3.11.2", "numpy": "2.4.6", "scipy": "1.17.1", "mujoco": "3.3.0",
                     "exudyn": "1.9.0", "cpr_sim": "0.1.0"},
        "engines": list(engines),
        "reference": {"variant": "spatial", "torsion_reading": "with_rod_torsion", "paper_reading": "literal"},
    }
    (root / "manifest.json").write_text(json.dumps(manifest, indent=1))
    curves = {"with_rod_torsion": {"T2a": _curve("T2a"), "TL": _curve("TL")},
              "literal": {"T2a": _curve("T2a"), "TL": _curve("TL", shift_deg=6.0)}}
    (root / "reference" / "curves.json").write_text(json.dumps(curves))

    offsets = {"mujoco": 0.3, "exudyn": 0.6}
    all_cases = []
    for curve, n in (("T2a", 3), ("TL", 2)):
        for k in range(n):
            for e in engines:
                sigma = -40.0 + 80.0 * k / max(n - 1, 1) if curve == "T2a" else -20.0 + 40.0 * k
                base = _curve(curve)[int(round((sigma + 60.0) / 5.0))]
                qt = base["q_deg"]
                d = offsets.get(e, 0.4) * (1 + k)
                qexp = [qt[0] + d, qt[1] - 0.5 * d]
                status, event, message = "event", {
                    "kind": "snap" if curve == "T2a" else "out_of_plane", "q_exp_deg": qexp,
                    "p_exp_m": [base["p_m"][0] + 0.002 * (1 + k), base["p_m"][1] - 0.001, 0.0004 * k],
                    "detail": "TEST DATA: kinetic energy x1e3 above running level"}, "ok"
                if curve == "TL" and k == 1 and e == engines[-1]:
                    status, event, message = "no_event", None, NO_EVENT_MESSAGE
                c = {"curve": curve, "index": k, "engine": e, "sigma_deg": sigma,
                     "ramp": {"start_deg": [qt[0] - 10, qt[1] + 10], "end_deg": [qt[0] + 5, qt[1] - 5],
                              "rate_deg_per_s": 0.5, "steps": 40},
                     "status": status, "message": message, "event": event,
                     "q_t_deg": qt if event else None, "p_t_m": base["p_m"] if event else None,
                     "p_m_m": base["p_m"] if event else None,
                     "e_q_deg": float(np.hypot(d, 0.5 * d)) if event else None,
                     "e_p_mm": 2.2 * (1 + k) if event else None, "e_m_mm": 1.1 * (1 + k) if event else None,
                     "e_q_paper_deg": (float(np.hypot(d, 0.5 * d)) + (3.0 if curve == "TL" else 0.0))
                     if event else None,
                     "predicted_q_deg": qt, "wall_s": 12.5 + k, "history": f"cases/{curve}_{k:02d}_{e}.npz"}
                all_cases.append(c)
                (root / "cases" / f"{curve}_{k:02d}_{e}.json").write_text(json.dumps(c))
    # one failed case (T2a index 3, first engine)
    e0 = engines[0]
    failed = {"curve": "T2a", "index": 3, "engine": e0, "sigma_deg": 60.0,
              "ramp": {"start_deg": [10.0, 110.0], "end_deg": [25.0, 95.0], "rate_deg_per_s": 0.5, "steps": 40},
              "status": "failed", "message": FAILED_MESSAGE, "event": None, "q_t_deg": None, "p_t_m": None,
              "p_m_m": None, "e_q_deg": None, "e_p_mm": None, "e_m_mm": None, "e_q_paper_deg": None,
              "predicted_q_deg": [20.0, 100.0], "wall_s": 3.0, "history": None}
    all_cases.append(failed)
    (root / "cases" / f"T2a_03_{e0}.json").write_text(json.dumps(failed))

    summary = {"tables": {}, "stable_points": {}, "confusion": {},
               "notes": ["TEST DATA: exudyn TL events come late because the imperfection is small."],
               "goals": {"e_q_deg": 1.0, "stable_mm": 2.0}, "wall_time_s": 123.4}
    if summary_tables:
        for curve in ("T2a", "TL"):
            summary["tables"][curve] = {}
            for e in engines:
                cs = [c for c in all_cases if c["curve"] == curve and c["engine"] == e]
                summary["tables"][curve][e] = {m: _stats(c[m] for c in cs)
                                               for m in ("e_q_deg", "e_p_mm", "e_m_mm", "e_q_paper_deg")}
    if stable:
        for e in engines:
            errs = []
            for k, q in enumerate(([-10.0, 30.0], [0.0, 60.0], [15.0, 80.0])):
                err = 0.5 + 0.4 * k + (0.2 if e == "exudyn" else 0.0)
                s = {"index": k, "engine": e, "q_deg": q, "converged": True, "message": "settled",
                     "ee_engine_m": [0.1, 0.3 + err * 1e-3, 0.0], "ee_reference_m": [0.1, 0.3, 0.0],
                     "error_mm": err}
                errs.append(err)
                (root / "stable" / f"{k:02d}_{e}.json").write_text(json.dumps(s))
            if e == engines[0]:  # a stable-point task that raised, recorded the way the runner does
                (root / "stable" / f"03_{e}.json").write_text(json.dumps({
                    "index": 3, "sigma": 10.0, "delta": 60.0, "engine": e, "status": "failed",
                    "message": STABLE_FAILED_MESSAGE, "traceback": "Traceback (most recent call last):\n  ...",
                    "wall_s": 0.1}))
            st = _stats(errs)
            summary["stable_points"][e] = {"mean_mm": st["mean"], "median_mm": st["median"], "max_mm": st["max"],
                                           "std_mm": st["std"], "n": st["n"]}
    if confusion:
        rows = [{"index": 0, "engine": "exudyn", "q_deg": [-5.0, 5.0], "region": "4",
                 "reference_stable": {"planar": True, "spatial": False, "spatial_paper": False},
                 "engine_stable": False, "delta_pz_mm": 14.2, "status": "ok", "message": "perturbation grew"},
                {"index": 1, "engine": "exudyn", "q_deg": [-30.0, 50.0], "region": "1",
                 "reference_stable": {"planar": True, "spatial": True, "spatial_paper": True},
                 "engine_stable": True, "delta_pz_mm": 0.01, "status": "ok", "message": "perturbation decayed"}]
        for c in rows:
            (root / "confusion" / f"{c['index']:02d}_{c['engine']}.json").write_text(json.dumps(c))
        summary["confusion"] = {"exudyn": {"planar": {"tp": 1, "tn": 0, "fp": 1, "fn": 0, "agreement": 0.5, "n": 2},
                                           "spatial": {"tp": 1, "tn": 1, "fp": 0, "fn": 0, "agreement": 1.0,
                                                       "n": 2}}}
    if stiffness:
        (root / "stiffness.json").write_text(json.dumps({
            "rows": [{"chain": "inner", "n_b": 8, "identified": [0.95, 110.0, 0.11],
                      "eq15": {"literal": [1.0, 120.0, 0.10], "consistent": [1.0, 120.0, 3.2e-4],
                               "with_rod_torsion": [1.0, 120.0, 0.12]}}],
            "notes": ["TEST DATA: torsion identified from a twist test."]}))
    if videos:
        (root / "videos" / "T2a_00_mujoco.png").write_bytes(_tiny_png())
        (root / "videos" / "T2a_00_mujoco.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42 test data")
        (root / "videos" / "snap_t2a.json").write_text(json.dumps({
            "video": "videos/T2a_00_mujoco.mp4", "stills": ["videos/T2a_00_mujoco.png"], "frames": 240,
            "events": [{"kind": "snap", "time_s": 3.2}]}))
    (root / "summary.json").write_text(json.dumps(summary, indent=1))
    return root


@pytest.fixture
def results_dir(tmp_path) -> Path:
    return make_results_dir(tmp_path / "run")


def _find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


@pytest.fixture(scope="session")
def chromium():
    """Path of a headless Chromium; install Debian's ``chromium`` (``apt-get install -y chromium``)."""
    exe = _find_chromium()
    if exe is None:
        pytest.skip("chromium not installed (apt-get update && apt-get install -y chromium); "
                    "the browser rendering check needs it")
    try:
        subprocess.run([exe, "--version"], capture_output=True, timeout=30, check=True)
    except (OSError, subprocess.SubprocessError) as exc:
        pytest.skip(f"chromium at {exe} does not run: {exc}")
    return exe
