"""One joint in the middle of the arm that stretches or folds it: an elbow singularity."""

from __future__ import annotations

import numpy as np

from dharm.singularity.kinds.base import Reading, Scene
from dharm.singularity.kinds.geometry import wrist_centre


def shoulder_point(scene: Scene) -> np.ndarray:
    """The point of the first axis nearest the second (its origin when they are parallel) [m]."""
    o1, z1, o2, z2 = scene.O[0], scene.Z[0], scene.O[1], scene.Z[1]
    b = z1 @ z2
    den = 1.0 - b * b
    if den < 1e-12:
        return o1
    w = o1 - o2
    t1 = (b * (z2 @ w) - (z1 @ w)) / den
    return o1 + t1 * z1


def stretch(scene: Scene, m: int) -> str:
    """ "stretched" or "folded": the wrist centre farther from or nearer to the shoulder
    than with joint m turned half a turn; "" when the arm has no wrist centre or joint m
    does not change that distance."""
    if scene.wrist is None or scene.robot.joint_types[m] != "revolute":
        return ""
    q = scene.q.copy()
    q[m] += np.pi
    frames = scene.robot.joint_frames(q)
    other = wrist_centre(frames[:, :3, 3], frames[:, :3, 2])
    if other is None:
        return ""
    s = shoulder_point(scene)
    here, there = np.linalg.norm(scene.wrist - s), np.linalg.norm(other - s)
    if abs(here - there) <= 1e-6 * scene.reach:
        return ""  # joint m turns the wrist centre about the shoulder: not an elbow
    return "stretched" if here > there else "folded"


class Elbow:
    """A single joint between the shoulder and the wrist whose value alone is singular."""

    name = "elbow"

    def read(self, scene: Scene, left: tuple[int, ...]) -> Reading | None:
        if len(left) != 1 or not 0 < left[0] < scene.wrist_from:
            return None
        m = left[0]
        how = stretch(scene, m)
        if not how:
            return None
        return Reading("elbow", f"{scene.value(m)} ({how})", (m,))
