"""The pieces every somass HTML report is made of: one self-contained page, plots embedded (§4.1.4, §4.7).

A report is a file a researcher opens, mails and keeps: it must show the
same thing on any machine and years later, so it loads nothing — no
scripts, fonts, styles or images from anywhere (images are ``data:`` URIs,
the style is inline).  The browser test checks that no request leaves the page.
"""
from __future__ import annotations

import base64
import html
import io
from typing import Any, Iterable, Sequence

#: Pixels per inch of the embedded plots (a 6.4-inch-wide plot is 640 px: sharp, a few tens of kB).
PLOT_DPI = 100

_STYLE = """
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1100px; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eee; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.verdict { font-size: 1.2em; font-weight: bold; padding: 0.4em 0.8em; display: inline-block; }
.ok { background: #d8f0d8; } .bad { background: #f6d6d6; }
code { background: #f4f4f4; padding: 0 3px; } img.plot { display: block; margin: 0.5em 0; }
.frames { display: flex; flex-wrap: wrap; gap: 6px; } .frames figure { margin: 0; font-size: 0.8em; }
ul.calls { font-size: 0.85em; font-family: monospace; } ul.calls ul.calls { margin: 0; font-size: 1em; }
summary { cursor: pointer; } li.failed { color: #a00; }
div.keyframe-line { display: inline-block; vertical-align: top; margin: 0 8px 8px 0; max-width: 660px; }
div.keyframe-line h3 { font-size: 0.85em; font-weight: normal; margin: 0.2em 0; }
"""


def esc(v: Any) -> str:
    return html.escape(str(v), quote=True)


def page(title: str, body: str) -> str:
    """A whole HTML document with *body* (already HTML)."""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{_STYLE}</style></head>\n<body>\n{body}\n</body></html>\n")


def table(head: Sequence[str], rows: Iterable[Sequence[Any]], cls: str = "", num: Sequence[int] = ()) -> str:
    """An HTML table; cells are escaped unless they are :class:`Raw`; columns in *num* are right-aligned."""
    out = [f"<table class=\"{esc(cls)}\"><thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for r in rows:
        cells = []
        for i, c in enumerate(r):
            text = c.html if isinstance(c, Raw) else esc(c)
            cells.append(f"<td class=\"num\">{text}</td>" if i in num else f"<td>{text}</td>")
        out.append(f"<tr class=\"{esc(cls)}-row\">" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


class Raw:
    """A table cell that is already HTML."""

    def __init__(self, html_text: str):
        self.html = html_text


def png_data_uri(data: bytes, mime: str = "image/png") -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode("ascii")


def figure_img(fig: Any, alt: str) -> str:
    """A matplotlib figure as an embedded ``<img class="plot">`` (and the figure closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=PLOT_DPI, bbox_inches="tight")
    plt.close(fig)
    return f"<img class=\"plot\" alt=\"{esc(alt)}\" src=\"{png_data_uri(buf.getvalue())}\">"


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt
