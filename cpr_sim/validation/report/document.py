"""A tiny document model rendered twice, to HTML and to Markdown, so that the two reports say the same.

Blocks (headings, paragraphs, lists, tables, images, preformatted text,
collapsible details) hold *inlines*: a plain ``str`` or a tuple
``("code", s)``, ``("b", s)``, ``("em", s)``, ``("flag", s)``,
``("a", text, href)``, ``("tb", traceback)``, or a list of them.
:func:`fmt` and :func:`fmt_vec` format the numbers the sections print.
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["Cell", "Table", "Doc", "num", "fmt", "fmt_vec", "sci"]


# --------------------------------------------------------------------------------------------- numbers
def num(v) -> float | None:
    """``v`` as a finite float, or None (bools, strings, None, NaN)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


def fmt(v, digits: int = 2) -> str:
    """``v`` with ``digits`` decimals, or an em dash when it is not a finite number."""
    x = num(v)
    if x is None:
        return "—"
    return f"{x:.{digits}f}"


def fmt_vec(v, digits: int = 2, scale: float = 1.0) -> str:
    """``(a, b, ...)`` of the entries of ``v`` times ``scale``, or an em dash."""
    if not isinstance(v, (list, tuple)) or not v:
        return "—"
    parts = [fmt(x * scale if num(x) is not None else None, digits) for x in v]
    return "(" + ", ".join(parts) + ")"


def sci(v) -> str:
    """``v`` with 4 significant digits, or an em dash."""
    x = num(v)
    return "—" if x is None else f"{x:.4g}"


# ------------------------------------------------------------------------------------------ the model
@dataclass
class Cell:
    text: Any                  # str or list of inlines
    cls: str | None = None
    span: int = 1
    header: bool = False


@dataclass
class Table:
    columns: list              # list of str/Cell (the last header row)
    rows: list                 # list of list of str/Cell
    groups: list | None = None  # optional first header row: list of (label, span)
    caption: str | None = None
    cls: str | None = None


# inlines: plain str, ("code", s), ("b", s), ("a", text, href), ("flag", s), ("em", s)
def _h_inl(x) -> str:
    if isinstance(x, str):
        return html.escape(x)
    if isinstance(x, list):
        return "".join(_h_inl(i) for i in x)
    kind = x[0]
    if kind == "code":
        return f"<code>{html.escape(x[1])}</code>"
    if kind == "b":
        return f"<strong>{html.escape(x[1])}</strong>"
    if kind == "em":
        return f"<em>{html.escape(x[1])}</em>"
    if kind == "flag":
        return f'<span class="flag">{html.escape(x[1])}</span>'
    if kind == "a":
        return f'<a href="{html.escape(x[2], quote=True)}">{html.escape(x[1])}</a>'
    if kind == "tb":
        return f"<details><summary>traceback</summary><pre>{html.escape(x[1])}</pre></details>"
    raise ValueError(kind)


