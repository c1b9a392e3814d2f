"""Numerical IK front-end: option checks, restarts within a time budget, honest reasons."""

from __future__ import annotations

import math
import time
import weakref

import numpy as np

from dharm.checks import check_count
from dharm.errors import InputError
from dharm.ik.result import IKResult
from dharm.kernels import PARALLEL_IK_FROM
from dharm.se3 import POSE_TOLERANCE, check_finite, check_pose

#: Iterations per descent before a restart is drawn.
MAX_ITERATIONS = 30
#: Random restarts after the first descent fails.
RESTARTS = 50
_ALL_AXES = np.ones(6)
IK_OPTIONS = frozenset(
    (
        "tol_pos",
        "tol_rot",
        "mask",
        "weights",
        "joint_limits",
        "restarts",
        "seed",
        "max_iterations",
        "time_budget",
        "method",
    )
)


_ik_kernels = None


def _kernels():
    # numba loads on the first solve, not at import.
    global _ik_kernels
    if _ik_kernels is None:
        from dharm.kernels import ik

        _ik_kernels = ik
    return _ik_kernels


def check_options(tol_pos, tol_rot, mask, weights) -> np.ndarray:
    """Return the (6,) weights [vx vy vz wx wy wz] after checking tolerances and mask."""
    for name, tol in (("tol_pos", tol_pos), ("tol_rot", tol_rot)):
        if isinstance(tol, bool) or not (
            isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0
        ):
            raise InputError(f"{name}: expected a positive tolerance [m or rad], got {tol!r}")
    if mask is None and weights is None:
        return _ALL_AXES
    w = np.ones(6)
    if weights is not None:
        try:
            w = np.array(weights, dtype=np.float64)
        except (TypeError, ValueError):
            w = None
        if w is None or w.shape != (6,) or not np.isfinite(w).all() or (w < 0).any():
            raise InputError(
                f"weights: expected 6 non-negative numbers for [vx vy vz wx wy wz], got {weights!r}"
            )
    if mask is not None:
        m = np.asarray(mask)
        if m.shape != (6,) or not np.isin(m, (0, 1)).all():
            raise InputError(f"mask: expected 6 booleans for [x y z rx ry rz], got {mask!r}")
        w = w * m.astype(np.float64)
    if not (w > 0).any():
        raise InputError("mask/weights: nothing left to solve (every axis has weight 0)")
    return w


def _check_counts(restarts, max_iterations, seed, time_budget):
    check_count(restarts, name="restarts", lo=0)
    check_count(max_iterations, name="max_iterations", lo=1)
    check_count(seed, name="seed", lo=0)
    if time_budget is not None and (
        isinstance(time_budget, bool)
        or not isinstance(time_budget, (int, float))
        or not time_budget > 0
    ):
        raise InputError(f"time_budget: expected a positive number of seconds, got {time_budget!r}")


_CLOSED_FORM: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _has_closed_form(robot) -> bool:
    # Detected once per robot from its joint axes (dharm.ik.analytic).
    known = _CLOSED_FORM.get(robot)
    if known is None:
        from dharm.ik.analytic import detect_family
        from dharm.ik.closed import SIX_AXIS_FAMILIES

        known = detect_family(robot) in SIX_AXIS_FAMILIES
        _CLOSED_FORM[robot] = known
    return known


def _pose(T):
    # One pose is checked in compiled code (fast); the numpy check explains a failure.
    if type(T) is np.ndarray and T.shape == (4, 4) and T.dtype == np.float64:
        if _kernels().pose_status(T, POSE_TOLERANCE) == 0:
            return T
    return check_pose(T, name="T")


