"""The robot drawn from its rod centre-lines: any engine's history, no OpenGL needed.

Each rod (``rod_centrelines_m`` of the history, named in ``metadata["rods"]``)
is a polyline in its chain's colour (:data:`cpr_sim.plots.CHAIN_COLORS`; a
reference-model leg ``outer`` takes the outer chains'), far rods first; the EE
is a red disc and the motor axis a dark one. Lines are drawn at twice the
resolution and averaged down (anti-aliasing).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..plots import CHAIN_COLORS
from .clip import HistoryClip, Sample
from .framing import Framing

__all__ = ["CentrelineScene", "rod_colour"]

_SUPERSAMPLE = 2
_EE = (200, 30, 30)
_AXIS = (60, 60, 70)
_FALLBACK = (110, 110, 110)


def rod_colour(name: str) -> tuple[int, int, int]:
    """The 8-bit RGB colour of rod ``name`` (``inner/rod0``, ``outer_pos/rod2``, a reference leg ``outer``)."""
    chain = name.split("/")[0]
    rgb = CHAIN_COLORS.get(chain) or (CHAIN_COLORS["outer_pos"] if chain.startswith("outer") else None)
    if rgb is None:
        return _FALLBACK
    return tuple(int(round(255 * c)) for c in rgb)  # type: ignore[return-value]


class CentrelineScene:
    """Draws a clip's centre-lines in each framing; ``rod_width_px`` is the rods' width in the image."""

    def __init__(self, framings: Sequence[Framing], rod_names: Sequence[str], rod_width_px: float,
                 background: tuple[int, int, int] = (236, 236, 240)) -> None:
        self.framings = tuple(framings)
        self.colours = [rod_colour(n) for n in rod_names]
        self.rod_width_px = float(rod_width_px)
        self.background = background

    def __enter__(self) -> "CentrelineScene":
        return self

    def __exit__(self, *exc) -> None:
        return None

    def render(self, clip: HistoryClip, s: Sample) -> list[np.ndarray]:
        """One image per framing of the robot at ``s``."""
        from PIL import Image, ImageDraw

        lines = clip.lines_at(s)
        out = []
        k = _SUPERSAMPLE
        for fr in self.framings:
            img = Image.new("RGB", (fr.width_px * k, fr.height_px * k), self.background)
            draw = ImageDraw.Draw(img)
            w = max(1, int(round(self.rod_width_px * k)))
            ax = fr.project(np.zeros(3)) * k
            r = 1.5 * w
            draw.ellipse([ax[0] - r, ax[1] - r, ax[0] + r, ax[1] + r], fill=_AXIS)
            order = np.argsort(-fr.depth(lines.mean(axis=1)))      # far rods first
            for j in order:
                pts = fr.project(lines[j]) * k
                pts = pts[np.all(np.isfinite(pts), axis=1)]
                if len(pts) >= 2:
                    xy = [tuple(p) for p in pts]
                    draw.line(xy, fill=self.colours[j], width=w)
                    h = 0.5 * w       # round joints (PIL's joint="curve" costs 7x as much)
                    for x, y in xy:
                        draw.ellipse([x - h, y - h, x + h, y + h], fill=self.colours[j])
            ee = fr.project(s.ee_position_m) * k
            r = 2.0 * w
            draw.ellipse([ee[0] - r, ee[1] - r, ee[0] + r, ee[1] + r], fill=_EE)
            out.append(np.asarray(img.reduce(k)))
        return out
