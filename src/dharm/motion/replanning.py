"""Replanning a path that failed its screen: null-space self-motion, small offset, detour.

Each candidate is screened again; the best one is kept, with the strategy that made it
and how far its tool path deviates from the original.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.motion.path import Path
from dharm.motion.screening import ScreenReport, screen, screen_joints
from dharm.se3 import pose_error
from dharm.singularity.thresholds import Thresholds

STRATEGIES = ("nullspace", "offset", "detour")
#: A candidate whose tool stays this close to the original path [m] keeps the path.
ON_PATH = 1e-6


@dataclass(frozen=True)
class Candidate:
    """One replanning attempt: its strategy, screen and deviation from the old path [m]."""

    __repr__ = short_repr

    strategy: str
    detail: str
    path: Path
    report: ScreenReport
    deviation: float


@dataclass(frozen=True)
class ReplanResult:
    """The outcome of `replan`.

    strategy: the winner ("none" when nothing beat the original); path, q, report: the
    kept plan and its screen; deviation [m]: largest tool-position distance from the
    original path; original: the first screen; candidates: every attempt; message:
    what happened, in words.
    """

    __repr__ = short_repr

    strategy: str
    path: Path
    q: np.ndarray
    report: ScreenReport
    deviation: float
    original: ScreenReport
    candidates: tuple[Candidate, ...]
    message: str

    @property
    def improved(self) -> bool:
        """True when the kept plan is better than the original."""
        return self.strategy != "none"


def _rank(report: ScreenReport) -> tuple:
    # Smaller is better: safe plans first, then fewer bad samples, then the worst figures.
    s = report.summary()
    return (
        not report.safe,
        s["states"]["unreachable"],
        s["states"]["critical"],
        round(s["peak_parallel_index"], 6),
        -s["min_sigma_min"],
        s["peak_speed_ratio"],
    )


def path_from_poses(t, poses, dt) -> Path:
    """Return a Path through sampled poses, twists by central differences."""
    v = np.gradient(poses[:, :3, 3], t, axis=0)
    dR = np.gradient(poses[:, :3, :3], t, axis=0)
    W = dR @ np.swapaxes(poses[:, :3, :3], 1, 2)
    w = 0.5 * np.stack(
        [W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], axis=1
    )
    return Path(t=t, poses=poses, twists=np.hstack([v, w]), dt=dt)


def _deviation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1).max())


def replan(
    robot,
    path: Path,
    q0,
    *,
    strategy: str = "auto",
    thresholds: Thresholds | None = None,
    offset: float = 0.0005,
    detour: float = 0.005,
    report: ScreenReport | None = None,
) -> ReplanResult:
    """Return a better plan for `path` from q0 when its screen fails.

    `strategy`: "auto" (every strategy that applies: null space on redundant arms, a
    path offset of `offset` [m] along the tool z axis (either sign), a detour of
    `detour` [m] along the escape direction at the worst sample), or one of them.
    """
    if strategy not in ("auto", *STRATEGIES):
        raise InputError(f"strategy: expected 'auto' or one of {STRATEGIES}, got {strategy!r}")
    for name, v in (("offset", offset), ("detour", detour)):
        if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
            raise InputError(f"{name}: expected a positive distance [m], got {v!r}")
    th = thresholds or Thresholds()
    q0 = robot.check_start(q0)
    if not isinstance(path, Path):
        raise InputError(f"path: expected a dharm.motion.Path, got {type(path).__name__}")
    if report is not None and (
        report.q.shape != (len(path), robot.n) or not np.array_equal(report.t, path.t)
    ):
        raise InputError(
            f"report: expected the screen of this path on {robot.name} ({len(path)} samples, {robot.n} joints), "
            f"got one of {report.q.shape}"
        )
    original = report if report is not None else screen(robot, path, q0, thresholds=th)
    if original.safe and strategy == "auto":
        return ReplanResult(
            "none",
            path,
            original.q,
            original,
            0.0,
            original,
            (),
            "the original plan passes its screen",
        )
    wanted = STRATEGIES if strategy == "auto" else (strategy,)
    candidates = []
    if "nullspace" in wanted:
        if robot.n > 6:
            candidates.append(_nullspace(robot, path, q0, th))
        elif strategy == "nullspace":
            raise InputError(
                f"strategy 'nullspace': {robot.name} has {robot.n} joints, no self-motion"
            )
    if "offset" in wanted:
        candidates += _offsets(robot, path, q0, th, offset)
    if "detour" in wanted:
        c = _detour(robot, path, q0, th, original, detour)
        if c is not None:
            candidates.append(c)
    best = min(candidates, key=lambda c: _rank(c.report), default=None)
    if best is None or _rank(best.report) >= _rank(original):
        msg = "no strategy improved on the original plan"
        if robot.n > 6:
            msg += " (an alignment fixed by the tool pose, such as a stretched elbow, cannot be undone by self-motion)"
        return ReplanResult(
            "none", path, original.q, original, 0.0, original, tuple(candidates), msg
        )
    # A changed tool path is only worth it when it passes: a failing detour moves the
    # tool off the user's path (an insertion axis, say) and still needs the guard.
    if not best.report.safe and best.deviation > ON_PATH:
        msg = (
            f"no strategy made the plan pass; the best, {best.strategy} ({best.detail}), still fails and would move "
            f"the tool {best.deviation:.3g} m off the path, so the original path is kept"
        )
        return ReplanResult(
            "none", path, original.q, original, 0.0, original, tuple(candidates), msg
        )
    verdict = "passes" if best.report.safe else "improves on, but still fails,"
    msg = f"{best.strategy} ({best.detail}) {verdict} the screen; tool deviation {best.deviation:.3g} m"
    return ReplanResult(
        best.strategy,
        best.path,
        best.report.q,
        best.report,
        best.deviation,
        original,
        tuple(candidates),
        msg,
    )


def _nullspace(robot, path, q0, th) -> Candidate:
    from dharm.kernels.nullspace import GRADIENT_GAIN, P_ON, SPEED_SHARE, nullspace_path
    from dharm.singularity.measures import watched_pairs

    q0 = robot.check_q(q0, name="q0")
    pairs = watched_pairs(robot)
    step_max = SPEED_SHARE * robot.qd_max * path.dt  # the tracker's self-motion budget
    Q, st = nullspace_path(
        robot.F,
        robot.joint_codes,
        np.ascontiguousarray(path.poses),
        q0,
        robot.qlim,
        step_max,
        pairs,
        P_ON,
        1.0,
        0.0,
        GRADIENT_GAIN,
        1e-10,
    )
    dp, dr = pose_error(robot.fk(Q), path.poses)
    reached = (dp <= 1e-6) & (dr <= 1e-6)
    report = screen_joints(robot, path.t, Q, reached=reached, thresholds=th)
    return Candidate(
        "nullspace", "self-motion away from the watched alignments", path, report, float(dp.max())
    )


def _shifted(path, shift_tool) -> Path:
    poses = path.poses.copy()
    poses[:, :3, 3] += poses[:, :3, :3] @ shift_tool
    return Path(t=path.t, poses=poses, twists=path.twists, dt=path.dt)


def _offsets(robot, path, q0, th, offset) -> list[Candidate]:
    out = []
    for sign in (1.0, -1.0):
        p = _shifted(path, np.array([0.0, 0.0, sign * offset]))
        # The shifted path starts a little off the arm's tool: screen it from there.
        start = robot.ik(p.poses[0], q0, restarts=0)
        if not start.success:
            continue
        rep = screen(robot, p, start.q, thresholds=th)
        out.append(
            Candidate(
                "offset",
                f"{sign * offset * 1e3:+.2g} mm along the tool z axis",
                p,
                rep,
                _deviation(p.poses, path.poses),
            )
        )
    return out


def _detour(robot, path, q0, th, original, margin) -> Candidate | None:
    from dharm.singularity.escapes import escape

    risky = np.flatnonzero(original.states >= 1)
    if risky.size == 0:
        return None
    P = np.asarray(original.measures.parallel_index)
    worst = int(risky[np.argmax(P[risky])])
    try:
        esc = escape(robot, path.poses[worst], original.q[worst], margin)
    except InputError:
        return None
    # A smooth bump over the risky stretch (and as long again on either side), zero at its ends.
    half = max(risky[-1] - risky[0], 1)
    a, b = max(0, risky[0] - half), min(len(path) - 1, risky[-1] + half)
    k = np.arange(len(path))
    bump = np.where(
        (k >= a) & (k <= b), 0.5 * (1 - np.cos(2 * np.pi * (k - a) / max(b - a, 1))), 0.0
    )
    poses = path.poses.copy()
    poses[:, :3, 3] += margin * bump[:, None] * esc.direction
    p = path_from_poses(path.t, poses, path.dt)
    rep = screen(robot, p, q0, thresholds=th)
    return Candidate(
        "detour",
        f"{margin * 1e3:.3g} mm towards {np.round(esc.direction, 3).tolist()}",
        p,
        rep,
        _deviation(poses, path.poses),
    )
