"""The report as a document: a list of blocks (heading, paragraph, table, image)
rendered to Markdown and to a self-contained HTML page."""
from __future__ import annotations

import html
import re

import pandas as pd

__all__ = ["heading", "paragraph", "table", "image", "render_markdown", "render_html"]


def heading(level, text):
    return ("h", level, text)


def paragraph(text):
    return ("p", text)


def table(df):
    return ("table", df)


def image(src, caption):
    return ("img", src, caption)


def _md_cell(v):
    s = "" if v is None else str(v)
    return s.replace("|", "\\|").replace("\n", " ")


def _md_table(df: pd.DataFrame) -> str:
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(_md_cell(c) for c in cols) + " |",
             "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_md_cell(v) for v in row) + " |")
    return "\n".join(lines)


def render_markdown(blocks) -> str:
    """Markdown text of a block list."""
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2])
        elif b[0] == "p":
            out.append(b[1])
        elif b[0] == "table":
            out.append(_md_table(b[1]))
        elif b[0] == "img":
            out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*")
    return "\n\n".join(out) + "\n"


_CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; max-width: 70em;
       margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #f0f0f0; }
td:first-child, th:first-child { text-align: left; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def _inline_html(text: str) -> str:
    """Escape text; render `code` spans and **bold** of the Markdown subset used here."""
    parts = html.escape(text).split("`")
    for k in range(1, len(parts), 2):
        parts[k] = f"<code>{parts[k]}</code>"
    s = "".join(parts)
    bits = s.split("**")
    for k in range(1, len(bits), 2):
        bits[k] = f"<strong>{bits[k]}</strong>"
    return "".join(bits)


def render_html(blocks, title: str) -> str:
    """Self-contained HTML page of a block list (images by relative path)."""
    body = []
    for b in blocks:
        if b[0] == "h":
            body.append(f"<h{b[1]}>{html.escape(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            lines = b[1].split("\n")
            if all(ln.startswith("- ") for ln in lines):
                items = "".join(f"<li>{_inline_html(ln[2:])}</li>" for ln in lines)
                body.append(f"<ul>{items}</ul>")
            elif all(re.match(r"\d+\. ", ln) for ln in lines):
                items = "".join(f"<li>{_inline_html(ln.split('. ', 1)[1])}</li>" for ln in lines)
                body.append(f"<ol>{items}</ol>")
            else:
                body.append(f"<p>{_inline_html(b[1])}</p>")
        elif b[0] == "table":
            body.append(b[1].to_html(index=False, escape=True, border=0, na_rep=""))
        elif b[0] == "img":
            body.append(f'<figure><img src="{html.escape(b[1])}" alt="{html.escape(b[2])}">'
                        f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


# ---------------------------------------------------------------------------
