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
