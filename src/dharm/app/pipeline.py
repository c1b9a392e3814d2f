"""The path check, dharm's main job: screen a task's path, replan it, track it, judge it.

`run_check(task)` returns a CheckResult; `dharm.app.report.write_outputs` writes it out.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.app.advice import Advice, advise
from dharm.app.judge import Criterion, Judgement, exposure, judge
from dharm.app.task import Task
from dharm.motion.replanning import ReplanResult, replan
from dharm.motion.screening import UNREACHABLE, ScreenReport, screen
from dharm.motion.tracking import Trajectory, track, trajectory_from_joints
from dharm.singularity.thresholds import Thresholds


@dataclass(frozen=True)
class CheckResult:
    """Everything a path check found, and the verdict with what it rests on.

    screen: the original plan's screen; replan: what replanning did (None when the
    screen passed or the task's strategy is "none"); trajectory: the joint trajectory
    that would be executed (the tracked final plan, or an adopted null-space plan);
    judgement: the verdict and its criteria (`dharm.app.judge.Judgement`); baseline: the
    plain pseudo-inverse ("pinv") tracking of the original plan, for comparison;
    findings: the model's `Robot.check` findings; advice: concrete changes when the
    verdict is not safe (`dharm.app.advice.Advice`); seconds: wall time per stage.
    """

    __repr__ = short_repr

    task: Task
    screen: ScreenReport
    replan: ReplanResult | None
    trajectory: Trajectory
    judgement: Judgement
    baseline: Trajectory
    findings: tuple
    advice: tuple[Advice, ...]
    seconds: dict

    @property
    def verdict(self) -> str:
        """ "safe", "needs_guard" or "unsafe" (see `dharm.app.judge`)."""
        return self.judgement.verdict

    @property
    def safe(self) -> bool:
        """True only for the verdict "safe" (exit code 0 of `dharm check`)."""
        return self.judgement.verdict == "safe"

    @property
    def criteria(self) -> tuple[Criterion, ...]:
        """Every criterion of the verdict: name, value, limit, ok."""
        return self.judgement.criteria

    @property
    def problems(self) -> tuple[str, ...]:
        """The failing criteria, in words."""
        return tuple(c.text for c in self.judgement.failing)

    @property
    def critical_seconds(self) -> float:
        """Time the executed trajectory spends in the critical zone [s]."""
        return self.judgement.critical_seconds

    def baseline_summary(self) -> dict:
        """Return the pinv baseline's headline figures (peak speed ratio, errors, exposure)."""
        b = self.baseline
        th = Thresholds(**self.task.thresholds)
        _, warn, crit = exposure(b, th)
        finite = bool(np.isfinite(b.q).all() and np.isfinite(b.qd).all())
        return {
            "controller": b.controller,
            "peak_speed_ratio": b.peak_speed_ratio if finite else math.inf,
            "speed_violations": b.speed_violations,
            "peak_pos_error": b.peak_pos_error if finite else math.inf,
            "peak_rot_error": b.peak_rot_error if finite else math.inf,
            "completed": b.completed,
            "warning_seconds": warn,
            "critical_seconds": crit,
            "reason": b.reason,
        }

    def _repr_html_(self) -> str:
        """A notebook shows the verdict, its criteria and the profile (`dharm.viz.notebook`)."""
        from dharm.viz.notebook import check_html

        return check_html(self)

    def summary(self) -> dict:
        """Return the report as plain Python values (the JSON written by `write_outputs`)."""
        j = self.judgement
        t = self.task
        return {
            "task": t.name,
            "robot": t.robot.name,
            "verdict": j.verdict,
            "safe": self.safe,
            "criteria": [c.to_dict() for c in j.criteria],
            "problems": list(self.problems),
            "accepted": {
                "critical_seconds": t.accept.critical_seconds,
                "findings": t.accept.findings,
                "notes": list(j.accepted),
            },
            "tolerances": {
                "max_pos_error": t.tolerances.max_pos_error,
                "max_rot_error": t.tolerances.max_rot_error,
                "max_deviation": t.tolerances.max_deviation,
            },
            "model_findings": [
                {"text": str(f), "blocking": bool(getattr(f, "blocking", True))}
                for f in self.findings
            ],
            "advice": [a.to_dict() for a in self.advice],
            "screen": self.screen.summary(),
            "replan": None if self.replan is None else self.replan.summary(),
            "tracking": {
                **self.trajectory.summary(),
                "warning_seconds": j.warning_seconds,
                "critical_seconds": j.critical_seconds,
                "guard_acted_in_critical_zone": j.guard_acted,
            },
            "baseline": self.baseline_summary(),
            "seconds": self.seconds,
        }


def run_check(task: Task, *, progress=None) -> CheckResult:
    """Screen, replan (when the screen fails) and track `task`; judge the executed trajectory.

    Also tracks the original plan with the plain pseudo-inverse (the baseline) and, when
    the verdict is not safe, works out advice. `progress(stage)` is called before each
    stage ("screen", "replan", "track", "baseline", "judge").
    """
    note = progress or (lambda stage: None)
    th = Thresholds(**task.thresholds)
    seconds = {}
    with _stage("screen", note, seconds):
        report = screen(task.robot, task.path, task.q_start, thresholds=th)
    check_workspace(task, report)
    plan = None
    path = task.path
    if not report.safe and task.strategy != "none":
        with _stage("replan", note, seconds):
            plan = replan(
                task.robot,
                task.path,
                task.q_start,
                strategy=task.strategy,
                thresholds=th,
                report=report,
            )
        path = plan.path
    with _stage("track", note, seconds):
        if (
            plan is not None
            and plan.strategy == "nullspace"
            and (plan.report.speed_ratio <= 1.0).all()
        ):
            # The self-motion plan is an exact joint trajectory on the path: execute it as is.
            traj = trajectory_from_joints(task.robot, path, plan.q, controller="nullspace plan")
        else:
            traj = track(task.robot, path, task.q_start, controller=task.controller)
    with _stage("baseline", note, seconds):
        baseline = track(task.robot, task.path, task.q_start, controller="pinv")
    with _stage("judge", note, seconds):
        findings = tuple(task.robot.check())
        judgement = judge(
            task.robot,
            traj,
            task.path.poses,
            thresholds=th,
            tolerances=task.tolerances,
            accept=task.accept,
            findings=findings,
        )
        advice = advise(task, judgement, traj, report, plan, baseline)
    return CheckResult(task, report, plan, traj, judgement, baseline, findings, advice, seconds)


@contextmanager
def _stage(name: str, note, seconds: dict):
    # One stage of `run_check`: announce it, then time its body into seconds[name] [s].
    note(name)
    t0 = time.perf_counter()
    yield
    seconds[name] = time.perf_counter() - t0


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
