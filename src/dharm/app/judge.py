"""The judge of a path check: the criteria the executed trajectory must meet, and the verdict.

Every criterion is a figure of the joint trajectory that would be executed, with its
limit: peak joint speed ratio, joint position limits, completion, position and rotation
tracking error, deviation of the executed tool path from the task's path, time in the
critical zone, and the model's own findings (`Robot.check`; a finding with ``blocking=False``, such as
a joint range wider than a full turn, is listed but does not count). The verdict:

- ``"safe"``: every criterion holds;
- ``"needs_guard"``: the speeds and errors hold, but the trajectory spends more time in
  the critical zone than the task accepts, and holds them only because the guarded
  controller acted there (damped or scaled its command);
- ``"unsafe"``: anything else.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from dharm.errors import InputError
from dharm.motion.tracking import Trajectory
from dharm.singularity.thresholds import CRITICAL, WARNING, Thresholds, state

VERDICTS = ("safe", "needs_guard", "unsafe")
#: Default largest position tracking error [m]: 0.1 mm, the servo-cycle deviation that
#: trips a protective stop in seed 000's battery-insertion story.
MAX_POS_ERROR = 1e-4
#: Default largest rotation tracking error [rad] (the tracker's completion tolerance).
MAX_ROT_ERROR = 1e-3
#: Default largest distance of the executed tool path from the task's path [m].
MAX_DEVIATION = 1e-3
#: Criteria that must hold for `needs_guard` (the motion itself is fine).
MOTION = (
    "peak_speed_ratio",
    "joint_limits",
    "completed",
    "position_error",
    "rotation_error",
    "path_deviation",
)


@dataclass(frozen=True)
class Tolerances:
    """How close the executed trajectory must stay: max_pos_error [m] (tracking),
    max_rot_error [rad] (tracking), max_deviation [m] (executed tool path from the task's
    path, replanning included)."""

    max_pos_error: float = MAX_POS_ERROR
    max_rot_error: float = MAX_ROT_ERROR
    max_deviation: float = MAX_DEVIATION

    def __post_init__(self):
        for name in ("max_pos_error", "max_rot_error", "max_deviation"):
            v = getattr(self, name)
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or not v > 0
                or not math.isfinite(v)
            ):
                raise InputError(f"{name}: expected a positive finite tolerance, got {v!r}")
            object.__setattr__(self, name, float(v))


@dataclass(frozen=True)
class Accept:
    """Exposures a task accepts: critical_seconds [s] in the critical zone; findings: the
    model's `Robot.check` findings (True: judged as if there were none, and said so)."""

    critical_seconds: float = 0.0
    findings: bool = False

    def __post_init__(self):
        v = self.critical_seconds
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float))
            or not v >= 0
            or not math.isfinite(v)
        ):
            raise InputError(f"accept.critical_seconds: expected a time ≥ 0 [s], got {v!r}")
        object.__setattr__(self, "critical_seconds", float(v))
        if not isinstance(self.findings, bool):
            raise InputError(f"accept.findings: expected true or false, got {self.findings!r}")


@dataclass(frozen=True)
class Criterion:
    """One stated criterion: its value, its limit, whether it holds, and what it means.

    name: a stable key (see `Judgement.criteria`); value and limit in SI units (`unit`);
    ok: value within limit; text: the criterion in words, with the figures.
    """

    name: str
    value: float | bool | int
    limit: float | bool | int
    ok: bool
    unit: str
    text: str

    def to_dict(self) -> dict:
        """Return {name, value, limit, ok, unit, text} as plain values (for JSON)."""
        return asdict(self)


@dataclass(frozen=True)
class Judgement:
    """The verdict and what it rests on.

    verdict: "safe" | "needs_guard" | "unsafe"; criteria: every `Criterion`, in a fixed
    order; accepted: what the task accepted and whether it was needed, in words;
    warning_seconds, critical_seconds [s]: time of the executed trajectory at warning or
    worse, and at critical; guard_acted: the guarded controller damped or scaled its
    command while critical.
    """

    verdict: str
    criteria: tuple[Criterion, ...]
    accepted: tuple[str, ...] = field(default_factory=tuple)
    warning_seconds: float = 0.0
    critical_seconds: float = 0.0
    guard_acted: bool = False

    @property
    def failing(self) -> tuple[Criterion, ...]:
        """The criteria that do not hold."""
        return tuple(c for c in self.criteria if not c.ok)

    def criterion(self, name: str) -> Criterion:
        """Return the criterion called `name`."""
        for c in self.criteria:
            if c.name == name:
                return c
        raise KeyError(name)


def exposure(traj: Trajectory, thresholds: Thresholds) -> tuple[np.ndarray, float, float]:
    """Return (states (M,), warning_seconds, critical_seconds) of a tracked trajectory.

    Each sample stands for one servo period; warning seconds count warning or worse.
    """
    states = np.asarray(state(traj, thresholds))
    dt = float(traj.t[1] - traj.t[0]) if len(traj.t) > 1 else 0.0
    return states, float((states >= WARNING).sum() * dt), float((states >= CRITICAL).sum() * dt)


