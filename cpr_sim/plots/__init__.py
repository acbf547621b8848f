"""Figures: chain shapes, histories, workspace maps, validation plots; one palette.

Every figure is a :class:`matplotlib.figure.Figure` made without pyplot, so
the library never switches the backend or keeps figures alive.

Colours follow the paper: stable blue, unstable yellow, Type-1 red,
Type-2 black, U-singular (TL) green. The validation figures use the same
palette (agreement blue, disagreement red, undetermined grey) and one
colour per engine (:data:`ENGINE_COLORS`).
"""

from collections.abc import Sequence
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

#: One colour per chain (RGB in [0, 1]): the MuJoCo model's rods and every video's centre-line drawing.
CHAIN_COLORS = {"inner": (0.75, 0.35, 0.05), "outer_pos": (0.1, 0.25, 0.7), "outer_neg": (0.05, 0.45, 0.3)}


#: The formats :func:`save_figure` writes (matplotlib's own writers, no backend needed).
FIGURE_FORMATS = ("png", "svg", "pdf")


class FigureFormatError(ValueError):
    """A figure file name or format that :func:`save_figure` does not write (the message lists the valid ones)."""


def _format_of(name: str) -> str:
    fmt = name.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise FigureFormatError(f"cannot write a figure as {name!r}: use one of "
                                f"{', '.join(FIGURE_FORMATS)} (the file suffix or --figure-format)")
    return fmt


def figure_paths(path: str | Path, formats: Sequence[str] = ()) -> list[Path]:
    """The files :func:`save_figure` writes: ``path`` (its suffix is its format), then ``path`` with the suffix of
    each further format in ``formats`` (duplicates dropped), e.g. ``map.png`` + ``("svg",)`` -> map.png, map.svg."""
    path = Path(path)
    first = _format_of(path.suffix or "?")
    out, seen = [path], {first}
    for f in formats:
        fmt = _format_of(f)
        if fmt not in seen:
            seen.add(fmt)
            out.append(path.with_suffix(f".{fmt}"))
    return out


def save_figure(fig, path: str | Path, *, formats: Sequence[str] = (), dpi: int = 150, tight: bool = False) -> Path:
    """Save ``fig`` at ``path`` (format from its suffix: .png, .svg or .pdf) and in each of ``formats`` beside it
    (same name, other suffix); parent folders created. Returns ``path``; :func:`figure_paths` lists every file.

    ``tight``: crop to the drawn content (``bbox_inches="tight"``). A figure
    made with :class:`matplotlib.figure.Figure` needs no backend and holds no
    pyplot state; saving neither switches the backend nor closes the figure.
    Raises :class:`FigureFormatError` (before writing anything) for another suffix or format.
    """
    paths = figure_paths(path, formats)
    paths[0].parent.mkdir(parents=True, exist_ok=True)
    from matplotlib import rc_context

    for p in paths:
        # no dates in SVG/PDF and fixed SVG element ids: the same figure gives the same file
        meta = {"Date": None} if p.suffix == ".svg" else {"CreationDate": None} if p.suffix == ".pdf" else None
        with rc_context({"svg.hashsalt": "cpr_sim"}):
            fig.savefig(p, dpi=dpi, metadata=meta, **({"bbox_inches": "tight"} if tight else {}))
    return paths[0]