def _md_esc(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def _m_inl(x) -> str:
    if isinstance(x, str):
        return _md_esc(x)
    if isinstance(x, list):
        return "".join(_m_inl(i) for i in x)
    kind = x[0]
    if kind == "code":
        return "`" + x[1].replace("`", "'").replace("\n", " ") + "`"
    if kind in ("b", "flag"):
        return f"**{_md_esc(x[1])}**"
    if kind == "em":
        return f"*{_md_esc(x[1])}*"
    if kind == "a":
        return f"[{_md_esc(x[1])}]({x[2]})"
    if kind == "tb":
        return " (traceback in report.html)"
    raise ValueError(kind)


def _cell(c) -> Cell:
    return c if isinstance(c, Cell) else Cell(c)


class Doc:
    """Blocks rendered both to HTML and to Markdown, so that the two reports say the same."""

    def __init__(self):
        self.blocks: list = []

    def h(self, level: int, text: str, anchor: str | None = None):
        self.blocks.append(("h", level, text, anchor))

    def p(self, *inlines, cls: str | None = None):
        self.blocks.append(("p", list(inlines), cls))

    def ul(self, items: list):
        self.blocks.append(("ul", items))

    def table(self, t: Table):
        self.blocks.append(("table", t))

    def img(self, name: str, caption: str):
        self.blocks.append(("img", name, caption))

    def pre(self, text: str):
        self.blocks.append(("pre", text))

    def details(self, summary: str, doc: "Doc"):
        self.blocks.append(("details", summary, doc))

    def video(self, name: str, caption: str):
        """An MP4 of the results folder: embedded (data URI, ``<video controls>``) in HTML, linked in Markdown."""
        self.blocks.append(("video", name, caption))

    # -- HTML
    def to_html(self, images: dict[str, bytes], stills: dict[str, bytes], videos: dict[str, bytes] | None = None) -> str:
        out = []
        for b in self.blocks:
            k = b[0]
            if k == "h":
                _, lvl, text, anchor = b
                a = f' id="{anchor}"' if anchor else ""
                out.append(f"<h{lvl}{a}>{html.escape(text)}</h{lvl}>")
            elif k == "p":
                cls = f' class="{b[2]}"' if b[2] else ""
                out.append(f"<p{cls}>{_h_inl(b[1])}</p>")
            elif k == "ul":
                out.append("<ul>" + "".join(f"<li>{_h_inl(i)}</li>" for i in b[1]) + "</ul>")
            elif k == "pre":
                out.append(f"<pre>{html.escape(b[1])}</pre>")
            elif k == "img":
                _, name, cap = b
                data = images.get(name) if name in images else stills.get(name)
                if data is None:
                    continue
                uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
                out.append(f'<figure><img src="{uri}" alt="{html.escape(cap, quote=True)}">'
                           f"<figcaption>{html.escape(cap)}</figcaption></figure>")
            elif k == "details":
                out.append(f"<details><summary>{html.escape(b[1])}</summary>{b[2].to_html(images, stills, videos)}"
                           "</details>")
            elif k == "video":
                _, name, cap = b
                data = (videos or {}).get(name)
                if data is None:
                    out.append(f'<p class="notrun">video {html.escape(name)}: file missing</p>')
                    continue
                uri = "data:video/mp4;base64," + base64.b64encode(data).decode("ascii")
                out.append(f'<figure><video controls preload="metadata" style="max-width:100%" src="{uri}" '
                           f'title="{html.escape(cap, quote=True)}"></video>'
                           f"<figcaption>{html.escape(cap)}</figcaption></figure>")
            elif k == "table":
                out.append(_table_html(b[1]))
        return "\n".join(out)

    # -- Markdown
    def to_md(self, image_paths: dict[str, str]) -> str:
        out = []
        for b in self.blocks:
            k = b[0]
            if k == "h":
                out.append("#" * b[1] + " " + b[2])
            elif k == "p":
                out.append(_m_inl(b[1]))
            elif k == "ul":
                out.append("\n".join("- " + _m_inl(i) for i in b[1]))
            elif k == "pre":
                out.append("```\n" + b[1] + "\n```")
            elif k == "img":
                _, name, cap = b
                if name in image_paths:
                    out.append(f"![{_md_esc(cap)}]({image_paths[name]})\n\n*{_md_esc(cap)}*")
            elif k == "details":
                out.append(f"**{b[1]}**\n\n" + b[2].to_md(image_paths))
            elif k == "video":
                _, name, cap = b
                out.append(f"[video: {_md_esc(cap)}]({name})")
            elif k == "table":
                out.append(_table_md(b[1]))
        return "\n\n".join(out) + "\n"


def _cls(c: str | None) -> str:
    return f' class="{c}"' if c else ""


def _table_html(t: Table) -> str:
    cls = f' class="{t.cls}"' if t.cls else ""
    s = [f"<table{cls}>"]
    if t.caption:
        s.append(f"<caption>{html.escape(t.caption)}</caption>")
    s.append("<thead>")
    if t.groups:
        s.append("<tr>" + "".join(
            f'<th colspan="{span}" class="group">{html.escape(lab)}</th>' if span > 1 else
            f'<th class="group">{html.escape(lab)}</th>' for lab, span in t.groups) + "</tr>")
    if t.columns:
        s.append("<tr>" + "".join(f"<th{_cls(_cell(c).cls)}>{_h_inl(_cell(c).text)}</th>" for c in t.columns)
                 + "</tr>")
    s.append("</thead><tbody>")
    for row in t.rows:
        tds = []
        for c in row:
            c = _cell(c)
            tag = "th" if c.header else "td"
            attrs = (f' class="{c.cls}"' if c.cls else "") + (f' colspan="{c.span}"' if c.span > 1 else "")
            tds.append(f"<{tag}{attrs}>{_h_inl(c.text)}</{tag}>")
        rcls = ' class="assumed"' if any("assumed" in (_cell(c).cls or "").split() for c in row) else ""
        s.append(f"<tr{rcls}>" + "".join(tds) + "</tr>")
    s.append("</tbody></table>")
    return "".join(s)


def _table_md(t: Table) -> str:
    cols = [_m_inl(_cell(c).text) for c in t.columns]
    if not cols:  # Markdown needs a header row
        cols = [" "] * max((sum(_cell(c).span for c in row) for row in t.rows), default=1)
    if t.groups:  # flatten the group row into the column names
        names, k = [], 0
        for lab, span in t.groups:
            for _ in range(span):
                if k < len(cols):
                    names.append(f"{lab} {cols[k]}".strip() if lab else cols[k])
                k += 1
        cols = names + cols[len(names):]
    lines = []
    if t.caption:
        lines.append(f"*{_md_esc(t.caption)}*\n")
    lines.append("| " + " | ".join(cols) + " |")
    lines.append("|" + "|".join(["---"] * len(cols)) + "|")
    for row in t.rows:
        cells = []
        for c in row:
            c = _cell(c)
            cells.extend([_m_inl(c.text)] + [""] * (c.span - 1))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


