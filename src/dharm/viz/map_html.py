"""A singularity map as one self-contained HTML page: the critical region of a scan in 3-D.

A three-joint scan becomes two surfaces in joint space — where the arm turns warning
(orange, faint) and critical (red) — from the map's own thresholds; two joints give an
image of the state, one a curve. plotly draws it, inlined (`dharm.viz.html_page`).
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from dharm.errors import InputError
from dharm.viz.html_page import figure_div, page

__all__ = ["MAX_AXIS_POINTS", "closeness", "map_html", "write_map_html"]

#: Grid points per joint in the 3-D view (a finer scan is thinned evenly: 40³ points
#: keep the page near 3 MB besides plotly itself).
MAX_AXIS_POINTS = 40


def _thin(axis) -> np.ndarray:
    from dharm.viz.arm_plotly import even_indices

    return even_indices(len(axis), MAX_AXIS_POINTS)


def closeness(smap, level: str = "critical") -> np.ndarray:
    """Return a field (`smap.shape`) that reaches 1 exactly where the state turns `level`.

    The largest of P / p_th, σ_th / σ_min and (when set) condition / condition_th, for
    the `level` ("warning" or "critical") thresholds of the map, clipped to [0, 3]: a
    smooth stand-in for the state, so its surface at 1 is the region's boundary.
    """
    if level not in ("warning", "critical"):
        raise InputError(f"level: expected 'warning' or 'critical', got {level!r}")
    th = smap.thresholds
    p_th, s_th, c_th = (
        (th.p_critical, th.sigma_critical, th.condition_critical)
        if level == "critical"
        else (th.p_warning, th.sigma_warning, th.condition_warning)
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        field = np.fmax(np.asarray(smap.parallel_index) / p_th, s_th / np.asarray(smap.sigma_min))
        if c_th is not None:
            field = np.fmax(field, np.asarray(smap.condition) / c_th)
    return np.clip(np.nan_to_num(field, nan=3.0, posinf=3.0), 0.0, 3.0)


def _figure(smap):
    import plotly.graph_objects as go

    joints, units, axes = list(smap.joints), list(smap.units), smap.axes
    title = {j: f"{j} [{u}]" for j, u in zip(joints, units, strict=True)}
    if len(joints) == 3:
        keep = np.ix_(*(_thin(a) for a in axes))
        grids = np.meshgrid(*(a[i.ravel()] for a, i in zip(axes, keep, strict=True)), indexing="ij")
        xyz = {k: g.ravel().round(5).tolist() for k, g in zip("xyz", grids, strict=True)}
        fig = go.Figure()
        for level, colour, opacity in (("warning", "#f0a202", 0.25), ("critical", "#d7263d", 0.7)):
            value = closeness(smap, level)[keep].ravel().round(4)
            fig.add_trace(go.Isosurface(
                **xyz, value=value.tolist(), isomin=1.0, isomax=1.0,
                surface_count=1, caps={"x_show": False, "y_show": False, "z_show": False},
                colorscale=[[0, colour], [1, colour]], showscale=False, opacity=opacity,
                name=f"{level} region", showlegend=True,
            ))  # fmt: skip
        fig.update_layout(scene={"xaxis_title": title[joints[0]], "yaxis_title": title[joints[1]],
                                 "zaxis_title": title[joints[2]], "aspectmode": "cube"})  # fmt: skip
        return fig
    states = np.asarray(smap.states(), dtype=float)
    if len(joints) == 2:
        scale = [[0, "#2e9d4f"], [1 / 3, "#2e9d4f"], [1 / 3, "#f0a202"], [2 / 3, "#f0a202"],
                 [2 / 3, "#d7263d"], [1, "#d7263d"]]  # fmt: skip
        fig = go.Figure(go.Heatmap(x=axes[0].tolist(), y=axes[1].tolist(), z=states.T.tolist(),
                                   zmin=-0.5, zmax=2.5, colorscale=scale,
                                   colorbar={"tickvals": [0, 1, 2],
                                             "ticktext": ["normal", "warning", "critical"]}))  # fmt: skip
        fig.update_layout(xaxis_title=title[joints[0]], yaxis_title=title[joints[1]])
        return fig
    if len(joints) == 1:
        fig = go.Figure(go.Scatter(x=axes[0].tolist(), y=states.tolist(), mode="lines",
                                   line={"shape": "hvh"}))  # fmt: skip
        fig.update_layout(xaxis_title=title[joints[0]],
                          yaxis={"tickvals": [0, 1, 2], "ticktext": ["normal", "warning", "critical"]})  # fmt: skip
        return fig
    raise InputError(
        f"map: a picture shows one to three scanned joints, got {len(joints)} ({', '.join(joints)})"
    )


def map_html(smap) -> str:
    """Return a self-contained HTML page of `smap` (1–3 scanned joints): its state regions."""
    from dharm.viz.maps import held_text

    fig = _figure(smap)
    crit, warn = smap.critical_region(), smap.warning_region()
    held = held_text(smap, {})
    fig.update_layout(template="plotly_white", height=680, margin={"t": 50},
                      title=f"{smap.robot}: critical and warning regions over "
                            f"{', '.join(smap.joints)}")  # fmt: skip
    whole = (
        '<p class="note" style="color:#b71c1c">Every point is critical: the fixed joints make '
        "the arm singular whatever the scanned joints do; scan with other values for them.</p>"
        if crit.all()
        else ""
    )
    th = smap.thresholds
    body = (
        f'<header class="info"><h1>Singularity map of {html.escape(smap.robot)}</h1>'
        f"<p>{crit.size} grid points over {html.escape(', '.join(smap.joints))}: "
        f"{crit.mean():.1%} critical, {warn.mean():.1%} warning. {html.escape(held)}</p></header>"
        f"<main><section>{whole}{figure_div(fig, 'map3d')}"
        f'<p class="note">Critical: P ≥ {th.p_critical:g} or σ_min ≤ {th.sigma_critical:g}; '
        f"warning: P ≥ {th.p_warning:g} or σ_min ≤ {th.sigma_warning:g}. Watched groups: "
        f"{html.escape(', '.join('–'.join(g) for g in smap.watched) or 'none')}.</p>"
        "</section></main>"
    )
    return page(f"dharm map: {smap.robot}", body)


def write_map_html(smap, path) -> Path:
    """Write `map_html(smap)` to `path` atomically; return the path."""
    from dharm.io.atomic import write_text

    return write_text(path, map_html(smap))
