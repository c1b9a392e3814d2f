"""The path check, dharm's main job: screen a task's path, replan it, track it, judge it.

`run_check(task)` returns a CheckResult; `dharm.app.report.write_outputs` writes it out.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.app.judge import judge
from dharm.app.task import Task
from dharm.motion.replanning import ReplanResult, replan
from dharm.motion.screening import UNREACHABLE, ScreenReport, screen
from dharm.motion.tracking import Trajectory, track, trajectory_from_joints
from dharm.singularity.figures import Thresholds


@dataclass(frozen=True)
class CheckResult:
    """Everything a path check found.

    screen: the original plan's screen; replan: what replanning did (None when the
    screen passed or the task's strategy is "none"); trajectory: the tracked joint
    trajectory of the final plan; safe: whether that trajectory keeps every joint within
    its speed and position limits, completes the path and tracks it within 1 mm;
    problems: why not, in words; seconds: wall time per stage.
    """

    __repr__ = short_repr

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
