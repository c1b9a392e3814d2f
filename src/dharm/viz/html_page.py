"""One self-contained HTML page: plotly's JavaScript and every style inlined, nothing fetched.

The page opens with the network off. plotly's bundle carries URLs inside its code
(map tile servers, its logo link) that a plain report never uses; they are written
with escaped slashes (``https:\\/\\/``, the same JavaScript string) so the file holds no
``http://`` or ``https://`` at all and no tool mistakes one for a reference to load.
"""

from __future__ import annotations

import html
import re

__all__ = ["CONFIG", "figure_div", "page", "plotly_bundle"]

#: plotly config of every figure: no logo link, no "edit in chart studio", fits its box.
CONFIG = {"displaylogo": False, "responsive": True}

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #222; background: #fafafa; }
header { padding: 14px 24px; color: white; }
header.safe { background: #2e7d32; } header.needs_guard { background: #b26a00; }
header.unsafe { background: #b71c1c; } header.info { background: #37474f; }
header h1 { margin: 0; font-size: 22px; } header p { margin: 4px 0 0; }
main { padding: 8px 24px 32px; max-width: 1280px; }
section { background: white; border: 1px solid #ddd; border-radius: 6px; margin: 14px 0;
          padding: 10px 16px; }
h2 { font-size: 17px; margin: 6px 0 8px; }
table { border-collapse: collapse; font-size: 14px; }
td, th { border-bottom: 1px solid #e4e4e4; padding: 4px 10px; text-align: left; }
td.ok { color: #2e7d32; font-weight: 600; } td.fail { color: #b71c1c; font-weight: 600; }
.note { color: #555; font-size: 13px; }
.plot { width: 100%; }
"""


def plotly_bundle() -> str:
    """Return plotly.js (the version the installed plotly package ships), URLs escaped."""
    from plotly.offline import get_plotlyjs

    js = get_plotlyjs()
    # "https://x" and "https:\/\/x" are the same string (or regex) in JavaScript.
    js = re.sub(
        r"(https?):/(/)?", lambda m: m.group(1) + ":\\/" + ("\\/" if m.group(2) else ""), js
    )
    return js.replace("</script", "<\\/script")


def figure_div(fig, div_id: str, *, height: int | None = None) -> str:
    """Return the <div> and <script> that draw plotly figure `fig` (no bundle included)."""
    if height is not None:
        fig.update_layout(height=height)
    text = fig.to_html(
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config=CONFIG,
        auto_play=False,
        default_height=height or "100%",
    )
    return re.sub(r"(https?):/(/)", r"\1:\\/\\/", text)


def page(title: str, body: str) -> str:
    """Return a whole HTML document: `body` (HTML) under an inlined style and plotly.js."""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style>"
        f"<script>{plotly_bundle()}</script></head>\n<body>\n{body}\n</body></html>\n"
    )
