"""Statistics of a validation run: the paper's Tables 1–2 layout, stable points, confusion matrices.

Reads the task files of an output folder and returns the dict written to
``summary.json`` (nothing is recomputed: ``cpr-sim report DIR`` rebuilds it
from the cached files).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["stats", "summarize", "PAPER_TABLES", "GOALS"]

#: The paper's experimental numbers (Tables 1 and 2; stable points Section 5.4): context, not targets.
PAPER_TABLES = {
    "T2a": {"e_q_deg": {"mean": 2.68, "median": 2.78, "max": 6.56, "std": 1.59},
            "e_p_mm": {"mean": 23.13, "median": 17.04, "max": 67.53, "std": 14.28},
            "e_m_mm": {"mean": 19.37, "median": 16.46, "max": 45.50, "std": 10.63}},
    "TL": {"e_q_deg": {"mean": 4.17, "median": 3.99, "max": 8.03, "std": 1.98},
           "e_p_mm": {"mean": 27.86, "median": 26.75, "max": 44.77, "std": 8.44},
           "e_m_mm": {"mean": 20.59, "median": 19.50, "max": 31.52, "std": 5.89}},
    "stable_e_m_mm_mean": 12.81,
}
GOALS = {"e_q_deg": 1.0, "stable_mm": 2.0, "confusion_agreement": 0.95}


def stats(values) -> dict:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], float)
    if v.size == 0:
        return {"n": 0, "mean": None, "median": None, "max": None, "std": None}
    return {"n": int(v.size), "mean": float(v.mean()), "median": float(np.median(v)), "max": float(v.max()),
            "std": float(v.std(ddof=1)) if v.size > 1 else 0.0}


def _load(folder: Path) -> list[dict]:
    """The task results in ``folder``; an unreadable or incomplete one raises ResultFileError naming it."""
    from ..io import ResultFileError, read_json

    out = []
    for p in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        d = read_json(p, expect=dict)
        if "engine" not in d:
            raise ResultFileError(f"{p}: incomplete task result (no 'engine'); rerun cpr-sim validate on this "
                                  "folder to recompute it")
        out.append(d)
    return out


def summarize(out: str | Path, case=None) -> dict:
    out = Path(out)
    cases = _load(out / "cases")
    stable = _load(out / "stable")
    confusion = _load(out / "confusion")
    engines = sorted({c["engine"] for c in cases + stable + confusion if "engine" in c})
    tables: dict = {}
    for curve in ("T2a", "TL"):
        tables[curve] = {}
        for eng in engines:
            cs = [c for c in cases if c.get("curve") == curve and c.get("engine") == eng]
            if not cs:
                continue
            tables[curve][eng] = {k: stats(c.get(k) for c in cs)
                                  for k in ("e_q_deg", "e_p_mm", "e_m_mm", "e_q_paper_deg", "e_q_identified_deg")}
            tables[curve][eng]["cases"] = len(cs)
            tables[curve][eng]["events"] = sum(c.get("status") == "event" for c in cs)
            tables[curve][eng]["failed"] = sum(c.get("status") == "failed" for c in cs)
    sp = {}
    for eng in engines:
        s = [c for c in stable if c.get("engine") == eng]
        if s:
            st = stats(c.get("error_mm") for c in s)
            sp[eng] = {"mean_mm": st["mean"], "median_mm": st["median"], "max_mm": st["max"], "std_mm": st["std"],
                       "n": st["n"], "not_converged": sum(not c.get("converged", False) for c in s)}
    conf: dict = {}
    for eng in engines:
        cs = [c for c in confusion if c.get("engine") == eng and c.get("engine_stable") is not None]
        if not cs:
            continue
        conf[eng] = {}
        for variant in ("planar", "spatial", "spatial_paper"):
            pairs = [(c["reference_stable"].get(variant), c["engine_stable"]) for c in cs
                     if c["reference_stable"].get(variant) is not None]
            if not pairs:
                continue
            tp = sum(r and e for r, e in pairs)
            tn = sum((not r) and (not e) for r, e in pairs)
            fp = sum(r and (not e) for r, e in pairs)   # model says stable, engine's perturbation grows
            fn = sum((not r) and e for r, e in pairs)
            by_region: dict = {}
            for c in cs:
                r = c["reference_stable"].get(variant)
                if r is None:
                    continue
                reg = by_region.setdefault(c["region"], {"agree": 0, "n": 0})
                reg["n"] += 1
                reg["agree"] += int(r == c["engine_stable"])
            conf[eng][variant] = {"tp": tp, "tn": tn, "fp": fp, "fn": fn, "n": len(pairs),
                                  "agreement": (tp + tn) / len(pairs), "by_region": by_region}
    notes = _notes(tables, sp, conf, case)
    return {"tables": tables, "paper": PAPER_TABLES, "stable_points": sp, "confusion": conf, "notes": notes,
            "goals": GOALS, "engines": engines,
            "failures": [{"file": f"{c.get('curve', '')}/{c.get('index')}/{c.get('engine')}",
                          "message": c.get("message", "")} for c in cases + stable + confusion
                         if c.get("status") == "failed"]}


def _notes(tables, sp, conf, case) -> list[str]:
    notes = []
    for curve in ("T2a", "TL"):
        for eng, t in tables.get(curve, {}).items():
            m = t["e_q_deg"]["mean"]
            if t["events"] < t["cases"]:
                notes.append(f"{curve}/{eng}: {t['cases'] - t['events']} of {t['cases']} ramps produced no "
                             f"{curve} event (see the failures section).")
            if m is not None and m > GOALS["e_q_deg"]:
                if curve == "T2a" and eng == "mujoco":
                    notes.append(f"T2a/mujoco: mean e_q {m:.2f} deg > 1 deg. A dynamic ramp passes a fold late "
                                 "(delayed bifurcation, the lag shrinks roughly as rate^(2/3)); the snap is "
                                 "recorded where the kinetic energy takes off, after the fold.")
                elif curve == "TL" and eng == "mujoco":
                    notes.append(f"TL/mujoco: mean e_q {m:.2f} deg > 1 deg. The out-of-plane threshold is crossed "
                                 "when the imperfection-driven displacement A/(q_c - q) reaches it, i.e. before "
                                 "the critical angle (imperfection size / threshold choice).")
                else:
                    notes.append(f"{curve}/{eng}: mean e_q {m:.2f} deg > 1 deg: the equivalent beam of the "
                                 "reference model (one beam per chain, N_f = 4, smeared spacer mass) versus "
                                 "the detailed rods and spacers.")
            mi = t["e_q_identified_deg"]["mean"]
            if curve == "TL" and mi is not None and m is not None and mi < m:
                notes.append(f"TL/{eng}: with the chain stiffness identified from the detailed Exudyn chain (section "
                             f"7) instead of the Eq. 15 formula, the reference model's TL moves to the engines: mean "
                             f"e_q {mi:.2f} deg instead of {m:.2f} deg. The formula's torsion is too low: Appendix A's "
                             "spacer term counts n_b clamped-clamped segments where the chain has n_b + 1, and "
                             "the printed outer-chain coefficient (12) is not what its derivation gives for two "
                             "rods (6).")
            mp = t["e_q_paper_deg"]["mean"]
            if curve == "TL" and mp is not None and m is not None and mp > 3 * max(m, 0.1):
                notes.append(f"TL/{eng}: against the paper's literal Eq. 15 the mean e_q is {mp:.1f} deg "
                             f"(vs {m:.2f} deg with the rods' own torsion): Appendix A neglects each rod's "
                             "Saint-Venant torsion G J, which dominates the chain's torsional stiffness.")
    for eng, s in sp.items():
        if s["mean_mm"] is not None and s["mean_mm"] > GOALS["stable_mm"]:
            notes.append(f"stable points/{eng}: mean EE error {s['mean_mm']:.2f} mm > 2 mm: discretisation "
                         "(N_f = 4 in the reference, 2 nodes per span in the engine) and the equivalent beam "
                         "(smeared spacers, Eq. 15 out-of-plane terms).")
    for eng, c in conf.items():
        sp_ = c.get("spatial")
        if sp_ and sp_["agreement"] < GOALS["confusion_agreement"]:
            notes.append(f"confusion/{eng}: the spatial reference agrees on {100 * sp_['agreement']:.0f} % "
                         "of the configurations (< 95 %).")
    return notes
