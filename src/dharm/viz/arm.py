"""The arm as a matplotlib picture: links, joint axes and frames, base, tool, risk colours.

`plot_robot` draws one configuration; `plot_sweep` traces the tool while one joint
moves; `ArmArtists` holds the drawn pieces so an animation moves them instead of
drawing the figure again (`dharm.viz.animation`). matplotlib is imported on first use.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from dharm.errors import InputError
from dharm.singularity.thresholds import Thresholds
from dharm.viz.geometry import RISK_COLORS, ArmGeometry, arm_geometry

__all__ = ["ArmArtists", "home", "plot_robot", "plot_sweep", "set_equal_limits"]

_AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue


def home(robot) -> np.ndarray:
    """Return q = 0 moved inside the joint limits (n,) [rad, m]: a pose worth showing."""
    return np.clip(np.zeros(robot.n), robot.qlim[:, 0], robot.qlim[:, 1])


def _axes3d(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        # Room on the left for the legend, so it never covers the arm.
        fig = plt.figure(figsize=(7.6, 6.0))
        ax = fig.add_axes((0.2, 0.02, 0.78, 0.92), projection="3d")
    elif getattr(ax, "name", "") != "3d":
        raise InputError(
            f"ax: expected a 3-D Axes (projection='3d'), got a {type(ax).__name__} "
            f"of projection {getattr(ax, 'name', '?')!r}"
        )
    return ax


def set_equal_limits(ax, points) -> None:
    """Give the 3-D Axes one scale on x, y and z around `points` (..., 3) [m]."""
    p = np.asarray(points).reshape(-1, 3)
    lo, hi = p.min(0), p.max(0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2 * 1.1, 1e-3)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _triad_segments(T, size) -> np.ndarray:
    # (..., 3, 2, 3): the x, y, z arrows of each frame in T (..., 4, 4).
    o = T[..., None, :3, 3]
    tips = o + size * np.swapaxes(T[..., :3, :3], -1, -2)
    return np.stack([np.broadcast_to(o, tips.shape), tips], axis=-2)


class ArmArtists:
    """The artists of one drawn arm; `update(geometry, k)` moves them to configuration k.

    Built once on a 3-D Axes from an `ArmGeometry` (one configuration or a stack);
    updating sets new coordinates and colours on the same artists, which is what makes
    an animation cheap (no Axes cleared, nothing created per frame).
    """

    def __init__(self, ax, robot, geometry: ArmGeometry, *, frames=True, frame_size=0.1, k=None):
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        self.robot = robot
        self.frames = frames
        self.frame_size = float(frame_size)
        g = self._pick(geometry, k)
        pts = g.points
        (self.links,) = ax.plot(*pts[:-1].T, color="#3b4252", lw=3.0, solid_capstyle="round")
        (self.tool_link,) = ax.plot(*pts[-2:].T, color="#3b4252", lw=1.5, ls="--")
        self.axis_lines = Line3DCollection(self._axis_segments(g), linewidths=3.0)
        self.axis_lines.set_color(list(g.colors))
        ax.add_collection3d(self.axis_lines)
        self.joints = []
        for i, kind in enumerate(robot.joint_types):
            marker = "o" if kind == "revolute" else "s"
            (dot,) = ax.plot(*pts[1 + i, :, None], marker=marker, ms=8, ls="none")
            dot.set_color(g.colors[i])
            dot.set_markeredgecolor("k")
            self.joints.append(dot)
        (self.base,) = ax.plot(*pts[0, :, None], marker="^", ms=12, color="k", ls="none")
        (self.tool,) = ax.plot(*pts[-1, :, None], marker="D", ms=7, color="#b48ead", ls="none")
        self.triads = None
        if frames:
            colors = [_AXIS_COLORS[j] for _ in range(robot.n + 2) for j in range(3)]
            self.triads = Line3DCollection(
                self._triads(g), colors=colors, linewidths=0.8, alpha=0.7
            )
            ax.add_collection3d(self.triads)

    @staticmethod
    def _pick(geometry: ArmGeometry, k) -> ArmGeometry:
        if k is None:
            return geometry
        return ArmGeometry(*(np.asarray(getattr(geometry, f.name))[k] for f in fields(geometry)))

    def _axis_segments(self, g: ArmGeometry) -> np.ndarray:
        # Each joint's axis as a segment through its origin, 1.5 frame sizes each way.
        o = g.frames[:, :3, 3]
        z = g.frames[:, :3, 2] * 1.5 * self.frame_size
        return np.stack([o - z, o + z], axis=1)

    def _triads(self, g: ArmGeometry) -> np.ndarray:
        T = np.concatenate([self.robot.base[None], g.frames, g.T_world_tool[None]])
        return _triad_segments(T, self.frame_size).reshape(-1, 2, 3)

    def update(self, geometry: ArmGeometry, k=None) -> list:
        """Move the artists to configuration k of `geometry`; return the changed artists."""
        g = self._pick(geometry, k)
        pts = g.points
        self.links.set_data_3d(*pts[:-1].T)
        self.tool_link.set_data_3d(*pts[-2:].T)
        self.axis_lines.set_segments(self._axis_segments(g))
        self.axis_lines.set_color(list(g.colors))
        for i, dot in enumerate(self.joints):
            dot.set_data_3d(*pts[1 + i, :, None])
            dot.set_color(g.colors[i])
            dot.set_markeredgecolor("k")
        self.tool.set_data_3d(*pts[-1, :, None])
        changed = [self.links, self.tool_link, self.axis_lines, self.tool, *self.joints]
        if self.triads is not None:
            self.triads.set_segments(self._triads(g))
            changed.append(self.triads)
        return changed


def _legend(ax, frames: bool, own_figure: bool) -> None:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=RISK_COLORS[0], lw=2.2, label="axis (not watched)"),
        Line2D([], [], color=RISK_COLORS[1], lw=2.2, label="watched: normal"),
        Line2D([], [], color=RISK_COLORS[2], lw=2.2, label="watched: warning"),
        Line2D([], [], color=RISK_COLORS[3], lw=2.2, label="watched: critical"),
        Line2D([], [], marker="^", color="k", ls="none", label="base"),
        Line2D([], [], marker="D", color="#b48ead", ls="none", label="tool"),
    ]
    if frames:
        handles.append(Line2D([], [], color="0.5", lw=0.8, label="frames x/y/z: red/green/blue"))
    if own_figure:
        ax.figure.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.8)
    else:
        ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.8)


def _label(ax, robot) -> None:
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def plot_robot(
    robot,
    q,
    ax=None,
    frames: bool = True,
    frame_size: float = 0.1,
    *,
    thresholds: Thresholds | None = None,
    legend: bool = True,
    title: str | None = None,
):
    """Draw the arm at q (n,) [rad, m] in 3-D; return the Axes.

    Links are the polyline through the base origin, each joint's origin, the flange and
    the tool; every joint's axis is a segment along its z through its origin (circles
    mark revolute joints, squares prismatic ones), coloured by risk: joints in a
    watched group (`robot.watched`) are green, orange or red as that group's parallel
    index is normal, warning or critical (`thresholds`, default `Thresholds()`); others
    are grey. With `frames`, each joint frame, the base and the tool get x/y/z arrows
    (red, green, blue) of `frame_size` [m]. The axes share one scale.

    ax: a 3-D Axes or None for a new figure. Raises InputError for a 2-D Axes or a
    frame_size that is not a positive number, ShapeError for a q of the wrong length.
    """
    if not isinstance(frame_size, (int, float)) or not np.isfinite(frame_size) or frame_size <= 0:
        raise InputError(f"frame_size: expected a positive length [m], got {frame_size!r}")
    q = robot.check_q(q)
    if q.ndim != 1:
        raise InputError(
            f"q: expected one configuration ({robot.n},), got shape {q.shape}; "
            "animate() draws a stack"
        )
    own_figure = ax is None
    ax = _axes3d(ax)
    g = arm_geometry(robot, q, thresholds)
    ArmArtists(ax, robot, g, frames=frames, frame_size=frame_size)
    set_equal_limits(ax, g.points)
    _label(ax, robot)
    if legend:
        _legend(ax, frames, own_figure)
    if title is None:
        watched = np.isfinite(g.risk)
        P = f", P {np.nanmax(g.risk):.3f}" if watched.any() else ", no watched axes"
        title = f"{robot.name}{P}"
    ax.set_title(title)
    return ax


def plot_sweep(
    robot, joint, q=None, ax=None, *, samples: int = 120, frames: bool = False, frame_size=0.1
):
    """Trace the tool origin while `joint` ("J1") moves over its limits, the others at q.

    A revolute joint sweeps the tool along an arc of a circle about its axis (a full
    circle when its limits span a turn), a prismatic one along a line: the check that
    a model's joints turn about the axes the drawing shows. The arm is drawn at q
    (default: 0 inside the limits) and the trace is the line labelled "tool trace".
    Returns the Axes. Raises InputError for an unknown joint or too few samples.
    """
    i = robot.joint_index(joint)
    if not isinstance(samples, (int, np.integer)) or samples < 2:
        raise InputError(f"samples: expected an integer ≥ 2, got {samples!r}")
    q = home(robot) if q is None else robot.check_q(q)
    if q.ndim != 1:
        raise InputError(f"q: expected one configuration ({robot.n},), got shape {q.shape}")
    Q = np.repeat(q[None], samples, axis=0)
    Q[:, i] = np.linspace(*robot.qlim[i], samples)
    trace = np.asarray(robot.fk(Q))[:, :3, 3]
    ax = plot_robot(robot, q, ax=ax, frames=frames, frame_size=frame_size, legend=False, title="")
    ax.plot(*trace.T, color="#5e81ac", lw=1.8, label="tool trace")
    ax.plot(*trace[[0, -1]].T, color="#5e81ac", marker="|", ms=10, ls="none")
    g = arm_geometry(robot, q)
    set_equal_limits(ax, np.concatenate([g.points, trace]))
    lo, hi = robot.qlim[i]
    unit = "rad" if robot.joint_types[i] == "revolute" else "m"
    ax.set_title(f"{robot.name}: tool over {joint} from {lo:.3g} to {hi:.3g} {unit}")
    ax.legend(loc="upper left", fontsize=7)
    return ax
