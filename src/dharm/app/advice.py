"""Advice for a check that is not safe: concrete changes, each confirmed where it can be.

The main one is the smallest shift of the whole path — where the workpiece is placed —
that keeps the arm out of the critical zone when replanning cannot: candidate directions
come from the escape directions (`dharm.singularity.escape`) at the worst sample of the
executed trajectory, the shift along each grows until a screen of the shifted path has
no critical or unreachable sample and no branch jump, is then narrowed by bisection, and
the winner is confirmed by a screen of the full shifted path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm.errors import DharmError
from dharm.motion.path import Path
from dharm.motion.screening import screen
from dharm.singularity.thresholds import CRITICAL, Thresholds

#: Shifts of the whole path tried along each direction [m], smallest first.
SHIFTS = (0.001, 0.002, 0.004, 0.007, 0.01, 0.015, 0.02, 0.03, 0.05, 0.075, 0.1)
#: How many of the best escape directions are tried.
DIRECTIONS = 4
#: Samples of the path screened per trial shift (the confirmation screens all).
TRIAL_SAMPLES = 600
#: Bisection steps between the last failing and the first passing shift.
BISECTIONS = 4


@dataclass(frozen=True)
class Advice:
    """One concrete change, in words and figures.

    kind: "shift" (move the whole path / workpiece), "slower", "tolerance", "model",
    "accept"; text: the advice in words; shift (3,) [m] in base axes for kind "shift"
    (else None); confirmed: a screen of the changed task passed (None: not screened);
    figures: the confirming screen's headline figures (shift_mm, peak_parallel_index,
    min_sigma_min), or None.
    """

    kind: str
    text: str
    shift: np.ndarray | None = None
    confirmed: bool | None = None
    figures: dict | None = None

    def to_dict(self) -> dict:
        """Return the advice as plain values (for JSON)."""
        return {
            "kind": self.kind,
            "text": self.text,
            "shift_m": None if self.shift is None else [float(v) for v in self.shift],
            "confirmed": self.confirmed,
            "figures": self.figures,
        }


def shifted(path: Path, shift, *, every: int = 1) -> Path:
    """Return `path` translated by `shift` (3,) [m] in base axes, keeping every k-th sample."""
    idx = np.arange(0, len(path), every)
    if idx[-1] != len(path) - 1:
        idx = np.append(idx, len(path) - 1)
    poses = path.poses[idx].copy()
    poses[:, :3, 3] += shift
    dt = path.dt * every
    return Path(t=path.t[idx], poses=poses, twists=path.twists[idx], dt=dt)


#: A start configuration moved by more than this [rad, m] onto the shifted path is another
#: IK branch, not the same arm posture: that shift does not count.
SAME_BRANCH = 0.5


def _clear(robot, path: Path, q_start, th: Thresholds, shift, every: int):
    # Screen the shifted path from the start configuration moved onto its first pose:
    # the ScreenReport when it has no critical sample and no jump, False when it has,
    # None when the shifted start is out of reach.
    p = shifted(path, shift, every=every)
    start = robot.ik(p.poses[0], q_start, restarts=0)
    if not start.success or np.abs(start.q - q_start).max() > SAME_BRANCH:
        return None
    try:
        rep = screen(robot, p, start.q, thresholds=th, max_warning_fraction=1.0)
    except DharmError:
        return None
    ok = not (rep.states >= CRITICAL).any() and not any("jumps" in r for r in rep.reasons)
    return rep if ok else False


def smallest_shift(
    robot,
    path: Path,
    q_start: np.ndarray,
    q_worst: np.ndarray,
    k_worst: int,
    th: Thresholds,
    cause: str,
) -> tuple[np.ndarray, object] | None:
    """Return the smallest found shift of the whole path that keeps it out of the critical zone.

    Args:
        robot: the arm; path: the task's path; q_start (n,) its start configuration.
        q_worst (n,), k_worst: the configuration and sample index where it is worst.
        th: the thresholds of the critical zone.
        cause: "parallel_index" or "sigma_min", the measure the escape directions improve.

    Returns:
        (shift (3,) [m] in base axes, the ScreenReport of the full shifted path), or None
        when no shift up to `SHIFTS[-1]` along the `DIRECTIONS` best escape directions works.
    """
    from dharm.singularity.escapes import escape

    try:
        esc = escape(robot, path.poses[k_worst], q_worst, 0.005, measure=cause)
    except DharmError:
        return None
    # values: P (lower is better) or σ_min (higher is better); unreached directions last.
    v = np.asarray(esc.values)
    key = np.where(np.isnan(v), np.inf, v if cause == "parallel_index" else -v)
    order = np.argsort(key)
    order = order[np.isfinite(key[order])]
    dirs = esc.directions[order[:DIRECTIONS]]
    every = max(1, len(path) // TRIAL_SAMPLES)
    best = None
    for d in dirs:
        lo = 0.0
        for s in SHIFTS:
            if best is not None and s >= best[0]:
                break
            if _clear(robot, path, q_start, th, s * d, every):
                hi = s
                for _ in range(BISECTIONS):
                    mid = 0.5 * (lo + hi)
                    if _clear(robot, path, q_start, th, mid * d, every):
                        hi = mid
                    else:
                        lo = mid
                best = (hi, d)
                break
            lo = s
    if best is None:
        return None
    # Confirm on every sample, growing the shift a little if the thinned screen missed one.
    for grow in (1.0, 1.1, 1.25, 1.5):
        rep = _clear(robot, path, q_start, th, best[0] * grow * best[1], 1)
        if rep:
            return best[0] * grow * best[1], rep
    return None


def direction_words(robot, q: np.ndarray, d: np.ndarray) -> str:
    """Return a direction (3,) in words: towards/away from the shoulder, up/down, or axes."""
    F = robot.joint_frames(q)
    p_tool = robot.fk(q)[:3, 3]
    shoulder = F[1, :3, 3] if robot.n > 1 else F[0, :3, 3]
    to_sh = shoulder - p_tool
    to_sh = to_sh / max(np.linalg.norm(to_sh), 1e-12)
    c = float(d @ to_sh)
    axes = f"[{d[0]:+.2f}, {d[1]:+.2f}, {d[2]:+.2f}] in base axes"
    if c >= 0.7:
        return f"towards the shoulder ({axes})"
    if c <= -0.7:
        return f"away from the shoulder ({axes})"
    if abs(d[2]) >= 0.8:
        return f"{'up' if d[2] > 0 else 'down'} ({axes})"
    return f"along {axes}"


def advise(
    task, judgement, trajectory, screen_report, replan_result, baseline=None
) -> tuple[Advice, ...]:
    """Return concrete changes that would make `task` pass, for its failing criteria.

    Args:
        task: the `Task`; judgement: its `Judgement`; trajectory: the executed
        `Trajectory`; screen_report: the original plan's `ScreenReport`; replan_result:
        the `ReplanResult` or None; baseline: the plain pseudo-inverse's `Trajectory` on
        the original plan, or None.

    Returns:
        The advice, most useful first (empty for a safe verdict).
    """
    out: list[Advice] = []
    if judgement.verdict == "safe":
        return ()
    robot, th = task.robot, Thresholds(**task.thresholds)
    failing = {c.name: c for c in judgement.failing}
    if "critical_seconds" in failing:
        out.append(_shift_advice(task, th, trajectory, screen_report))
        out.append(
            Advice(
                "accept",
                f"or accept the exposure: `accept: {{critical_seconds: {math.ceil(judgement.critical_seconds * 100) / 100:g}}}` "
                "in the task file, and run the guard on the controller",
            )
        )
    if "peak_speed_ratio" in failing and math.isfinite(failing["peak_speed_ratio"].value):
        k = failing["peak_speed_ratio"].value
        out.append(
            Advice(
                "slower",
                f"slow the path down: it needs {k:.3g}× the joint speed limits; make its "
                f"segments at least {math.ceil(k * 100) / 100:g}× longer (lower speed:)",
            )
        )
    replanned = replan_result is not None and replan_result.strategy != "none"
    if "path_deviation" in failing and replanned:
        c = failing["path_deviation"]
        strategy = replan_result.strategy
        out.append(
            Advice(
                "tolerance",
                f"the executed path strays {c.value * 1e3:.3g} mm from yours (replanning: {strategy}); "
                f"allow it with {_length_setting('max_deviation', c.value * 1.05)} if the clearance permits, "
                "or set `strategy: none`",
            )
        )
    if "model_findings" in failing:
        out.append(
            Advice(
                "model",
                "fix the model before trusting any check of it: "
                + "; ".join(str(f) for f in robot.check() if getattr(f, "blocking", True))
                + " (or `accept: {findings: true}` if they are intended)",
            )
        )
    if "position_error" in failing and "critical_seconds" not in failing:
        c = failing["position_error"]
        out.append(
            Advice(
                "tolerance",
                f"the tracker lags {c.value * 1e3:.3g} mm behind the path: slow the path down "
                f"or allow {_length_setting('max_pos_error', c.value * 1.05)}",
            )
        )
    out.append(_controller_advice(task, judgement, failing, baseline))
    return tuple(a for a in out if a is not None)


def _length_setting(key: str, value: float) -> str:
    # A task file reads lengths in its declared unit: give the line for both.
    return f"`{key}: {value * 1e3:.3g}` in a task file in mm (`{key}: {value:.3g}` in m)"


def _controller_advice(task, judgement, failing, baseline) -> Advice | None:
    # The guarded controller trades accuracy for bounded speeds near a singularity; where
    # the plain pseudo-inverse already holds every speed and error limit, that trade is
    # what fails the check, and saying so is the concrete change.
    if baseline is None or task.controller == "pinv":
        return None
    if not ({"position_error", "rotation_error"} & set(failing)):
        return None
    pos = judgement.criterion("position_error").limit
    rot = judgement.criterion("rotation_error").limit
    holds = (
        baseline.completed
        and baseline.peak_speed_ratio <= 1.0
        and baseline.peak_pos_error <= pos
        and baseline.peak_rot_error <= rot
    )
    if not holds:
        return None
    return Advice(
        "controller",
        f"the plain pseudo-inverse tracks this path within every speed and error limit "
        f"(peak {baseline.peak_speed_ratio:.3g}× the joint speed limits, "
        f"{baseline.peak_pos_error * 1e3:.3g} mm), while the {task.controller} controller's "
        "damping costs the accuracy that fails here: set `controller: pinv` and keep the "
        "guard (dharm.Guard) on the robot as the safety net",
    )


def _shift_advice(task, th, trajectory, screen_report) -> Advice:
    robot = task.robot
    # The worst sample: the executed trajectory's, on the task's own path.
    N = len(task.path)
    P = np.asarray(trajectory.parallel_index[:N])
    smin = np.asarray(trajectory.sigma_min[:N])
    if P.max() >= th.p_critical:
        k, cause, figure = int(np.argmax(P)), "parallel_index", f"P ≤ {th.p_critical:g}"
    else:
        k, cause, figure = int(np.argmin(smin)), "sigma_min", f"σ_min ≥ {th.sigma_critical:g}"
    q_worst = screen_report.q[k] if screen_report.states[k] < 3 else trajectory.q[k]
    found = smallest_shift(robot, task.path, task.q_start, q_worst, k, th, cause)
    if found is None:
        return Advice(
            "shift",
            f"no shift of the whole path up to {SHIFTS[-1] * 1e3:g} mm keeps the arm out of the critical "
            "zone: change the tool orientation along the path, the start configuration (another "
            "IK branch), or the arm's placement",
            confirmed=False,
        )
    shift, rep = found
    dist = float(np.linalg.norm(shift))
    s = rep.summary()
    words = direction_words(robot, q_worst, shift / dist)
    return Advice(
        "shift",
        f"moving the workpiece (the whole path) {dist * 1e3:.3g} mm {words} keeps {figure} "
        f"along the path (screened: peak P {s['peak_parallel_index']:.4f}, smallest σ_min "
        f"{s['min_sigma_min']:.4g}, no critical sample)",
        shift=shift,
        confirmed=True,
        figures={
            "shift_mm": dist * 1e3,
            "peak_parallel_index": s["peak_parallel_index"],
            "min_sigma_min": s["min_sigma_min"],
        },
    )