def solve_ik(
    robot,
    T,
    q0=None,
    *,
    tol_pos=1e-6,
    tol_rot=1e-6,
    mask=None,
    weights=None,
    joint_limits=True,
    restarts=RESTARTS,
    seed=0,
    max_iterations=MAX_ITERATIONS,
    time_budget=None,
    method="auto",
    warm_start=None,
) -> IKResult:
    """Solve IK for T (4, 4) or a stack (..., 4, 4); see `Robot.ik`."""
    T = _pose(T)
    w = check_options(tol_pos, tol_rot, mask, weights)
    if not (
        restarts is RESTARTS
        and max_iterations is MAX_ITERATIONS
        and type(seed) is int
        and seed == 0
        and time_budget is None
    ):
        _check_counts(restarts, max_iterations, seed, time_budget)
    if method not in ("auto", "numerical", "analytic"):
        raise InputError(f"method: expected 'auto', 'numerical' or 'analytic', got {method!r}")
    limits = bool(joint_limits)
    q0 = robot.qlim.mean(axis=1) if q0 is None else robot.check_q(q0, name="q0")
    if q0.ndim > 1:
        try:
            np.broadcast_shapes(q0.shape[:-1], T.shape[:-2])
        except ValueError:
            raise InputError(
                f"q0: expected shape ({robot.n},) or {T.shape[:-2] + (robot.n,)} to match T, got {q0.shape}"
            ) from None
        if q0.shape[:-1] != T.shape[:-2] and T.ndim == 2:
            raise InputError(
                f"q0: one target T (4, 4) takes one q0 ({robot.n},), got shape {q0.shape}"
            )
    if warm_start is not None:
        q0 = _warm_start(robot, warm_start, T, q0)
    # The closed form serves full-pose targets (no mask or weights) within the limits.
    if method == "analytic" or (
        method == "auto" and w is _ALL_AXES and limits and _has_closed_form(robot)
    ):
        from dharm.ik.closed import nearest_closed_form

        check_finite(q0, name="q0")
        res = nearest_closed_form(robot, T, q0, tol_pos, tol_rot, required=method == "analytic")
        if res is not None:
            return res
    k = _kernels()
    args = (robot.qlim, w, float(tol_pos), float(tol_rot), int(max_iterations))
    deadline = None if time_budget is None else time.perf_counter() + time_budget
    if T.ndim == 2 and q0.ndim == 1:
        q, st = _solve_single(robot, k, T, q0, args, restarts, limits, seed, deadline)
        if st[k.S_STATUS] == k.NON_FINITE:
            check_finite(q0, name="q0")
        return _single_result(robot, k, T, q, st, w, tol_pos, tol_rot, limits, deadline)
    lead = T.shape[:-2]
    check_finite(q0, name="q0")
    try:
        Q0 = np.ascontiguousarray(np.broadcast_to(q0, lead + (robot.n,)).reshape(-1, robot.n))
    except ValueError:
        raise InputError(
            f"q0: expected shape ({robot.n},) or {lead + (robot.n,)}, got {q0.shape}"
        ) from None
    Tf = np.ascontiguousarray(T.reshape(-1, 4, 4))
    Q, S = _solve_rounds(robot, k, Tf, Q0, args, restarts, limits, seed, deadline)
    return _batch_result(robot, k, Tf, Q, S, w, tol_pos, tol_rot, limits, lead, deadline)


def _warm_start(robot, model, T, q0):
    # The network's proposal replaces q0 as the first seed; the solve and its checks stay.
    if not (hasattr(model, "propose_one") and hasattr(model, "check_robot")):
        raise InputError(
            "warm_start: expected a dharm.learn.LearnedIK (from dharm.learn.train or "
            f"dharm.learn.load), got {type(model).__name__}"
        )
    model.check_robot(robot, name="warm_start")
    if T.ndim == 2 and q0.ndim == 1 and q0.dtype == np.float64:
        q = model.propose_one(T, q0)
        if q is not None:
            return q
    check_finite(q0, name="q0")
    return model.propose(T, q0)


def _better(k, new, old) -> bool:
    ok_new = new[k.S_STATUS] == k.CONVERGED
    return ok_new or new[k.S_POS] + new[k.S_ROT] < old[k.S_POS] + old[k.S_ROT]


def _solve_single(robot, k, T, q0, args, restarts, limits, seed, deadline):
    F, types = robot.F, robot.joint_codes
    if deadline is None:
        return k.solve(F, types, T, q0, *args, restarts, limits, np.uint64(seed), robot.reach)
    # With a time budget, restarts run in small rounds and the clock is read between them.
    q, st = k.solve(F, types, T, q0, *args, 0, limits, np.uint64(seed), robot.reach)
    done = 0
    while st[k.S_STATUS] != k.CONVERGED and done < restarts and time.perf_counter() < deadline:
        step = min(4, restarts - done)
        q2, s2 = k.solve(
            F, types, T, q, *args, step, limits, np.uint64(seed + done + 1), robot.reach
        )
        done += step
        iterations = st[k.S_ITERATIONS] + s2[k.S_ITERATIONS]
        if _better(k, s2, st):
            q, st = q2, s2
        st[k.S_ITERATIONS], st[k.S_RESTARTS] = iterations, done
    return q, st


def _batch_kernel(k, count):
    return k.solve_batch if count >= PARALLEL_IK_FROM else k.solve_batch_serial


def _solve_rounds(robot, k, T, Q0, args, restarts, limits, seed, deadline):
    F, types = robot.F, robot.joint_codes
    if deadline is None:
        return _batch_kernel(k, len(T))(
            F, types, T, Q0, *args, restarts, limits, np.uint64(seed), robot.reach
        )
    # Rounds over the unsolved targets, so that a time budget stops between rounds.
    Q, S = _batch_kernel(k, len(T))(F, types, T, Q0, *args, 0, limits, np.uint64(seed), robot.reach)
    done = 0
    while done < restarts and time.perf_counter() < deadline:
        todo = np.flatnonzero(S[:, k.S_STATUS] != k.CONVERGED)
        if todo.size == 0:
            break
        step = min(4, restarts - done)
        Q2, S2 = _batch_kernel(k, len(todo))(
            F, types, T[todo], Q[todo], *args, step, limits, np.uint64(seed + done + 1), robot.reach
        )
        done += step
        iterations = S[todo, k.S_ITERATIONS] + S2[:, k.S_ITERATIONS]
        better = (S2[:, k.S_STATUS] == k.CONVERGED) | (
            S2[:, k.S_POS] + S2[:, k.S_ROT] < S[todo, k.S_POS] + S[todo, k.S_ROT]
        )
        Q[todo[better]] = Q2[better]
        S[todo[better]] = S2[better]
        S[todo, k.S_ITERATIONS] = iterations
        S[todo, k.S_RESTARTS] = done
    return Q, S


