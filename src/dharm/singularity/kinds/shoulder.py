"""The wrist centre over the first axis: a shoulder singularity."""

from __future__ import annotations

import numpy as np

from dharm.singularity.kinds.base import Reading, Scene

#: Distances below this share of the reach count as zero.
_TOL = 1e-6


class Shoulder:
    """The wrist centre on the J1 axis, or in the plane of the J1 and J2 axes when they
    meet (an arm whose shoulder offset keeps the centre off the axis)."""

    name = "shoulder"

    def read(self, scene: Scene, left: tuple[int, ...]) -> Reading | None:
        W = scene.wrist
        if W is None:
            return None
        o1, z1, o2, z2 = scene.O[0], scene.Z[0], scene.O[1], scene.Z[1]
        tol = _TOL * scene.reach
        names = scene.robot.joint_names
        if np.linalg.norm(np.cross(W - o1, z1)) < tol:
            return Reading("shoulder", f"wrist centre on the {names[0]} axis", left)
        normal = np.cross(z1, z2)
        size = np.linalg.norm(normal)
        if size < 1e-9 or abs((o2 - o1) @ normal) / size > tol:
            return None
        if abs((W - o1) @ normal) / size < tol:
            return Reading(
                "shoulder", f"wrist centre in the plane of the {names[0]} and {names[1]} axes", left
            )
        return None
