"""Each link's transform A_i of a robot, for checking a DH table or a chain by hand."""

from __future__ import annotations

import numpy as np

from dharm.dh import _rz, _translation, dh_transform
from dharm.se3 import check_finite, inverse

__all__ = ["link_transforms"]


def link_transforms(robot, q) -> np.ndarray:
    """Return each link's transform A_i (..., n, 4, 4) of `robot` at q (..., n) [rad, m].

    ``base @ A_1 @ … @ A_n @ tool == fk(q)``. For a DH robot A_i is `dh_transform` of
    row i with the joint value added; for a URDF chain it is the joint's motion followed
    by the fixed transform to the next joint.
    """
    a = robot.check_q(q)
    check_finite(a, name="q")
    codes = robot.joint_codes
    if robot.dh is not None:
        rows = robot.dh.rows
        value = a * robot.directions
        theta = rows[:, 0] + np.where(codes == 0, value, 0.0)
        d = rows[:, 1] + np.where(codes == 1, value, 0.0)
        return dh_transform(theta, d, rows[:, 2], rows[:, 3], convention=robot.dh.convention)
    zero = np.zeros_like(a)
    motion = np.where((codes == 0)[:, None, None], _rz(a), _translation(zero, zero, a))
    links = motion @ robot.F[1:]
    # Fold the chain's ends so that base · ∏A · tool is fk exactly.
    links[..., 0, :, :] = inverse(robot.base) @ robot.F[0] @ links[..., 0, :, :]
    links[..., -1, :, :] = links[..., -1, :, :] @ inverse(robot.tool)
    return links
