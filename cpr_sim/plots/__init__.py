"""Figures: chain shapes, workspace maps, validation plots.

Every figure is a :class:`matplotlib.figure.Figure` made without pyplot, so
the library never switches the backend or keeps figures alive.

Colours follow the paper: stable blue, unstable yellow, Type-1 red,
Type-2 black, U-singular (TL) green.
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
}


def save_figure(fig, path, *, dpi: int = 150, tight: bool = False):
    """Save ``fig`` at ``path`` (parent folders created; format from the suffix), return the path.

    ``tight``: crop to the drawn content (``bbox_inches="tight"``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    return path
