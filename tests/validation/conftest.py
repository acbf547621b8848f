"""A small validation results directory built from the records with plain numbers (TEST DATA, not physics).

:func:`make_results_dir` writes what the runner would write, through the same records
(:mod:`cpr_sim.validation.records`): manifest, predicted curves, case files per curve and engine with one
failed and one no-event case, stable points (one task that raised), two perturbed configurations, a
stiffness study, a video record with a tiny PNG still, and the summary the runner computes. Options drop
parts to test the "not run" paths.
"""

from __future__ import annotations

import json
import math
import shutil
import struct
import subprocess
import zlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cpr_sim.energy.curves import CurvePoint
from cpr_sim.ramps import Event
from cpr_sim.validation.metrics import summarize
from cpr_sim.validation.records import (Curve, Manifest, PerturbedConfiguration, RampCase, RampEvent,
                                        ReferenceCurves, StablePoint, Status, StiffnessRow, StiffnessStudy,
                                        TaskFailure, Variant, VideoRender)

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


def _curve(kind: str, shift_deg: float = 0.0) -> list[CurvePoint]:
    """Made-up curves: T2a an arc far out, TL a short arc near the axis (test data)."""
    pts = []
    for s in np.linspace(-60.0, 60.0, 25):
        if kind == "T2a":
            q = (s - 40.0, s + 40.0)
            rad = 0.45
        else:
            q = (s - 100.0 - shift_deg, s + 100.0 + shift_deg)
            rad = 0.25 - 0.002 * shift_deg
        ang = math.radians(s + 90.0)
        pts.append(CurvePoint(float(s), 0.5 * (q[0] - q[1]), (float(q[0]), float(q[1])),
                              (rad * math.cos(ang), rad * math.sin(ang), 0.0), "fold" if kind == "T2a" else "TL"))
    return pts


def _write(path: Path, record) -> None:
    path.write_text(json.dumps(record.to_json(), indent=1))


def _manifest(root: Path, engines) -> Manifest:
    return Manifest(
        command="cpr-sim validate --case quick --out " + str(root), date="2025-01-01T12:00:00+00:00",
        case={"name": "quick", "engines": list(engines), "variant": "spatial",
              "t2a": {"count": 3, "sigma_range_deg": [-40.0, 40.0], "rate_deg_per_s": 0.5},
              "tl": {"count": 2, "sigma_range_deg": [-20.0, 20.0], "rate_deg_per_s": 0.5}},
        engines=tuple(engines),
        robot={"name": "rfrfr_prototype (test data)", "path": "models/rfrfr_prototype.toml",
               "parameters": [["geometry.flexible_length_m", 0.56, "given: paper Section 2"],
                              ["material.youngs_modulus_pa", 36.1e9, "given: calibrated (paper Sec. 2)"],
                              ["material.density_kg_per_m3", 1900.0, "assumed: pultruded fibreglass 1800-2100"],
                              ["chains.rod_spacing_m", 0.010, "assumed: chosen to reproduce TL at n_b = 8"]]},
        versions={"python": "3.11.2", "numpy": "2.4.6", "scipy": "1.17.1", "mujoco": "3.3.0", "exudyn": "1.9.0",
                  "cpr_sim": "0.1.0"},
        reference={"variant": "spatial", "torsion_reading": "with_rod_torsion", "paper_reading": "literal"})


def _ramp_case(curve: str, k: int, n: int, e: str, engines) -> RampCase:
    """Engine ``e``'s ramp ``k`` of ``n`` on ``curve``: an event offset from the curve (TL 1 of the last: none)."""
    sigma = -40.0 + 80.0 * k / max(n - 1, 1) if curve == "T2a" else -20.0 + 40.0 * k
    base = _curve(curve)[int(round((sigma + 60.0) / 5.0))]
    qt = base.q_deg
    d = {"mujoco": 0.3, "exudyn": 0.6}.get(e, 0.4) * (1 + k)
    ramp = {"start_deg": [qt[0] - 10, qt[1] + 10], "end_deg": [qt[0] + 5, qt[1] - 5], "rate_deg_per_s": 0.5,
            "steps": 40, "hold_s": 1.0, "dwell_s": 0.0}
    common = dict(ramp=ramp, predicted_q_deg=qt, wall_s=12.5 + k, history=f"cases/{curve}_{k:02d}_{e}.npz",
                  engine_status="completed")
    if curve == "TL" and k == 1 and e == engines[-1]:
        return RampCase(Curve(curve), k, e, sigma, Status.NO_EVENT, NO_EVENT_MESSAGE, **common)
    ev = RampEvent("snap" if curve == "T2a" else "out_of_plane", (qt[0] + d, qt[1] - 0.5 * d),
                   (base.p_m[0] + 0.002 * (1 + k), base.p_m[1] - 0.001, 0.0004 * k),
                   "TEST DATA: kinetic energy x1e3 above running level")
    eq = float(np.hypot(d, 0.5 * d))
    return RampCase(Curve(curve), k, e, sigma, Status.EVENT, "ok", event=ev, q_t_deg=qt, p_t_m=base.p_m,
                    p_m_m=base.p_m, e_q_deg=eq, e_p_mm=2.2 * (1 + k), e_m_mm=1.1 * (1 + k),
                    e_q_paper_deg=eq + (3.0 if curve == "TL" else 0.0), **common)


