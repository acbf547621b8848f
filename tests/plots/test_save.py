"""``save_figure``: PNG, SVG and PDF from the suffix and on request, parseable, reproducible, no pyplot state."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import matplotlib
import matplotlib.pyplot as plt
import pytest
from matplotlib.figure import Figure
from PIL import Image

from cpr_sim.plots import FigureFormatError, figure_paths, save_figure


def _figure() -> Figure:
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.plot([0, 1, 2], [0, 1, 0], label="a line")
    ax.set_xlabel("x [m]")
    return fig


def test_formats_beside_the_path_all_parseable(tmp_path):
    backend, figs = matplotlib.get_backend(), plt.get_fignums()
    path = save_figure(_figure(), tmp_path / "sub" / "f.png", dpi=50, formats=("svg", "pdf", "png"))
    assert path == tmp_path / "sub" / "f.png"
    files = figure_paths(path, ("svg", "pdf", "png"))
    assert [p.name for p in files] == ["f.png", "f.svg", "f.pdf"]
    with Image.open(files[0]) as im:
        assert im.format == "PNG" and im.size == (150, 100)          # 3 x 2 in at 50 dpi
    root = ET.parse(files[1]).getroot()
    assert root.tag.endswith("svg") and root.attrib["width"].endswith("pt")
    pdf = files[2].read_bytes()
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF")
    assert matplotlib.get_backend() == backend and plt.get_fignums() == figs    # no backend switch, no pyplot


def test_format_from_the_suffix_and_reproducible_vector_files(tmp_path):
    a = save_figure(_figure(), tmp_path / "a.svg")
    b = save_figure(_figure(), tmp_path / "b.svg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.svg", "b.svg"]
    assert a.read_bytes() == b.read_bytes()           # no date in the file: the same figure, the same bytes
    save_figure(_figure(), tmp_path / "c.pdf")
    save_figure(_figure(), tmp_path / "d.pdf")
    assert (tmp_path / "c.pdf").read_bytes() == (tmp_path / "d.pdf").read_bytes()


@pytest.mark.parametrize("path, formats", [("f.jpg", ()), ("f", ()), ("f.png", ("eps",))])
def test_unknown_format_one_clear_error_nothing_written(tmp_path, path, formats):
    with pytest.raises(FigureFormatError, match="use one of png, svg, pdf"):
        save_figure(_figure(), tmp_path / path, formats=formats)
    assert list(tmp_path.iterdir()) == []
