"""Screening, replanning and escapes: the warning comes first, the tool stays on the path."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.motion import line
from dharm.motion.replanning import replan
from dharm.motion.screening import UNREACHABLE, screen
from dharm.se3 import pose_error
from dharm.singularity.escapes import escape, joint_gradient, nullspace_escape
from dharm.singularity.measures import measures


def wrist_crossing(name="ur5"):
    robot = dharm.load(name)
    qa = np.array(
        [0.0, -1.2, 1.4, -1.6, 0.3, 0.3] if name == "ur5" else [0.0, 0.5, -1.0, 0.3, 0.3, 0.3]
    )
    qb = qa.copy()
    qb[4] = -0.3
    return robot, line(robot.fk(qa), robot.fk(qb), 2.0), qa


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_wrist_crossing_warns_before_critical(name):
    robot, path, q0 = wrist_crossing(name)
    rep = screen(robot, path, q0)
    assert not rep.safe
    assert 0 <= rep.first_warning < rep.first_critical
    assert rep.lead_samples == rep.first_critical - rep.first_warning
    assert rep.lead_seconds == pytest.approx(rep.lead_samples * path.dt)
    assert rep.measures.parallel_index.shape == (len(path),)
    assert any("critical" in r for r in rep.reasons)


def test_screen_needs_speed_within_limits_on_a_calm_path():
    robot = dharm.load("ur5")
    q0 = np.array([0.0, -1.2, 1.4, -1.6, -1.5, 0.3])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [0.05, 0.05, 0.0]
    rep = screen(robot, line(A, B, 2.0), q0)
    assert rep.safe and rep.first_warning == -1 and rep.lead_samples == -1
    assert (rep.speed_ratio < 1).all()


def test_unreachable_samples_are_marked():
    robot = dharm.load("ur5")
    q0 = np.array([0.0, -1.2, 1.4, -1.6, -1.5, 0.3])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [2.0, 0.0, 0.0]
    rep = screen(robot, line(A, B, 1.0, dt=0.01), q0)
    assert (rep.states == UNREACHABLE).any() and not rep.safe
    assert rep.first_critical >= 0 and rep.first_warning <= rep.first_critical


def test_screen_is_fast_enough_to_be_batch_code():
    """Not a timing test: the screen of 500 samples runs through one IK path call."""
    robot = dharm.load("humanoid7")
    q0 = np.array([0.2, 0.5, 0.1, -1.0, 0.2, 0.6, 0.1])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [0.05, 0.0, 0.02]
    rep = screen(robot, line(A, B, 0.5), q0)
    assert rep.q.shape == (501, 7)


def test_nullspace_replan_keeps_the_tool_on_the_path():
    robot = dharm.load("lwr4")
    qa = np.array([0.3, 0.15, 0.4, -1.2, 0.3, 0.8, 0.2])
    qb = qa.copy()
    qb[1] = -0.15
    path = line(robot.fk(qa), robot.fk(qb), 1.0)
    res = replan(robot, path, qa, strategy="nullspace")
    cand = res.candidates[0]
    assert cand.strategy == "nullspace" and cand.deviation <= 1e-6
    dp, _ = pose_error(robot.fk(cand.report.q), path.poses)
    assert dp.max() <= 1e-6
    assert res.message


def test_start_outside_the_limits_is_refused():
    robot = dharm.load("puma560")
    q0 = np.array([0.0, -1.2, 1.4, -1.6, 0.3, 0.3])
    with pytest.raises(dharm.InputError, match="J2"):
        screen(robot, line(robot.fk(q0), robot.fk(q0), 1.0), q0)


def test_offset_replan_deviates_by_the_offset():
    robot, path, q0 = wrist_crossing()
    res = replan(robot, path, q0, strategy="offset", offset=0.0005)
    assert len(res.candidates) == 2  # both signs along the tool z axis
    assert all(abs(c.deviation - 0.0005) < 1e-12 for c in res.candidates)


def test_escape_is_the_best_sample_and_honest():
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 1e-3, 0.3])
    e = escape(robot, robot.fk(q), q, 0.005)
    assert e.reached.any()
    assert e.value == pytest.approx(np.nanmin(e.values))
    assert e.improvement >= 0 and e.value <= e.value_now
    # 5 mm at a fixed orientation barely unwinds the wrist: P stays above 0.99.
    assert e.value > 0.99


def test_escape_refuses_q_now_whose_tool_is_not_at_the_target():
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 1e-3, 0.3])
    T = robot.fk(q)
    far = T.copy()
    far[:3, 3] += [0.06, 0, 0]  # 60 mm off: more than the 5 mm margin
    with pytest.raises(dharm.InputError, match="60 mm") as info:
        escape(robot, far, q, 0.005)
    assert "q_now" in str(info.value) and "T_target" in str(info.value)
    turned = T @ dharm.se3.pose(rpy=[0, 0, 0.2])  # the tool turned 0.2 rad
    with pytest.raises(dharm.InputError, match="11.5°"):
        escape(robot, turned, q, 0.005)
    near = T.copy()
    near[:3, 3] += [0.004, 0, 0]  # within the margin: the arm tracking a little behind
    assert escape(robot, near, q, 0.005).reached.any()


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "humanoid7"])
def test_nullspace_escape_undoes_a_shoulder_alignment(name):
    robot = dharm.load(name)
    q = np.array([0.3, 1e-3, 0.4, -1.0, 0.3, 0.8, 0.2])
    e = nullspace_escape(robot, q)
    assert e.reached_below and e.p_end < 0.95 <= e.p_start
    assert e.tool_drift <= 1e-6 and e.rot_drift <= 1e-6


def test_nullspace_escape_says_a_stretched_elbow_cannot_be_undone():
    robot = dharm.load("lwr4")
    q = np.array([0.3, 0.5, 0.4, 1e-3, 0.3, 0.8, 0.2])
    e = nullspace_escape(robot, q)
    assert not e.reached_below and "not below" in e.reason
    assert e.tool_drift <= 1e-6


def test_joint_gradient_improves_the_measure():
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 0.05, 0.3])
    g = joint_gradient(robot, q, measure="sigma_min")
    before = measures(robot, q).sigma_min
    after = measures(robot, q + 0.01 * g).sigma_min
    assert after > before and np.linalg.norm(g) == pytest.approx(1.0)


def test_joint_gradient_in_null_space_keeps_the_tool():
    robot = dharm.load("lwr4")
    q = np.array([0.3, 0.1, 0.4, -1.0, 0.3, 0.8, 0.2])
    g = joint_gradient(robot, q, nullspace=True)
    J = robot.jacobian(q)
    assert np.abs(J @ g).max() < 1e-9


@pytest.mark.parametrize(
    "call",
    [
        lambda r, q: escape(r, r.fk(q), q, margin=0),
        lambda r, q: escape(r, r.fk(q), q, measure="speed"),
        lambda r, q: escape(r, r.fk(q), q, joints=["J9", "J1"]),
        lambda r, q: joint_gradient(r, q, nullspace=True),
        lambda r, q: nullspace_escape(r, q),
        lambda r, q: replan(r, line(r.fk(q), r.fk(q + 0.01), 1.0), q, strategy="teleport"),
    ],
)
def test_bad_input(call):
    robot = dharm.load("ur5")
    with pytest.raises(dharm.DharmError):
        call(robot, np.array([0.0, -1.2, 1.4, -1.6, 0.3, 0.3]))


@pytest.mark.parametrize(
    "warn, critical", [(0.99, 0.95), (0.95, 1.5), (-0.1, 0.99), ("high", 0.99)]
)
def test_screen_names_its_own_threshold_shortcuts(warn, critical):
    # Was "thresholds: expected p_warning ≤ p_critical …": names screen's caller never typed.
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 0.3, 0.3])
    path = line(robot.fk(q), robot.fk(q), 0.01, dt=0.005)
    with pytest.raises(dharm.InputError) as info:
        dharm.screen(robot, path, q, warn=warn, critical=critical)
    assert str(info.value).startswith("warn, critical: expected 0 ≤ warn ≤ critical ≤ 1")
    assert f"warn={warn!r}, critical={critical!r}" in str(info.value)


def test_a_nullspace_plan_is_what_the_check_executes():
    from dharm.app.pipeline import run_check
    from dharm.app.task import task_from_dict

    data = {
        "robot": "lwr4",
        "units": {"length": "m", "angle": "rad"},
        "start": [0.3, 0.15, 0.4, -1.2, 0.3, 0.8, 0.2],
        "path": [{"type": "line", "by": {"xyz": [0.0, 0.06, 0.0]}, "duration": 1.0}],
        "strategy": "nullspace",
    }
    result = run_check(task_from_dict(data, where="test"))
    # The start holds J2 near 0 (J1 ∥ J3 close): the plain plan fails its screen, and
    # the self-motion plan keeps the tool on the path within the joint speed limits,
    # so it is the trajectory the check executes, as planned.
    assert not result.screen.safe
    plan = result.replan
    assert plan is not None and plan.strategy == "nullspace"
    assert (plan.report.speed_ratio <= 1.0).all()
    assert plan.report.measures.parallel_index.max() < result.screen.measures.parallel_index.max()
    traj = result.trajectory
    assert traj.controller == "nullspace plan"
    assert traj.peak_pos_error <= 1e-6 and np.array_equal(traj.q, plan.q)


def test_strategies_are_one_table_of_one_interface():
    from dharm.motion.replanning import STRATEGIES, Strategy

    assert list(STRATEGIES) == ["nullspace", "offset", "detour"]
    for name, strategy in STRATEGIES.items():
        assert isinstance(strategy, Strategy) and strategy.name == name
    ur5, lwr4 = dharm.load("ur5"), dharm.load("lwr4")
    assert STRATEGIES["nullspace"].unavailable(ur5) and not STRATEGIES["nullspace"].unavailable(
        lwr4
    )
    with pytest.raises(dharm.InputError, match="strategy"):
        replan(ur5, dharm.motion.line(np.eye(4), np.eye(4), 0.1), np.zeros(6), strategy="sideways")


def test_joint_gradient_of_p_is_the_exact_slope_and_lowers_p():
    # The closed-form gradient of P agrees with central differences of the measure.
    robot = dharm.load("ur5")
    q = np.array([0.2, -1.2, 1.4, -1.6, 0.3, 0.3])
    g = joint_gradient(robot, q)  # measure="parallel_index"
    eps = 1e-6
    fd = np.array(
        [
            (
                measures(robot, q - eps * e).parallel_index
                - measures(robot, q + eps * e).parallel_index
            )
            / (2 * eps)
            for e in np.eye(robot.n)
        ]
    )
    assert np.allclose(g, fd / np.linalg.norm(fd), atol=1e-6)
    assert measures(robot, q + 0.01 * g).parallel_index < measures(robot, q).parallel_index
