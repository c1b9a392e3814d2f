"""robot.ik_all: every distinct verified solution of one target, nearest the reference first."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.ik.multi import fold_turns
from dharm.se3 import pose_error


def _wrapped(robot, d):
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    return np.where(revolute, (d + np.pi) % (2 * np.pi) - np.pi, d)


@pytest.mark.parametrize("name", ["ur5", "puma560", "example6", "panda"])
def test_every_row_is_a_distinct_verified_solution_and_the_original_is_among_them(name):
    robot = dharm.load(name)
    rng = np.random.default_rng(3)
    for q in robot.random_q(4, seed=int(rng.integers(1000))):
        T = robot.fk(q)
        Q = robot.ik_all(T, q).q
        assert Q.ndim == 2 and Q.shape[1] == robot.n and len(Q) >= 1
        pos, rot = pose_error(robot.fk(Q), np.broadcast_to(T, (len(Q), 4, 4)))
        assert pos.max() < 1e-8 and rot.max() < 1e-8
        assert robot.within_limits(Q).all()
        gaps = np.abs(Q[:, None] - Q[None]).max(axis=2) + np.eye(len(Q)) * 10
        assert gaps.min() > 1e-6  # distinct rows
        # The reference itself is a solution: it comes first (distance 0, or a twin of it).
        assert np.abs(Q[0] - q).max() < 1e-6
        d = np.linalg.norm(Q - q, axis=1)
        assert np.all(np.diff(d) >= -1e-12)


@pytest.mark.parametrize(
    "q, count",
    [
        (np.radians([29.387, -80.738, -118.048, -71.214, 90.0, -60.613]), 8),
        (np.array([0.3, -1.1, 1.2, -1.6, 0.9, 0.4]), 4),  # the other wrist cannot close
    ],
)
def test_a_ur_arm_closed_form_agrees_with_a_wide_search(q, count):
    robot = dharm.load("ur5")
    T = robot.fk(q)
    Q = robot.ik_all(T).q
    distinct, copies = fold_turns(robot, Q)
    assert len(distinct) == count and sum(len(c) for c in copies) == len(Q)
    for d, group in zip(distinct, copies, strict=True):
        assert np.array_equal(group[0], d)
        assert np.abs(_wrapped(robot, group - d)).max() < 1e-9  # copies differ by 2π only
    searched, _ = fold_turns(robot, robot.ik_all(T, method="numerical", seeds=300).q, tol=1e-5)
    assert len(searched) == count
    for s in searched:  # every solution the search finds, the closed form has
        assert np.abs(_wrapped(robot, distinct - s)).max(axis=1).min() < 1e-6
    # Nearest the zero configuration first when no reference is given.
    norms = np.linalg.norm(Q, axis=1)
    assert np.all(np.diff(norms) >= -1e-12)


def test_an_unreachable_target_has_no_solution():
    robot = dharm.load("ur5")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0, 0]
    sols = robot.ik_all(T)
    assert sols.q.shape == (0, 6) and len(sols) == 0 and sols.residuals.shape == (0, 2)
    assert sols.distinct.shape == (0, 6) and fold_turns(robot, sols)[0].shape == (0, 6)


def test_joint_weights_reorder_the_solutions():
    robot = dharm.load("ur5")
    q = np.array([0.3, -1.1, 1.2, -1.6, 0.9, 0.4])
    ref = np.zeros(6)
    plain = robot.ik_all(robot.fk(q), ref).q
    heavy = robot.ik_all(robot.fk(q), ref, joint_weights=[100, 1, 1, 1, 1, 1]).q
    assert sorted(map(tuple, plain)) == sorted(map(tuple, heavy))
    w = np.array([100, 1, 1, 1, 1, 1.0])
    d = np.sqrt(((heavy - ref) ** 2 * w).sum(axis=1))
    assert np.all(np.diff(d) >= -1e-12)


def test_a_redundant_arm_gets_a_sample_of_its_solutions():
    robot = dharm.load("lwr4")
    q = np.array([0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1])
    Q = robot.ik_all(robot.fk(q), q).q
    assert len(Q) >= 8
    pos, rot = pose_error(robot.fk(Q), np.broadcast_to(robot.fk(q), (len(Q), 4, 4)))
    assert pos.max() < 1e-8 and rot.max() < 1e-8


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"method": "closed"}, "method"),
        ({"seeds": 0, "method": "numerical"}, "seeds"),
        ({"joint_weights": [1, 1]}, "joint_weights"),
    ],
)
def test_bad_options_are_input_errors(kwargs, words):
    robot = dharm.load("ur5")
    with pytest.raises(dharm.InputError, match=words):
        robot.ik_all(robot.fk(np.zeros(6)), np.zeros(6), **kwargs)
    with pytest.raises(dharm.InputError, match="one target"):
        robot.ik_all(np.stack([np.eye(4)] * 2))


@pytest.mark.parametrize(
    "name, method", [("ur5", "auto"), ("panda", "auto"), ("panda", "analytic")]
)
@pytest.mark.parametrize(
    "T, words",
    [
        (np.full((4, 4), np.nan), r"T\[0, 0\] is nan"),
        (np.diag([1.0, 1.0, 1.0, 2.0]), "last row must be"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "determinant"),
        (np.diag([1.0, 2.0, 1.0, 1.0]), "orthonormal"),
    ],
)
def test_a_bad_float64_target_is_named_with_or_without_a_closed_form(name, method, T, words):
    """The (4, 4) float64 fast path leaves the pose check to the closed form's kernel or
    to the search; either way the refusal names what is wrong, before any other error."""
    with pytest.raises(dharm.InputError, match=words):
        dharm.load(name).ik_all(T, method=method)


# --------------------------------------------------------------------------- the result object
@pytest.mark.parametrize("name", ["ur5", "puma560", "lwr4"])
def test_ik_all_returns_solutions_nearest_first_each_verified(name):
    robot = dharm.load(name)
    for q in robot.random_q(3, seed=21):
        T = robot.fk(q)
        sols = robot.ik_all(T, q)
        assert isinstance(sols, dharm.IKSolutions)
        assert sols.solver == "analytic" and sols.count == len(sols) == len(sols.q) >= 1
        assert sols.q.shape == (sols.count, robot.n) and np.array_equal(sols.q_ref, q)
        # Every row checked by an FK of its own, and the residuals say the same.
        pos, rot = pose_error(robot.fk(sols.q), np.broadcast_to(T, (len(sols), 4, 4)))
        assert pos.max() < 1e-8 and rot.max() < 1e-8
        assert np.allclose(sols.residuals, np.c_[pos, rot], atol=1e-12)
        assert np.array_equal(sols.pos_error, sols.residuals[:, 0])
        assert robot.within_limits(sols.q).all()
        # Nearest first: the distances are the rows' own, in non-decreasing order.
        assert np.allclose(sols.distance, np.linalg.norm(sols.q - q, axis=1))
        assert np.all(np.diff(sols.distance) >= 0)


def test_ik_all_of_each_target_equals_the_batch_closed_form():
    from dharm.ik import analytic

    robot = dharm.load("puma560")
    Ts = robot.fk(robot.random_q(6, seed=8))
    batch = analytic.solve_batch(robot, Ts)
    for t, T in enumerate(Ts):
        loop = robot.ik_all(T).q
        rows = batch.solutions(t)
        assert len(loop) == len(rows)
        key = lambda Q: Q[np.lexsort(np.round(Q, 9).T[::-1])]  # noqa: E731
        assert np.allclose(key(loop), key(rows), atol=1e-12)


def test_the_search_names_itself_and_folds_like_fold_turns():
    robot = dharm.load("ur5")
    T = robot.fk(np.array([0.3, -1.1, 1.2, -1.6, 0.9, 0.4]))
    searched = robot.ik_all(T, method="numerical", seeds=40)
    assert searched.solver == "numerical" and len(searched) >= 1
    closed = robot.ik_all(T)
    distinct, copies = fold_turns(robot, closed.q)
    assert np.array_equal(closed.distinct, distinct)
    assert len(closed.copies) == len(copies)
    assert all(np.array_equal(a, b) for a, b in zip(closed.copies, copies, strict=True))
    assert sum(map(len, closed.copies)) == len(closed)


def test_array_use_of_the_result_still_works_with_a_deprecation_warning():
    robot = dharm.load("ur5")
    sols = robot.ik_all(robot.fk(np.array([0.3, -1.1, 1.2, -1.6, 0.9, 0.4])))
    with pytest.warns(DeprecationWarning, match=r"\.q"):
        assert np.array_equal(np.asarray(sols), sols.q)
    with pytest.warns(DeprecationWarning):
        assert sols.shape == sols.q.shape
    with pytest.warns(DeprecationWarning):
        assert np.array_equal(sols[0], sols.q[0]) and np.array_equal(sols[:, 1], sols.q[:, 1])
    with pytest.warns(DeprecationWarning):
        assert [tuple(r) for r in sols] == [tuple(r) for r in sols.q]
    with pytest.warns(DeprecationWarning):
        assert np.allclose(sols - sols.q[0], sols.q - sols.q[0])
    assert len(sols) == sols.count  # the count: not a deprecated use
    with pytest.raises(AttributeError):
        _ = sols.no_such_field


def test_the_solutions_keep_their_own_target_and_reference():
    # Reusing T or q after the call must not change the result's lazy residuals.
    robot = dharm.load("ur5")
    q = np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2])
    T = robot.fk(q)
    sols = robot.ik_all(T, q)
    T[:3, 3] += 0.5
    q[:] = 0.0
    assert sols.residuals.max() < 1e-9 and sols.q_ref[0] == 0.3
