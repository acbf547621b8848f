"""The paper's experimental protocol (Section 5) with simulators standing in for the prototype.

The σ/δ coordinates and the approach path are :mod:`cpr_sim.paths`, the
traced T2a/TL curves the reference model's (:mod:`cpr_sim.energy.curves`);
this module adds what only the validation needs: the closest point q_t of a
traced curve to an engine's q_exp (:func:`closest_point`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["closest_point"]


def closest_point(curve: list[dict], q_deg) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Closest point q_t of the polyline through ``curve`` (dicts with q_deg, p_m) to ``q_deg``.

    Returns (q_t (2,), p_t (3,) linearly interpolated along the segment,
    distance in degrees), or None for an empty curve.
    """
    if not curve:
        return None
    Q = np.array([c["q_deg"] for c in curve], float)
    P = np.array([c["p_m"] for c in curve], float)
    q = np.asarray(q_deg, float)
    if len(Q) == 1:
        return Q[0], P[0], float(np.linalg.norm(q - Q[0]))
    best = None
    for i in range(len(Q) - 1):
        a, b = Q[i], Q[i + 1]
        ab = b - a
        t = float(np.clip(np.dot(q - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0))
        x = a + t * ab
        dist = float(np.linalg.norm(q - x))
        if best is None or dist < best[2]:
            best = (x, P[i] + t * (P[i + 1] - P[i]), dist)
    return best
