"""What every replanning strategy shares: the question it answers and the answer's form.

A strategy is one class with a readable `name` and one method, `propose`, that turns a
`Problem` (the robot, the path, the start and the original screen) into candidate
plans, each screened again. Strategies are registered by name in one table
(`dharm.motion.replanning.STRATEGIES`); adding one is one new file and one table row.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from dharm._repr import short_repr
from dharm.motion.path import Path
from dharm.motion.screening import ScreenReport
from dharm.singularity.thresholds import Thresholds

__all__ = ["Candidate", "Problem", "Strategy", "deviation", "path_from_poses"]


@dataclass(frozen=True)
class Candidate:
    """One replanning attempt: its strategy, screen and deviation from the old path [m]."""

    __repr__ = short_repr

    strategy: str
    detail: str
    path: Path
    report: ScreenReport
    deviation: float

    def summary(self) -> dict:
        """Return the attempt as plain Python values: strategy, detail, deviation_m [m], verdict."""
        return {
            "strategy": self.strategy,
            "detail": self.detail,
            "deviation_m": self.deviation,
            "verdict": self.report.verdict,
        }


@dataclass(frozen=True)
class Problem:
    """What a strategy replans: robot, path (N samples), q0 (n,) [rad, m] checked,
    thresholds, the original screen, and the distances offset and detour [m]."""

    robot: object
    path: Path
    q0: np.ndarray
    thresholds: Thresholds
    original: ScreenReport
    offset: float
    detour: float


class Strategy:
    """Base of the replanning strategies: a `name` and `propose`.

    `unavailable(robot)` says why the strategy cannot run on a robot ("" when it can):
    asked for by name, that is an error; under "auto" the strategy is skipped.
    """

    name: ClassVar[str] = ""

    def unavailable(self, robot) -> str:
        """Return why this strategy cannot replan on `robot`, or "" when it can."""
        return ""

    def propose(self, problem: Problem) -> list[Candidate]:
        """Return the candidate plans (each with its screen) for `problem`; may be empty."""
        raise NotImplementedError


def path_from_poses(t, poses, dt) -> Path:
    """Return a Path through sampled poses (N, 4, 4) at t (N,) [s], twists by central differences."""
    v = np.gradient(poses[:, :3, 3], t, axis=0)
    dR = np.gradient(poses[:, :3, :3], t, axis=0)
    W = dR @ np.swapaxes(poses[:, :3, :3], 1, 2)
    w = 0.5 * np.stack(
        [W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], axis=1
    )
    return Path(t=t, poses=poses, twists=np.hstack([v, w]), dt=dt)


def deviation(a: np.ndarray, b: np.ndarray) -> float:
    """Return the largest tool-position distance between pose stacks a and b (N, 4, 4) [m]."""
    return float(np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1).max())
