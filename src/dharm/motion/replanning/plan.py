"""`replan`: try the strategies on a path that failed its screen and keep the best plan.

Each candidate is screened again; the best one is kept, with the strategy that made it
and how far its tool path deviates from the original (`ReplanResult`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.motion.path import Path
from dharm.motion.replanning.base import Candidate, Problem
from dharm.motion.replanning.table import STRATEGIES
from dharm.motion.screening import ScreenReport, screen
from dharm.singularity.thresholds import Thresholds

__all__ = ["ON_PATH", "ReplanResult", "rank", "replan"]

#: A candidate whose tool stays this close to the original path [m] keeps the path.
ON_PATH = 1e-6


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

    def summary(self) -> dict:
        """Return the outcome as plain Python values (the "replan" part of a check's report).

        Keys: strategy, message, deviation_m [m], screen (the kept plan's
        `ScreenReport.summary`) and candidates (each `Candidate.summary`).
        """
        return {
            "strategy": self.strategy,
            "message": self.message,
            "deviation_m": self.deviation,
            "screen": self.report.summary(),
            "candidates": [c.summary() for c in self.candidates],
        }


def _original_kept(path: Path, original: ScreenReport, candidates, message: str) -> ReplanResult:
    # The outcome that keeps the original plan: strategy "none", no deviation.
    return ReplanResult(
        "none", path, original.q, original, 0.0, original, tuple(candidates), message
    )


def rank(report: ScreenReport) -> tuple:
    """Return a sort key of a screen: smaller is better (safe first, then fewer bad
    samples, then the worst figures)."""
    s = report.summary()
    return (
        not report.safe,
        s["states"]["unreachable"],
        s["states"]["critical"],
        round(s["peak_parallel_index"], 6),
        -s["min_sigma_min"],
        s["peak_speed_ratio"],
    )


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
    if not isinstance(strategy, str) or strategy not in ("auto", *STRATEGIES):
        raise InputError(
            f"strategy: expected 'auto' or one of {list(STRATEGIES)}, got {strategy!r}"
        )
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
        return _original_kept(path, original, (), "the original plan passes its screen")
    problem = Problem(robot, path, q0, th, original, float(offset), float(detour))
    candidates = []
    for name in STRATEGIES if strategy == "auto" else (strategy,):
        chosen = STRATEGIES[name]
        why = chosen.unavailable(robot)
        if why and strategy != "auto":
            raise InputError(f"strategy {name!r}: {why}")
        if not why:
            candidates += chosen.propose(problem)
    best = min(candidates, key=lambda c: rank(c.report), default=None)
    if best is None or rank(best.report) >= rank(original):
        msg = "no strategy improved on the original plan"
        if robot.n > 6:
            msg += " (an alignment fixed by the tool pose, such as a stretched elbow, cannot be undone by self-motion)"
        return _original_kept(path, original, candidates, msg)
    # A changed tool path is only worth it when it passes: a failing detour moves the
    # tool off the user's path (an insertion axis, say) and still needs the guard.
    if not best.report.safe and best.deviation > ON_PATH:
        msg = (
            f"no strategy made the plan pass; the best, {best.strategy} ({best.detail}), still fails and would move "
            f"the tool {best.deviation:.3g} m off the path, so the original path is kept"
        )
        return _original_kept(path, original, candidates, msg)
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
