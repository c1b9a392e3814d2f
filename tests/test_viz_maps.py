"""Maps people can read: titled P-map pictures, the critical region marked, the 3-D page."""

from __future__ import annotations

import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import dharm  # noqa: E402
from _browser import image_stats, open_offline, wait_for_plots  # noqa: E402
from dharm import cli  # noqa: E402
from dharm.singularity import scan  # noqa: E402
from dharm.viz.map_html import closeness, map_html  # noqa: E402
from dharm.viz.maps import plot_slices  # noqa: E402

Q_UR5 = np.array([0.0, -1.2, 1.4, 0.0, 0.0, 0.4])


@pytest.fixture(scope="module")
def ur5():
    return dharm.load("ur5")


def test_map_title_names_joints_units_and_fixed_values(ur5):
    m = scan(ur5, {"J4": (-3, 3, 31), "J5": (-3, 3, 61)}, fixed=Q_UR5)
    ax = plot_slices(m)
    title = ax.get_title()
    assert ax.get_xlabel() == "J4 [rad]" and ax.get_ylabel() == "J5 [rad]"
    for part in ("parallel index P", "J1 = 0", "J2 = -1.2", "J3 = 1.4", "J6 = 0.4", "[rad, m]"):
        assert part in title
    assert "J4 =" not in title and "J5 =" not in title  # scanned joints are the axes
    plt.close(ax.figure)


def test_critical_region_is_outlined_where_the_state_is_critical(ur5):
    m = scan(ur5, {"J4": (-3, 3, 31), "J5": (-3, 3, 61)}, fixed=Q_UR5)
    assert 0 < m.critical_region().mean() < 1
    ax = plot_slices(m)
    red = [c for c in ax.collections if hasattr(c, "get_paths") and
           any(np.allclose(matplotlib.colors.to_rgba("#d7263d"), e) for e in c.get_edgecolor())]  # fmt: skip
    assert red, "no red outline of the critical region"
    # The outline runs along J5 ≈ 0, where J4 ∥ J6 (P ≥ 0.99 within about 8°).
    ys = np.concatenate([p.vertices[:, 1] for c in red for p in c.get_paths()])
    assert np.abs(ys).max() < 0.2
    hatched = [c for c in ax.collections if any(getattr(c, "hatches", None) or [None])]
    assert hatched
    plt.close(ax.figure)


def test_a_slice_critical_everywhere_warns(ur5):
    m = scan(ur5, {"J4": (-3, 3, 11), "J6": (-3, 3, 11)}, fixed=Q_UR5)  # J5 = 0 held
    assert m.critical_region().all()
    with pytest.warns(dharm.SingularityWarning, match="every point .* J5 = 0"):
        ax = plot_slices(m)
    assert any("whole slice critical" in t.get_text() for t in ax.texts)
    plt.close(ax.figure)
    m = scan(ur5, {"J4": (-3, 3, 11), "J6": (-3, 3, 11)}, fixed=Q_UR5 + [0, 0, 0, 0, 1.0, 0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plt.close(plot_slices(m).figure)


def test_closeness_reaches_one_at_the_state_boundary(ur5):
    m = scan(ur5, {"J4": (-2, 2, 9), "J5": (-2, 2, 41), "J6": (-2, 2, 7)}, fixed=Q_UR5)
    for level, mask in (("critical", m.critical_region()),
                        ("warning", m.critical_region() | m.warning_region())):  # fmt: skip
        assert np.array_equal(closeness(m, level) >= 1.0, mask)


def test_map_html_three_joints_offline(ur5, tmp_path):
    m = scan(ur5, {"J4": (-2, 2, 12), "J5": (-2, 2, 41), "J6": (-2, 2, 10)}, fixed=Q_UR5)
    text = map_html(m)
    assert not re.search(r"https?://", text) and "isosurface" in text
    p = tmp_path / "map.html"
    p.write_text(text, encoding="utf-8")
    with open_offline(p) as visit:
        wait_for_plots(visit.page)
        visit.page.wait_for_selector("#map3d canvas")
        visit.page.wait_for_timeout(500)
        shot = visit.page.locator("#map3d").screenshot()
    assert visit.console_errors == [] and all(u.startswith("file:") for u in visit.requests)
    _, ink, colours = image_stats(shot)
    assert ink > 0.05 and colours > 20


def test_cli_map_html(monkeypatch, capsys, tmp_path):
    out = tmp_path / "m.html"
    monkeypatch.setattr(sys, "argv", ["dharm", "map", "ur5", "--joints", "J4,J5,J6", "--res",
                                      "8", "--html", str(out)])  # fmt: skip
    try:
        cli.main()
        code = 0
    except SystemExit as exc:
        code = exc.code or 0
    assert code == 0 and f"wrote {out}" in capsys.readouterr().out
    assert out.stat().st_size > 1e6 and "map3d" in out.read_text(encoding="utf-8")