def _stable(root: Path, engines) -> None:
    for e in engines:
        for k, q in enumerate(((-10.0, 30.0), (0.0, 60.0), (15.0, 80.0))):
            err = 0.5 + 0.4 * k + (0.2 if e == "exudyn" else 0.0)
            _write(root / "stable" / f"{k:02d}_{e}.json",
                   StablePoint(k, e, q, 0.5 * (q[0] + q[1]), 0.5 * (q[0] - q[1]), True, "settled",
                               (0.1, 0.3 + err * 1e-3, 0.0), (0.1, 0.3, 0.0), "converged", 1.0, err))
    # a stable-point task that raised, recorded the way the runner does
    _write(root / "stable" / f"03_{engines[0]}.json",
           TaskFailure({"index": 3, "sigma": 10.0, "delta": 60.0, "engine": engines[0]}, STABLE_FAILED_MESSAGE,
                       "Traceback (most recent call last):\n  ...", 0.1))


def _confusion(root: Path) -> None:
    ref = {Variant.PLANAR: True, Variant.SPATIAL: False, Variant.SPATIAL_PAPER: False}
    rows = [PerturbedConfiguration(0, "exudyn", (-5.0, 5.0), 0.0, -5.0, "4", ref, False, 14.2, Status.OK,
                                   "perturbation grew", 2.0),
            PerturbedConfiguration(1, "exudyn", (-30.0, 50.0), 10.0, -40.0, "1",
                                   {v: True for v in Variant}, True, 0.01, Status.OK, "perturbation decayed", 2.0)]
    for c in rows:
        _write(root / "confusion" / f"{c.index:02d}_{c.engine}.json", c)


def _stiffness(root: Path) -> None:
    _write(root / "stiffness.json", StiffnessStudy(
        (StiffnessRow("inner", 8, (0.95, 110.0, 0.11), {"literal": (1.0, 120.0, 0.10),
                                                        "consistent": (1.0, 120.0, 3.2e-4),
                                                        "with_rod_torsion": (1.0, 120.0, 0.12)}),),
        {"literal": 129.6, "with_rod_torsion": 173.4}, ("TEST DATA: torsion identified from a twist test.",)))


def _tiny_mp4(path: Path) -> None:
    """A real 1 s H.264 MP4 (10 frames of 64 x 48), so that a browser can load the embedded video."""
    import imageio.v2 as imageio
    import numpy as np

    frames = [np.full((48, 64, 3), 25 * k, dtype=np.uint8) for k in range(10)]
    imageio.mimwrite(path, frames, fps=10, codec="libx264", macro_block_size=16, output_params=["-pix_fmt", "yuv420p"])


def _videos(root: Path) -> None:
    """The two videos of a validation (a T2a snap, a TL buckling), each with three stills and their captions."""
    specs = (("snap_t2a", Curve.T2A, Event("snap", 40, 3.2, (0.1, -1.2), (0.2, -0.3, 0.0), "TEST DATA: snap")),
             ("buckle_tl", Curve.TL, Event("out_of_plane", 60, 5.1, (1.5, -4.6), (0.0, -0.25, 0.002),
                                           "TEST DATA: out of plane")))
    for stem, curve, ev in specs:
        stills = tuple(f"videos/{stem}_still{k}_{tag}.png" for k, tag in enumerate(("before", "peak", "after"), 1))
        for still in stills:
            (root / still).write_bytes(_tiny_png())
        _tiny_mp4(root / "videos" / f"{stem}.mp4")
        caps = tuple(f"TEST DATA: {tag} the {curve} event" for tag in ("before", "at", "after"))
        _write(root / "videos" / f"{stem}.json",
               VideoRender(f"videos/{stem}.mp4", stills, 240, (ev,), caps, curve, f"TEST DATA: {curve} ramp",
                           (f"TEST DATA: {curve} window at 0.5x real time",), 12.5))


def make_results_dir(root: Path, *, engines=ENGINES, stiffness: bool = True, confusion: bool = True,
                     stable: bool = True, videos: bool = True) -> Path:
    """A results folder written through the records, as the runner writes it (TEST DATA, not physics)."""
    root = Path(root)
    for sub in ("reference", "cases", "stable", "confusion", "videos"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    _write(root / "manifest.json", _manifest(root, engines))
    curves = ReferenceCurves.from_traced({"with_rod_torsion": {"T2a": _curve("T2a"), "TL": _curve("TL")},
                                          "literal": {"T2a": _curve("T2a"), "TL": _curve("TL", shift_deg=6.0)}})
    _write(root / "reference" / "curves.json", curves)
    for curve, n in (("T2a", 3), ("TL", 2)):
        for k in range(n):
            for e in engines:
                _write(root / "cases" / f"{curve}_{k:02d}_{e}.json", _ramp_case(curve, k, n, e, engines))
    # one failed case (T2a index 3, first engine): the engine lost its solution
    e0 = engines[0]
    _write(root / "cases" / f"T2a_03_{e0}.json", RampCase(
        Curve.T2A, 3, e0, 60.0, Status.FAILED, FAILED_MESSAGE, predicted_q_deg=(20.0, 100.0), wall_s=3.0,
        ramp={"start_deg": [10.0, 110.0], "end_deg": [25.0, 95.0], "rate_deg_per_s": 0.5, "steps": 40,
              "hold_s": 1.0, "dwell_s": 0.0}, engine_status="failed"))
    if stable:
        _stable(root, engines)
    if confusion:
        _confusion(root)
    if stiffness:
        _stiffness(root)
    if videos:
        _videos(root)
    summary = replace(summarize(root), wall_time_s_this_run=123.4)
    (root / "summary.json").write_text(json.dumps(summary.to_json(), indent=1))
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
