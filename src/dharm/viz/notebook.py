"""What a notebook shows for dharm's objects: the arm as a PNG, reports as HTML with plots.

`Robot._repr_png_`, `ScreenReport._repr_html_` and `Trajectory._repr_html_` reach these
through the view table (`dharm.viz.views` registers them), `CheckResult._repr_html_`
(above viz) calls `check_html` directly, so Jupyter draws the arm and the profiles
instead of printing a repr. The pictures are PNGs embedded as data, no script.
"""

from __future__ import annotations

import base64
import html
import io

import numpy as np

from dharm.viz.output import pyplot

__all__ = ["check_html", "robot_png", "screen_html", "trajectory_html"]


def _png(fig, dpi: int = 80) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return buf.getvalue()


def _img(png: bytes) -> str:
    return f'<img alt="plot" src="data:image/png;base64,{base64.b64encode(png).decode()}">'


def robot_png(robot, q=None) -> bytes:
    """Return a PNG of the arm at q (default 0 inside the limits) with its frames."""
    pyplot()
    from dharm.viz.arm import home, plot_robot
    from dharm.viz.geometry import frame_size_for

    ax = plot_robot(robot, home(robot) if q is None else q, frame_size=frame_size_for(robot))
    return _png(ax.figure)


def _rows(pairs) -> str:
    cells = "".join(
        f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(_fmt(v))}</td></tr>" for k, v in pairs
    )
    return f'<table style="border-collapse:collapse">{cells}</table>'


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _measures_png(t, m, thresholds, title: str) -> bytes:
    plt = pyplot()
    from dharm.viz.profiles import plot_measures

    fig, axes = plt.subplots(3, 1, figsize=(7, 5.5), sharex=True)
    plot_measures(t, m, thresholds=thresholds, axes=axes, title=title)
    fig.tight_layout()
    return _png(fig)


def screen_html(report) -> str:
    """Return HTML for a `ScreenReport`: the verdict, its figures and the P/σ_min/condition plot."""
    s = report.summary()
    pairs = [(k, s[k]) for k in ("verdict", "samples", "first_warning", "first_warning_time",
                                 "lead_seconds", "peak_parallel_index", "min_sigma_min",
                                 "peak_speed_ratio")]  # fmt: skip
    reasons = "".join(f"<li>{html.escape(r)}</li>" for r in report.reasons)
    png = _measures_png(report.t, report.measures, report.thresholds, f"screen: {report.verdict}")
    return f"<div><b>ScreenReport</b>{_rows(pairs)}<ul>{reasons}</ul>{_img(png)}</div>"


def trajectory_html(traj) -> str:
    """Return HTML for a `Trajectory`: its headline figures, measures and joint speeds."""
    plt = pyplot()
    from dharm.viz.profiles import plot_joint_speeds, plot_measures

    s = traj.summary()
    fig, axes = plt.subplots(4, 1, figsize=(7, 7), sharex=True)
    plot_measures(traj.t, traj, axes=axes[:3], title=f"{traj.controller}: {traj.reason}")
    names = [f"J{i + 1}" for i in range(traj.q.shape[1])]
    plot_joint_speeds(traj.t, traj.qd, traj.qd_max, names, ax=axes[3])
    fig.tight_layout()
    return f"<div><b>Trajectory</b>{_rows(s.items())}{_img(_png(fig))}</div>"


def check_html(result) -> str:
    """Return HTML for a `CheckResult`: the verdict, its criteria and the executed profile."""
    colour = {"safe": "#2e7d32", "needs_guard": "#b26a00"}.get(result.verdict, "#b71c1c")
    rows = "".join(
        f"<tr><td>{html.escape(c.name)}</td><td>{html.escape(_fmt(c.value))}</td>"
        f"<td>{html.escape(_fmt(c.limit))} {html.escape(c.unit)}</td>"
        f'<td style="color:{"#2e7d32" if c.ok else "#b71c1c"}">{"holds" if c.ok else "fails"}</td></tr>'
        for c in result.criteria
    )
    advice = "".join(f"<li>{html.escape(a.text)}</li>" for a in result.advice)
    traj = result.trajectory
    png = _measures_png(traj.t, traj, result.screen.thresholds, f"executed ({traj.controller})")
    ok = np.isfinite(traj.q).all()
    return (
        f'<div><div style="background:{colour};color:white;padding:6px 10px">'
        f"<b>{html.escape(result.task.name)}: {html.escape(result.verdict)}</b></div>"
        f'<table style="border-collapse:collapse">{rows}</table>'
        f"<ul>{advice}</ul>{_img(png) if ok else ''}</div>"
    )
