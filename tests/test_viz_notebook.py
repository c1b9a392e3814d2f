"""Notebook views: the arm as a PNG, screen / trajectory / check results as HTML with plots."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest
from PIL import Image

import dharm


def _ink(png: bytes) -> float:
    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    return float((a < 245).any(axis=2).mean())


def _images(text: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([^"]+)"', text)]


@pytest.fixture(scope="module")
def small_check():
    from dharm.app.pipeline import run_check
    from dharm.app.task import task_from_dict

    data = {
        "robot": "ur5",
        "units": {"length": "m", "angle": "deg"},
        "start": [0, -70, 80, -100, -90, 0],
        "servo_period": 0.01,
        "path": [{"type": "line", "by": {"xyz": [0.02, 0, 0]}, "duration": 0.3}],
        "strategy": "none",
    }
    return run_check(task_from_dict(data, where="small"))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_robot_shows_as_a_picture(name):
    png = dharm.load(name)._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert min(Image.open(io.BytesIO(png)).size) > 200 and _ink(png) > 0.02


def test_reports_show_figures_and_plots(small_check):
    r = small_check
    for obj, words in (
        (r.screen, ["ScreenReport", r.screen.verdict, "peak_parallel_index"]),
        (r.trajectory, ["Trajectory", "peak_speed_ratio", r.trajectory.controller]),
        (r, [r.verdict, *(c.name for c in r.criteria)]),
    ):
        text = obj._repr_html_()
        for w in words:
            assert w in text
        images = _images(text)
        assert len(images) == 1 and _ink(images[0]) > 0.05
        assert not re.search(r"https?://", text)


def test_views_load_from_viz_on_first_use():
    # Robot sits below dharm.viz and never imports it: `import dharm` leaves viz out, the
    # first view loads the module that registers the pictures.
    import subprocess
    import sys

    code = (
        "import sys, dharm\n"
        "before = 'dharm.viz' in sys.modules\n"
        "png = dharm.load('ur5')._repr_png_()\n"
        "print(before, 'dharm.viz.views' in sys.modules, png[:4] == b'\\x89PNG')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "True"]


def test_the_view_table_finds_a_base_class_view_and_none_otherwise(monkeypatch):
    from dharm import _views

    monkeypatch.setattr(_views, "_TABLE", {})
    monkeypatch.setattr(_views, "_PROVIDERS", ["dharm._no_such_views_module"])

    class Base:
        pass

    class Child(Base):
        pass

    with pytest.raises(ModuleNotFoundError):
        _views.find(Child(), "text/html")
    assert _views._PROVIDERS == ["dharm._no_such_views_module"]  # kept, tried again
    _views._PROVIDERS.clear()
    assert _views.view(Child(), "text/html") is None
    _views.register(Base, "text/html", lambda obj, tag: f"<{tag}>{type(obj).__name__}")
    assert _views.view(Child(), "text/html", "b") == "<b>Child"
    assert _views.view(Child(), "image/png") is None