def _verdict(k, st, tol_pos, tol_rot, limits):
    # Success from the verified residual of the returned q and its place in the limits.
    return (
        (st[..., k.S_MPOS] <= tol_pos)
        & (st[..., k.S_MROT] <= tol_rot)
        & ((st[..., k.S_INSIDE] > 0) | (not limits))
    )


def _single_result(robot, k, T, q, st, w, tol_pos, tol_rot, limits, deadline) -> IKResult:
    s = st.tolist()  # Python floats: cheaper than numpy scalars for one target
    ok = s[k.S_MPOS] <= tol_pos and s[k.S_MROT] <= tol_rot and (s[k.S_INSIDE] > 0 or not limits)
    reason = ""
    if not ok:
        ran_out = deadline is not None and time.perf_counter() >= deadline
        q, st, reason = diagnose(robot, T, q, st, w, tol_pos, tol_rot, limits, ran_out)
        ok = not reason
        s = st.tolist()
    return IKResult(
        q=q,
        success=ok,
        iterations=int(s[k.S_ITERATIONS]),
        restarts=int(s[k.S_RESTARTS]),
        pos_error=s[k.S_POS],
        rot_error=s[k.S_ROT],
        reason=reason,
    )


def _batch_result(robot, k, T, Q, S, w, tol_pos, tol_rot, limits, lead, deadline) -> IKResult:
    ok = _verdict(k, S, tol_pos, tol_rot, limits)
    ran_out = deadline is not None and time.perf_counter() >= deadline
    reasons = np.full(len(ok), "", dtype=object)
    for i in np.flatnonzero(~ok):  # failures only: each needs its own diagnosis
        Q[i], S[i], reasons[i] = diagnose(
            robot, T[i], Q[i], S[i], w, tol_pos, tol_rot, limits, ran_out
        )
        ok[i] = not reasons[i]
    return IKResult(
        q=Q.reshape(lead + (robot.n,)),
        success=ok.reshape(lead),
        iterations=S[:, k.S_ITERATIONS].astype(np.int64).reshape(lead),
        restarts=S[:, k.S_RESTARTS].astype(np.int64).reshape(lead),
        pos_error=S[:, k.S_POS].reshape(lead),
        rot_error=S[:, k.S_ROT].reshape(lead),
        reason=reasons.reshape(lead),
    )


def diagnose(robot, T, q, st, w, tol_pos, tol_rot, limits, ran_out):
    """Return (q, stats, reason) for a failed target: a rescued solution or why there is none.

    A descent without limits, then each revolute joint wrapped by whole turns into its
    limits, sometimes finds what the limited search missed (a near-singular target); it
    is kept only when it passes the same verification as any solution.
    """
    k = _kernels()
    gap = T[:3, 3] - robot.F[0][:3, 3]
    big = float(np.abs(gap).max())  # scaled: the norm of (1e308, 1e308, 0) is no overflow
    d = big * float(np.linalg.norm(gap / big)) if big > 0 else 0.0
    if d > robot.reach * (1 + 1e-9) and (w[:3] > 0).all():
        return (
            q,
            st,
            (
                f"unreachable: the target is {d:.4g} m from the first joint, beyond the arm's reach of {robot.reach:.4g} m"
            ),
        )
    budget = "time budget spent" if ran_out else f"{int(st[k.S_RESTARTS])} restarts spent"
    free, free_st = k.solve(
        robot.F,
        robot.joint_codes,
        T,
        q,
        robot.qlim,
        w,
        min(tol_pos, 1e-9),
        min(tol_rot, 1e-9),
        100,
        8,
        False,
        np.uint64(7),
        np.inf,
    )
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
    # pair, or σ_min when no watched pair explains it.
    from dharm.singularity.measures import measures
    from dharm.singularity.thresholds import Thresholds
    from dharm.singularity.watched import alignment

    if not np.isfinite(q).all():
        return ""
    th = Thresholds()
    pair = alignment(robot, q, p_min=th.p_warning)
    if pair:
        return f"; the closest configuration is near a singularity: {pair} line up"
    smin = measures(robot, q).sigma_min
    if smin <= th.sigma_warning:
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
