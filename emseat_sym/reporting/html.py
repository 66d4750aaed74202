"""``report.html``: the Markdown report as one self-contained HTML page.

The page is made from the same text as ``report.md`` by a small converter for the
Markdown the report uses (headings, paragraphs, bullet lists, pipe tables with
alignment, images, links, ``*emphasis*``, ``**strong**`` and ``code``). Figures are
embedded as base64 data, and the style sheet is inline, so the page needs no network and
no files beside it.

Examples
--------
>>> markdown_to_html("# Title\\n\\nSome *text* with `code`.")
'<h1>Title</h1>\\n<p>Some <em>text</em> with <code>code</code>.</p>'
>>> print(markdown_to_html("| a | b |\\n| :--- | ---: |\\n| 1 | 2 |"))
<table>
<thead><tr><th style="text-align:left">a</th><th style="text-align:right">b</th></tr></thead>
<tbody>
<tr><td style="text-align:left">1</td><td style="text-align:right">2</td></tr>
</tbody>
</table>
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import Callable, Optional
from urllib.parse import unquote

from emseat_sym._atomic import atomic_write_bytes

__all__ = ["markdown_to_html", "report_html", "write_report_html"]

_MIME = {".png": "image/png", ".svg": "image/svg+xml"}

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:60rem;margin:2rem auto;
padding:0 1rem;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem;display:block;overflow-x:auto}
th,td{border:1px solid #ccc;padding:.25rem .5rem}th{background:#f3f3f3}
code{background:#f3f3f3;padding:0 .2rem;border-radius:3px}
img{max-width:100%;height:auto;display:block;margin:1rem 0 .25rem}
h1{font-size:1.6rem}h2{font-size:1.3rem;border-bottom:1px solid #ddd;margin-top:2rem}
"""

Resolver = Callable[[str], Optional[str]]


def _inline(text: str, resolve: Resolver | None) -> str:
    out = html.escape(text.replace("\0", "\ufffd"), quote=False)
    images: list[str] = []

    def image(m):
        alt, src = m.group(1), html.unescape(m.group(2))
        data = resolve(src) if resolve else None
        images.append(f'<img alt="{html.escape(alt)}" src="{html.escape(data or src)}">')
        return f"\0{len(images) - 1}\0"

    # Images stand in as NUL-delimited numbers (a NUL of the text itself became U+FFFD)
    # until the other patterns have run, so that they never scan a figure's base64 data.
    out = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)", image, out)
    out = re.sub(r"(?<!!)\[([^\]]+)\]\(([^)\s]+)\)",
                 lambda m: f'<a href="{m.group(2)}">{m.group(1)}</a>', out)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    out = re.sub(r"(?<![\w*])\*([^*\s][^*]*?)\*(?![\w*])", r"<em>\1</em>", out)
    if images:
        out = re.sub(r"\0(\d+)\0", lambda m: images[int(m.group(1))], out)
    return out


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _table(lines: list[str], resolve) -> str:
    head, rule, body = _cells(lines[0]), _cells(lines[1]), [_cells(x) for x in lines[2:]]
    align = ["right" if r.endswith(":") and not r.startswith(":") else
             "center" if r.startswith(":") and r.endswith(":") and len(r) > 2 else "left"
             for r in rule]

    def row(cells, tag):
        return "<tr>" + "".join(
            f'<{tag} style="text-align:{a}">{_inline(c, resolve)}</{tag}>'
            for c, a in zip(cells, align)) + "</tr>"

    return "\n".join(["<table>", f"<thead>{row(head, 'th')}</thead>", "<tbody>",
                      *(row(r, "td") for r in body), "</tbody>", "</table>"])


def markdown_to_html(text: str, resolve: Resolver | None = None) -> str:
    """HTML of the report's Markdown; ``resolve(src)`` may replace an image source."""
    blocks = re.split(r"\n\s*\n", text.strip())
    out = []
    for block in blocks:
        lines = block.splitlines()
        first = lines[0]
        m = re.match(r"^(#{1,6})\s+(.*)$", first)
        if m and len(lines) == 1:
            n = len(m.group(1))
            out.append(f"<h{n}>{_inline(m.group(2), resolve)}</h{n}>")
        elif len(lines) >= 2 and first.lstrip().startswith("|") and \
                re.match(r"^\s*\|?\s*:?-{3,}", lines[1]):
            out.append(_table(lines, resolve))
        elif all(re.match(r"^\s*[-*]\s+", x) or x.startswith("  ") for x in lines):
            items: list[str] = []
            for x in lines:
                if re.match(r"^\s*[-*]\s+", x):
                    items.append(re.sub(r"^\s*[-*]\s+", "", x))
                else:
                    items[-1] += " " + x.strip()
            out.append("<ul>\n" + "\n".join(f"<li>{_inline(i, resolve)}</li>"
                                             for i in items) + "\n</ul>")
        else:
            out.append(f"<p>{_inline(' '.join(x.strip() for x in lines), resolve)}</p>")
    return "\n".join(out)


def _embedder(base_dir: Path) -> Resolver:
    def resolve(src: str) -> str | None:
        if "://" in src or src.startswith("data:"):
            return None
        path = (base_dir / unquote(src))
        mime = _MIME.get(path.suffix.lower())
        if mime is None or not path.is_file():
            return None
        return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")
    return resolve


def report_html(markdown: str, base_dir, title: str = "emseat study report") -> str:
    """The whole page: ``markdown`` converted, images under ``base_dir`` embedded."""
    body = markdown_to_html(markdown, _embedder(Path(base_dir)))
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n"
            f"<body>\n{body}\n</body>\n</html>\n")


def write_report_html(path, markdown: str) -> Path:
    """Write :func:`report_html` of ``markdown`` atomically; images are read beside it."""
    path = Path(path)
    first = markdown.lstrip().splitlines()[0] if markdown.strip() else ""
    title = first.lstrip("# ").strip() or "emseat study report"
    return atomic_write_bytes(path, report_html(markdown, path.parent, title).encode("utf-8"))
