"""Shared pieces of the `dharm` command: the Typer app, common options, joint parsing."""

from __future__ import annotations

import typer

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="dharm: serial robot arms from DH tables or URDF — kinematics, IK, singularities.",
    pretty_exceptions_enable=False,
)
# Joint values such as -1.57 must reach the command as numbers, not as unknown options.
NUMBERS = {"ignore_unknown_options": True}

ROBOT = typer.Argument(
    ..., help="Built-in robot name (see `dharm robots`) or a .yaml/.json/.urdf file."
)
DEG = typer.Option(
    False, "--deg", help="Joint angles in degrees (prismatic joints stay in metres)."
)
JSON = typer.Option(False, "--json", help="Print JSON instead of a table.")
TIP = typer.Option(None, "--tip", help="URDF tip link, for a branching tree.")


def console():
    from rich.console import Console

    return Console()


def joint_values(robot, values: list[float], degrees: bool):
    import numpy as np

    from dharm.errors import ShapeError

    q = np.array(values, dtype=float)
    if q.shape != (robot.n,):
        raise ShapeError(f"Q: expected {robot.n} joint values for {robot.name}, got {q.size}")
    if degrees:
        revolute = np.array([t == "revolute" for t in robot.joint_types])
        q = np.where(revolute, np.radians(q), q)
    return q


DASK = typer.Option(
    None,
    "--dask",
    help="Run on a Dask cluster: a scheduler address (host:8786) or local[:N] for N local worker processes.",
)


def on_cluster(spec, work):
    """Return work(client): client None when spec is None, else a Dask client for spec."""
    if spec is None:
        return work(None)
    from dharm.distributed import session

    with session(spec) as client:
        return work(client)
