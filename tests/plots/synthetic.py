"""Hand-made maps (TEST DATA, not physics) whose regions are known by construction.

A WS map: solved inside r < 0.55 m (T1a there); an unstable annulus 0.2 < r < 0.45 m whose lowest mode is
out of plane (region (4), bounded by TL), an in-plane unstable disc r < 0.07 m inside a T2b loop of radius
0.075 m (region (3)), stable elsewhere (region (1)). ``spatial=False`` drops the annulus (planar: no TL).
A JS map: stable, with an out-of-plane unstable band |q1 - q2 - 200°| < 40° (region (4)) between two TL lines.
A T2a window: 5° wide; no solution below the fold line u = 0 (T2a), region (2) for 0 < u < 0.8°, region (1)
beyond T1a (u > 0.8°), with u = (q1 - q2)/2 - u0 the distance in δ from the fold.
"""

from __future__ import annotations

import numpy as np

from cpr_sim.maps.boundaries import ROW_COLUMNS
from cpr_sim.maps.flood import NODE_FIELDS, FloodState, Grid, StopReason
from cpr_sim.maps.pipeline import WorkspaceMap

REGION2_WIDTH_DEG = 0.8


def _state(grid: Grid, solved, stable, oop, seed, sign_t1=None) -> FloodState:
    arrays = {k: np.full(grid.shape, fill, dtype=dt) for k, (dt, fill, _) in NODE_FIELDS.items()}
    arrays["solved"] = solved
    arrays["stable"] = solved & stable
    arrays["reason"] = np.where(solved, StopReason.EXPANDED, StopReason.NOT_REACHED).astype(np.int8)
    arrays["lowest_mode_out_of_plane"] = np.where(solved, oop, np.nan)
    arrays["negative_eigenvalues"] = np.where(solved, (~stable).astype(np.int16), -1).astype(np.int16)
    if sign_t1 is not None:
        arrays["sign_T1"] = np.where(solved, sign_t1, 0).astype(np.int8)
    z = np.zeros(grid.shape + (1,))
    return FloodState(grid, arrays, z, z.copy(), seed)


def _rows(p: np.ndarray) -> np.ndarray:
    """Curve rows (k, len(ROW_COLUMNS)): points p (k, 2) in the map's units, images beside them."""
    out = np.zeros((len(p), len(ROW_COLUMNS)))
    out[:, 0:2] = p
    out[:, 2:4] = p[:, ::-1]
    return out


def _circle(r: float, n: int = 120, centre=(0.0, 0.0)) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])


def ws_map(spatial: bool = True, n: int = 61) -> tuple[WorkspaceMap, dict[str, np.ndarray]]:
    """(map, the masks of regions (1), (3), (4) by construction)."""
    g = Grid.uniform("ws", (-0.6, -0.6), (0.6, 0.6), n)
    X, Y = np.meshgrid(g.axis0, g.axis1, indexing="ij")
    r = np.hypot(X, Y)
    solved = r < 0.55
    four = solved & (r > 0.2) & (r < 0.45) if spatial else np.zeros_like(solved)
    three = r < 0.07
    stable = solved & ~four & ~three
    oop = np.where(four, 0.9, 0.1)
    curves = {"T1a": _rows(_circle(0.55)), "T2b": _rows(_circle(0.075, 40))}
    if spatial:
        curves["TL"] = _rows(np.vstack([_circle(0.2), _circle(0.45)]))
    seed = (n // 2, n // 2 - int(0.45 / (1.2 / (n - 1))))
    m = WorkspaceMap(None, _state(g, solved, stable, oop, seed), curves,
                     {"model": {"variant": "spatial" if spatial else "planar"}})
    return m, {"(1)": stable, "(3)": three & solved, "(4)": four}


def js_map(spatial: bool = True, n: int = 61) -> tuple[WorkspaceMap, dict[str, np.ndarray]]:
    lo, hi = np.radians(-330.0), np.radians(150.0)
    g = Grid.uniform("js", (lo, lo), (hi, hi), n)
    Q1, Q2 = np.degrees(np.meshgrid(g.axis0, g.axis1, indexing="ij"))
    solved = np.ones(g.shape, bool)
    four = (np.abs(Q1 - Q2 - 200.0) < 40.0) if spatial else np.zeros(g.shape, bool)
    stable = ~four
    s = np.linspace(-330.0, 150.0, 200)
    curves = {"T1a": _rows(np.radians(np.column_stack([s, s])))}
    if spatial:
        tl = [np.column_stack([s, s - d]) for d in (160.0, 240.0)]
        tl = np.vstack([t[(t[:, 1] >= -330.0) & (t[:, 1] <= 150.0)] for t in tl])
        curves["TL"] = _rows(np.radians(tl))
    m = WorkspaceMap(None, _state(g, solved, stable, np.where(four, 0.9, 0.1), (n // 2, n // 2)), curves,
                     {"model": {"variant": "spatial" if spatial else "planar"}})
    return m, {"(1)": stable, "(4)": four}


def t2a_window(n: int = 31, sigma_deg: float = -150.0, delta_deg: float = 8.4) -> tuple[WorkspaceMap, dict]:
    """A window centred on the fold point (sigma, delta); returns (map, masks of regions (1) and (2))."""
    q0 = np.array([sigma_deg + delta_deg, sigma_deg - delta_deg])
    g = Grid.uniform("js", np.radians(q0 - 2.5), np.radians(q0 + 2.5), n)
    Q1, Q2 = np.degrees(np.meshgrid(g.axis0, g.axis1, indexing="ij"))
    u = 0.5 * (Q1 - Q2) - delta_deg
    solved = u > 0.0
    sign = np.where(u > REGION2_WIDTH_DEG, 1, -1)
    sig = np.linspace(sigma_deg - 2.5, sigma_deg + 2.5, 60)

    def line(du):     # q at delta = delta_deg + du along sigma
        return np.radians(np.column_stack([sig + delta_deg + du, sig - delta_deg - du]))

    curves = {"T2a": _rows(line(0.0)), "T1a": _rows(line(REGION2_WIDTH_DEG))}
    seed = tuple(int(v) for v in np.argwhere(u > REGION2_WIDTH_DEG + 1.0)[0])
    meta = {"model": {"variant": "planar"},
            "t2a_window": {"sigma_deg": sigma_deg, "delta_deg": delta_deg, "half_size_deg": 2.5}}
    m = WorkspaceMap(None, _state(g, solved, np.ones(g.shape, bool), np.zeros(g.shape), seed, sign), curves, meta)
    return m, {"(1)": solved & (sign == 1), "(2)": solved & (sign == -1)}
