"""``cpr-sim report DIR --figure-format svg pdf``: every report figure also as SVG and PDF; the page embeds PNG."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from cpr_sim.cli import main

from ..validation.conftest import make_results_dir


def test_report_writes_each_figure_in_the_asked_formats(tmp_path, capsys):
    out = make_results_dir(tmp_path / "run")
    assert main(["report", str(out), "--figure-format", "svg", "pdf"]) == 0
    printed = capsys.readouterr().out
    pngs = sorted((out / "figures").glob("*.png"))
    assert len(pngs) == 5, pngs
    for png in pngs:
        svg, pdf = png.with_suffix(".svg"), png.with_suffix(".pdf")
        assert ET.parse(svg).getroot().tag.endswith("svg")
        assert pdf.read_bytes().startswith(b"%PDF-")
        assert f"wrote {svg}" in printed
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 5 and "image/svg" not in html
