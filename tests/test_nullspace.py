"""The one self-motion: alignment objective, its exact gradient, the projector, the step rule."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dharm
from dharm.kernels import nullspace as ns
from dharm.singularity.measures import watched_pairs

ROBOTS = ("lwr4", "humanoid7", "panda", "stanford")


@pytest.fixture(scope="module")
def robots():
    return {name: dharm.load(name) for name in ROBOTS}


def _fd(robot, q, fun, h=1e-6):
    out = np.empty(robot.n)
    for k in range(robot.n):
        x = q.copy()
        x[k] += h
        up = fun(robot.jacobian(x))
        x[k] -= 2 * h
        out[k] = (up - fun(robot.jacobian(x))) / (2 * h)
    return out


@settings(max_examples=12, deadline=None, derandomize=True)
@given(name=st.sampled_from(ROBOTS), seed=st.integers(0, 10_000), p_on=st.sampled_from([0.0, 0.5]))
def test_gradients_match_finite_differences(robots, name, seed, p_on):
    robot = robots[name]
    q = robot.random_q(seed=seed)
    pairs = watched_pairs(robot)
    J = robot.jacobian(q)
    g = np.empty(robot.n)
    ns.alignment_gradient(J, robot.joint_codes, pairs, p_on, g)
    fd = _fd(robot, q, lambda J: ns.alignment(J, robot.joint_codes, pairs, p_on))
    np.testing.assert_allclose(g, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))
    m = np.empty(robot.n)
    ns.manipulability_gradient(J, robot.joint_codes, m, np.empty((6, 6)))

    def half_logdet(J):
        G = J @ J.T
        return 0.5 * np.linalg.slogdet(G + 1e-9 * np.trace(G) * np.eye(6))[1]

    fm = _fd(robot, q, half_logdet)
    np.testing.assert_allclose(m, fm, atol=1e-5 * max(1.0, np.abs(fm).max()))


@settings(max_examples=12, deadline=None, derandomize=True)
@given(name=st.sampled_from(("lwr4", "humanoid7", "panda")), seed=st.integers(0, 10_000))
def test_projector_removes_the_row_space_and_respects_blocked_joints(robots, name, seed):
    robot = robots[name]
    rng = np.random.default_rng(seed)
    q = robot.random_q(seed=int(rng.integers(2**31)))
    J = robot.jacobian(q)
    z = rng.normal(size=robot.n)
    once = z.copy()
    assert ns.project(J, np.zeros(robot.n, dtype=np.bool_), once, np.empty((6, 6)))
    assert np.abs(J @ once).max() < 1e-9 * np.abs(z).max()
    twice = once.copy()
    ns.project(J, np.zeros(robot.n, dtype=np.bool_), twice, np.empty((6, 6)))
    np.testing.assert_allclose(twice, once, atol=1e-9 * np.abs(z).max())
    # A blocked joint: zero there, and no tool motion from the others.
    blocked = np.zeros(robot.n, dtype=np.bool_)
    blocked[rng.integers(robot.n)] = True
    zb = z.copy()
    ns.project(J, blocked, zb, np.empty((6, 6)))
    assert (zb[blocked] == 0).all()
    assert np.abs(J @ zb).max() < 1e-9 * np.abs(z).max()


def test_descend_lowers_the_objective_within_its_budget(robots):
    robot = robots["lwr4"]
    q = np.array([0.2, 0.6, 0.3, -1.3, 0.2, 0.15, 0.1])  # J5 ∥ J7 within 9°
    pairs = watched_pairs(robot)
    J = robot.jacobian(q)
    g, dq = np.empty(7), np.empty(7)
    assert ns.objective_gradient(J, robot.joint_codes, pairs, 0.9, 1.0, 0.0, g, np.empty((6, 6)))
    budget = 0.5 * robot.qd_max * 1e-3
    k = ns.descend(J, np.zeros(7, dtype=np.bool_), g, budget, np.inf, dq, np.empty((6, 6)))
    assert k > 0
    assert np.abs(dq).max() > 0 and (np.abs(dq) <= budget * (1 + 1e-12)).all()
    assert np.isclose(np.abs(dq / budget).max(), 1.0)  # an infinite gain moves at the budget
    f = ns.alignment(J, robot.joint_codes, pairs, 0.9)
    assert ns.alignment(robot.jacobian(q + dq), robot.joint_codes, pairs, 0.9) < f
    # Below the activation nothing pulls.
    far = np.array([0.2, 0.6, 0.3, -1.3, 0.2, 1.2, 0.1])
    ns.alignment_gradient(robot.jacobian(far), robot.joint_codes, pairs, 0.9, g)
    np.testing.assert_array_equal(g, 0.0)
