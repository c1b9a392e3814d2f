"""Every solution: closed form where the geometry has one, else multi-start search.

Solutions are sorted by (weighted) joint distance from a reference configuration —
the "smallest joint change" rule.
"""

from __future__ import annotations

import numpy as np

from dharm.checks import check_count
from dharm.errors import InputError, NoClosedFormError
from dharm.ik.front import solve_ik
from dharm.ik.result import IKSolutions, solutions
from dharm.se3 import check_pose

#: Seeds for the numerical search of every solution (plus q_ref).
SEARCH_SEEDS = 96
#: Two solutions closer than this in every joint [rad or m] are the same one.
DISTINCT = 1e-6


def sort_by_distance(robot, Q, q_ref, weights=None) -> np.ndarray:
    """Return the rows of Q (k, n) sorted by weighted joint distance from q_ref."""
    return _nearest_first(robot, Q, q_ref, weights)[0]


def _nearest_first(robot, Q, q_ref, weights=None) -> tuple[np.ndarray, np.ndarray]:
    # (rows of Q nearest q_ref first, their distances); weights checked here.
    w = None if weights is None else check_joint_weights(robot, weights)
    if Q.shape[0] == 0 or q_ref is None:
        return Q, np.zeros(Q.shape[0])
    d2 = (Q - q_ref) ** 2
    d = np.sqrt((d2 if w is None else d2 * w).sum(axis=1))  # unit weights: the same bits
    order = np.argsort(d, kind="stable")
    return Q[order], d[order]


def check_joint_weights(robot, weights) -> np.ndarray:
    """Return per-joint weights (n,) ≥ 0 for the distance rule."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (robot.n,) or not np.isfinite(w).all() or (w < 0).any():
        raise InputError(f"joint_weights: expected {robot.n} non-negative numbers, got {weights!r}")
    return w


def distinct_rows(Q, tol=DISTINCT) -> np.ndarray:
    """Return Q without rows that repeat an earlier one to within tol in every joint."""
    keep = []
    for i in range(Q.shape[0]):
        if not any(np.abs(Q[i] - Q[j]).max() <= tol for j in keep):
            keep.append(i)
    return Q[keep]


def fold_turns(robot, Q, q_ref=None, tol=DISTINCT) -> tuple[np.ndarray, list[np.ndarray]]:
    """Group solutions that differ only by whole turns (2π) of revolute joints.

    Q (k, n) [rad, m]: solutions of one target. Returns ``(distinct, copies)``:
    `distinct` (m, n) holds one row per group, the copy nearest `q_ref` (default: the
    zero configuration), groups in order of that distance; ``copies[i]`` (k_i, n) is
    group i, nearest first, so ``copies[i][0] == distinct[i]``. Two rows are copies when
    every revolute joint differs by a multiple of 2π and every joint by at most `tol`
    beyond that.
    """
    Q = np.asarray(getattr(Q, "q", Q), dtype=np.float64)  # an IKSolutions or an array
    if Q.ndim != 2 or Q.shape[1] != robot.n:
        raise InputError(f"Q: expected solutions of shape (k, {robot.n}), got {Q.shape}")
    ref = np.zeros(robot.n) if q_ref is None else robot.check_q(q_ref, name="q_ref")
    Q = sort_by_distance(robot, Q, ref)
    if Q.shape[0] == 0:
        return Q, []
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    d = Q[:, None, :] - Q[None, :, :]
    d = np.where(revolute, (d + np.pi) % (2 * np.pi) - np.pi, d)
    same = np.abs(d).max(axis=2) <= tol
    group = np.argmax(same, axis=1)  # the nearest row each one is a copy of
    leaders = np.flatnonzero(group == np.arange(len(Q)))
    return Q[leaders], [Q[group == i] for i in leaders]


def ik_all(
    robot,
    T,
    q_ref=None,
    *,
    joint_weights=None,
    method="auto",
    seeds=SEARCH_SEEDS,
    seed=0,
    free_values=None,
    parameter="q3",
) -> IKSolutions:
    """Return every distinct verified solution inside the limits for one target T.

    `method`: "auto" (closed form when the geometry has one, else search),
    "analytic" (closed form or an error), "numerical" (multi-start search: for
    redundant arms a sample of the infinitely many solutions). For a 7R S-R-S arm the
    closed form sweeps `free_values` of `parameter`: "q3" (joint 3 [rad]) or "psi" (the
    arm angle [rad]); default 72 values. Rows are sorted by joint distance from `q_ref`
    (weighted by `joint_weights`; without `q_ref`, from the zero configuration). Where
    the limits allow more than a turn, the whole-turn copies of a solution are separate
    rows; `fold_turns` (or the result's `fold`) groups them.

    Returns:
        IKSolutions: ``.q`` (k, n) nearest first, ``.distance``, ``.solver``
        ("analytic" or "numerical"), ``.residuals``, ``.distinct`` and ``.copies``
        (whole-turn copies folded). Array use of the result itself still works,
        deprecated.
    """
    # A float64 (4, 4) target is checked by the closed form's kernel, whose refusal
    # names what is wrong, or below before a search reads it: ~20 µs a call.
    checked = not (type(T) is np.ndarray and T.dtype == np.float64 and T.shape == (4, 4))
    if checked:
        T = check_pose(T, name="T")
        if T.shape != (4, 4):
            raise InputError(
                f"T: ik_all takes one target (4, 4), got shape {T.shape}; loop over targets"
            )
    if method not in ("auto", "analytic", "numerical"):
        raise InputError(f"method: expected 'auto', 'analytic' or 'numerical', got {method!r}")
    if q_ref is not None:
        q_ref = robot.check_q(q_ref, name="q_ref")
        if q_ref.shape != (robot.n,):
            raise InputError(f"q_ref: expected shape ({robot.n},), got {q_ref.shape}")
    Q, solver = None, "analytic"
    if method != "numerical":
        from dharm.ik import analytic

        Q = analytic.solve_all(robot, T, free_values=free_values, q_ref=q_ref, parameter=parameter)
    if Q is None:
        T = T if checked else check_pose(T, name="T")
        if method == "analytic":
            raise NoClosedFormError(
                f"{robot.name}: no closed-form family detected for this geometry; use method='numerical'"
            )
        Q, solver = _search(robot, T, q_ref, seeds, seed), "numerical"
    ref = np.zeros(robot.n) if q_ref is None else q_ref
    Q, d = _nearest_first(robot, Q, ref, joint_weights)
    return solutions(robot, Q, d, ref, solver, T)


def _search(robot, T, q_ref, seeds, seed) -> np.ndarray:
    check_count(seeds, name="seeds", lo=1)
    starts = robot.random_q(seeds, seed=seed)
    if q_ref is not None:
        starts = np.vstack([q_ref, starts])
    res = solve_ik(
        robot,
        np.broadcast_to(T, (len(starts), 4, 4)),
        starts,
        restarts=0,
        tol_pos=1e-10,
        tol_rot=1e-10,
        max_iterations=60,
    )
    return distinct_rows(res.q[res.success])
