"""Report writing for a path check: report.json, the trajectory (CSV, ROS JSON), PNG plots."""

from __future__ import annotations

from pathlib import Path as FilePath

import numpy as np

from dharm.app.pipeline import CheckResult
from dharm.singularity.thresholds import Thresholds


def write_outputs(result: CheckResult, out_dir) -> list[FilePath]:
    """Write report.json, report.html, trajectory.csv, trajectory_ros.json and two PNG plots.

    Each file is written to a temporary name and renamed into place (`dharm.io.atomic`),
    and report.json comes last: an interruption leaves only whole files, and a
    report.json means the whole set is there. Raises `OutputError` when `out_dir`
    cannot be created or written, before anything is written.
    """
    from dharm.io.atomic import ensure_folder, write_text
    from dharm.io.jsontext import dumps
    from dharm.io.trajectory import write_csv, write_mat, write_ros_json
    from dharm.viz.profiles import plot_joint_speeds, plot_measures
    from dharm.viz.report_html import write_report_html

    out = ensure_folder(out_dir)
    robot = result.task.robot
    traj = result.trajectory
    files = [write_csv(out / "trajectory.csv", traj.t, traj.q, traj.qd, robot.joint_names)]
    files.append(
        write_ros_json(out / "trajectory_ros.json", traj.t, traj.q, traj.qd, robot.joint_names)
    )
    files.append(write_mat(out / "trajectory.mat", traj.t, traj.q, traj.qd, robot.joint_names))

    from dharm.singularity.measures import measures
    from dharm.viz.output import pyplot, write_png

    plt = pyplot()

    th = Thresholds(**result.task.thresholds)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    plot_measures(
        result.screen.t,
        result.screen.measures,
        thresholds=th,
        axes=axes,
        title=f"{result.task.name}: planned path and tracked trajectory",
    )
    m = measures(robot, traj.q)
    axes[0].plot(traj.t, m.parallel_index, color="C3", lw=1, label="tracked")
    axes[1].semilogy(
        traj.t, np.where(np.isfinite(m.condition), m.condition, np.nan), color="C3", lw=1
    )
    axes[2].plot(traj.t, m.sigma_min, color="C3", lw=1)
    axes[0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    files.append(out / "measures.png")
    write_png(fig, files[-1])
    fig, ax = plt.subplots(figsize=(9, 3.5))
    plot_joint_speeds(
        traj.t,
        traj.qd,
        robot.qd_max,
        robot.joint_names,
        ax=ax,
        title=f"{result.task.name}: joint speeds ({traj.controller})",
    )
    fig.tight_layout()
    files.append(out / "joint_speeds.png")
    write_png(fig, files[-1])
    files.append(write_report_html(result, out / "report.html"))
    report = dumps(result.summary(), indent=2)
    files.insert(0, write_text(out / "report.json", report))
    return files
