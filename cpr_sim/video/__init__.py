"""Videos of ramps that a viewer understands: framed views, slow motion and a banner at events, stills, a panel.

Engine-independent; the MuJoCo renderer (:mod:`cpr_sim.mujoco.render`) and
the centre-line drawing (:mod:`.lines`, any engine's history, no OpenGL) only
draw the views. Public API::

    VideoOptions(width=None, height=540, fps=30, playback=4.0, event_video_s=6.0, views=("front", "side"),
                 composite=False, ...)                            # frozen, validated
    render_history(history_or_npz, path, options=None, curves=None) -> VideoResult   # from centre-lines
    render_video(clip, make_scene, path, options=None, curves=None) -> VideoResult   # the one loop
    iter_frames(clip, make_scene, options=None, curves=None) -> Iterator[(FrameInfo, frame)]
    predicted_curves(robot, step_deg=10.0) -> {"T2a": (M, 2), "TL": (M, 2)}          # (sigma, delta) deg
    HistoryClip(history)                   # the shown rows, interpolated between rows
    View, VIEWS, Framing, fit_framing      # orthographic views framed to the robot's extent
    EventWindow, event_windows, frame_times, event_label   # slow motion and banners
    FrameLayout, compose_frame             # bands, views, panel
"""

from .clip import INTERPOLATE_GAP, VIDEO_EVENT_KINDS, HistoryClip, Sample
from .frames import FrameLayout, compose_frame
from .framing import VIEWS, Framing, View, fit_framing
from .lines import CentrelineScene
from .render import (FrameInfo, Scene, Still, VideoOptions, VideoPlan, VideoResult, iter_frames, predicted_curves,
                     render_history, render_video, rod_width_px, stability_trace)
from .timeline import EventWindow, FrameTime, event_label, event_windows, frame_times

__all__ = ["INTERPOLATE_GAP", "VIDEO_EVENT_KINDS", "HistoryClip", "Sample", "FrameLayout", "compose_frame", "VIEWS",
           "Framing", "View", "fit_framing", "CentrelineScene", "FrameInfo", "Scene", "Still", "VideoOptions",
           "VideoPlan", "VideoResult", "iter_frames", "predicted_curves", "render_history", "render_video",
           "rod_width_px", "stability_trace", "EventWindow", "FrameTime", "event_label", "event_windows",
           "frame_times"]
