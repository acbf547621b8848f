"""The layout of a video frame: an information band, the views side by side, a banner band, a panel.

::

    +---------------------------------------------+----------------+
    | t, real-time rate, motor angles, EE (header)                 |
    | view labels                                                  |
    +----------------------+----------------------+----------------+
    |                      |                      |                |
    |   view 1 (front)     |   view 2 (side)      |  panel         |
    |                      |                      |  (composite)   |
    +----------------------+----------------------+----------------+
    | banner: "T2a snap at q = ... | slow motion 0.5x"  (events only) |
    +--------------------------------------------------------------+

The text lives in bands of its own, so it never covers the robot; the bands'
heights and the font scale with the frame height (a row is
:data:`ROW_FRACTION` of it), and a line that would not fit the width is set
smaller. The frame's size is rounded down to a multiple of
:data:`MACRO_BLOCK` pixels (H.264 encodes whole macro blocks).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["FrameLayout", "compose_frame", "draw_text", "BACKGROUND", "BANNER_COLOURS", "MACRO_BLOCK",
           "ROW_FRACTION"]

#: Frame width and height are multiples of this (the H.264 macro block the encoder needs).
MACRO_BLOCK = 8
#: Height of one text row of the bands, as a fraction of the frame height (at least 12 px).
ROW_FRACTION = 0.055
BACKGROUND = (246, 246, 246)
_TEXT = (25, 25, 25)
_MUTED = (90, 90, 90)
_RULE = (170, 170, 175)
#: Banner fill per curve (the package palette: Type 2 black, TL green), white text.
BANNER_COLOURS = {"T2a": (0, 0, 0), "TL": (44, 160, 44)}


@lru_cache(maxsize=32)
def _font(size: int):
    from matplotlib import font_manager
    from PIL import ImageFont

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)


def draw_text(draw, xy: tuple[int, int], text: str, size: int, max_width: int, fill=_TEXT) -> None:
    """Draw ``text`` at ``xy`` (top left) in DejaVu Sans of ``size`` px, set smaller until it fits ``max_width``."""
    while size > 7 and draw.textlength(text, font=_font(size)) > max_width:
        size -= 1
    draw.text(xy, text, fill=fill, font=_font(size))


@dataclass(frozen=True)
class FrameLayout:
    """Pixel layout of a frame of ``width`` x ``height`` with ``n_views`` views and a panel ``panel_px`` wide."""

    width: int
    height: int
    n_views: int
    panel_px: int = 0

    @classmethod
    def make(cls, width: int, height: int, n_views: int, panel_fraction: float = 0.0) -> "FrameLayout":
        """The layout of a ``width`` x ``height`` frame (rounded down to :data:`MACRO_BLOCK`), the panel taking
        ``panel_fraction`` of the width."""
        w, h = (int(width) // MACRO_BLOCK) * MACRO_BLOCK, (int(height) // MACRO_BLOCK) * MACRO_BLOCK
        if w < 64 or h < 64:
            raise ValueError(f"a video frame must be at least 64 x 64 pixels, got {width} x {height}")
        if n_views < 1:
            raise ValueError("a video needs at least one view")
        if not 0.0 <= panel_fraction < 0.8:
            raise ValueError(f"panel_fraction must be in [0, 0.8), got {panel_fraction}")
        return cls(w, h, int(n_views), int(round(panel_fraction * w)))

    @property
    def row_px(self) -> int:
        return max(12, int(round(ROW_FRACTION * self.height)))

    @property
    def font_px(self) -> int:
        return max(8, int(round(0.72 * self.row_px)))

    @property
    def header_px(self) -> int:
        return 2 * self.row_px

    @property
    def footer_px(self) -> int:
        return int(round(1.3 * self.row_px))

    @property
    def view_size(self) -> tuple[int, int]:
        """(width, height) of each view."""
        return ((self.width - self.panel_px) // self.n_views, self.height - self.header_px - self.footer_px)

    def view_origin(self, k: int) -> tuple[int, int]:
        """Top-left pixel of view ``k``."""
        return (k * self.view_size[0], self.header_px)

    @property
    def panel_origin(self) -> tuple[int, int]:
        return (self.width - self.panel_px, self.header_px)

    @property
    def panel_size(self) -> tuple[int, int]:
        return (self.panel_px, self.view_size[1])

    @property
    def footer_origin(self) -> tuple[int, int]:
        return (0, self.height - self.footer_px)


@lru_cache(maxsize=8)
def _label_row(layout: FrameLayout, labels: tuple[str, ...]) -> np.ndarray:
    """The header's second row, the view labels (the same in every frame: drawn once)."""
    from PIL import Image, ImageDraw

    r, f = layout.row_px, layout.font_px
    pad = max(3, r // 4)
    img = Image.new("RGB", (layout.width, layout.header_px - r), BACKGROUND)
    draw = ImageDraw.Draw(img)
    for k, label in enumerate(labels):
        x, _ = layout.view_origin(k)
        draw_text(draw, (x + pad, (r - f) // 2), label, max(8, int(0.85 * f)), layout.view_size[0] - 2 * pad,
                  fill=_MUTED)
    row = np.asarray(img)
    row.setflags(write=False)
    return row


def compose_frame(layout: FrameLayout, views: Sequence[np.ndarray], info: str, view_labels: Sequence[str],
                  banner: str | None = None, banner_colour: tuple[int, int, int] = (0, 0, 0),
                  panel: np.ndarray | None = None) -> np.ndarray:
    """One RGB frame (height, width, 3) of ``layout``: the bands' text, the views, the banner (if any), the panel."""
    from PIL import Image, ImageDraw

    if len(views) != layout.n_views or len(view_labels) != layout.n_views:
        raise ValueError(f"compose_frame: {layout.n_views} views expected, got {len(views)} images and "
                         f"{len(view_labels)} labels")
    frame = np.empty((layout.height, layout.width, 3), np.uint8)
    vw, vh = layout.view_size
    # every pixel is written once: the bands below, the views and the panel, the gap between them here
    frame[layout.header_px:layout.header_px + vh, layout.n_views * vw:layout.width - layout.panel_px] = BACKGROUND
    if panel is None and layout.panel_px:
        frame[layout.header_px:layout.header_px + vh, layout.width - layout.panel_px:] = BACKGROUND
    for k, img in enumerate(views):
        x, y = layout.view_origin(k)
        frame[y:y + vh, x:x + vw] = img[:vh, :vw, :3]
    if panel is not None:
        x, y = layout.panel_origin
        pw, ph = layout.panel_size
        frame[y:y + ph, x:x + pw] = panel[:ph, :pw, :3]
    line = max(1, layout.height // 270)             # a thin rule between the views and before the panel
    for k in range(1, layout.n_views + (1 if layout.panel_px else 0)):
        x = k * vw if k < layout.n_views else layout.width - layout.panel_px
        frame[layout.header_px:layout.header_px + vh, x:x + line] = _RULE
    r, f = layout.row_px, layout.font_px
    pad = max(3, r // 4)
    # text is drawn on the bands only (a PIL image of the whole frame costs more than the text)
    head = Image.new("RGB", (layout.width, r), BACKGROUND)
    draw_text(ImageDraw.Draw(head), (pad, (r - f) // 2), info, f, layout.width - 2 * pad)
    frame[:r] = np.asarray(head)
    frame[r:layout.header_px] = _label_row(layout, tuple(view_labels))
    if banner:
        fx, fy = layout.footer_origin
        foot = Image.new("RGB", (layout.width, layout.footer_px), banner_colour)
        bf = max(8, int(round(0.65 * layout.footer_px)))
        draw_text(ImageDraw.Draw(foot), (pad, (layout.footer_px - int(1.17 * bf)) // 2), banner, bf,
                  layout.width - 2 * pad, fill=(255, 255, 255))
        frame[fy:] = np.asarray(foot)
    else:
        frame[layout.height - layout.footer_px:] = BACKGROUND
    return frame
