"""Figures (matplotlib, Agg backend): chain shapes, workspace maps, validation plots.

Colours follow the paper: stable blue, unstable yellow, Type-1 red,
Type-2 black, U-singular (TL) green.
"""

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
    """Save ``fig`` at ``path`` (parent folders created), release it, return the path.

    ``tight``: crop to the drawn content (``bbox_inches="tight"``). A figure
    made with :class:`matplotlib.figure.Figure` needs no backend and holds no
    pyplot state; one made through pyplot is closed there.
    """
    from pathlib import Path

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    if fig.canvas.manager is not None:  # registered with pyplot: unregister it
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path
