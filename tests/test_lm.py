"""The one SVD, Cholesky and Levenberg–Marquardt kernels (`kernels.linalg`, `kernels.lm`)."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.kernels import linalg, lm
from dharm.se3 import pose_error

ALL_ROWS = np.ones(6)


@pytest.mark.parametrize("shape", [(6, 7), (6, 6), (4, 6), (3, 9)])
def test_jacobi_matches_numpy_and_accumulates_an_orthogonal_rotation(shape):
    rng = np.random.default_rng(3)
    W0 = rng.standard_normal(shape)
    W0[-1] = W0[0] + 1e-9 * W0[-1]  # a nearly dependent row: tiny singular value
    W = W0.copy()
    p, L = shape
    sig2 = np.empty(p)
    Q = np.empty((p, p))
    top = linalg.jacobi(W, p, L, sig2, Q, True)
    expected = np.linalg.svd(W0, compute_uv=False)
    assert np.allclose(np.sort(np.sqrt(sig2))[::-1], expected, rtol=1e-12, atol=1e-14 * expected[0])
    assert top == pytest.approx(expected[0] ** 2, rel=1e-13)
    assert np.allclose(Q @ Q.T, np.eye(p), atol=1e-13)
    assert np.allclose(Q @ W0, W, atol=1e-13)
    G = W @ W.T  # rows mutually orthogonal
    assert np.allclose(G - np.diag(np.diag(G)), 0.0, atol=1e-12 * expected[0] ** 2)


def test_jacobi_lanes_equals_single():
    rng = np.random.default_rng(4)
    K = 5
    W0 = rng.standard_normal((6, 7, K))
    W0[:, :, 2] = 0.0  # an idle lane stays zero
    sig2 = np.empty((6, K))
    linalg.jacobi_lanes(W0.copy(), 6, 7, sig2)
    for lane in range(K):
        one = np.empty(6)
        linalg.jacobi(W0[:, :, lane].copy(), 6, 7, one, np.empty((6, 6)), False)
        assert np.array_equal(sig2[:, lane], one)
    assert (sig2[:, 2] == 0.0).all()


def test_cholesky_solves_and_refuses_indefinite():
    rng = np.random.default_rng(5)
    A = rng.standard_normal((7, 7))
    H = A @ A.T + 0.1 * np.eye(7)
    g = rng.standard_normal(7)
    x = np.empty(7)
    assert linalg.cholesky_solve(H.copy(), g, 7, x)
    assert np.allclose(H @ x, g, rtol=1e-10, atol=1e-12)
    assert not linalg.cholesky_solve(-H, g, 7, x)


def test_damped_solve_matches_the_normal_equations():
    rng = np.random.default_rng(6)
    J = rng.standard_normal((6, 7))
    sw = rng.random(6) + 0.5
    blocked = np.array([False, True, False, False, False, False, True])
    b = rng.standard_normal(6)
    y = np.empty(6)
    assert linalg.damped_solve(J, sw, blocked, b, 1e-3, y, np.empty((6, 6)))
    Jw = sw[:, None] * J[:, ~blocked]
    assert np.allclose((Jw @ Jw.T + 1e-3 * np.eye(6)) @ y, b, atol=1e-10)


def test_pose_residual_is_the_rotation_vector():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    for angle in (0.0, 1e-9, 0.7, np.pi - 1e-7, np.pi):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        A = np.eye(4)
        A[:3, 3] = rng.standard_normal(3)
        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(angle * axis).as_matrix()
        T[:3, 3] = A[:3, 3] + [0.1, 0.0, -0.2]
        e = np.empty(6)
        dp, ang = linalg.pose_residual(T, A, e)
        assert dp == pytest.approx(np.hypot(0.1, 0.2), rel=1e-14)
        assert ang == pytest.approx(angle, abs=1e-7)
        assert np.allclose(e[:3], [0.1, 0.0, -0.2], atol=1e-15)
        # The rotation vector up to the sign ambiguity at exactly π.
        assert np.allclose(e[3:], angle * axis, atol=1e-6) or (
            angle == np.pi and np.allclose(e[3:], -angle * axis, atol=1e-6)
        )


def _descend(robot, T, q0, held, max_iter=100):
    return lm.descend_once(
        robot.F, robot._types, T, q0, robot.qlim, ALL_ROWS, held, 1e-10, 1e-10, max_iter, True
    )


def test_descend_reaches_a_nearby_target():
    robot = dharm.load("panda")
    q_true = robot.random_q(1, seed=8)[0]
    T = robot.fk(q_true)
    q0 = q_true + 0.05
    q, it, pos, ang, ok = _descend(robot, T, q0, np.zeros(robot.n, dtype=bool))
    assert ok and 0 < it <= 100
    dp, dr = pose_error(robot.fk(q), T)
    assert dp <= 1e-10 and dr <= 1e-10
    assert robot.within_limits(q)


def test_held_joints_never_move_and_the_others_still_solve():
    robot = dharm.load("panda")  # 7 joints: holding one leaves 6 for a 6-D target
    q_true = robot.random_q(1, seed=9)[0]
    T = robot.fk(q_true)
    held = np.zeros(robot.n, dtype=bool)
    held[2] = True
    q0 = q_true + 0.04
    q0[2] = q_true[2]  # the held joint already where the target needs it
    q, _it, _pos, _ang, ok = _descend(robot, T, q0, held)
    assert q[2] == q0[2]
    assert ok
    assert pose_error(robot.fk(q), T)[0] <= 1e-10


def test_holding_every_joint_changes_nothing():
    robot = dharm.load("ur5")
    q0 = robot.random_q(1, seed=10)[0]
    T = robot.fk(q0 + 0.1)
    q, _it, _pos, _ang, ok = _descend(robot, T, q0, np.ones(robot.n, dtype=bool), max_iter=20)
    assert np.array_equal(q, q0)
    assert not ok


def test_held_joint_lowers_the_error_of_the_rest():
    # A target the held arm cannot meet exactly: the error still falls from the start.
    robot = dharm.load("ur5")
    q_true = robot.random_q(1, seed=11)[0]
    T = robot.fk(q_true)
    q0 = q_true + 0.2
    held = np.zeros(robot.n, dtype=bool)
    held[0] = True
    q, _it, pos, ang, _ok = _descend(robot, T, q0, held)
    start = pose_error(robot.fk(q0), T)
    assert q[0] == q0[0]
    assert pos + ang < start[0] + start[1]


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_polish_takes_descends_steps(name):
    # lm.polish is descend with nothing held and no limits: the same q from candidates a
    # little off their target (and from one far off, which may fail).
    r = dharm.load(name)
    rng = np.random.default_rng(11)
    held = np.zeros(r.n, dtype=np.bool_)
    met = 0
    for scale in (1e-7, 1e-5, 1e-3, 0.3):
        q_star = rng.uniform(r.qlim[:, 0], r.qlim[:, 1])
        T = r.fk(q_star)
        q0 = q_star + scale * rng.standard_normal(r.n)
        a, b = q0.copy(), q0.copy()
        ok = lm.polish(r.F, r.joint_codes, T, a, ALL_ROWS, 1e-9, 1e-9, 8)
        _, _, _, ok_d = lm.descend(
            r.F, r.joint_codes, T, b, r.qlim, ALL_ROWS, held, 1e-9, 1e-9, 8, False,
            lm.workspace(r.n),
        )  # fmt: skip
        # The same steps; kernels compiled apart (the shipped ones were) may round an
        # operation differently, and on a 7-axis arm that drift grows along the null space
        # over the iterations (9e-12 rad seen); a held joint or a limit moves q far more.
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
        assert ok == ok_d
        met += ok
    assert met >= 3
