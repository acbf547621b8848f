"""When each video frame is taken: the normal pace, and slow motion around each event.

Outside the events a frame is taken every ``playback / fps`` seconds of the
clip (``playback`` x real time). Each event of the clip
(:data:`~cpr_sim.video.clip.VIDEO_EVENT_KINDS`) opens an
:class:`EventWindow`: from ``pre_s`` before the event to the end of the
motion it starts, i.e. the first row after the EE's fastest motion where the
EE speed has fallen below ``settle_fraction`` of that peak, plus ``post_s``
(at most ``max_s`` after the event, at most the clip's end). Windows that
overlap are merged. Inside a window the video slows down so that the window
lasts about ``event_video_s`` seconds of video (never faster than
``playback``); its rate is written in the banner. The stills of a window are
taken at its start (before the event), at the EE's fastest motion and at its
end (after the motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ramps import Event, EventKind
from .clip import HistoryClip

__all__ = ["EventWindow", "FrameTime", "event_label", "event_windows", "frame_times", "nice_rate"]


def event_label(e: Event) -> str:
    """What a viewer calls the event: ``T2a snap``, ``TL buckling``, ``T2a limit point``, ``TL bifurcation``."""
    if e.kind is EventKind.SNAP:
        return "T2a snap"
    if e.kind is EventKind.OUT_OF_PLANE:
        return "TL buckling"
    if e.kind is EventKind.LIMIT_POINT:
        return "T2a limit point"
    if e.kind is EventKind.BIFURCATION:
        return "TL bifurcation" if e.out_of_plane else "in-plane bifurcation"
    return str(e.kind)


def nice_rate(x: float) -> float:
    """``x`` rounded to two significant digits (a rate a banner can state exactly)."""
    if not math.isfinite(x) or x <= 0:
        raise ValueError(f"a playback rate must be a positive number, got {x!r}")
    e = math.floor(math.log10(x)) - 1
    return round(x / 10.0 ** e) * 10.0 ** e


@dataclass(frozen=True)
class EventWindow:
    """The stretch of the clip around one or more events that the video slows down for and marks with a banner."""

    events: tuple[Event, ...]
    start_s: float
    end_s: float
    peak_s: float                 # time of the EE's fastest motion in the window
    peak_speed_m_per_s: float
    playback: float               # video speed / real time inside the window

    @property
    def label(self) -> str:
        """The events' names, e.g. ``T2a snap`` or ``T2a limit point + T2a snap``."""
        seen: list[str] = []
        for e in self.events:
            if event_label(e) not in seen:
                seen.append(event_label(e))
        return " + ".join(seen)

    @property
    def curve(self) -> str:
        """``TL`` for an out-of-plane event, else ``T2a`` (the banner's colour)."""
        return "TL" if any(e.out_of_plane for e in self.events) else "T2a"

    def contains(self, t: float) -> bool:
        return self.start_s - 1e-9 <= t < self.end_s - 1e-9

    def banner(self, normal_playback: float) -> str:
        """The banner text: the events, the motor angles at the first, the slow-motion rate."""
        q = self.events[0].q_exp_deg
        pace = (f"slow motion {self.playback:g}x real time (elsewhere {normal_playback:g}x)"
                if self.playback < normal_playback else f"{self.playback:g}x real time")
        return f"{self.label} at q = ({q[0]:.2f}, {q[1]:.2f}) deg  |  {pace}"


@dataclass(frozen=True)
class FrameTime:
    """One video frame: the clip time it shows and the event window it lies in (index, or None)."""

    time_s: float
    window: int | None


def _window(clip: HistoryClip, e: Event, *, pre_s: float, settle_fraction: float, post_s: float,
            max_s: float) -> tuple[float, float, float, float]:
    t, v = clip.time_s, clip.ee_speed_m_per_s
    start = max(e.time_s - pre_s, clip.start_s)
    cap = min(e.time_s + max_s, clip.end_s)
    seg = np.nonzero((t >= e.time_s - 1e-9) & (t <= cap + 1e-9))[0]
    if seg.size == 0:
        return start, min(e.time_s + post_s, clip.end_s), e.time_s, 0.0
    k = int(seg[np.argmax(v[seg])])
    peak = float(v[k])
    after = seg[(seg > k) & (v[seg] < settle_fraction * peak)]
    end = float(t[after[0]]) + post_s if after.size else cap
    return start, min(max(end, e.time_s + post_s), clip.end_s), float(t[k]), peak


def event_windows(clip: HistoryClip, *, playback: float, event_video_s: float = 6.0, pre_s: float = 1.0,
                  settle_fraction: float = 0.05, post_s: float = 0.5, max_s: float = 15.0) -> tuple[EventWindow, ...]:
    """The event windows of ``clip`` (module docstring), merged where they overlap, in time order.

    ``event_video_s``: the video seconds a window should last (its playback rate is the window's length
    over this, rounded to two digits, at most ``playback``); 0 keeps every window at ``playback``.
    """
    if event_video_s < 0 or pre_s < 0 or post_s < 0 or max_s <= 0 or not 0 < settle_fraction < 1:
        raise ValueError("event_windows: event_video_s, pre_s and post_s must be >= 0, max_s > 0 and "
                         "settle_fraction in (0, 1)")
    spans = []
    for e in clip.events:
        s, en, pk, v = _window(clip, e, pre_s=pre_s, settle_fraction=settle_fraction, post_s=post_s, max_s=max_s)
        if spans and s <= spans[-1][1]:
            evs, s0, e0, pk0, v0 = spans[-1][2], spans[-1][0], spans[-1][1], spans[-1][3], spans[-1][4]
            spans[-1] = (s0, max(e0, en), evs + (e,), pk if v > v0 else pk0, max(v, v0))
        else:
            spans.append((s, en, (e,), pk, v))
    out = []
    for s, en, evs, pk, v in spans:
        rate = playback
        if event_video_s > 0 and en > s:
            rate = min(playback, nice_rate((en - s) / event_video_s))
        out.append(EventWindow(evs, s, en, pk, v, rate))
    return tuple(out)


def frame_times(clip: HistoryClip, windows: tuple[EventWindow, ...], *, fps: int,
                playback: float) -> tuple[FrameTime, ...]:
    """The clip time of every frame: ``playback / fps`` apart, ``window.playback / fps`` inside a window.

    A frame lands on each window's start (the normal pace never steps over it) and on the clip's end.
    """
    if fps <= 0 or playback <= 0:
        raise ValueError("frame_times: fps and playback must be > 0")
    out: list[FrameTime] = []
    t, end = clip.start_s, clip.end_s
    starts = [w.start_s for w in windows]
    while t <= end + 1e-9:
        k = next((i for i, w in enumerate(windows) if w.contains(t)), None)
        out.append(FrameTime(t, k))
        step = (windows[k].playback if k is not None else playback) / fps
        nxt = t + step
        if k is None:
            ahead = [s for s in starts if t + 1e-9 < s < nxt - 1e-9]
            if ahead:
                nxt = ahead[0]
        t = nxt
    if out[-1].time_s < end - 1e-6:         # the last frame shows the clip's end
        out.append(FrameTime(end, next((i for i, w in enumerate(windows) if w.contains(end)), None)))
    return tuple(out)
