"""Self-contained HTML rendering of the report sections: images embedded as base64 data URIs,
inline CSS, no scripts, so report.html opens from disk in any browser with no server."""

from __future__ import annotations

import base64
import html as _html
import re
from typing import Dict, List, Optional

import numpy as np

from .tables import display

# max-width keeps the page inside a 1400 px window; wide tables scroll inside their own box
# (div.t) instead of widening the page; figures scale down to the text width.
CSS = """
body { font-family: sans-serif; margin: 2em auto; max-width: 1150px; padding: 0 1em;
       color: #222; overflow-wrap: anywhere; }
div.t { max-width: 100%; overflow-x: auto; }
details { margin: 0.4em 0; } summary { cursor: pointer; color: #124; }
ul.findings li { margin: 0.3em 0; }
h1 { border-bottom: 2px solid #444; } h2 { border-bottom: 1px solid #aaa; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 2px 6px; text-align: left; }
th { background: #eee; } td.n { text-align: right; font-variant-numeric: tabular-nums; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
nav a { margin-right: 1em; }
"""


def _inline(text: str) -> str:
    """Escape, then render the Markdown **bold** and `code` used in the section texts."""
    text = _html.escape(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", text)


def _table(header, rows) -> str:
    head = "".join(f"<th>{_html.escape(str(h))}</th>" for h in header)
    def cell(v) -> str:
        numeric = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
        attr = ' class="n"' if numeric else ""
        return f"<td{attr}>{_html.escape(display(v))}</td>"

    body = "".join("<tr>" + "".join(cell(v) for v in r) + "</tr>" for r in rows)
    return f'<div class="t"><table><tr>{head}</tr>{body}</table></div>'


def _image(path: str, key: str, caption: str) -> str:
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    caption = _html.escape(caption)
    return (f'<figure><img alt="{_html.escape(key)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{caption}</figcaption></figure>")


def _blocks(blocks, figures: Dict[str, str], captions: Dict[str, str]) -> List[str]:
    parts = []
    for b in blocks:
        if b[0] == "p" and b[1].startswith("- "):
            items = "".join(f"<li>{_inline(x[2:])}</li>" for x in b[1].split("\n"))
            parts.append(f'<ul class="findings">{items}</ul>')
        elif b[0] == "p":
            parts.append(f"<p>{_inline(b[1])}</p>")
        elif b[0] == "h3":
            parts.append(f"<h3>{_inline(b[1])}</h3>")
        elif b[0] == "table":
            parts.append(_table(b[1], b[2]))
        elif b[0] == "img":
            parts.append(_image(figures[b[1]], b[1], captions.get(b[1], b[1])))
        elif b[0] == "details":
            parts.append(f"<details><summary>{_inline(b[1])}</summary>"
                         + "\n".join(_blocks(b[2], figures, captions)) + "</details>")
    return parts


def render(sections, figures: Dict[str, str], captions: Optional[Dict[str, str]] = None) -> str:
    captions = captions or {}
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             '<meta name="viewport" content="width=device-width, initial-scale=1">',
             f"<title>{_html.escape(sections[0][0])}</title><style>{CSS}</style></head><body>"]
    nav = " ".join(f'<a href="#s{i}">{_html.escape(t)}</a>'
                   for i, (t, _) in enumerate(sections) if i)
    for i, (title, blocks) in enumerate(sections):
        tag = "h1" if i == 0 else "h2"
        parts.append(f'<{tag} id="s{i}">{_html.escape(title)}</{tag}>')
        if i == 0:
            parts.append(f"<nav>{nav}</nav>")
        parts.extend(_blocks(blocks, figures, captions))
    parts.append("</body></html>")
    return "\n".join(parts)
