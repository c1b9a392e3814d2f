"""The arm in an interactive 3-D plotly figure, playing a joint trajectory under a time slider.

One frame per shown sample moves the links, the joint markers (coloured by risk), the
joint axes and the tool; the paths drawn once stay (the executed tool path coloured by
state, the original and the replanned plans). plotly is imported on first use.
"""

from __future__ import annotations

import numpy as np

from dharm.viz.geometry import ArmGeometry, arm_geometry, frame_size_for

__all__ = ["MAX_FRAMES", "STATE_COLORS", "arm_figure", "even_indices"]

#: Most animation frames in a figure: each costs about 1 kB; plotly redraws a 3-D scene per step.
MAX_FRAMES = 150
#: Colours of normal, warning, critical, unreachable samples.
STATE_COLORS = ("#2e9d4f", "#f0a202", "#d7263d", "#6a1b9a")
_STATE_NAMES = ("normal", "warning", "critical", "unreachable")


def even_indices(count: int, most: int) -> np.ndarray:
    """Return at most `most` indices spread evenly over range(count), first and last included."""
    if count <= most:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, most).round().astype(int))


def _discrete(colors) -> list:
    # A colorscale that maps the integers 0…k-1 (cmin 0, cmax k-1) to one flat colour each.
    k = len(colors)
    scale = []
    for i, c in enumerate(colors):
        scale += [[i / k, c], [(i + 1) / k, c]]
    return scale


def _arm_traces(robot, g: ArmGeometry, size: float) -> list[dict]:
    # The moving traces of one configuration (plain dicts: cheap to build per frame).
    pts = g.points
    o = g.frames[:, :3, 3]
    z = g.frames[:, :3, 2] * 1.5 * size
    hover = [
        f"{name}: P {r:.4f}" if np.isfinite(r) else f"{name}: not watched"
        for name, r in zip(robot.joint_names, g.risk, strict=True)
    ]

    def xyz(p):
        return {k: np.where(np.isnan(p[:, i]), None, p[:, i]).tolist() for i, k in enumerate("xyz")}

    return [
        {"type": "scatter3d", "mode": "lines", **xyz(pts), "name": "links",
         "line": {"color": "#3b4252", "width": 9}, "hoverinfo": "skip"},
        {"type": "scatter3d", "mode": "markers", **xyz(o), "name": "joints", "text": hover,
         "hoverinfo": "text",
         "marker": {"color": list(g.colors), "size": 6, "line": {"color": "black", "width": 1},
                    "symbol": ["circle" if t == "revolute" else "square" for t in robot.joint_types]}},
        {"type": "scatter3d", "mode": "markers", **xyz(pts[-1:]), "name": "tool",
         "marker": {"color": "#b48ead", "size": 6, "symbol": "diamond"}},
    ] + [
        # One trace per joint axis: a line trace takes one colour reliably in plotly 3-D.
        {"type": "scatter3d", "mode": "lines", **xyz(np.stack([o[i] - z[i], o[i] + z[i]])),
         "name": "joint axes", "legendgroup": "axes", "showlegend": i == 0,
         "line": {"color": g.colors[i], "width": 7}, "hoverinfo": "skip"}
        for i in range(robot.n)
    ]  # fmt: skip


def _path_trace(points, name, *, color="#90a4ae", dash="dash", width=3, states=None) -> dict:
    p = np.asarray(points)
    trace = {"type": "scatter3d", "mode": "lines", "name": name, "x": p[:, 0].tolist(),
             "y": p[:, 1].tolist(), "z": p[:, 2].tolist(), "hoverinfo": "name"}  # fmt: skip
    if states is None:
        trace["line"] = {"color": color, "width": width, "dash": dash}
    else:
        k = len(STATE_COLORS)
        trace["line"] = {"color": np.asarray(states, float).tolist(), "width": width + 3,
                         "colorscale": _discrete(STATE_COLORS), "cmin": 0, "cmax": k - 1}  # fmt: skip
        trace["text"] = [_STATE_NAMES[int(s)] for s in states]
        trace["hoverinfo"] = "name+text"
    return trace


def arm_figure(
    robot,
    t,
    Q,
    *,
    states=None,
    paths: dict | None = None,
    thresholds=None,
    frames: int = MAX_FRAMES,
    title: str = "",
):
    """Return a plotly Figure of the arm playing q (N, n) at times t (N,) [s], with a slider.

    states (N,): 0–3 per sample; when given, the tool path is drawn coloured by state.
    paths: {name: points (M, 3)} drawn once as dashed lines (e.g. the original plan).
    At most `frames` samples (spread evenly, the last included) become slider steps; the
    figure opens at the first. The 3-D axes share one scale.
    """
    import plotly.graph_objects as go

    t = np.asarray(t, float)
    index = even_indices(len(t), frames)
    g = arm_geometry(robot, np.asarray(Q)[index], thresholds)
    size = frame_size_for(robot)
    pick = [
        ArmGeometry(g.points[k], g.frames[k], g.T_world_tool[k], g.risk[k], g.state[k])
        for k in range(len(index))
    ]
    still = []
    tool = np.asarray(robot.fk(Q))[:, :3, 3]
    still.append(
        _path_trace(tool, "executed tool path (by state)", states=states)
        if states is not None
        else _path_trace(tool, "executed tool path", color="#5e81ac", dash="solid")
    )
    colours = iter(["#90a4ae", "#5e81ac", "#8e24aa", "#00897b"])
    for name, pts in (paths or {}).items():
        still.append(_path_trace(pts, name, color=next(colours, "#999"), dash="dash"))
    moving = _arm_traces(robot, pick[0], size)
    fig = go.Figure(data=moving + still)
    n_moving = len(moving)
    fig.frames = [
        go.Frame(data=_arm_traces(robot, p, size), traces=list(range(n_moving)), name=str(k))
        for k, p in enumerate(pick)
    ]
    every = [g.points.reshape(-1, 3), tool] + [np.asarray(p) for p in (paths or {}).values()]
    allp = np.concatenate(every)
    lo, hi = allp.min(0), allp.max(0)
    centre, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2 * 1.08, 1e-3)
    ranges = {f"{a}axis": {"range": [centre[i] - half, centre[i] + half], "title": f"{a} [m]"}
              for i, a in enumerate("xyz")}  # fmt: skip
    step = {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
            "transition": {"duration": 0}}  # fmt: skip
    fig.update_layout(
        title=title,
        template="plotly_white",
        scene={**ranges, "aspectmode": "cube", "uirevision": "keep",
               "camera": {"eye": {"x": 1.25, "y": 1.25, "z": 0.8}}},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        legend={"x": 0, "y": 1},
        sliders=[{
            "active": 0, "pad": {"t": 10}, "ticklen": 2,
            "currentvalue": {"prefix": "t = ", "suffix": " s", "font": {"color": "#222"}},
            # One tick per step: their labels would overlap, the current value says the time.
            "font": {"color": "rgba(0,0,0,0)"},
            "steps": [{"label": f"{t[i]:.3f}", "method": "animate",
                       "args": [[str(k)], step]} for k, i in enumerate(index)],
        }],
        updatemenus=[{
            "type": "buttons", "showactive": False, "x": 0.0, "y": 0.0, "xanchor": "left",
            "buttons": [
                {"label": "▶ play", "method": "animate",
                 "args": [None, {**step, "frame": {"duration": 60, "redraw": True},
                                 "fromcurrent": True}]},
                {"label": "❚❚ pause", "method": "animate", "args": [[None], step]},
            ],
        }],
    )  # fmt: skip
    return fig
