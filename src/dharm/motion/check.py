"""The path check, dharm's main job: screen a task's path, replan it, track it, report.

`run_check(task)` returns a CheckResult; `write_outputs(result, out_dir)` writes the
report (JSON), the joint trajectory (CSV and ROS JointTrajectory JSON) and PNG plots.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path as FilePath

import numpy as np

from dharm.motion.replanning import ReplanResult, replan
from dharm.motion.screening import UNREACHABLE, ScreenReport, screen
from dharm.motion.task import Task
from dharm.motion.tracking import Trajectory, track, trajectory_from_joints
from dharm.singularity.figures import Thresholds

#: Largest position tracking error of a safe trajectory [m].
MAX_POS_ERROR = 1e-3


@dataclass(frozen=True)
class CheckResult:
    """Everything a path check found.

    screen: the original plan's screen; replan: what replanning did (None when the
    screen passed or the task's strategy is "none"); trajectory: the tracked joint
    trajectory of the final plan; safe: whether that trajectory keeps every joint within
    its speed and position limits, completes the path and tracks it within 1 mm;
    problems: why not, in words; seconds: wall time per stage.
    """

    task: Task
    screen: ScreenReport
    replan: ReplanResult | None
    trajectory: Trajectory
    safe: bool
    problems: tuple[str, ...]
    seconds: dict

    def summary(self) -> dict:
        """Return the report as plain Python values (the JSON written by `write_outputs`)."""
        return {
            "task": self.task.name,
            "robot": self.task.robot.name,
            "safe": self.safe,
            "problems": list(self.problems),
            "screen": self.screen.summary(),
            "replan": None
            if self.replan is None
            else {
                "strategy": self.replan.strategy,
                "message": self.replan.message,
                "deviation_m": self.replan.deviation,
                "screen": self.replan.report.summary(),
                "candidates": [
                    {
                        "strategy": c.strategy,
                        "detail": c.detail,
                        "deviation_m": c.deviation,
                        "verdict": c.report.verdict,
                    }
                    for c in self.replan.candidates
                ],
            },
            "tracking": self.trajectory.summary(),
            "seconds": self.seconds,
        }


def run_check(task: Task, *, progress=None) -> CheckResult:
    """Screen, replan (when the screen fails) and track `task`; judge the final trajectory.

    `progress(stage)` is called before each stage ("screen", "replan", "track").
    """
    note = progress or (lambda stage: None)
    th = Thresholds(**task.thresholds)
    seconds = {}
    t0 = time.perf_counter()
    note("screen")
    report = screen(task.robot, task.path, task.q_start, thresholds=th)
    seconds["screen"] = time.perf_counter() - t0
    check_workspace(task, report)
    plan = None
    path = task.path
    if not report.safe and task.strategy != "none":
        note("replan")
        t0 = time.perf_counter()
        plan = replan(
            task.robot,
            task.path,
            task.q_start,
            strategy=task.strategy,
            thresholds=th,
            report=report,
        )
        seconds["replan"] = time.perf_counter() - t0
        path = plan.path
    note("track")
    t0 = time.perf_counter()
    if plan is not None and plan.strategy == "nullspace" and (plan.report.speed_ratio <= 1.0).all():
        # The self-motion plan is an exact joint trajectory on the path: execute it as is.
        traj = trajectory_from_joints(task.robot, path, plan.q, controller="nullspace plan")
    else:
        traj = track(task.robot, path, task.q_start, controller=task.controller)
    seconds["track"] = time.perf_counter() - t0
    problems = judge(traj)
    return CheckResult(task, report, plan, traj, not problems, tuple(problems), seconds)


def check_workspace(task: Task, report: ScreenReport) -> None:
    """Raise TaskFileError when some path sample is out of the arm's workspace.

    Samples the branch-following screen could not reach get a full IK search with
    restarts; only those it cannot reach either count (a sample lost to a singularity
    on the way is the screen's business, not a bad task).
    """
    from dharm.errors import TaskFileError

    lost = np.flatnonzero(report.states == UNREACHABLE)
    if lost.size == 0:
        return
    res = task.robot.ik(task.path.poses[lost], report.q[lost], restarts=20)
    out = lost[~np.atleast_1d(res.success)]
    if out.size:
        k = int(out[0])
        p = task.path.poses[k, :3, 3]
        where = task.source or task.name
        raise TaskFileError(
            f"{where}: path: leaves the workspace of {task.robot.name} at sample {k} "
            f"(t = {task.path.t[k]:.3f} s, tool at [{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}] m; "
            f"{out.size} samples out of reach)"
        )


def judge(traj: Trajectory) -> list[str]:
    """Return why a tracked trajectory is not safe (empty when it is)."""
    out = []
    if not (np.isfinite(traj.q).all() and np.isfinite(traj.qd).all()):
        out.append("the trajectory holds NaN or inf")
    if traj.speed_violations:
        out.append(
            f"{traj.speed_violations} samples exceed a joint speed limit (peak {traj.peak_speed_ratio:.2f}× the limit)"
        )
    if traj.limit_violations:
        out.append(f"{traj.limit_violations} samples outside the joint limits")
    if not traj.completed:
        out.append(f"the path was not completed: {traj.reason}")
    if traj.peak_pos_error > MAX_POS_ERROR:
        out.append(
            f"position tracking error reached {traj.peak_pos_error * 1e3:.3g} mm (limit {MAX_POS_ERROR * 1e3:g} mm)"
        )
    return out


def write_outputs(result: CheckResult, out_dir) -> list[FilePath]:
    """Write report.json, trajectory.csv, trajectory_ros.json, measures.png, joint_speeds.png.

    Each file is written to a temporary name and renamed into place (`dharm.io.atomic`),
    and report.json comes last: an interruption leaves only whole files, and a
    report.json means the whole set is there. Raises `OutputError` when `out_dir`
    cannot be created or written, before anything is written.
    """
    from dharm.io.atomic import atomic_path, ensure_folder, write_text
    from dharm.io.trajectory import write_csv, write_ros_json
    from dharm.viz.profiles import plot_joint_speeds, plot_measures

    out = ensure_folder(out_dir)
    robot = result.task.robot
    traj = result.trajectory
    files = [write_csv(out / "trajectory.csv", traj.t, traj.q, traj.qd, robot.joint_names)]
    files.append(
        write_ros_json(out / "trajectory_ros.json", traj.t, traj.q, traj.qd, robot.joint_names)
    )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dharm.singularity.figures import measures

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
    try:
        with atomic_path(files[-1]) as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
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
    try:
        with atomic_path(files[-1]) as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    report = json.dumps(_json_safe(result.summary()), indent=2, allow_nan=False)
    files.insert(0, write_text(out / "report.json", report))
    return files


def _json_safe(x):
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return None if np.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return _json_safe(x.item())
    return x
