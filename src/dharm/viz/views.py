"""What `dharm.viz` draws for the results of the layers below it, registered in one table.

A `Robot` shows as its picture in a notebook, a `ScreenReport` and a `Trajectory` as
their figures with the profiles plotted (`dharm.viz.notebook`), and
`SelftestReport.write_pngs` writes the joint sweeps (`write_sweeps`). Those types sit
below `dharm.viz` and must not import it; they look their views up in `dharm._views`,
which this module fills when it is imported (the package root names it, so it loads
on the first view).
"""

from __future__ import annotations

from pathlib import Path

from dharm._views import register
from dharm.bringup.selftest import SelftestReport
from dharm.motion.screening import ScreenReport
from dharm.motion.trajectory import Trajectory
from dharm.robot import Robot
from dharm.viz.arm import plot_sweep
from dharm.viz.notebook import robot_png, screen_html, trajectory_html
from dharm.viz.output import pyplot, write_png

__all__ = ["write_sweeps"]


def write_sweeps(report: SelftestReport, folder) -> list[Path]:
    """Write one PNG per joint sweep of a selftest report (``sweep_J1.png`` …) into `folder`.

    Each file is written atomically. Returns the paths. Raises OutputError when the
    folder cannot be written.
    """
    from dharm.io.atomic import ensure_folder

    pyplot()
    out = ensure_folder(folder)
    paths = []
    for jt in report.joints:
        ax = plot_sweep(report.robot, jt.joint)
        ax.set_title(f"{report.robot.name} {jt.joint}: {jt.fit_text}", fontsize=9)
        paths.append(write_png(ax.figure, out / f"sweep_{jt.joint}.png", dpi=100))
    return paths


register(Robot, "image/png", robot_png)
register(ScreenReport, "text/html", screen_html)
register(Trajectory, "text/html", trajectory_html)
register(SelftestReport, "sweep pngs", write_sweeps)
