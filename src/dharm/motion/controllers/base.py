"""The one interface of a tracking controller (`Controller`), as mink's `Task` and `Limit`.

A controller turns the task twist of every servo cycle into joint velocities. Each
concrete controller is one file in this folder with one `run` that calls its compiled
loop (`dharm.kernels.control`), and one line in the table of `__init__.py`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from dharm.motion.controllers.options import TrackOptions
from dharm.motion.path import Path

__all__ = ["Controller", "run_loop"]


class Controller(ABC):
    """A resolved-rate tracking controller.

    Class attributes: `name` (the value users pass as ``controller=``), `enforces_limits`
    (True: the joint speed and position limits hold by construction; False: they are
    only recorded, see `Trajectory.speed_violations`), `summary` (one line, in words).
    """

    name: ClassVar[str]
    enforces_limits: ClassVar[bool] = False
    summary: ClassVar[str] = ""

    @abstractmethod
    def run(
        self, robot, path: Path, q0: np.ndarray, options: TrackOptions, pairs, out
    ) -> tuple[int, int]:
        """Track `path` from q0 (n,) [rad, m], writing one row per servo cycle into out.

        Args:
            robot: the `dharm.Robot`.
            path: the `dharm.motion.Path` (poses, twists, dt).
            q0: the checked start (n,) [rad, m].
            options: the checked `TrackOptions`.
            pairs: the watched joint pairs (m, 2) int64, 0-based.
            out: (M, 2n + TRACK_FIGURES) rows [q | q̇ | figures] (`dharm.kernels.control`).

        Returns:
            (rows written, status: COMPLETED, OVERRUN or NON_FINITE).
        """

    def __repr__(self) -> str:
        return f"<controller {self.name!r}: {self.summary}>"


def run_loop(kernel, robot, path: Path, q0: np.ndarray, pairs, *rest) -> tuple[int, int]:
    """Call a compiled tracking loop with the chain, path and start every loop takes first.

    `rest` are the loop's own arguments (its options record, weights, limits, out).
    Returns (rows written, status).
    """
    M, status = kernel(
        robot.F,
        robot.joint_codes,
        pairs,
        np.ascontiguousarray(path.poses),
        np.ascontiguousarray(path.twists),
        float(path.dt),
        q0,
        *rest,
    )
    return int(M), int(status)
