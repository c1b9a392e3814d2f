"""A real headless Chromium with the network off, driven by Playwright (Debian's chromium).

`.ci/run` installs chromium with `tools/install-test-deps`; no test skips without it.
"""

from __future__ import annotations

import contextlib
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@dataclass
class Visit:
    """A page opened offline: the page, what it logged and every URL it asked for."""

    page: object
    console_errors: list = field(default_factory=list)
    requests: list = field(default_factory=list)


@contextlib.contextmanager
def open_offline(path: Path, *, width: int = 1280, height: int = 900):
    """Open `path` (file://) in a fresh Chromium profile with every non-file request refused."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as profile, sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            headless=True,
            args=FLAGS,
            offline=True,
            viewport={"width": width, "height": height},
        )
        try:
            page = ctx.new_page()
            visit = Visit(page)

            def route(r):
                visit.requests.append(r.request.url)
                r.continue_() if r.request.url.startswith("file:") else r.abort()

            ctx.route("**/*", route)
            page.on(
                "console",
                lambda m: visit.console_errors.append(m.text) if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: visit.console_errors.append(str(e)))
            page.goto(Path(path).resolve().as_uri())
            yield visit
        finally:
            ctx.close()


def wait_for_plots(page, timeout_ms: int = 60_000) -> None:
    """Wait until every plotly figure on the page has been drawn."""
    page.wait_for_function(
        "() => { const d = [...document.querySelectorAll('.plotly-graph-div')];"
        " return d.length > 0 && d.every(x => x._fullLayout); }",
        timeout=timeout_ms,
    )


def image_stats(png: bytes) -> tuple[tuple[int, int], float, int]:
    """(size, share of pixels that differ from the most common colour, distinct colours)."""
    import io

    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).reshape(-1, 3)
    colours, counts = np.unique(a, axis=0, return_counts=True)
    return Image.open(io.BytesIO(png)).size, 1.0 - counts.max() / len(a), len(colours)


def pixel_change(a: bytes, b: bytes) -> float:
    """Share of pixels that differ between two screenshots of the same size."""
    import io

    from PIL import Image

    x = np.asarray(Image.open(io.BytesIO(a)).convert("RGB")).astype(int)
    y = np.asarray(Image.open(io.BytesIO(b)).convert("RGB")).astype(int)
    return float((np.abs(x - y).sum(axis=2) > 30).mean())
