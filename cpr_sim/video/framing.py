"""Orthographic views of the robot, each framed to what the robot occupies over the whole clip.

A :class:`View` is a viewing direction with an up vector (the robot's frame:
z along the motor axis, out of the motion plane; gravity along -y):

* ``front``: looking along -z at the motion plane, x to the right, y up;
* ``side``: looking along +x, z (out of plane) to the right, y up, so
  that TL's out-of-plane buckling shows as a sideways motion;
* ``oblique``: from above the front right, both at once, foreshortened.

:func:`fit_framing` fits an orthographic camera (:class:`Framing`: centre,
world height of the image) to a cloud of points, e.g. every rod centre-line
point of every shown row (:meth:`~cpr_sim.video.clip.HistoryClip.extent_points`),
with a margin. The same framing drives MuJoCo's camera and the centre-line
drawing (:mod:`cpr_sim.video.lines`), so both show the same picture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["View", "VIEWS", "Framing", "fit_framing"]


def _unit(v) -> tuple[float, float, float]:
    a = np.asarray(v, float)
    a = a / np.linalg.norm(a)
    return (float(a[0]), float(a[1]), float(a[2]))


@dataclass(frozen=True)
class View:
    """A viewing direction (``forward``, unit) and the image's up (``up``, unit, orthogonal to it)."""

    name: str
    forward: tuple[float, float, float]
    up: tuple[float, float, float]
    label: str

    def __post_init__(self) -> None:
        if abs(float(np.dot(self.forward, self.up))) > 1e-9:
            raise ValueError(f"view {self.name!r}: up must be orthogonal to forward")

    @property
    def right(self) -> np.ndarray:
        """The image's right in world coordinates (forward x up)."""
        return np.cross(self.forward, self.up)

    def axes(self) -> np.ndarray:
        """Rows: right, up, forward (world coordinates)."""
        return np.array([self.right, self.up, self.forward])


def _oblique() -> View:
    f = np.array(_unit((-0.55, -0.35, -0.76)))
    up = np.array([0.0, 1.0, 0.0]) - f * f[1]
    return View("oblique", _unit(f), _unit(up), "oblique: from the front right, above")


#: The views a video can show, by name.
VIEWS: dict[str, View] = {
    "front": View("front", (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), "front: x right, y up"),
    "side": View("side", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), "side: z (out of plane) right, y up"),
    "oblique": _oblique(),
}


@dataclass(frozen=True)
class Framing:
    """An orthographic camera: ``view``, the world point at the image centre, the world height of the image.

    ``depth_far_m``: how far behind the centre (along ``view.forward``) the framed points reach (a backdrop
    goes beyond it).
    """

    view: View
    centre_m: tuple[float, float, float]
    height_m: float
    width_px: int
    height_px: int
    depth_far_m: float = 0.0

    @property
    def metres_per_pixel(self) -> float:
        return self.height_m / self.height_px

    @property
    def width_m(self) -> float:
        return self.height_m * self.width_px / self.height_px

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (x right, y down; the image spans [0, width] x [0, height]) of ``points`` (..., 3)."""
        d = np.asarray(points, float) - np.asarray(self.centre_m)
        u = d @ self.view.right
        v = d @ np.asarray(self.view.up)
        s = 1.0 / self.metres_per_pixel
        return np.stack([0.5 * self.width_px + u * s, 0.5 * self.height_px - v * s], axis=-1)

    def depth(self, points: np.ndarray) -> np.ndarray:
        """Distance of ``points`` (..., 3) behind the centre along the viewing direction."""
        return (np.asarray(points, float) - np.asarray(self.centre_m)) @ np.asarray(self.view.forward)


def fit_framing(view: View, points: np.ndarray, width_px: int, height_px: int, *, margin: float = 0.06,
                pad_m: float = 0.02, min_height_m: float = 0.05) -> Framing:
    """The orthographic framing of ``view`` that shows every one of ``points`` (N, 3).

    The points' extent on the image plane, grown by ``pad_m`` on every side (the parts around the
    centre-lines: clamps, spacers, the EE block) and by ``margin`` of the image on each edge, fits the
    ``width_px`` x ``height_px`` image; the image is at least ``min_height_m`` high.
    """
    if width_px <= 0 or height_px <= 0:
        raise ValueError(f"fit_framing: the image size must be positive, got {width_px} x {height_px}")
    p = np.asarray(points, float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        raise ValueError("fit_framing: no finite points to frame")
    ax = view.axes()
    uvw = p @ ax.T
    lo, hi = uvw.min(axis=0), uvw.max(axis=0)
    lo[:2] -= pad_m
    hi[:2] += pad_m
    mid = 0.5 * (lo + hi)
    span_u, span_v = hi[0] - lo[0], hi[1] - lo[1]
    height = max(span_v, span_u * height_px / width_px) / (1.0 - 2.0 * margin)
    centre = mid @ ax
    return Framing(view, (float(centre[0]), float(centre[1]), float(centre[2])), max(float(height), min_height_m),
                   int(width_px), int(height_px), float(hi[2] - mid[2] + pad_m))
