"""The options and arguments several `dharm` commands share, declared once."""

from __future__ import annotations

import typer

# Joint values such as -1.57 must reach the command as numbers, not as unknown options.
NUMBERS = {"ignore_unknown_options": True}

ROBOT = typer.Argument(
    ..., help="Built-in robot name (see `dharm robots`) or a .yaml/.json/.urdf file."
)
DEG = typer.Option(
    False,
    "--deg",
    help="Joint angles and rpy in degrees, wherever the command reads angles "
    "(prismatic joints stay in metres).",
)
Q = typer.Argument(..., help="Joint values, base to tool [rad, or deg with --deg; m].")
JSON = typer.Option(False, "--json", help="Print JSON instead of a table.")
TIP = typer.Option(None, "--tip", help="URDF tip link, for a branching tree.")

DASK = typer.Option(
    None,
    "--dask",
    help="Run on a Dask cluster: a scheduler address (host:8786) or local[:N] for N local worker processes.",
)
