"""The joints the parallel index watches, as names and indices, and their alignment at q.

The model's own accessors of `Robot.watched`, below every layer that reads them: the
IK's failure note (`dharm.ik`), the measures (`dharm.singularity.measures` re-exports
`watched_groups` and `watched_pairs`), screening and tracking. Finding the pairs from
the geometry is `dharm.singularity.watched`'s work (`Robot.watched` asks it lazily).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence

import numpy as np

from dharm.errors import InputError
from dharm.kernels.defaults import P_WARNING

__all__ = ["alignment", "watched_groups", "watched_pairs"]


def watched_groups(robot, joints=None) -> tuple[tuple[str, ...], ...]:
    """Return the groups of joint names whose axes the parallel index watches.

    `joints` is None (the model's `robot.watched`), one group of names such as
    ``["J4", "J6"]``, or a list of groups such as ``[["J1", "J3"], ["J5", "J7"]]``; a
    group is a pair or more (every two of its axes are compared). Raises InputError
    naming an unknown joint and the valid names, and for an empty list (it would watch
    nothing, and P would read 0 whatever the arm does).
    """
    if joints is None:
        return tuple(tuple(g) for g in robot.watched)
    expected = "a list of joint names such as ['J4', 'J6'] or a list of such lists"
    if isinstance(joints, str) or not isinstance(joints, (Sequence, np.ndarray)):
        raise InputError(f"joints: expected {expected}, got {joints!r}")
    items = list(joints)
    if not items:
        raise InputError(
            f"joints: expected at least one group of ≥ 2 joint names such as "
            f"{list(robot.joint_names[:2])}, got an empty list (P of no axes would be 0)"
        )
    if all(isinstance(j, str) for j in items):
        groups = [items]
    elif all(not isinstance(g, str) and isinstance(g, (Sequence, np.ndarray)) for g in items):
        groups = [list(g) for g in items]
    else:
        raise InputError(f"joints: expected {expected}, got {joints!r}")
    out = []
    for group in groups:
        for j in group:
            if not isinstance(j, str) or j not in robot.joint_names:
                raise InputError(
                    f"joints: expected names from {list(robot.joint_names)} of {robot.name}, "
                    f"got {j!r}"
                )
        if len(group) < 2 or len(set(group)) != len(group):
            raise InputError(f"joints: expected a group of ≥ 2 distinct joint names, got {group}")
        out.append(tuple(group))
    return tuple(out)


_default_pairs: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def watched_pairs(robot, joints=None) -> np.ndarray:
    """Return the watched joint pairs as 0-based indices (m, 2) int64 (see `watched_groups`)."""
    # The model's own pairs are looked up once per robot (robots are immutable): a
    # control loop calling measures at 1 kHz should not re-parse names every cycle.
    if joints is not None:
        return _pairs(robot, watched_groups(robot, joints))
    pairs = _default_pairs.get(robot)
    if pairs is None:
        pairs = _pairs(robot, watched_groups(robot, None))
        _default_pairs[robot] = pairs
    return pairs


def _pairs(robot, groups) -> np.ndarray:
    # Every two joints of every group, as 0-based indices (m, 2).
    idx = [
        (robot.joint_names.index(g[a]), robot.joint_names.index(g[b]))
        for g in groups
        for a in range(len(g))
        for b in range(a + 1, len(g))
    ]
    return np.array(idx, dtype=np.int64).reshape(-1, 2)


def alignment(robot, q, *, p_min: float = P_WARNING) -> str:
    """Return the watched pair lined up at one configuration q (n,), in words, or "".

    ``"J4 ∥ J6 (P 0.99998, J5 = 0.36°)"``: the watched pair with the largest |cos| at q,
    its P and the joints between the two (those that line them up); "" when nothing is
    watched or P < `p_min` [-] (default the warning threshold).
    """
    pairs = watched_pairs(robot)
    if len(pairs) == 0:
        return ""
    Z = robot.joint_frames(q)[:, :3, 2]
    cos = np.abs(np.einsum("ma,ma->m", Z[pairs[:, 0]], Z[pairs[:, 1]]))
    k = int(np.argmax(cos))
    if cos[k] < p_min:
        return ""
    i, j = (int(x) for x in pairs[k])
    names = robot.joint_names
    between = [
        f"{names[m]} = {math.degrees(math.remainder(q[m], 2 * math.pi)):.3g}°"
        for m in range(i + 1, j)
        if robot.joint_types[m] == "revolute"
    ]
    extra = ", " + ", ".join(between) if 0 < len(between) <= 2 else ""
    return f"{names[i]} ∥ {names[j]} (P {min(cos[k], 1.0):.5f}{extra})"
