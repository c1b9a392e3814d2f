"""Stepping back from a singularity (seed 000 §3.3): retreat the tool, bend the elbow.

The tool retreats a short distance along its own −x axis and the elbow bends a few
degrees further towards folded; the other joints put the tool at the retreated
position through the one Levenberg–Marquardt descent (`dharm.kernels.lm`) with the elbow
held by its joint mask. When that solve cannot hold the tool's position, the fallback
moves one joint — the elbow — alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm.errors import InputError

__all__ = ["STEP_BACK", "STEP_BACK_TOL", "StepBack", "elbow_index", "plan_step_back"]

#: Default step-back: (retreat along the tool's −x [m], elbow bend [rad]).
STEP_BACK = (0.002, math.radians(5.0))
#: The retreat solve must put the tool within this of the retreated position [m], else
#: the single-joint fallback (the elbow alone) is used.
STEP_BACK_TOL = 1e-6
# LM iterations per pass of the retreat solve.
_ITERATIONS = 100
# Position weight of the retreat solve [1/m]: 1 mm of position error costs like 1 rad.
_POSITION_WEIGHT = 1000.0


class _Auto:
    # Stands for "pick the elbow from the arm's layout" (a joint could be named anything).
    __slots__ = ()

    def __repr__(self) -> str:
        return "AUTO"


#: The default elbow: J4 on arms with 7 or more joints, else J3 (see `elbow_index`).
AUTO = _Auto()


@dataclass(frozen=True)
class StepBack:
    """A planned step-back: joint target q (n,) [rad, m] and how it was found.

    method: "retreat" (the tool backed off along its −x axis with the elbow bent, solved
    with the elbow held) or "elbow only" (that solve could not hold the tool's position:
    the single-joint fallback bends the elbow alone) or "none" (no elbow to bend and no
    retreat found: q unchanged); pos_error: the retreat solve's distance from the
    retreated position [m]; reason: why the fallback was taken (empty otherwise).
    """

    q: np.ndarray
    method: str
    pos_error: float
    reason: str


def elbow_index(robot, elbow=AUTO) -> int | None:
    """Return the 0-based index of the joint a step-back bends, or None for no bend.

    AUTO: J4 on arms with 7 or more joints, else J3 (when revolute); a name picks one.
    """
    if elbow is None:
        return None
    if elbow is AUTO:
        i = 3 if robot.n >= 7 else 2
        if robot.n <= i or robot.joint_types[i] != "revolute":
            return None
        return i
    i = robot.joint_index(elbow)
    if robot.joint_types[i] != "revolute":
        raise InputError(
            f"elbow: expected a revolute joint to bend, got {elbow!r} ({robot.joint_types[i]})"
        )
    return i


def plan_step_back(robot, q: np.ndarray, *, distance: float, angle: float, elbow) -> StepBack:
    """Plan a step-back from q (n,) [rad, m]: distance [m] along the tool's −x, the elbow
    (index or None) bent by angle [rad] towards folded (the direction that brings the
    tool closer to the shoulder, J2's origin). q is taken as checked and finite.

    The elbow's new value is held exactly and the remaining joints put the tool at the
    retreated position, keeping its orientation as well as they can: position weighted
    far above orientation (so a near-singular wrist is not whipped for the last fraction
    of a degree), then the position polished exactly. When that leaves the tool more than
    `STEP_BACK_TOL` from the retreated position, the elbow is bent alone. The target is
    clipped into the joint limits.
    """
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    T0 = robot.fk(q)
    goal = T0.copy()
    goal[:3, 3] = T0[:3, 3] - distance * T0[:3, 0]
    bent = np.clip(q, lo, hi)
    held = np.zeros(robot.n, dtype=bool)
    if elbow is not None and angle > 0:
        sign = _fold_sign(robot, q, elbow, angle)
        bent[elbow] = np.clip(q[elbow] + sign * angle, lo[elbow], hi[elbow])
        held[elbow] = True
    weights = np.array([_POSITION_WEIGHT**2] * 3 + [1.0] * 3)
    x = _masked_lm(robot, goal, bent, held, weights)
    x = _masked_lm(robot, goal, x, held, np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))
    err = float(np.linalg.norm(robot.fk(x)[:3, 3] - goal[:3, 3]))
    if err <= STEP_BACK_TOL:
        return StepBack(np.clip(x, lo, hi), "retreat", err, "")
    why = (
        f"the retreat solve ends {err * 1e3:.3g} mm from the retreated position "
        f"(tolerance {STEP_BACK_TOL * 1e3:g} mm)"
    )
    if held.any():
        return StepBack(bent, "elbow only", err, why + ": the elbow is bent alone")
    return StepBack(np.clip(q, lo, hi), "none", err, why + " and there is no elbow to bend")


def _fold_sign(robot, q, elbow: int, angle: float) -> float:
    # +1 or −1: the elbow direction that brings the tool closer to the shoulder.
    shoulder = robot.joint_frames(q)[1, :3, 3] if robot.n > 1 else robot.F[0][:3, 3]
    trial = np.stack([q, q])
    trial[0, elbow] += angle
    trial[1, elbow] -= angle
    d = np.linalg.norm(robot.fk(trial)[:, :3, 3] - shoulder, axis=1)
    return 1.0 if d[0] <= d[1] else -1.0


def _masked_lm(robot, goal, x, held, weights) -> np.ndarray:
    # The one Levenberg–Marquardt descent (`dharm.kernels.lm`) with the held joints
    # masked: they never move, the others descend within the joint limits.
    from dharm.kernels import lm

    q, _it, _pos, _ang, _ok = lm.descend_once(
        robot.F, robot.joint_codes, goal, x, robot.qlim, weights, held, 1e-12, 1e-12,
        _ITERATIONS, True,
    )  # fmt: skip
    return q if np.isfinite(q).all() else x
