"""Tracking a Cartesian path: the guarded controller against the naive baselines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dharm
from dharm.errors import InputError, ShapeError
from dharm.motion import line
from dharm.motion.tracking import Trajectory, track
from dharm.singularity import measures

SPEED_TOL = 1e-9  # rounding allowance on |q̇_i| / q̇max_i ≤ 1


def wrist_crossing(name):
    """A 2 s straight line whose joint solution passes within 1e-3 rad of J5 = 0.

    From q_a (J5 = +0.15) to the pose of q_b (J5 = −0.15, J4 turned by −0.02 rad so that
    the line misses the singular pose by a hair instead of running through it, which is
    the case that whips the wrist).
    """
    robot = dharm.load(name)
    if name == "ur5":
        qa = np.array([0.0, -1.2, 1.4, -1.6, 0.15, 0.3])
    else:
        qa = np.array([0.0, 0.5, -2.0, -1.0, 0.15, 0.2])
    qb = qa.copy()
    qb[4] = -0.15
    qb[3] -= 0.02
    return robot, line(robot.fk(qa), robot.fk(qb), 2.0), qa


def elbow_stretch():
    """LWR4 moving its tool straight away from the shoulder until 20 mm past full reach.

    Returns robot, path, q0 and the feasible samples: wrist centre at least 5 mm inside
    the reach (J4 → 0 there), where the guarded tracker must stay on the path.
    """
    robot = dharm.load("lwr4")
    q0 = np.array([0.2, 0.6, 0.3, -1.3, 0.2, 0.9, 0.1])
    frames = robot.joint_frames(q0)
    shoulder, wrist = frames[1, :3, 3], frames[5, :3, 3]
    reach = 0.400 + 0.390  # shoulder–elbow + elbow–wrist [m]
    u = (wrist - shoulder) / np.linalg.norm(wrist - shoulder)
    T_start = robot.fk(q0)
    T_end = T_start.copy()
    T_end[:3, 3] += (reach - np.linalg.norm(wrist - shoulder) + 0.020) * u
    path = line(T_start, T_end, 2.0)
    wrists = path.poses[:, :3, 3] - T_start[:3, 3] + wrist  # orientation is constant
    feasible = np.linalg.norm(wrists - shoulder, axis=1) <= reach - 0.005
    return robot, path, q0, feasible, reach


def assert_sane(traj: Trajectory, robot):
    for name in ("q", "qd", "pos_error", "rot_error", "sigma_min", "parallel_index"):
        assert np.isfinite(getattr(traj, name)).all(), name
    M = len(traj.t)
    assert traj.q.shape == traj.qd.shape == (M, robot.n)
    assert traj.pos_error.shape == traj.condition.shape == (M,)
    np.testing.assert_allclose(np.diff(traj.t), traj.t[1] - traj.t[0])


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_scenario_really_passes_the_wrist_singularity(name):
    robot, path, q0 = wrist_crossing(name)
    exact = robot.ik_path(path.poses, q0)
    ok = exact.success
    assert ok.mean() > 0.98  # a few samples right at the singularity may be missed
    assert np.abs(exact.q[ok, 4]).min() < 1e-3
    # The exact joint path whips the wrist far beyond its speed limits.
    both = ok[1:] & ok[:-1]
    speeds = np.abs(np.diff(exact.q, axis=0))[both] / path.dt
    assert (speeds / robot.qd_max).max() > 20


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_guarded_crosses_the_wrist_within_speed_limits(name):
    robot, path, q0 = wrist_crossing(name)
    traj = track(robot, path, q0)
    assert_sane(traj, robot)
    assert traj.controller == "guarded"
    assert traj.peak_speed_ratio <= 1.0 + SPEED_TOL
    assert (np.abs(traj.qd) <= robot.qd_max * (1 + SPEED_TOL)).all()
    assert traj.peak_pos_error < 1e-3
    assert traj.completed, traj.reason
    assert traj.reason.startswith("completed")
    assert traj.min_sigma < 0.01  # it did go through the singular region
    assert traj.limit_violations == 0


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_pinv_baseline_breaks_the_speed_limits(name):
    robot, path, q0 = wrist_crossing(name)
    traj = track(robot, path, q0, "pinv")
    assert_sane(traj, robot)
    assert traj.peak_speed_ratio > 5
    assert traj.speed_violations > 0
    assert "speed limits" in traj.reason and "'pinv'" in traj.reason


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_fixed_damping_stays_finite(name):
    robot, path, q0 = wrist_crossing(name)
    traj = track(robot, path, q0, "dls")
    assert_sane(traj, robot)
    assert traj.completed
    assert traj.peak_pos_error < 5e-3
    assert (traj.damping[:-1] == 0.05).all()


def test_elbow_stretch_stops_at_the_reachable_end():
    robot, path, q0, feasible, reach = elbow_stretch()
    traj = track(robot, path, q0)
    assert_sane(traj, robot)
    assert traj.peak_speed_ratio <= 1.0 + SPEED_TOL
    N = len(path)
    assert traj.pos_error[:N][feasible].max() < 1e-3
    assert not traj.completed
    assert "out of reach" in traj.reason
    assert len(traj.t) == N + round(0.5 * path.duration / path.dt)
    # The arm ends stretched (J4 ≈ 0), wrist centre at full reach, tool as close to the
    # unreachable end as the reach allows (20 mm short, give or take the orientation).
    frames = robot.joint_frames(traj.q[-1])
    assert abs(np.linalg.norm(frames[5, :3, 3] - frames[1, :3, 3]) - reach) < 1e-3
    assert abs(traj.q[-1, 3]) < 0.05
    assert 0.015 < traj.pos_error[-1] < 0.021
    # Critical: the self-motion holds the watched elbow pair apart only as far as the
    # reach allows.
    assert traj.min_sigma < 0.005


def test_elbow_stretch_pinv_goes_wild():
    robot, path, q0, feasible, _ = elbow_stretch()
    traj = track(robot, path, q0, "pinv")
    assert_sane(traj, robot)
    assert not traj.completed
    assert traj.peak_speed_ratio > 1


def test_feasible_path_is_tracked_tightly_by_every_controller():
    robot = dharm.load("ur5")
    q0 = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    A = robot.fk(q0)
    B = dharm.se3.pose([0.1, -0.15, 0.08], rotvec=[0.2, -0.1, 0.3]) @ A
    B[:3, 3] = A[:3, 3] + [0.1, -0.15, 0.08]
    path = line(A, B, 2.0)
    for controller in ("pinv", "dls", "guarded"):
        traj = track(robot, path, q0, controller)
        assert traj.completed
        assert len(traj.t) == len(path)  # no overrun needed
        assert traj.peak_pos_error < 1e-4
        assert traj.peak_rot_error < 1e-4
        assert traj.peak_speed_ratio < 1
        # Undamped away from singularities: the same answer as the pseudo-inverse.
        if controller == "guarded":
            assert (traj.damping == 0).all()


def test_speed_scaling_falls_behind_then_catches_up():
    robot = dharm.load("ur5")
    q0 = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [0.25, -0.3, 0.15]
    path = line(A, B, 0.3)  # too fast for 180°/s joints
    free = track(robot, path, q0, "pinv")
    assert free.peak_speed_ratio > 1
    traj = track(robot, path, q0)
    assert traj.peak_speed_ratio <= 1.0 + SPEED_TOL
    assert (traj.speed_scale < 1).any()
    assert traj.peak_pos_error > free.peak_pos_error  # it fell behind …
    assert traj.completed  # … and caught up in the overrun
    assert traj.duration > path.duration
    assert "after the path's end" in traj.reason


def test_overrun_exhausted_says_not_completed():
    robot = dharm.load("ur5")
    q0 = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [0.25, -0.3, 0.15]
    traj = track(robot, line(A, B, 0.3), q0, overrun=0)
    assert not traj.completed
    assert traj.reason.startswith("not completed")
    assert len(traj.t) == len(line(A, B, 0.3))


def test_position_limits_are_enforced_and_reported():
    robot = dharm.load("ur5")
    q0 = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    A = robot.fk(q0)
    B = dharm.se3.pose([0.1, -0.15, 0.08], rotvec=[0.2, -0.1, 0.3]) @ A
    B[:3, 3] = A[:3, 3] + [0.1, -0.15, 0.08]
    path = line(A, B, 2.0)  # J3 runs from 1.6 down to about 1.26
    qlim = robot.qlim.copy()
    qlim[2] = [1.4, 2 * math.pi]
    narrow = robot.replace(qlim=qlim)
    naive = track(narrow, path, q0, "pinv")
    assert naive.limit_violations > 0
    assert "outside the joint limits" in naive.reason
    traj = track(narrow, path, q0)
    assert traj.limit_violations == 0
    assert traj.q[:, 2].min() >= 1.4
    assert traj.q[-1, 2] == pytest.approx(1.4)
    assert not traj.completed
    assert "J3 stopped at a position limit" in traj.reason


def test_task_weights_keep_the_heavy_axis():
    robot, path, q0 = wrist_crossing("ur5")

    def peak_z_error(traj):
        N = min(len(path), len(traj.t))
        z = robot.fk(traj.q[:N])[:, 2, 3]
        return np.abs(z - path.poses[:N, 2, 3]).max()

    even = track(robot, path, q0, task_weights=[1, 1, 1, 1, 1, 1])
    z_first = track(robot, path, q0, task_weights=[1, 1, 100, 0.1, 0.1, 0.1])
    assert even.peak_speed_ratio <= 1 + SPEED_TOL
    assert z_first.peak_speed_ratio <= 1 + SPEED_TOL
    assert peak_z_error(z_first) < 0.5 * peak_z_error(even)


def test_null_space_motion_climbs_manipulability_and_holds_the_tool():
    robot = dharm.load("lwr4")
    q0 = np.array([0.2, 0.6, 0.3, -1.3, 0.2, 0.15, 0.1])
    T = robot.fk(q0)
    path = line(T, T, 1.0)
    held = track(robot, path, q0, nullspace=None)
    np.testing.assert_array_equal(held.q[-1], q0)
    moved = track(robot, path, q0, nullspace="manipulability")
    assert moved.peak_pos_error < 1e-6
    assert moved.peak_rot_error < 1e-6
    w = measures(robot, moved.q[[0, -1]]).manipulability
    assert w[1] > w[0]
    assert np.abs(moved.q[-1] - q0).max() > 1e-3  # the arm did move, inside its null space
    assert moved.peak_speed_ratio <= 0.5 + SPEED_TOL


def test_null_space_parallel_measure_spreads_the_watched_axes():
    robot = dharm.load("lwr4")
    q0 = np.array([0.2, 0.6, 0.3, -1.3, 0.2, 0.15, 0.1])  # J5 ∥ J7 within 9°
    T = robot.fk(q0)
    traj = track(robot, line(T, T, 1.0), q0, nullspace="parallel", nullspace_gain=2.0)
    # The self-motion runs at up to half the speed limits: its second-order drift, caught
    # by the feedback, stays at micrometres.
    assert traj.peak_pos_error < 1e-5
    assert traj.parallel_index[0] > 0.98 and traj.parallel_index[-1] < 0.95
    assert traj.peak_speed_ratio < 0.51  # half the limits, plus the feedback's share


def test_trajectory_is_immutable_and_summarises():
    robot, path, q0 = wrist_crossing("ur5")
    traj = track(robot, path, q0)
    with pytest.raises(AttributeError):
        traj.completed = False
    s = traj.summary()
    assert s["completed"] is True
    assert s["peak_speed_ratio"] == traj.peak_speed_ratio
    assert s["min_sigma"] == traj.min_sigma == traj.sigma_min.min()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"controller": "jacobian"}, "controller"),
        ({"gain": 0.0}, "gain"),
        ({"gain": -1.0}, "gain"),
        ({"damping": 0.0}, "damping"),
        ({"damping": float("nan")}, "damping"),
        ({"sigma_damping": -0.1}, "sigma_damping"),
        ({"overrun": -1.0}, "overrun"),
        ({"tol_pos": 0}, "tol_pos"),
        ({"task_weights": [1, 1, 1]}, "task_weights"),
        ({"task_weights": [1, 1, 1, 0, 1, 1]}, r"task_weights\[3\]"),
        ({"nullspace": "wiggle"}, "nullspace"),
        ({"nullspace_from": 1.0}, "nullspace_from"),
        ({"nullspace_from": "high"}, "nullspace_from"),
        ({"p_penalty": float("inf")}, "p_penalty"),
        ({"p_horizon": 0.0}, "p_horizon"),
        ({"speed": 2.0}, "speed"),
    ],
)
def test_bad_options_name_the_option(kwargs, match):
    robot, path, q0 = wrist_crossing("ur5")
    with pytest.raises(InputError, match=match):
        track(robot, path, q0, **kwargs)


def test_bad_start_names_the_problem():
    robot, path, q0 = wrist_crossing("ur5")
    with pytest.raises(ShapeError, match="q0"):
        track(robot, path, q0[:5])
    bad = q0.copy()
    bad[2] = np.nan
    with pytest.raises(InputError, match=r"q0\[2\]"):
        track(robot, path, bad)
    narrow = robot.replace(qlim=np.tile([-1.0, 1.0], (6, 1)))
    with pytest.raises(InputError, match="joint J2 = -1.2 is outside its limits"):
        track(narrow, path, q0)
    with pytest.raises(InputError, match="path"):
        track(robot, path.poses, q0)


# --------------------------------------------------------------------------- avoidance
def alignment_crossing(name, joint, start, sweep=0.3, duration=4.0):
    """A line from q_a (joint = +sweep) to the pose of q_b (joint = −sweep): the plain
    pseudo-inverse follows it through joint = 0, where two watched axes line up (J6 = 0:
    J5 ∥ J7; J2 = 0: J1 ∥ J3) while the 7-axis arm stays full rank."""
    robot = dharm.load(name)
    qa = np.array(start, dtype=float)
    j = robot.joint_index(joint)
    qa[j] = sweep
    qb = qa.copy()
    qb[j] = -sweep
    return robot, line(robot.fk(qa), robot.fk(qb), duration), qa


@pytest.mark.parametrize(
    ("name", "joint"), [("lwr4", "J6"), ("iiwa14", "J6"), ("humanoid7", "J6"), ("lwr4", "J2")]
)
@settings(max_examples=4, deadline=None, derandomize=True)
@given(
    d1=st.floats(-0.3, 0.3),
    d3=st.floats(-0.3, 0.3),
    j4=st.floats(-1.5, -1.1),
)
def test_guarded_self_motion_keeps_watched_pairs_out_of_critical(name, joint, d1, d3, j4):
    robot, path, q0 = alignment_crossing(name, joint, [0.2 + d1, 0.6, 0.3 + d3, j4, 0.2, 0.9, 0.1])
    plain = track(robot, path, q0, "pinv")
    assert plain.peak_parallel_index > 0.999  # the scenario does drive the pair into line
    traj = track(robot, path, q0)
    assert_sane(traj, robot)
    assert traj.completed, traj.reason
    assert traj.peak_parallel_index <= 0.99
    assert traj.peak_pos_error <= 1e-4
    assert traj.peak_speed_ratio <= 1.0 + SPEED_TOL
    assert traj.limit_violations == 0
    # Without the self-motion the guarded tracker goes through the alignment as well.
    assert track(robot, path, q0, nullspace=None).peak_parallel_index > 0.999


def test_replanning_and_tracking_share_one_self_motion():
    # The same objective and projector: on the same path both keep P at its start value.
    from dharm.motion.replanning import replan

    robot, path, q0 = alignment_crossing("humanoid7", "J6", [0.2, 0.6, 0.3, -1.3, 0.2, 0.9, 0.1])
    traj = track(robot, path, q0)
    plan = replan(robot, path, q0, strategy="nullspace").candidates[0]
    P_plan = plan.report.summary()["peak_parallel_index"]
    assert traj.peak_parallel_index <= 0.99 and P_plan <= 0.99
    assert abs(traj.peak_parallel_index - P_plan) < 0.01


def test_jitter_is_the_rms_joint_acceleration():
    robot, path, q0 = wrist_crossing("ur5")
    runs = {c: track(robot, path, q0, c) for c in ("pinv", "dls", "guarded")}
    for traj in runs.values():
        qd = traj.qd[:-1]
        expected = np.sqrt(np.mean((np.diff(qd, axis=0) / path.dt) ** 2, axis=0))
        np.testing.assert_allclose(traj.jitter, expected)
        assert traj.jitter.shape == (robot.n,)
        assert traj.summary()["peak_jitter"] == traj.peak_jitter == traj.jitter.max()
    # The wrist flip of the plain pseudo-inverse is thousands of times rougher.
    assert runs["pinv"].peak_jitter > 100 * runs["guarded"].peak_jitter
    # A constant-velocity command has no jitter.
    T = robot.fk(q0)
    still = track(robot, line(T, T, 0.2), q0, "pinv")
    np.testing.assert_allclose(still.jitter, 0.0, atol=1e-9)


def test_p_penalty_trades_accuracy_for_distance_from_alignment():
    robot, path, q0 = wrist_crossing("ur5")
    plain = track(robot, path, q0)
    held = track(robot, path, q0, p_penalty=1000.0, p_horizon=0.1)
    assert_sane(held, robot)
    assert plain.peak_parallel_index > 0.999
    assert held.peak_parallel_index < 0.99  # kept J5 away from 0 …
    assert held.min_sigma > 10 * plain.min_sigma
    assert held.peak_pos_error > plain.peak_pos_error  # … at a cost in accuracy, reported
    assert held.peak_pos_error < 0.25  # bounded (the path's own length is 0.1 m scale)
    assert held.peak_speed_ratio <= 1.0 + SPEED_TOL
    # Off by default, and a weight of 0 is the plain guarded tracker.
    np.testing.assert_array_equal(track(robot, path, q0, p_penalty=0.0).q, plain.q)
    with pytest.raises(InputError, match="p_penalty"):
        track(robot, path, q0, p_penalty=-1.0)
