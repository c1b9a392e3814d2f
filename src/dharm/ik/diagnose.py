"""Why a numerical IK solve failed, in words, and the rescue tried before saying so."""

from __future__ import annotations

import numpy as np

from dharm.kernels.defaults import P_WARNING, SIGMA_WARNING
from dharm.robot.watch import alignment, watched_pairs


def kernels():
    """Return `dharm.kernels.ik` (numba loads on the first solve, not at import)."""
    from dharm.kernels import ik

    return ik


def diagnose(robot, T, q, st, w, tol_pos, tol_rot, limits, ran_out):
    """Return (q, stats, reason) for a failed target: a rescued solution or why there is none.

    A descent without limits, then each revolute joint wrapped by whole turns into its
    limits, sometimes finds what the limited search missed (a near-singular target); it
    is kept only when it passes the same verification as any solution.
    """
    k = kernels()
    gap = T[:3, 3] - robot.F[0][:3, 3]
    big = float(np.abs(gap).max())  # scaled: the norm of (1e308, 1e308, 0) is no overflow
    d = big * float(np.linalg.norm(gap / big)) if big > 0 else 0.0
    if d > robot.reach * (1 + 1e-9) and (w[:3] > 0).all():
        return (
            q,
            st,
            (
                f"unreachable: the target is {d:.4g} m from the first joint, more than the arm's "
                f"links and tool add up to ({robot.reach:.4g} m, a bound above its real reach)"
            ),
        )
    budget = "time budget spent" if ran_out else f"{int(st[k.S_RESTARTS])} restarts spent"
    from dharm.kernels.ik_options import ik_options

    # A free search (no limits, eight restarts of 100 iterations) to the tighter of the
    # tolerances and 1e-9; what it finds is then wrapped into the limits.
    rescue = ik_options(
        tol_pos=min(tol_pos, 1e-9), tol_rot=min(tol_rot, 1e-9), weights=w,
        max_iterations=100, restarts=8, seed=7, joint_limits=False,
    )  # fmt: skip
    free, free_st = k.solve(robot.chain, np.ascontiguousarray(robot.qlim), rescue, T, q)
    if free_st[k.S_STATUS] == k.CONVERGED:
        wrapped = _wrap_into_limits(robot, free)
        v = k.verify(robot.F, robot.joint_codes, T, wrapped, w)
        inside = robot.within_limits(wrapped)
        if v[2] <= tol_pos and v[3] <= tol_rot and (inside or not limits):
            st = st.copy()
            st[k.S_POS], st[k.S_ROT], st[k.S_MPOS], st[k.S_MROT] = v
            st[k.S_INSIDE] = float(inside)
            st[k.S_ITERATIONS] += free_st[k.S_ITERATIONS]
            return wrapped, st, ""
        if limits:
            out = np.flatnonzero((wrapped < robot.qlim[:, 0]) | (wrapped > robot.qlim[:, 1]))
            names = ", ".join(
                f"{robot.joint_names[j]} = {wrapped[j]:.4g} outside [{robot.qlim[j, 0]:.4g}, {robot.qlim[j, 1]:.4g}]"
                for j in out
            )
            return (
                q,
                st,
                f"joint limits in the way: a solution exists with {names}; none found inside the limits ({budget})",
            )
    return (
        q,
        st,
        (
            f"not reached ({budget}): the closest pose found is {st[k.S_POS]:.3g} m and {st[k.S_ROT]:.3g} rad away; "
            "the target may be outside the workspace, or need more restarts or a better q0"
            + _singular_note(robot, q)
        ),
    )


def _singular_note(robot, q) -> str:
    # Name what makes the closest configuration ill-conditioned: the lined-up watched
    # pair, or σ_min when no watched pair explains it. The IK sits below
    # `dharm.singularity`, so it reads the robot's watched pairs and the measures kernel
    # directly, with the state rule's default warning thresholds.
    if not np.isfinite(q).all():
        return ""
    pair = alignment(robot, q, p_min=P_WARNING)
    if pair:
        return f"; the closest configuration is near a singularity: {pair} line up"
    from dharm.kernels import measures  # numba is loaded: a solve has run

    figures, _ = measures.measures(robot.F, robot.joint_codes, q, watched_pairs(robot))
    smin = figures[0]  # σ_min first (`dharm.kernels.measures.ROWS`)
    if smin <= SIGMA_WARNING:
        return f"; the closest configuration is near a singularity (σ_min {smin:.2g})"
    return ""


def _wrap_into_limits(robot, q):
    # Whole turns of a revolute joint change nothing in the pose: take the reading inside.
    out = q.copy()
    for j, kind in enumerate(robot.joint_types):
        if kind != "revolute":
            continue
        lo, hi = robot.qlim[j]
        v = lo + np.mod(q[j] - lo, 2 * np.pi)
        if not lo <= q[j] <= hi and v <= hi:
            out[j] = v
    return out
