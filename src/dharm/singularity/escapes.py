"""Which way out of a singularity: Cartesian escape directions and joint-space escapes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.kernels.defaults import P_WARNING
from dharm.singularity.measures import Measures, measures, watched_groups

MEASURES = ("parallel_index", "sigma_min")


@dataclass(frozen=True)
class Escape:
    """The best sampled tool displacement away from a singularity.

    direction (3,) unit vector in base axes; q (n,) the IK solution there; measures its
    figures; value and value_now the chosen measure there and at q_now; improvement
    their difference, positive when better (P lower or σ_min higher).
    samples: directions (K, 3), q (K, n), values (K,), reached (K,) for plotting.
    """

    __repr__ = short_repr

    direction: np.ndarray
    q: np.ndarray
    measures: Measures
    measure: str
    value: float
    value_now: float
    improvement: float
    margin: float
    directions: np.ndarray
    q_samples: np.ndarray
    values: np.ndarray
    reached: np.ndarray


def _why_unreached(margin, sol, max_step) -> str:
    # What to change when no displaced target was reached (q_now is at T_target, checked
    # before): the step or the margin.
    head = f"escape: none of the {len(sol.q)} targets {margin:g} m around T_target was reached"
    if np.asarray(sol.success).any():
        return (
            f"{head} without a branch change: each solution moves some joint more than "
            f"max_step={max_step:g} [rad or m] from q_now; pass a larger max_step"
        )
    return (
        f"{head}: IK from q_now failed in every direction (joint limits or the edge of the "
        f"workspace); try a smaller margin than {margin:g} m or move q_now off its limits"
    )


#: q_now's tool may turn at most this far from T_target's orientation [rad].
AT_TARGET_ROTATION = 0.05


def _check_at_target(robot, T, q_now, margin) -> None:
    # The escape moves the tool `margin` from T_target, starting from q_now: an arm
    # whose tool is already farther than that from T_target is somewhere else, and its
    # "escape" would be a move to T_target in disguise.
    from dharm.se3 import pose_error

    pos, rot = (float(x) for x in pose_error(robot.fk(q_now), T))
    if pos > margin or rot > AT_TARGET_ROTATION:
        p = robot.fk(q_now)[:3, 3]
        raise InputError(
            f"escape: the tool at q_now is {pos * 1e3:.3g} mm and {np.degrees(rot):.3g}° from "
            f"T_target (at most margin = {margin * 1e3:g} mm and "
            f"{np.degrees(AT_TARGET_ROTATION):.3g}° expected): T_target is the pose the arm is "
            f"at, q_now its joint values; the tool at q_now is at "
            f"[{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}] m (`dharm fk` of q_now gives the whole pose)"
        )


def sphere_directions(n_azimuth: int = 24, n_polar: int = 12) -> np.ndarray:
    """Return unit vectors (n_azimuth · n_polar, 3) on a latitude–longitude grid (no poles twice)."""
    for name, v in (("n_azimuth", n_azimuth), ("n_polar", n_polar)):
        if not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"directions: expected positive integers, got {name}={v!r}")
    az = np.arange(n_azimuth) * (2 * np.pi / n_azimuth)
    polar = (np.arange(n_polar) + 0.5) * (np.pi / n_polar)
    A, P = np.meshgrid(az, polar, indexing="ij")
    return np.stack([np.sin(P) * np.cos(A), np.sin(P) * np.sin(A), np.cos(P)], axis=-1).reshape(
        -1, 3
    )


def _score(m: Measures, measure: str) -> np.ndarray:
    # Larger is better for both choices.
    return -np.asarray(m.parallel_index) if measure == "parallel_index" else np.asarray(m.sigma_min)


def escape(
    robot,
    T_target,
    q_now,
    margin: float = 0.005,
    *,
    measure: str = "parallel_index",
    directions=(24, 12),
    joints=None,
    max_step: float = 1.0,
) -> Escape:
    """Return the tool displacement of length `margin` [m] that best restores distance.

    T_target (4, 4) is the pose the arm is at (or tracking) and q_now (n,) its joint
    values [rad, m]: the tool at q_now must lie within `margin` of T_target and turn at
    most `AT_TARGET_ROTATION` from it, or InputError says where the tool is.
    Candidate targets are T_target moved by margin·d (orientation kept) for d on a sphere
    (`directions` = (azimuth, polar) counts or an (K, 3) array); each is solved by IK
    warm-started from q_now; the best by `measure` ("parallel_index": lowest P of the
    watched `joints`, or "sigma_min": highest σ_min) wins. A solution that moves some
    joint more than `max_step` [rad or m] from q_now is a branch change, not an escape,
    and counts as not reached.
    """
    if measure not in MEASURES:
        raise InputError(f"measure: expected one of {MEASURES}, got {measure!r}")
    if not (isinstance(margin, (int, float)) and np.isfinite(margin) and margin > 0):
        raise InputError(f"margin: expected a positive distance [m], got {margin!r}")
    q_now = robot.check_q(q_now, name="q_now")
    if q_now.shape != (robot.n,):
        raise InputError(f"q_now: expected shape ({robot.n},), got {q_now.shape}")
    watched_groups(robot, joints)  # names checked before any work
    if isinstance(directions, tuple) and len(directions) == 2:
        D = sphere_directions(*directions)
    else:
        D = np.asarray(directions, dtype=np.float64)
        if D.ndim != 2 or D.shape[1] != 3 or len(D) == 0 or not np.isfinite(D).all():
            raise InputError(
                f"directions: expected (azimuth, polar) counts or a (K, 3) array, got shape {D.shape}"
            )
        norms = np.linalg.norm(D, axis=1, keepdims=True)
        if (norms < 1e-12).any():
            raise InputError("directions: expected non-zero direction vectors, got a zero row")
        D = D / norms
    from dharm.se3 import check_pose

    T = check_pose(T_target, name="T_target")
    if T.shape != (4, 4):
        raise InputError(f"T_target: expected one pose (4, 4), got shape {T.shape}")
    _check_at_target(robot, T, q_now, margin)
    targets = np.repeat(T[None], len(D), axis=0)
    targets[:, :3, 3] += margin * D
    sol = robot.ik(targets, q_now, restarts=0, max_iterations=200)
    reached = sol.success & (np.abs(sol.q - q_now).max(axis=1) <= max_step)
    m_all = measures(robot, sol.q, joints=joints)
    score = np.where(reached, _score(m_all, measure), -np.inf)
    now = measures(robot, q_now, joints=joints)
    value_now = float(_score(now, measure))
    if not reached.any():
        raise InputError(_why_unreached(margin, sol, max_step))
    best = int(np.argmax(score))
    m_best = measures(robot, sol.q[best], joints=joints)
    sign = -1.0 if measure == "parallel_index" else 1.0
    return Escape(
        direction=D[best],
        q=sol.q[best],
        measures=m_best,
        measure=measure,
        value=float(sign * score[best]),
        value_now=float(sign * value_now),
        improvement=float(score[best] - value_now),
        margin=float(margin),
        directions=D,
        q_samples=sol.q,
        values=sign * np.where(reached, score, np.nan),
        reached=reached,
    )


def joint_gradient(
    robot, q, *, measure: str = "parallel_index", nullspace: bool = False, joints=None, eps=1e-6
):
    """Return the unit joint direction (n,) that most improves `measure` per unit of joint travel.

    With nullspace=True (redundant arms) the gradient is projected onto the Jacobian's
    null space, so moving along it leaves the tool where it is (to first order). P's
    gradient is exact (that of its worst watched pair); σ_min's is a central difference
    with step `eps` [rad or m].
    """
    if measure not in MEASURES:
        raise InputError(f"measure: expected one of {MEASURES}, got {measure!r}")
    q = robot.check_q(q)
    if q.shape != (robot.n,):
        raise InputError(f"q: expected shape ({robot.n},), got {q.shape}")
    if nullspace and robot.n <= 6:
        raise InputError(
            f"nullspace: {robot.name} has {robot.n} joints, no null space for a 6-D task"
        )
    if measure == "parallel_index":
        g = _p_gradient(robot, q, joints)
    else:
        # σ_min has no closed-form gradient here: central differences of the one measure.
        steps = np.eye(robot.n) * eps
        up = _score(measures(robot, q + steps, joints=joints), measure)
        down = _score(measures(robot, q - steps, joints=joints), measure)
        g = (up - down) / (2 * eps)
    if nullspace:
        from dharm.kernels.nullspace import project  # the one null-space projector

        g = np.ascontiguousarray(g, dtype=np.float64)
        project(robot.jacobian(q), np.zeros(robot.n, dtype=np.bool_), g, np.empty((6, 6)))
    norm = np.linalg.norm(g)
    return g / norm if norm > 0 else g


def _p_gradient(robot, q, joints) -> np.ndarray:
    # −∇P (n,): the exact gradient of the worst watched pair's |cos| (the one in
    # `dharm.kernels.nullspace`), negated so that it points to lower P like `_score`.
    from dharm.kernels.nullspace import cos_gradient, worst_pair
    from dharm.singularity.measures import watched_pairs

    pairs = watched_pairs(robot, joints)
    J = np.ascontiguousarray(robot.jacobian(q))
    g = np.zeros(robot.n)
    c, m = worst_pair(J, robot.joint_codes, pairs)
    if m >= 0 and abs(c) < 1.0:  # P is clipped at 1: flat beyond it
        cos_gradient(J, robot.joint_codes, pairs[m, 0], pairs[m, 1], -np.sign(c), g)
    return g


@dataclass(frozen=True)
class NullspaceEscape:
    """Self-motion out of an alignment: q_path (K, n) from q to q_end, tool fixed.

    tool_drift [m] / rot_drift [rad] are the largest pose errors along the way;
    p_start, p_end the parallel index before and after; reached_below whether P fell
    below the target; reason says why not.
    """

    __repr__ = short_repr

    q_end: np.ndarray
    q_path: np.ndarray
    p_start: float
    p_end: float
    tool_drift: float
    rot_drift: float
    reached_below: bool
    reason: str


def nullspace_escape(
    robot, q, *, target: float = P_WARNING, steps: int = 400, beta: float = 0.0, joints=None
) -> NullspaceEscape:
    """Move a redundant arm through its self-motion until P < target, the tool held fixed."""
    from dharm.kernels.nullspace import nullspace_path
    from dharm.singularity.measures import watched_pairs

    q = robot.check_q(q)
    if robot.n <= 6:
        raise InputError(
            f"nullspace_escape: {robot.name} has {robot.n} joints; self-motion needs more than 6"
        )
    if not (isinstance(steps, (int, np.integer)) and steps > 0):
        raise InputError(f"steps: expected a positive integer, got {steps!r}")
    robot.check_start(q, name="q")
    pairs = watched_pairs(robot, joints)
    T = robot.fk(q)
    Ts = np.repeat(T[None], steps, axis=0)
    step_max = 0.02 * np.ones(robot.n)  # [rad] per step: a slow, smooth self-motion
    Q, st = nullspace_path(
        robot.F, robot.joint_codes, Ts, q, robot.qlim, step_max, pairs, 0.0, 1.0, float(beta), np.inf,
        1e-10,
    )  # fmt: skip
    P = np.asarray(measures(robot, Q, joints=joints).parallel_index)
    below = np.flatnonzero(P < target)
    end = int(below[0]) if below.size else len(Q) - 1
    from dharm.se3 import pose_error

    drift, rot = pose_error(robot.fk(Q[: end + 1]), T)
    p0 = float(measures(robot, q, joints=joints).parallel_index)
    reason = ""
    if not below.size:
        reason = (
            f"self-motion lowered P from {p0:.4f} to {float(P.min()):.4f}, not below {target}: "
            "the alignment is fixed by the tool pose (e.g. a stretched elbow set by the shoulder–wrist distance)"
        )
    return NullspaceEscape(
        q_end=Q[end],
        q_path=Q[: end + 1],
        p_start=p0,
        p_end=float(P[end]),
        tool_drift=float(drift.max()),
        rot_drift=float(rot.max()),
        reached_below=bool(below.size),
        reason=reason,
    )
