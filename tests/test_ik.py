"""Numerical IK: round trips, honest failures, options and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.se3 import pose, pose_error

MODELS = dharm.list_models()


def verified(robot, T, Q, tol=1e-6):
    """Independent check: FK through the public API, pose_error and the limits."""
    dp, dr = pose_error(robot.fk(Q), T)
    return (dp <= tol) & (dr <= tol) & robot.within_limits(Q)


@pytest.mark.parametrize("name", MODELS)
def test_round_trip_random_configurations(name):
    robot = dharm.load(name)
    q_true = robot.random_q(10_000, seed=11)
    T = robot.fk(q_true)
    res = robot.ik(T, robot.random_q(10_000, seed=12))
    assert res.success.mean() >= 0.999, res.reason[~res.success][:3]
    assert verified(robot, T[res.success], res.q[res.success]).all()
    assert (res.reason[res.success] == "").all() and (res.reason[~res.success] != "").all()


def test_single_equals_batch():
    robot = dharm.load("panda")
    q_true = robot.random_q(20, seed=1)
    T = robot.fk(q_true)
    q0 = robot.random_q(20, seed=2)
    batch = robot.ik(T, q0)
    for i in range(20):
        single = robot.ik(T[i], q0[i])
        assert single.success == batch.success[i]
        assert np.array_equal(single.q, batch.q[i])


def test_seed_makes_restarts_reproducible():
    robot = dharm.load("puma560")
    T = robot.fk(robot.random_q(200, seed=3))
    a = robot.ik(T, seed=5)
    b = robot.ik(T, seed=5)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.restarts, b.restarts)


def test_no_false_success():
    """Half the targets are out of reach or posed by joints outside the limits."""
    robot = dharm.load("lwr4")
    rng = np.random.default_rng(4)
    n = 10_000
    q = robot.random_q(n, seed=5)
    T = robot.fk(q)
    far = rng.random(n) < 0.25
    p = T[far, :3, 3]
    T[far, :3, 3] = 2.0 * p / np.linalg.norm(p, axis=1, keepdims=True)  # reach is 1.18 m
    outside = ~far & (rng.random(n) < 1 / 3)
    wide = q.copy()
    wide[outside] = rng.uniform(-np.pi, np.pi, (outside.sum(), robot.n))
    T[outside] = robot.fk(wide[outside])
    res = robot.ik(T, restarts=5)
    assert far.sum() >= 10 and res.success.sum() >= 10  # neither check below is vacuous
    assert not res.success[far].any()
    assert verified(robot, T[res.success], res.q[res.success]).all()
    assert all("unreachable" in r for r in res.reason[far])


def test_unreachable_reason_names_the_reach():
    robot = dharm.load("ur5")
    res = robot.ik(pose([3.0, 0.0, 0.0]), restarts=2)
    assert not res.success and "unreachable" in res.reason and "reach" in res.reason
    # The figure is the sum of the links and the tool, an upper bound: it must not read as
    # the arm's rated reach (a new user's IRB 140: 1.264 m said, 0.81 m rated).
    assert "a bound above its real reach" in res.reason


def test_joint_limits_in_the_way_is_said():
    robot = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]], qlim=[[-0.1, 0.1], [0.5, 1.0]])
    T = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]]).fk([1.0, 0.2])
    res = robot.ik(T, mask=[1, 1, 0, 0, 0, 0], restarts=5)
    assert not res.success
    assert "joint limits" in res.reason and "J1" in res.reason


def test_limits_off_allows_outside_solutions():
    robot = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]], qlim=[[-0.1, 0.1], [0.5, 1.0]])
    T = robot.fk([1.0, 0.2])
    res = robot.ik(T, mask=[1, 1, 0, 0, 0, 0], joint_limits=False)
    assert res.success and res.pos_error <= 1e-6


def test_position_only_mask():
    robot = dharm.load("ur5")
    target = robot.fk(robot.random_q(seed=6))
    target[:3, :3] = np.eye(3)  # orientation not reachable together with this position? free anyway
    res = robot.ik(target, mask=[1, 1, 1, 0, 0, 0])
    assert res.success and res.pos_error <= 1e-6


def test_a_mask_drops_the_axes_a_planar_arm_cannot_serve():
    robot = dharm.load("planar3")
    T = pose([1.5, 1.0, 0.0], rpy=[0, 0, 0.3])
    res = robot.ik(T, mask=[1, 1, 0, 0, 0, 1])
    assert res.success
    assert pose_error(robot.fk(res.q), T)[0] <= 1e-6


def test_weights_shift_accuracy_between_axes():
    # A 2R arm serves x and y but not also the tool's heading: the weights decide which
    # gives way, and by how much.
    robot = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]], qlim=[[-3, 3], [-3, 3]])
    T = pose([1.2, 0.8, 0.0], rpy=[0, 0, 1.6])
    errors = {}
    for name, w in (
        ("position", [1, 1, 0, 0, 0, 0.01]),
        ("even", [1, 1, 0, 0, 0, 1]),
        ("heading", [0.01, 0.01, 0, 0, 0, 1]),
    ):
        res = robot.ik(T, [0.2, 0.5], weights=w, restarts=5)
        assert not res.success and np.isfinite(res.q).all()
        errors[name] = pose_error(robot.fk(res.q), T)
    pos = [errors[k][0] for k in ("position", "even", "heading")]
    rot = [errors[k][1] for k in ("position", "even", "heading")]
    assert pos[0] < pos[1] < pos[2] and rot[0] > rot[1] > rot[2]
    assert pos[0] < 0.05 * pos[2] and rot[2] < 0.05 * rot[0]  # a 100:1 weight is felt


def test_near_singular_elbow_targets_meet_tight_tolerance():
    robot = dharm.load("lwr4")
    q = robot.random_q(2000, seed=7)
    q[:, 3] = np.random.default_rng(8).uniform(-1e-2, 1e-2, 2000)
    res = robot.ik(robot.fk(q), robot.random_q(2000, seed=9))
    assert res.success.mean() >= 0.999


def test_time_budget_stops_restarts():
    """A target blocked by the limits keeps drawing restarts until the budget is spent."""
    robot = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]], qlim=[[-0.1, 0.1], [0.5, 1.0]])
    T = dharm.Robot.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]]).fk([1.0, 0.2])
    # Ten million restarts would take minutes; the budget stops the rounds (no wall-time
    # assertion: the count of restarts spent shows it stopped early).
    res = robot.ik(T, mask=[1, 1, 0, 0, 0, 0], restarts=10**7, time_budget=0.05)
    assert not res.success and 0 < res.restarts < 10**7 and "time budget" in res.reason


@pytest.mark.parametrize(
    "kwargs",
    [
        {"tol_pos": 0},
        {"tol_rot": -1e-6},
        {"tol_pos": float("nan")},
        {"mask": [0, 0, 0, 0, 0, 0]},
        {"mask": [1, 1, 1]},
        {"weights": [1, 1, 1, 1, 1, -1]},
        {"restarts": -1},
        {"max_iterations": 0},
        {"seed": -3},
        {"time_budget": 0},
    ],
)
def test_bad_options(kwargs):
    robot = dharm.load("ur5")
    with pytest.raises(dharm.InputError):
        robot.ik(robot.fk(np.zeros(6)), **kwargs)


@pytest.mark.parametrize(
    "T",
    [np.eye(3), np.full((4, 4), np.nan), np.diag([1.0, 1.0, -1.0, 1.0]), np.ones((4, 4)), "pose"],
)
def test_bad_targets(T):
    robot = dharm.load("ur5")
    with pytest.raises(dharm.DharmError):
        robot.ik(T)


def test_bad_q0():
    robot = dharm.load("ur5")
    T = robot.fk(np.zeros(6))
    for q0 in ([0.0] * 5, [np.nan] * 6, np.zeros((3, 6))):
        with pytest.raises(dharm.DharmError):
            robot.ik(T, q0)


def test_ik_path_stays_on_branch():
    robot = dharm.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    T0 = robot.fk(q0)
    T_seq = np.repeat(T0[None], 200, axis=0)
    T_seq[:, 2, 3] += np.linspace(0, -0.15, 200)
    res = robot.ik_path(T_seq, q0)
    assert res.success.all() and res.jumps.size == 0 and res.first_failure == -1
    assert verified(robot, T_seq, res.q).all()
    assert np.abs(np.diff(res.q, axis=0)).max() < 0.05


def test_ik_path_reports_where_it_fails():
    robot = dharm.load("ur5")
    q0 = np.array([0.0, -1.2, 1.2, -1.5, -1.5, 0.0])
    T_seq = np.repeat(robot.fk(q0)[None], 50, axis=0)
    T_seq[:, 0, 3] += np.linspace(0, 2.0, 50)  # runs out of the workspace
    res = robot.ik_path(T_seq, q0)
    assert res.first_failure > 0 and not res.success[-1] and "sample" in res.reason
