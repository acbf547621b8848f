"""Figures: chain shapes, histories, workspace maps, validation plots; one palette.

Every figure is a :class:`matplotlib.figure.Figure` made without pyplot, so
the library never switches the backend or keeps figures alive.

Colours follow the paper: stable blue, unstable yellow, Type-1 red,
Type-2 black, U-singular (TL) green. The validation figures use the same
palette (agreement blue, disagreement red, undetermined grey) and one
colour per engine (:data:`ENGINE_COLORS`).
"""

from pathlib import Path

COLORS = {
    "stable": "#1f4e9c",
    "unstable": "#f2c12e",
    "T1": "#d62728",
    "T2": "#000000",
    "TL": "#2ca02c",
    "strain": "#9467bd",
    "no_solution": "#bbbbbb",
    # validation figures: engine answers against the reference, goals, the ramps behind the events
    "agree": "#1f4e9c",
    "disagree": "#d62728",
    "undetermined": "#bbbbbb",
    "goal": "#d62728",
    "ramp": "#bfbfbf",
    "text": "#666666",
}

#: One colour per engine, used in every figure that compares them (fallbacks for others, in order).
ENGINE_COLORS = {"mujoco": "#d95f02", "exudyn": "#7570b3", "reference": "#1b9e77"}
EXTRA_ENGINE_COLORS = ("#e7298a", "#66a61e", "#a6761d")


def save_figure(fig, path, *, dpi: int = 150, tight: bool = False):
    """Save ``fig`` at ``path`` (parent folders created; format from the suffix), return the path.

    ``tight``: crop to the drawn content (``bbox_inches="tight"``). A figure
    made with :class:`matplotlib.figure.Figure` needs no backend and holds no
    pyplot state; one made through pyplot is closed there.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    return path
