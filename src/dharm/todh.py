"""Any canonical chain → the same arm described by a DH table (standard or modified).

The joint axes at q = 0 are lines in the base frame, oriented along each joint's positive
motion (so every joint direction of the result is +1 and the joint offsets are the rows'
θ, or d for a prismatic joint). DH frames are put on them by the textbook construction,
with these rules where the textbook leaves a choice:

- skew axes: x along their unique common normal, from the earlier axis to the later one;
- intersecting axes: x = z_earlier × z_later, through the intersection point (a = 0);
- parallel axes (within `PARALLEL_TOL` [rad]): the common normal through the previous
  frame's origin, so that the row's d is 0; collinear axes keep the previous x (a = 0);
- the first frame: on the first axis at the foot of the robot base origin, x along the
  base x axis turned square to the axis (base y when x lies along it); the rest goes
  into `base`;
- the last frame: on the last axis at the foot of the flange origin, x along the
  flange's x turned square to the axis (its y when x lies along it); the rest goes
  into `tool`.

Axes a little off parallel have a common normal far away: a DH table would then carry
lengths of kilometres and lose the round trip to rounding. Such a pair is refused with a
`ModelError` naming it (the known weakness of DH for nearly parallel axes).

`rebuild` gives a DH robot another table, joint directions, base or tool, and keeps the
rest of the model (calibration, bring-up, a task's extra tool).
"""

from __future__ import annotations

import numpy as np

from dharm.dh import Convention
from dharm.errors import ModelError
from dharm.robot import Robot
from dharm.se3 import inverse

#: Axes closer than this to parallel [rad] are treated as parallel.
PARALLEL_TOL = 1e-9
#: A common normal whose feet lie farther than this many reaches away is refused.
FAR = 100.0


def _unit(v):
    return v / np.linalg.norm(v)


def _square(v, z, fallback):
    # v turned square to z; the fallback axis when v lies along z.
    w = v - (v @ z) * z
    if np.linalg.norm(w) < 1e-6:
        w = fallback - (fallback @ z) * z
    return _unit(w)


def _foot(p, u, point):
    return p + ((point - p) @ u) * u


def _normal(p, u, p2, w, anchor, x_prev, names, scale):
    """Return (foot on the first line, foot on the second, x) of the two lines' common normal.

    `anchor` is the point on line 1 used when the lines are parallel.
    """
    c = np.cross(u, w)
    s = np.linalg.norm(c)
    if s < PARALLEL_TOL:
        foot1 = _foot(p, u, anchor)
        foot2 = _foot(p2, w, foot1)
        v = foot2 - foot1
        dist = np.linalg.norm(v)
        x = v / dist if dist > 1e-12 * scale else x_prev
        return foot1, foot2, x
    # Closest points p + t u and p2 + t2 w.
    r = p2 - p
    b = u @ w
    t = (r @ u - b * (r @ w)) / (1 - b * b)
    t2 = (b * (r @ u) - r @ w) / (1 - b * b)
    foot1, foot2 = p + t * u, p2 + t2 * w
    far = max(np.linalg.norm(foot1 - p), np.linalg.norm(foot2 - p2))
    if far > FAR * scale:
        raise ModelError(
            f"to_dh: joints {names[0]}–{names[1]}: the axes are {np.arcsin(min(s, 1.0)):.3g} rad "
            f"from parallel, so their common normal lies {far:.3g} m away; a DH table would carry "
            "that length and lose the round trip (square the axes, or keep the URDF chain)"
        )
    # The normal of two non-parallel lines is along u × w exactly; the feet only give its sign
    # (rounding would tilt foot2 - foot1 when the lines nearly intersect).
    x = c / s
    if (foot2 - foot1) @ x < 0:
        x = -x
    return foot1, foot2, x


def _frame(x, z, origin):
    x = _unit(x - (x @ z) * z)
    T = np.eye(4)
    T[:3, 0], T[:3, 2] = x, z
    T[:3, 1] = np.cross(z, x)
    T[:3, 3] = origin
    return T


def _rows(frames, convention) -> np.ndarray:
    rows = []
    for D_prev, D_next in zip(frames[:-1], frames[1:], strict=True):
        T = inverse(D_prev) @ D_next
        R, t = T[:3, :3], T[:3, 3]
        if convention is Convention.STANDARD:  # Rz(θ) Tz(d) Tx(a) Rx(α)
            theta = np.arctan2(R[1, 0], R[0, 0])
            alpha = np.arctan2(R[2, 1], R[2, 2])
            a = np.cos(theta) * t[0] + np.sin(theta) * t[1]
            d = t[2]
        else:  # Rx(α) Tx(a) Rz(θ) Tz(d)
            theta = np.arctan2(-R[0, 1], R[0, 0])
            alpha = np.arctan2(-R[1, 2], R[2, 2])
            a = t[0]
            d = -np.sin(alpha) * t[1] + np.cos(alpha) * t[2]
        rows.append([theta, d, a, alpha])
    return np.array(rows)


