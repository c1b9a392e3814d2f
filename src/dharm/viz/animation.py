"""Animate a joint trajectory: one figure whose arm artists move frame by frame."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from dharm.errors import DharmError, InputError
from dharm.io.atomic import atomic_path
from dharm.singularity.thresholds import Thresholds
from dharm.viz.arm import ArmArtists, set_equal_limits
from dharm.viz.geometry import arm_geometry
from dharm.viz.output import pyplot

__all__ = ["animate", "frame_times", "trajectory_arrays"]

#: Most frames an animation draws unless told otherwise (a 2-minute move at 30 fps).
MAX_FRAMES = 3600


def trajectory_arrays(robot, trajectory, fps: float = 30.0) -> tuple[np.ndarray, np.ndarray]:
    """Return (t (N,) [s], q (N, n)) of anything with `.t` and `.q`, or of a q array (N, n).

    A bare array is taken as samples 1/fps apart. Raises ShapeError / InputError when q
    does not fit the robot or t is not increasing.
    """
    if hasattr(trajectory, "q"):
        Q = robot.check_q(np.asarray(trajectory.q, dtype=float))
        t = np.asarray(getattr(trajectory, "t", np.arange(len(Q)) / fps), dtype=float)
    else:
        try:
            Q = robot.check_q(np.asarray(trajectory, dtype=float))
        except (TypeError, ValueError) as exc:
            raise InputError(
                f"trajectory: expected a Trajectory or a q array (N, {robot.n}), got {exc}"
            ) from None
        t = np.arange(len(Q)) / fps if Q.ndim == 2 else np.zeros(0)
    if Q.ndim != 2 or len(Q) < 1:
        raise InputError(f"trajectory: expected q of shape (N, {robot.n}), got {Q.shape}")
    if t.shape != (len(Q),) or (np.diff(t) < 0).any() or not np.isfinite(t).all():
        raise InputError(f"trajectory: expected increasing finite times t ({len(Q)},)")
    return t, Q


def frame_times(t, fps: float, frames: int | None = None) -> np.ndarray:
    """Return the sample index shown in each frame: real time at `fps`, or `frames` spread evenly."""
    if frames is None:
        count = int(round((t[-1] - t[0]) * fps)) + 1
        if count > MAX_FRAMES:
            raise InputError(
                f"animate: {t[-1] - t[0]:.1f} s at {fps:g} fps needs {count} frames "
                f"(at most {MAX_FRAMES}); pass frames= or a lower fps"
            )
        times = t[0] + np.arange(count) / fps
    else:
        times = np.linspace(t[0], t[-1], frames)
    return np.clip(np.searchsorted(t, times - 1e-12), 0, len(t) - 1)


def _writer(path: Path, fps: float):
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise DharmError(
                f"{path}: an .mp4 needs the ffmpeg program, and none is on PATH; "
                "install ffmpeg (e.g. apt-get install ffmpeg) or write a .gif"
            )
        return animation.FFMpegWriter(fps=fps)
    raise InputError(f"path: expected a file ending in .gif or .mp4, got {str(path)!r}")


def animate(
    robot,
    trajectory,
    path="motion.gif",
    fps: float = 30,
    *,
    frames: int | None = None,
    frame_size: float = 0.1,
    thresholds: Thresholds | None = None,
    dpi: int = 80,
    show_frames: bool = True,
) -> Path:
    """Write an animation of the arm following `trajectory` to `path` (.gif, or .mp4); return it.

    trajectory: a `Trajectory` (from `track`), a `ScreenReport`, a file read by
    `dharm.io.trajectory.read_csv`, or a q array (N, n) [rad, m] (samples 1/fps apart).
    By default the animation runs in real time (one frame every 1/fps s of the
    trajectory); `frames` instead spreads that many frames evenly over it. The figure
    is drawn once; each frame moves its artists (`ArmArtists.update`), colours the
    watched joints by risk and prints the time. A .gif is written with Pillow; an .mp4
    needs ffmpeg (a DharmError says so when it is missing). The file is written under a
    temporary name in the same folder and renamed, so it is whole or absent.
    """
    plt = pyplot()
    from matplotlib import animation

    if not isinstance(fps, (int, float)) or not np.isfinite(fps) or fps <= 0:
        raise InputError(f"fps: expected a positive number of frames per second, got {fps!r}")
    if frames is not None and (not isinstance(frames, (int, np.integer)) or frames < 1):
        raise InputError(f"frames: expected a positive integer, got {frames!r}")
    path = Path(path)
    writer = _writer(path, fps)
    if not path.parent.is_dir():
        raise InputError(f"path: expected an existing folder for {str(path)!r}, got none")
    t, Q = trajectory_arrays(robot, trajectory, fps)
    index = frame_times(t, fps, frames)
    geometry = arm_geometry(robot, Q[index], thresholds)

    fig = plt.figure(figsize=(6.0, 5.6))
    ax = fig.add_subplot(projection="3d")
    arm = ArmArtists(ax, robot, geometry, frames=show_frames, frame_size=frame_size, k=0)
    tool_path = geometry.points[:, -1]
    ax.plot(*tool_path.T, color="#5e81ac", lw=1.0, alpha=0.6)
    set_equal_limits(ax, geometry.points)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(robot.name)
    clock = ax.text2D(0.02, 0.95, "", transform=ax.transAxes, fontsize=9)

    def draw(k):
        clock.set_text(f"t = {t[index[k]]:.3f} s")
        return [*arm.update(geometry, k), clock]

    anim = animation.FuncAnimation(fig, draw, frames=len(index), blit=False)
    try:
        with atomic_path(path) as tmp:
            anim.save(tmp, writer=writer, dpi=dpi)
    finally:
        plt.close(fig)
    return path
