"""The composite video's panel: the operating point is drawn where the map puts it, the trace runs with it."""

from __future__ import annotations

import numpy as np
import pytest

from cpr_sim.plots.ramp_panel import RampPanel, map_limits

RED = np.array([0xD6, 0x27, 0x28])


def _panel(w: int = 401, h: int = 300) -> RampPanel:
    delta = np.linspace(20.0, 8.0, 50)
    path = np.column_stack([np.full(50, 30.0), delta])
    x = 30.0 + delta
    y = 0.5 * (delta - 12.0)                    # an eigenvalue crossing zero at delta = 12
    curves = {"T2a": np.array([[0.0, 11.4], [30.0, 13.3], [60.0, 11.9]]), "TL": np.array([[-90.0, 173.7]])}
    return RampPanel(path, x, "q_a1 [deg]", y, "lowest eigenvalue [rad^2/s^2]", curves,
                     [("T2a limit point", 30.0, 13.3, 43.3)], w, h)


def _centroid(img: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    x0, y0, x1, y1 = box
    sub = img[y0:y1, x0:x1].astype(int)
    hit = np.all(np.abs(sub - RED) < 30, axis=2)
    ys, xs = np.nonzero(hit)
    assert xs.size > 5, "no marker pixels"
    return np.array([x0 + xs.mean(), y0 + ys.mean()])


def test_the_operating_point_is_drawn_where_the_map_puts_it():
    p = _panel()
    img = p.frame((30.0, 16.0), 46.0, 2.0, 20)
    assert img.shape == (300, 401, 3) and img.dtype == np.uint8     # exactly the panel's size
    assert p.marker_position() == (30.0, 16.0)
    # the marker's pixels are centred where the map's transform puts (30, 16) (display y runs upwards)
    bb = p.ax_map.get_window_extent()
    box = (int(bb.x0), int(300 - bb.y1), int(bb.x1), int(300 - bb.y0))
    want = p.ax_map.transData.transform((30.0, 16.0))
    got = _centroid(img, box)
    assert got == pytest.approx([want[0], 300 - want[1]], abs=1.5)
    # a later frame: the marker moved down the map by the delta it moved
    img2 = p.frame((30.0, 10.0), 40.0, -1.0, 40)
    want2 = p.ax_map.transData.transform((30.0, 10.0))
    assert _centroid(img2, box) == pytest.approx([want2[0], 300 - want2[1]], abs=1.5)
    # the trace's solid part runs up to the current row and the current point
    x, y = p.done.get_data()
    assert len(x) == 42 and x[-1] == 40.0 and y[-1] == -1.0
    assert p.trace_marker.get_data()[0][0] == 40.0


def test_map_limits_keep_nearby_curves_and_the_path():
    path = np.array([[30.0, 20.0], [30.0, 8.0]])
    curves = {"T2a": np.array([[0.0, 11.4], [30.0, 13.3], [100.0, 5.0]]), "TL": np.array([[30.0, 145.6]])}
    (sx, sy) = map_limits(path, curves, near_deg=40.0, pad_deg=5.0)
    assert sx == (-5.0, 35.0) and sy == (3.0, 25.0)       # the TL point 125 deg away and sigma = 100 are left out
