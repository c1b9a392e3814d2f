"""What a picture of the arm is made of: link points, joint frames and each joint's risk.

Plain numpy, shared by the matplotlib plots and the HTML report: one batch call of the
kinematics per stack of configurations, no drawing library involved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm.errors import InputError
from dharm.se3 import inverse
from dharm.singularity.measures import parallel_index
from dharm.singularity.thresholds import Thresholds

__all__ = ["RISK_COLORS", "UNWATCHED", "ArmGeometry", "arm_geometry", "joint_risk"]

#: State of a joint that no watched group contains.
UNWATCHED = -1
#: Colour per joint state: unwatched, normal, warning, critical (index = state + 1).
RISK_COLORS = ("#4c566a", "#2e9d4f", "#f0a202", "#d7263d")


@dataclass(frozen=True)
class ArmGeometry:
    """The drawable parts of an arm at one configuration (arrays (...) lead for a stack).

    points (..., n + 3, 3): the base origin, each joint's origin, the flange and the
    tool origin, in the world frame [m] — the links are the polyline through them.
    frames (..., n, 4, 4): each joint's frame, z along its axis [m].
    T_world_tool (..., 4, 4): the tool pose. risk (..., n): P of the watched groups each
    joint belongs to [-] (NaN for an unwatched joint); state (..., n): -1 unwatched,
    0 normal, 1 warning, 2 critical (P against `Thresholds`).
    """

    points: np.ndarray
    frames: np.ndarray
    T_world_tool: np.ndarray
    risk: np.ndarray
    state: np.ndarray

    @property
    def colors(self) -> np.ndarray:
        """The colour of each joint by its state (`RISK_COLORS`), (..., n) strings."""
        return np.asarray(RISK_COLORS)[self.state + 1]


def joint_risk(robot, Q, thresholds: Thresholds | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return (risk, state), each (..., n): P of each joint's watched groups and its state.

    A joint in several watched groups takes the largest P of them. Joints no group
    watches get NaN and state -1 (`UNWATCHED`).
    """
    th = Thresholds() if thresholds is None else thresholds
    Q = robot.check_q(Q)
    risk = np.full(Q.shape, np.nan)
    for group in robot.watched:
        P = np.asarray(parallel_index(robot, Q, joints=list(group)))
        for name in group:
            i = robot.joint_index(name)
            risk[..., i] = np.fmax(risk[..., i], P)
    state = np.full(Q.shape, UNWATCHED, dtype=np.int8)
    seen = np.isfinite(risk)
    state[seen] = np.where(
        risk[seen] >= th.p_critical, 2, np.where(risk[seen] >= th.p_warning, 1, 0)
    )
    return risk, state


def arm_geometry(robot, Q, thresholds: Thresholds | None = None) -> ArmGeometry:
    """Return the `ArmGeometry` of q (n,) or a stack (..., n) [rad, m].

    Raises ShapeError / InputError (from the robot's checks) for a q of the wrong shape
    or with NaN entries.
    """
    Q = robot.check_q(Q)
    if not np.isfinite(Q).all():
        raise InputError(f"q: expected finite joint values for {robot.name}, got NaN or inf")
    frames = np.asarray(robot.joint_frames(Q))
    T_tool = np.asarray(robot.fk(Q))
    T_flange = T_tool @ inverse(robot.tool)
    lead = Q.shape[:-1]
    base = np.broadcast_to(robot.base[:3, 3], lead + (1, 3))
    points = np.concatenate(
        [base, frames[..., :3, 3], T_flange[..., None, :3, 3], T_tool[..., None, :3, 3]], axis=-2
    )
    risk, state = joint_risk(robot, Q, thresholds)
    return ArmGeometry(points, frames, T_tool, risk, state)


def frame_size_for(robot) -> float:
    """A joint-frame arrow length [m] that reads well for the arm's size: 8 % of its reach."""
    return max(0.08 * robot.reach, 1e-3)