def path_deviation(robot, traj: Trajectory, task_poses: np.ndarray) -> float:
    """Return the largest distance [m] of the executed tool path from the task's path.

    Sample k of the trajectory is compared with pose k of the task's path (its last pose
    once the path's time is over), so a replanned detour and tracking lag both count.
    """
    if not np.isfinite(traj.q).all():
        return math.inf
    k = np.minimum(np.arange(len(traj.t)), len(task_poses) - 1)
    p = robot.fk(traj.q)[:, :3, 3]
    return float(np.linalg.norm(p - task_poses[k, :3, 3], axis=1).max())


def judge(
    robot,
    traj: Trajectory,
    task_poses: np.ndarray,
    *,
    thresholds: Thresholds,
    tolerances: Tolerances | None = None,
    accept: Accept | None = None,
    findings=(),
) -> Judgement:
    """Return the verdict on an executed trajectory, with every criterion it rests on.

    Args:
        robot: the arm; traj: the joint trajectory that would be executed.
        task_poses (N, 4, 4): the task's own path (before any replanning).
        thresholds: where the critical zone starts; tolerances, accept: the task's
            (defaults: `Tolerances()`, `Accept()`).
        findings: the model's `Robot.check` findings.

    Returns:
        A `Judgement`: verdict "safe" | "needs_guard" | "unsafe" (see the module doc).
    """
    tol = tolerances or Tolerances()
    acc = accept or Accept()
    states, warn_s, crit_s = exposure(traj, thresholds)
    dev = path_deviation(robot, traj, task_poses)
    finite = bool(np.isfinite(traj.q).all() and np.isfinite(traj.qd).all())
    ratio = traj.peak_speed_ratio if finite else math.inf
    pos = traj.peak_pos_error if finite else math.inf
    rot = traj.peak_rot_error if finite else math.inf
    blocking = [f for f in findings if getattr(f, "blocking", True)]
    notes = [f for f in findings if not getattr(f, "blocking", True)]
    n_find = len(blocking)

    def le(a, b):
        return bool(a <= b)  # NaN and inf fail

    c = [
        Criterion(
            "peak_speed_ratio",
            ratio,
            1.0,
            le(ratio, 1.0),
            "-",
            f"peak joint speed {ratio:.3g}× the limit (limit 1)",
        ),
        Criterion(
            "joint_limits",
            traj.limit_violations,
            0,
            traj.limit_violations == 0,
            "samples",
            f"{traj.limit_violations} samples outside the joint position limits",
        ),
        Criterion(
            "completed",
            bool(traj.completed and finite),
            True,
            bool(traj.completed and finite),
            "-",
            "the path is completed"
            if traj.completed and finite
            else f"the path is not completed: {traj.reason}",
        ),
        Criterion(
            "position_error",
            pos,
            tol.max_pos_error,
            le(pos, tol.max_pos_error),
            "m",
            f"peak position tracking error {pos * 1e3:.3g} mm (limit {tol.max_pos_error * 1e3:.3g} mm)",
        ),
        Criterion(
            "rotation_error",
            rot,
            tol.max_rot_error,
            le(rot, tol.max_rot_error),
            "rad",
            f"peak rotation tracking error {math.degrees(rot):.3g}° (limit {math.degrees(tol.max_rot_error):.3g}°)",
        ),
        Criterion(
            "path_deviation",
            dev,
            tol.max_deviation,
            le(dev, tol.max_deviation),
            "m",
            f"the executed tool path strays up to {dev * 1e3:.3g} mm from the task's path "
            f"(limit {tol.max_deviation * 1e3:.3g} mm)",
        ),
        Criterion(
            "critical_seconds",
            crit_s,
            acc.critical_seconds,
            le(crit_s, acc.critical_seconds),
            "s",
            f"{crit_s:.3g} s in the critical zone (P ≥ {thresholds.p_critical:g} or "
            f"σ_min ≤ {thresholds.sigma_critical:g}; accepted {acc.critical_seconds:g} s)",
        ),
        Criterion(
            "model_findings",
            n_find,
            0,
            n_find == 0 or acc.findings,
            "findings",
            (
                f"{n_find} model findings"
                + (" (accepted by the task)" if n_find and acc.findings else "")
            )
            + ("" if not n_find else ": " + "; ".join(str(f) for f in blocking))
            + (
                ""
                if not notes
                else f" (and {len(notes)} notes: " + "; ".join(str(f) for f in notes) + ")"
            ),
        ),
    ]
    accepted = []
    if acc.critical_seconds > 0:
        accepted.append(
            f"up to {acc.critical_seconds:g} s in the critical zone (used {crit_s:.3g} s)"
        )
    if acc.findings:
        accepted.append(f"the model's findings ({n_find})")
    critical = states >= CRITICAL
    guard_acted = bool(
        traj.controller == "guarded"
        and ((traj.damping[critical] > 0) | (traj.speed_scale[critical] < 1)).any()
    )
    by_name = {x.name: x for x in c}
    if all(x.ok for x in c):
        verdict = "safe"
    elif (
        all(by_name[n].ok for n in MOTION)
        and by_name["model_findings"].ok
        and not by_name["critical_seconds"].ok
        and guard_acted
    ):
        verdict = "needs_guard"
    else:
        verdict = "unsafe"
    return Judgement(verdict, tuple(c), tuple(accepted), warn_s, crit_s, guard_acted)
