"""report.html of a path check: one self-contained page a person reads before the JSON.

The verdict and the criteria it rests on, the arm playing the executed trajectory under
a time slider (tool path coloured by state), P / σ_min / condition along time with the
warning and critical lines and the first warning marked, joint speeds against their
limits, the original plan against the replanned one and the baseline, and the advice.
plotly draws the figures; its JavaScript is inlined (`dharm.viz.html_page`).
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from dharm.singularity.thresholds import state
from dharm.viz.arm_plotly import MAX_FRAMES, arm_figure, even_indices
from dharm.viz.html_page import figure_div, page

__all__ = ["MAX_SERIES_POINTS", "report_html", "write_report_html"]

#: Samples per time series in the page (the 1 kHz trajectory is thinned evenly).
MAX_SERIES_POINTS = 1500
_WARN, _CRIT = "#f0a202", "#d7263d"


def _runs(result):
    """(label, t, measures-like, colour, dash) of every profile the report compares."""
    out = [("original plan (screen)", result.screen.t, result.screen.measures, "#607d8b", "dot")]
    rp = result.replan
    if rp is not None and rp.improved:
        out.append(
            (f"replanned ({rp.strategy})", rp.report.t, rp.report.measures, "#8e24aa", "dash")
        )
    b = result.baseline
    out.append((f"baseline ({b.controller}, original plan)", b.t, b, "#ef6c00", "dashdot"))
    traj = result.trajectory
    out.append((f"executed ({traj.controller})", traj.t, traj, "#1565c0", "solid"))
    return out


def _clean(a) -> list:
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a), a, np.nan).tolist()


def _measures_figure(result):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    th = result.screen.thresholds
    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.06,
                        subplot_titles=("parallel index P", "σ_min", "condition σ_max/σ_min"))  # fmt: skip
    for k, (label, t, m, colour, dash) in enumerate(_runs(result)):
        i = even_indices(len(t), MAX_SERIES_POINTS)
        for row, values in enumerate((m.parallel_index, m.sigma_min, m.condition), start=1):
            fig.add_trace(
                go.Scatter(x=np.asarray(t)[i].tolist(), y=_clean(np.asarray(values)[i]),
                           name=label, legendgroup=label, showlegend=row == 1, mode="lines",
                           line={"color": colour, "dash": dash, "width": 2 if k else 1.5}),
                row=row, col=1,
            )  # fmt: skip
    for row, (warn, crit) in enumerate(
        ((th.p_warning, th.p_critical), (th.sigma_warning, th.sigma_critical),
         (th.condition_warning, th.condition_critical)), start=1):  # fmt: skip
        for level, colour, name in ((warn, _WARN, "warning"), (crit, _CRIT, "critical")):
            if level is not None:
                fig.add_hline(y=level, line={"color": colour, "dash": "dash", "width": 1},
                              annotation_text=f"{name} {level:g}", row=row, col=1)  # fmt: skip
    fig.update_yaxes(type="log", row=3, col=1)
    k = result.screen.first_warning
    if k >= 0:
        tw = float(result.screen.t[k])
        fig.add_vline(x=tw, line={"color": _WARN, "width": 2})
        fig.add_annotation(x=tw, y=1.0, yref="paper", text=f"first warning t = {tw:.3f} s",
                           showarrow=False, xanchor="left", font={"color": _WARN})  # fmt: skip
    fig.update_xaxes(title_text="t [s]", row=3, col=1)
    fig.update_layout(template="plotly_white", height=640, margin={"t": 40, "b": 40},
                      legend={"orientation": "h", "y": -0.12})  # fmt: skip
    return fig


def _speeds_figure(result):
    import plotly.graph_objects as go

    traj = result.trajectory
    i = even_indices(len(traj.t), MAX_SERIES_POINTS)
    ratio = traj.speed_ratio[i]
    fig = go.Figure()
    for j, name in enumerate(result.task.robot.joint_names):
        fig.add_trace(go.Scatter(x=traj.t[i].tolist(), y=ratio[:, j].tolist(), mode="lines",
                                 name=name, line={"width": 1.5}))  # fmt: skip
    fig.add_hline(y=1.0, line={"color": _CRIT, "dash": "dash"}, annotation_text="speed limit")
    fig.update_layout(template="plotly_white", height=340, margin={"t": 30, "b": 40},
                      xaxis_title="t [s]", yaxis_title="|q̇| / q̇max",
                      title=f"joint speeds of the executed trajectory ({traj.controller})")  # fmt: skip
    return fig


def _plans_figure(result):
    import plotly.graph_objects as go

    names = list(result.task.robot.joint_names)
    bars = [("original plan", result.screen.speed_ratio, "#607d8b")]
    rp = result.replan
    if rp is not None and rp.improved:
        bars.append((f"replanned ({rp.strategy})", rp.report.speed_ratio, "#8e24aa"))
    base = result.baseline
    if np.isfinite(base.qd).all():
        bars.append((f"baseline ({base.controller})", base.speed_ratio.max(axis=0), "#ef6c00"))
    bars.append(("executed", result.trajectory.speed_ratio.max(axis=0), "#1565c0"))
    fig = go.Figure([go.Bar(x=names, y=np.asarray(v, float).tolist(), name=label,
                            marker_color=c) for label, v, c in bars])  # fmt: skip
    fig.add_hline(y=1.0, line={"color": _CRIT, "dash": "dash"}, annotation_text="speed limit")
    fig.update_layout(template="plotly_white", height=340, barmode="group",
                      yaxis={"title": "peak |q̇| / q̇max"},
                      title="peak joint speed each plan needs", margin={"t": 40, "b": 40})  # fmt: skip
    return fig


def _table(rows, head) -> str:
    cells = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(rows_cell(c) for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{cells}</tr>{body}</table>"


def rows_cell(c) -> str:
    if isinstance(c, bool):
        return f'<td class="{"ok" if c else "fail"}">{"yes" if c else "no"}</td>'
    if isinstance(c, float):
        return f"<td>{c:.4g}</td>"
    return f"<td>{html.escape(str(c))}</td>"


_WORDS = {"safe": "SAFE", "needs_guard": "NEEDS THE GUARD", "unsafe": "UNSAFE"}


def _value(c) -> str:
    if isinstance(c.value, bool) or isinstance(c.value, (int, np.integer)):
        return str(c.value)
    return f"{c.value:.4g}"


def _verdict_html(result) -> tuple[str, str]:
    verdict = result.verdict
    why = "; ".join(result.problems) or "every criterion holds"
    t = result.task
    head = (
        f'<header class="{verdict}"><h1>{html.escape(t.name)}: {_WORDS.get(verdict, verdict)}</h1>'
        f"<p>{html.escape(t.robot.name)}, {len(t.path)} path samples over "
        f"{t.path.duration:.3f} s, {html.escape(t.controller)} controller — {html.escape(why)}</p>"
        "</header>"
    )
    rows = "".join(
        f"<tr><td>{html.escape(c.name)}</td><td>{_value(c)}</td>"
        f"<td>{html.escape(str(c.limit))}</td><td>{html.escape(c.unit)}</td>"
        f'<td class="{"ok" if c.ok else "fail"}">{"holds" if c.ok else "fails"}</td>'
        f"<td>{html.escape(c.text)}</td></tr>"
        for c in result.criteria
    )
    table = (
        "<table><tr><th>criterion</th><th>value</th><th>limit</th><th>unit</th><th></th>"
        f"<th>meaning</th></tr>{rows}</table>"
    )
    j = result.judgement
    notes = [f"time at warning or worse {j.warning_seconds:.3f} s, critical {j.critical_seconds:.3f} s"
             + ("; the guard acted in the critical zone" if j.guard_acted else "")]  # fmt: skip
    notes += [f"accepted: {a}" for a in j.accepted]
    notes += [f"model finding: {f}" for f in result.findings]
    lis = "".join(f"<li>{html.escape(n)}</li>" for n in notes)
    return head, f"<section><h2>Verdict and criteria</h2>{table}<ul>{lis}</ul></section>"


def _advice_html(result) -> str:
    s = result.screen
    items = [
        f"screen of the original plan: {s.verdict}"
        + (f" — {'; '.join(s.reasons)}" if s.reasons else "")
    ]
    if s.first_warning >= 0:
        lead = (
            f", {s.lead_seconds:.3f} s before the first critical sample"
            if s.lead_samples >= 0
            else ""
        )
        items.append(f"first warning at t = {float(s.t[s.first_warning]):.3f} s{lead}")
    rp = result.replan
    if rp is not None:
        items.append(f"replanning: {rp.message}")
    b = result.baseline_summary()
    items.append(
        f"baseline ({b['controller']} on the original plan): peak joint speed "
        f"{b['peak_speed_ratio']:.3g}× the limit, {b['critical_seconds']:.3f} s critical; {b['reason']}"
    )
    lis = "".join(f"<li>{html.escape(i)}</li>" for i in items)
    advice = (
        "".join(
            f"<li><b>{html.escape(a.kind)}</b>: {html.escape(a.text)}"
            + (
                ""
                if a.confirmed is None
                else f" ({'confirmed' if a.confirmed else 'not confirmed'} by a screen)"
            )
            + "</li>"
            for a in result.advice
        )
        or "<li>none needed: the verdict is safe</li>"
    )
    cand = ""
    if rp is not None and rp.candidates:
        rows = [(c.strategy, c.detail, c.deviation * 1e3, c.report.verdict) for c in rp.candidates]
        cand = "<h2>Replanning candidates</h2>" + _table(
            rows, ("strategy", "detail", "deviation [mm]", "screen")
        )
    return (
        f"<section><h2>Advice</h2><ul>{advice}</ul><h2>Findings</h2><ul>{lis}</ul>{cand}</section>"
    )


def report_html(result) -> str:
    """Return report.html of a `CheckResult` as one self-contained HTML string."""
    robot = result.task.robot
    traj = result.trajectory
    th = result.screen.thresholds
    states = np.asarray(state(traj, th))
    paths = {"original plan": result.task.path.poses[:, :3, 3]}
    if result.replan is not None and result.replan.improved:
        paths[f"replanned ({result.replan.strategy})"] = result.replan.path.poses[:, :3, 3]
    for a in result.advice:
        if a.shift is not None:  # the path moved as the advice says
            shift = np.asarray(a.shift, float)
            label = f"advised shift ({np.linalg.norm(shift) * 1e3:.2f} mm)"
            paths[label] = result.task.path.poses[:, :3, 3] + shift
            break
    i = even_indices(len(traj.t), MAX_SERIES_POINTS)
    arm = arm_figure(robot, traj.t[i], traj.q[i], states=states[i], paths=paths,
                     thresholds=th, frames=MAX_FRAMES,
                     title="executed trajectory: drag the slider or press play")  # fmt: skip
    head, verdict = _verdict_html(result)
    body = (
        f"{head}<main>{verdict}"
        "<section><h2>The arm along the executed trajectory</h2>"
        '<p class="note">Joints coloured by risk (green normal, orange warning, red '
        "critical, grey not watched); tool path coloured by state.</p>"
        f"{figure_div(arm, 'arm3d', height=620)}</section>"
        f"<section><h2>Singularity figures along time</h2>"
        f"{figure_div(_measures_figure(result), 'measures')}</section>"
        f"<section><h2>Joint speeds</h2>{figure_div(_speeds_figure(result), 'speeds')}</section>"
        f"<section><h2>Plans compared</h2>{figure_div(_plans_figure(result), 'plans')}</section>"
        f"{_advice_html(result)}</main>"
    )
    return page(f"dharm check: {result.task.name}", body)


def write_report_html(result, path) -> Path:
    """Write `report_html(result)` to `path` atomically; return the path."""
    from dharm.io.atomic import write_text

    return write_text(path, report_html(result))
