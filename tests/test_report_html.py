"""report.html of `dharm check --out`: self-contained, offline, drawn, and its slider moves the arm."""

from __future__ import annotations

import re
from html.parser import HTMLParser

import numpy as np
import pytest
import yaml

from _browser import image_stats, open_offline, pixel_change, wait_for_plots


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs = []

    def handle_starttag(self, tag, attrs):
        self.refs += [v for k, v in attrs if k in ("src", "href") and v]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The built-in transfer (replanned, with a baseline) at a 5 ms servo period, written out."""
    from dharm.app.pipeline import run_check
    from dharm.app.report import write_outputs
    from dharm.app.task import builtin_task_path, task_from_dict

    data = yaml.safe_load(builtin_task_path("iiwa14_transfer").read_text())
    data["servo_period"] = 0.005
    result = run_check(task_from_dict(data, where="test"))
    out = tmp_path_factory.mktemp("check")
    files = write_outputs(result, out)
    return result, out / "report.html", files


def test_report_is_one_self_contained_file(written):
    result, path, files = written
    assert path in files
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size < 15e6
    assert not re.search(r"https?://", text)  # nothing to fetch, not even in plotly's code
    parser = _Refs()
    parser.feed(text)
    assert all(not r.startswith(("http", "//")) for r in parser.refs)
    assert "<script src" not in text and "<link" not in text
    assert "Plotly.newPlot" in text and result.task.name in text
    assert f'<header class="{result.verdict}">' in text
    for c in result.criteria:  # the verdict and every criterion it rests on
        assert f"<td>{c.name}</td>" in text
    assert "baseline (pinv" in text and result.replan is not None
    for part in ("Verdict and criteria", "Singularity figures", "Joint speeds", "Plans compared",
                 "Advice"):  # fmt: skip
        assert part in text


@pytest.fixture(scope="module")
def opened(written):
    """The report open in headless Chromium with the network off, every figure drawn."""
    with open_offline(written[1]) as visit:
        wait_for_plots(visit.page)
        visit.page.wait_for_selector("#arm3d canvas")
        visit.page.wait_for_timeout(500)
        yield visit


def test_report_opens_offline_and_draws(opened):
    visit = opened
    page = visit.page
    counts = page.evaluate(
        "() => ({canvas: document.querySelectorAll('#arm3d canvas').length,"
        " svg: document.querySelectorAll('#measures svg.main-svg').length,"
        " lines: document.querySelectorAll('#measures path.js-line').length,"
        " bars: document.querySelectorAll('#plans .point').length,"
        " refs: [...document.querySelectorAll('[src],[href]')]"
        "   .map(e => e.getAttribute('src') || e.getAttribute('href'))})"
    )
    shot = page.screenshot(full_page=True)
    arm = page.locator("#arm3d").screenshot()
    assert visit.console_errors == []
    assert all(u.startswith("file:") for u in visit.requests)
    assert counts["canvas"] >= 1 and counts["svg"] >= 1
    assert counts["lines"] >= 6 and counts["bars"] >= 7
    assert not [r for r in counts["refs"] if re.match(r"https?:", r)]
    size, ink, colours = image_stats(shot)
    assert size[1] > 1500 and ink > 0.15 and colours > 50
    _, arm_ink, _ = image_stats(arm)
    assert arm_ink > 0.02  # the arm and its paths are drawn on the 3-D canvas


def test_time_slider_moves_the_arm(written, opened):
    result = written[0]
    visit = opened
    page = visit.page
    read = "() => { const d = document.getElementById('arm3d').data[0]; return [d.x, d.y, d.z]; }"
    before, shot0 = page.evaluate(read), page.locator("#arm3d").screenshot()
    rail = page.locator("#arm3d .slider-rail-rect").bounding_box()
    page.mouse.click(rail["x"] + 0.9 * rail["width"], rail["y"] + rail["height"] / 2)
    page.wait_for_function(
        "() => document.getElementById('arm3d').layout.sliders[0].active > 0", timeout=20_000
    )
    page.wait_for_timeout(800)
    after, shot1 = page.evaluate(read), page.locator("#arm3d").screenshot()
    step = page.evaluate("() => document.getElementById('arm3d').layout.sliders[0].active")
    assert visit.console_errors == []
    b = np.array(before, dtype=float).T
    a = np.array(after, dtype=float).T
    assert b.shape == a.shape and np.abs(a - b).max() > 0.01  # the links moved [m]
    # The arm drawn is the trajectory's configuration at that slider step.
    robot = result.task.robot
    from dharm.viz.arm_plotly import MAX_FRAMES, even_indices
    from dharm.viz.geometry import arm_geometry
    from dharm.viz.report_html import MAX_SERIES_POINTS

    traj = result.trajectory
    series = even_indices(len(traj.t), MAX_SERIES_POINTS)
    shown = series[even_indices(len(series), MAX_FRAMES)[step]]
    expect = arm_geometry(robot, traj.q[shown]).points[:-1]
    assert np.allclose(a[: len(expect)], expect, atol=1e-9)
    assert pixel_change(shot0, shot1) > 0.002  # and the picture changed with it
