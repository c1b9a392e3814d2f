"""`dharm show` and `dharm animate`: the arm as a picture (PNG) and as a motion (GIF/MP4)."""

from __future__ import annotations

import typer

from dharm.cli._common import app, option_names, robot_at
from dharm.cli.options import DEG, NUMBERS, ROBOT, TIP, Q


@app.command(context_settings=NUMBERS)
@option_names(frame_size="--frame-size")
def show(
    robot: str = ROBOT,
    q: list[float] = Q,
    deg: bool = DEG,
    png: str = typer.Option(
        None, "--png", help="PNG file to write (default: ROBOT_NAME.png in this folder)."
    ),
    frames: bool = typer.Option(True, "--frames/--no-frames", help="Draw each joint's frame."),
    frame_size: float = typer.Option(
        None, "--frame-size", help="Frame arrow length [m] (default: 8 % of the arm's reach)."
    ),
    tip: str = TIP,
) -> None:
    """Draw the arm at Q: links, joint axes and frames, watched joints coloured by risk."""
    from dharm.viz.arm import plot_robot
    from dharm.viz.geometry import frame_size_for
    from dharm.viz.output import pyplot, write_png

    pyplot()
    r, qv = robot_at(robot, q, deg, tip)
    size = frame_size_for(r) if frame_size is None else frame_size
    ax = plot_robot(r, qv, frames=frames, frame_size=size)
    target = png if png is not None else f"{r.name}.png"
    write_png(ax.figure, target)
    print(f"wrote {target}")


@app.command(name="animate")
@option_names(fps="--fps", frames="--frames")
def animate_command(
    trajectory: str = typer.Argument(
        ..., help="Joint trajectory CSV (as `dharm check --out` writes it)."
    ),
    robot: str = typer.Option(..., "--robot", help="Built-in robot name or robot/URDF file."),
    out: str = typer.Option("motion.gif", "--out", help="Output .gif (or .mp4, needs ffmpeg)."),
    fps: float = typer.Option(30.0, "--fps", help="Frames per second of the animation."),
    frames: int = typer.Option(
        None, "--frames", help="Number of frames spread over the trajectory (default: real time)."
    ),
    tip: str = TIP,
) -> None:
    """Animate a joint trajectory CSV on the arm and write a GIF (or MP4)."""
    from dharm.errors import InputError
    from dharm.io.files import load
    from dharm.io.trajectory import read_csv
    from dharm.viz.animation import animate

    r = load(robot, tip=tip)
    data = read_csv(trajectory)
    if data.q.shape[1] != r.n or tuple(data.joint_names) != tuple(r.joint_names):
        raise InputError(
            f"{trajectory}: expected the joints of {r.name} {list(r.joint_names)}, "
            f"got {list(data.joint_names)}"
        )
    path = animate(r, data, out, fps=fps, frames=frames)
    print(f"wrote {path} ({len(data.t)} samples over {data.t[-1] - data.t[0]:.3f} s)")