def dh_frames(robot, convention="standard"):
    """Return the DH frames (n + 1, 4, 4) of `robot` at q = 0 in the world frame, by the rules above.

    Standard: frame k has z along joint k+1's axis (the last frame on joint n's axis at the
    flange). Modified: frame 0 on joint 1's axis, frame k (k ≥ 1) has z along joint k's axis.
    Raises ModelError naming the joint pair whose axes are nearly but not exactly parallel.
    """
    conv = Convention.parse(convention)
    n = robot.n
    J = robot.joint_frames(np.zeros(n))
    P, Z = J[:, :3, 3], J[:, :3, 2]
    scale = max(robot.reach, 1e-3)
    names = robot.joint_names
    T_base, T_flange = robot.base, robot.fk(np.zeros(n)) @ inverse(robot.tool)
    x = _square(T_base[:3, 0], Z[0], T_base[:3, 1])
    first = _foot(P[0], Z[0], T_base[:3, 3])
    origins, xs = [first], [x]
    anchor = first  # where the previous normal meets the earlier axis of the next pair
    for k in range(1, n):
        pair = (names[k - 1], names[k])
        f1, f2, x = _normal(P[k - 1], Z[k - 1], P[k], Z[k], anchor, xs[-1], pair, scale)
        # Standard: frame k sits on the later axis; modified: on the earlier one.
        origins.append(f2 if conv is Convention.STANDARD else f1)
        xs.append(x)
        anchor = f2
    origins.append(_foot(P[-1], Z[-1], T_flange[:3, 3]))
    xs.append(_square(T_flange[:3, 0], Z[-1], T_flange[:3, 1]))
    zs = [*Z, Z[-1]] if conv is Convention.STANDARD else [Z[0], *Z]
    return np.array([_frame(xk, zk, ok) for xk, zk, ok in zip(xs, zs, origins, strict=True)])


def to_dh(robot, convention="standard"):
    """Return the same arm as a Robot described by a DH table (see the module's rules).

    Joint names, types, limits, speeds and watched pairs are kept; joint directions are
    folded into the axes (all +1), joint offsets into the rows' θ (d when prismatic), and
    what the first and last DH frames leave over into `base` and `tool`. Its FK equals
    `robot.fk` to rounding (checked on random configurations).

    Raises ModelError naming the joint pair whose axes prevent a DH description.
    """
    conv = Convention.parse(convention)
    D = dh_frames(robot, conv)
    rows = _rows(D, conv)
    tool = inverse(D[-1]) @ robot.fk(np.zeros(robot.n))
    out = Robot.from_dh(
        rows,
        convention=conv,
        joint_types=list(robot.joint_types),
        qlim=robot.qlim,
        qd_max=robot.qd_max,
        names=robot.joint_names,
        base=D[0],
        tool=tool,
        name=robot.name,
        watched=robot.watched_declared,  # found pairs are found again, not declared
        description=robot.description,
        source=robot.source,
    )
    Q = robot.random_q(16, seed=0)
    err = float(np.abs(out.fk(Q) - robot.fk(Q)).max())
    if err > 1e-9 * max(1.0, robot.reach):
        raise ModelError(
            f"to_dh: {robot.name}: the DH description differs from the chain by {err:.3g} "
            "(axes nearly parallel within the tolerance?)"
        )
    return out


def line_rows(robot) -> np.ndarray:
    """Return the standard DH rows (n, 4) [rad, m] the module's rules put on `robot`'s axes.

    Rows 2 … n−1 and row 1's a and α depend only on the joint axes, not on the base or
    tool: two models of one arm have equal entries there (`dharm.bringup.compare`).
    """
    return _rows(dh_frames(robot, Convention.STANDARD), Convention.STANDARD)


def rebuild(robot, *, rows=None, directions=None, base=None, tool=None):
    """Return the DH robot `robot` with some of its table, directions, base or tool replaced.

    Names, types, limits, speeds, declared watched pairs and description are kept;
    pairs found from the geometry are found again on the copy (its geometry may differ).
    """
    return Robot.from_dh(
        robot.dh.rows if rows is None else rows,
        convention=robot.dh.convention,
        joint_types=list(robot.joint_types),
        qlim=robot.qlim,
        qd_max=robot.qd_max,
        directions=robot.directions if directions is None else directions,
        names=robot.joint_names,
        base=robot.base if base is None else base,
        tool=robot.tool if tool is None else tool,
        name=robot.name,
        watched=robot.watched_declared,  # found pairs are found again, not declared
        description=robot.description,
        source=robot.source,
    )
