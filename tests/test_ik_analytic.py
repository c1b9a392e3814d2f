"""Closed-form IK: family detection from geometry, every solution verified and complete."""

from __future__ import annotations

import math
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import dharm
from dharm.ik import analytic
from dharm.kernels.closed_form import subproblems as kernels
from dharm.se3 import pose, pose_error

DEG = math.pi / 180
SIX_AXIS = ["puma560", "example6", "ur5", "ur5e", "ur10"]
SEVEN_AXIS = ["lwr4", "iiwa14", "humanoid7"]
ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"


def wrapped(q):
    return (np.asarray(q) + np.pi) % (2 * np.pi) - np.pi


def angular_distance(Q, q):
    """Largest joint difference modulo 2π between each row of Q and q [rad]."""
    return np.abs(wrapped(Q - q)).max(axis=-1)


def puma_variant():
    """Puma560's DH with joint offsets, a reversed joint, a base and a tool transform."""
    puma = dharm.load("puma560")
    rows = puma.dh.rows.copy()
    rows[:, 0] += np.array([10, -20, 30, 0, 15, -40]) * DEG
    return dharm.Robot.from_dh(
        rows,
        qlim=puma.qlim,
        directions=[1, 1, -1, 1, 1, 1],
        base=pose([0.2, -0.1, 0.5], rpy=[0.3, -0.2, 1.0]),
        tool=pose([0.01, 0.02, 0.15], rpy=[0.5, 0.1, -0.3]),
        name="puma-variant",
    )


def craig_puma():
    """Craig's Puma 560 in the modified convention (rows θ_i, d_i, a_{i-1}, α_{i-1})."""
    table = [
        [0, 0, 0, 0],
        [0, 0, 0, -90 * DEG],
        [0, 0.15, 0.4318, 0],
        [0, 0.4318, 0.0203, -90 * DEG],
        [0, 0, 0, 90 * DEG],
        [0, 0, 0, -90 * DEG],
    ]
    return dharm.Robot.from_dh(table, convention="modified", name="craig-puma")


def ur5_variant():
    """UR5's DH with offsets, two reversed joints, base and tool, named like a Puma."""
    ur5 = dharm.load("ur5")
    rows = ur5.dh.rows.copy()
    rows[:, 0] += np.array([5, -90, 0, 90, 0, 30]) * DEG
    return dharm.Robot.from_dh(
        rows,
        qlim=ur5.qlim,
        directions=[1, -1, 1, 1, -1, 1],
        base=pose([0.0, 0.3, 0.1], rpy=[0.0, 0.0, 2.0]),
        tool=pose([0.0, 0.0, 0.12], rpy=[0.2, 0.0, 0.0]),
        name="puma560",
    )


def make(name):
    if name == "puma-variant":
        return puma_variant()
    if name == "craig-puma":
        return craig_puma()
    if name == "ur5-variant":
        return ur5_variant()
    return dharm.load(name)


# --------------------------------------------------------------------------- detection
@pytest.mark.parametrize(
    ("name", "family"),
    [
        ("puma560", "spherical_6r"),
        ("example6", "spherical_6r"),
        ("ur5", "ur_6r"),
        ("ur5e", "ur_6r"),
        ("ur10", "ur_6r"),
        ("lwr4", "srs_7r"),
        ("iiwa14", "srs_7r"),
        ("humanoid7", "srs_7r"),
        ("panda", None),
        ("stanford", None),
        ("planar3", None),
        ("puma-variant", "spherical_6r"),
        ("craig-puma", "spherical_6r"),
        ("ur5-variant", "ur_6r"),
    ],
)
def test_detect_family(name, family):
    assert analytic.detect_family(make(name)) == family


def test_detection_follows_geometry_not_name():
    panda = dharm.load("panda").replace(name="iiwa14")
    assert analytic.detect_family(panda) is None
    iiwa = dharm.load("iiwa14").replace(name="panda")
    assert analytic.detect_family(iiwa) == "srs_7r"
    # An offset between the wrist axes breaks the spherical wrist.
    rows = dharm.load("puma560").dh.rows.copy()
    rows[4, 1] = 0.01
    assert analytic.detect_family(dharm.Robot.from_dh(rows)) is None
    # A prismatic joint is outside every family.
    assert analytic.detect_family(dharm.Robot.from_dh(rows, joint_types="RRPRRR")) is None


def test_detect_family_is_cached():
    robot = dharm.load("ur5")
    assert analytic.detect_family(robot) == "ur_6r"
    assert analytic._plans[robot] is analytic._plans[robot]
    assert analytic.detect_family(robot) == "ur_6r"


# --------------------------------------------------------------------------- 6-axis
def check_solution_sets(robot, Q0, sets):
    """Each set reproduces FK(Q0[t]), lies in the limits, has distinct rows and holds Q0[t]."""
    Q = np.concatenate(sets)
    owner = np.repeat(np.arange(len(sets)), [len(S) for S in sets])
    assert all(len(S) >= 1 for S in sets)
    dp, dr = pose_error(robot.fk(Q), robot.fk(Q0)[owner])
    assert dp.max() <= 1e-10 and dr.max() <= 1e-10
    assert robot.within_limits(Q).all()
    # The original q is inside the limits, so it is returned as itself.
    gap = np.abs(Q - Q0[owner]).max(axis=1)
    starts = np.r_[0, np.cumsum([len(S) for S in sets])[:-1]]
    assert np.minimum.reduceat(gap, starts).max() < 1e-8
    # No joint vector twice in a set (distinct rows differ by far more than 1e-7).
    keys = np.c_[owner, np.round(Q, 7)]
    assert len(np.unique(keys, axis=0)) == len(Q)


@pytest.mark.parametrize("name", [*SIX_AXIS, "puma-variant", "craig-puma", "ur5-variant"])
def test_every_solution_reproduces_the_pose_and_the_original_is_found(name):
    robot = make(name)
    Q0 = robot.random_q(1000, seed=11)
    sets = [analytic.solve_all(robot, T) for T in robot.fk(Q0)]
    assert all(S.ndim == 2 and S.shape[1] == 6 for S in sets)
    check_solution_sets(robot, Q0, sets)


@pytest.mark.parametrize("name", ["puma560", "example6", "puma-variant", "craig-puma"])
def test_spherical_wrist_arms_have_eight_solutions_with_full_turn_limits(name):
    robot = make(name).replace(qlim=np.tile([-np.pi, np.pi], (6, 1)))
    counts = [len(analytic.solve_all(robot, robot.fk(q))) for q in robot.random_q(300, seed=12)]
    assert set(counts) == {8}


def _copies_inside(robot, w):
    # How many 2π-shifted copies of the wrapped joint vector w lie inside the limits.
    lo, hi = robot.qlim.T
    k = np.arange(-3, 4)[:, None] * 2 * np.pi
    return int(np.prod(((w + k >= lo - 1e-12) & (w + k <= hi + 1e-12)).sum(axis=0)))


@pytest.mark.parametrize("name", ["ur5", "ur5e", "ur10", "ur5-variant"])
def test_ur_arms_with_two_turn_limits_return_every_copy(name):
    robot = make(name)
    eight = 0
    for q in robot.random_q(300, seed=13):
        Q = analytic.solve_all(robot, robot.fk(q))
        distinct = np.unique(np.round(wrapped(Q), 7), axis=0)
        assert len(Q) >= 8
        assert len(distinct) in (2, 4, 6, 8)
        # Each distinct solution is there with every one of its copies inside ±360°.
        assert len(Q) == sum(_copies_inside(robot, w) for w in distinct)
        eight += len(distinct) == 8
    assert eight > 0.6 * 300


@pytest.mark.parametrize("name", [*SIX_AXIS, "puma-variant"])
def test_no_solution_is_missed_compared_with_numerical_multistart(name):
    """Every solution LM finds from 200 random starts is among the closed-form ones."""
    robot = make(name)
    rng = np.random.default_rng(14)
    for q in robot.random_q(6, seed=15):
        T = robot.fk(q)
        Q = analytic.solve_all(robot, T)
        starts = robot.random_q(200, seed=int(rng.integers(1 << 30)))
        res = robot.ik(
            np.broadcast_to(T, (200, 4, 4)), q0=starts, tol_pos=1e-10, tol_rot=1e-10, restarts=0
        )
        found = res.q[res.success]
        assert len(found) > 0
        for qn in found:
            assert angular_distance(Q, qn).min() < 1e-6


def test_unreachable_target_gives_no_solution():
    for name in ["puma560", "ur5", "iiwa14"]:
        robot = dharm.load(name)
        T = pose([5.0, 0.0, 0.0])
        Q = analytic.solve_all(robot, T)
        assert Q.shape == (0, robot.n)


def test_wrist_singularity_returns_a_flagged_representative():
    for name, q, coupled in [
        ("puma560", [0.3, 0.5, -1.0, 0.4, 0.0, 0.2], [3]),  # J4 ↔ J6
        ("ur5", [0.3, -0.5, 1.0, 0.4, 0.0, 0.2], [1, 2, 3]),  # J2 + J3 + J4 ↔ J6
    ]:
        robot = dharm.load(name)
        T = robot.fk(np.array(q))
        sol = analytic.solve(robot, T)
        assert len(sol) > 0 and sol.singular.any()
        assert (sol.flags[sol.singular] & kernels.WRIST_SINGULAR).all()
        dp, dr = pose_error(robot.fk(sol.q), T)
        assert dp.max() <= 1e-9 and dr.max() <= 1e-9
        # The representative puts the first of the coupled angles at its reference (q = 0).
        first = sol.q[sol.singular][:, coupled].sum(axis=1)
        assert np.abs(wrapped(first)).max() < 1e-9


def test_reference_configuration_picks_the_singular_representative():
    robot = dharm.load("puma560")
    q = np.array([0.3, 0.5, -1.0, 0.4, 0.0, 0.2])
    T = robot.fk(q)
    assert np.abs(analytic.solve_all(robot, T) - q).max(axis=1).min() > 0.1
    Q = analytic.solve_all(robot, T, q_ref=q)
    assert np.abs(Q - q).max(axis=1).min() < 1e-9


def test_near_singular_targets_keep_their_solution():
    robot = dharm.load("puma560")
    for q5 in (1e-4, 1e-6, 1e-7):
        q = np.array([0.3, 0.5, -1.0, 0.4, q5, 0.2])
        Q = analytic.solve_all(robot, robot.fk(q))
        dp, dr = pose_error(robot.fk(Q), robot.fk(q))
        assert dp.max() <= 1e-9 and dr.max() <= 1e-9
        assert np.abs(Q - q).max(axis=1).min() < 1e-6


def test_urdf_arms_are_solved_on_their_own_frames():
    cases = [
        ("ur_description/urdf/ur5_robot.urdf", "tool0", "ur_6r"),
        ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", "spherical_6r"),
    ]
    for rel, tip, family in cases:
        if not (ROBOTS / rel).is_file():
            pytest.skip(f"example-robot-data has no {rel}")
        robot = dharm.Robot.from_urdf(ROBOTS / rel, tip_link=tip)
        assert analytic.detect_family(robot) == family
        for q in robot.random_q(200, seed=16):
            T = robot.fk(q)
            Q = analytic.solve_all(robot, T)
            dp, dr = pose_error(robot.fk(Q), T)
            assert dp.max() <= 1e-10 and dr.max() <= 1e-10
            assert np.abs(Q - q).max(axis=1).min() < 1e-8


# --------------------------------------------------------------------------- 7-axis
@pytest.mark.parametrize("name", SEVEN_AXIS)
def test_srs_sweep_over_joint_3(name):
    robot = dharm.load(name)
    for q in robot.random_q(30, seed=17):
        T = robot.fk(q)
        Q = analytic.solve_srs(robot, T)  # 72 values of joint 3 across its limits
        assert len(Q) > 8
        dp, dr = pose_error(robot.fk(Q), T)
        assert dp.max() <= 1e-10 and dr.max() <= 1e-10
        assert robot.within_limits(Q).all()
        grid = np.linspace(*robot.qlim[2], analytic.N_FREE)
        assert np.abs(Q[:, 2, None] - grid).min(axis=1).max() < 1e-12


@pytest.mark.parametrize("name", SEVEN_AXIS)
def test_srs_recovers_the_original_when_its_joint_3_is_given(name):
    robot = dharm.load(name)
    for q in robot.random_q(300, seed=18):
        T = robot.fk(q)
        free = np.r_[q[2], np.linspace(-1.0, 1.0, 5)]
        Q = analytic.solve_srs(robot, T, free)
        dp, dr = pose_error(robot.fk(Q), T)
        assert dp.max() <= 1e-10 and dr.max() <= 1e-10
        assert np.abs(Q - q).max(axis=1).min() < 1e-8
        # One value passed alone: every solution has exactly that joint 3.
        Q1 = analytic.solve_srs(robot, T, q[2])
        assert np.all(Q1[:, 2] == q[2]) and np.abs(Q1 - q).max(axis=1).min() < 1e-8


@pytest.mark.parametrize("name", SEVEN_AXIS)
def test_srs_arm_angle_parameterisation(name):
    robot = dharm.load(name)
    counts = []
    for q in robot.random_q(300, seed=19):
        T = robot.fk(q)
        psi = analytic.arm_angle(robot, q)
        Q = analytic.solve_srs(robot, T, psi, parameter="psi")
        dp, dr = pose_error(robot.fk(Q), T)
        assert dp.max() <= 1e-10 and dr.max() <= 1e-10
        assert np.abs(Q - q).max(axis=1).min() < 1e-8
        # Every solution at ψ has that arm angle.
        assert np.abs(wrapped(analytic.arm_angle(robot, Q) - psi)).max() < 1e-7
        counts.append(len(Q))
    assert max(counts) == 8


def test_srs_default_arm_angle_sweep_covers_the_self_motion():
    robot = dharm.load("iiwa14")
    q = robot.random_q(seed=20)
    T = robot.fk(q)
    Q = analytic.solve_all(robot, T, parameter="psi")
    dp, dr = pose_error(robot.fk(Q), T)
    assert dp.max() <= 1e-10 and dr.max() <= 1e-10
    psi = analytic.arm_angle(robot, Q)
    # Solutions spread over the arm angles the limits allow, not one cluster.
    assert np.ptp(psi) > 1.0


# --------------------------------------------------------------------------- API edges
def test_no_family_returns_none_and_a_requested_family_is_checked():
    panda = dharm.load("panda")
    T = panda.fk(panda.random_q(seed=21))
    assert analytic.solve_all(panda, T) is None
    assert analytic.solve(panda, T) is None
    with pytest.raises(dharm.InputError, match="no closed-form family"):
        analytic.solve_all(panda, T, family="srs_7r")
    puma = dharm.load("puma560")
    Tp = puma.fk(puma.random_q(seed=22))
    with pytest.raises(dharm.InputError, match="spherical_6r"):
        analytic.solve_all(puma, Tp, family="ur_6r")
    with pytest.raises(dharm.InputError):
        analytic.solve_srs(puma, Tp)
    with pytest.raises(dharm.InputError, match="no free parameter"):
        analytic.solve_all(puma, Tp, free_values=[0.1])
    with pytest.raises(dharm.InputError, match="expected one of"):
        analytic.solve_all(puma, Tp, family="pieper")
    assert len(analytic.solve_all(puma, Tp, family="spherical_6r")) > 0
    iiwa = dharm.load("iiwa14")
    Ti = iiwa.fk(iiwa.random_q(seed=23))
    with pytest.raises(dharm.InputError, match="parameter"):
        analytic.solve_srs(iiwa, Ti, 0.1, parameter="elbow")
    with pytest.raises(dharm.InputError, match="free_values"):
        analytic.solve_srs(iiwa, Ti, [np.nan])


def test_bad_target_raises_pose_error():
    robot = dharm.load("ur5")
    with pytest.raises(dharm.PoseError):
        analytic.solve_all(robot, np.ones((4, 4)))
    with pytest.raises(dharm.InputError):
        analytic.solve_all(robot, np.full((4, 4), np.nan))
    with pytest.raises(dharm.ShapeError):
        analytic.solve_all(robot, np.eye(3))


def test_free_values_equal_modulo_two_pi_give_no_duplicates():
    robot = dharm.load("iiwa14")
    q = robot.random_q(seed=24)
    T = robot.fk(q)
    once = analytic.solve_srs(robot, T, [q[2]])
    twice = analytic.solve_srs(robot, T, [q[2], q[2], q[2] + 2 * np.pi])
    assert len(twice) == len(once)


@pytest.mark.parametrize("name", ["puma560", "ur5", "iiwa14"])
def test_batch_equals_loop(name):
    robot = dharm.load(name)
    Q0 = robot.random_q((3, 4), seed=25)
    T = robot.fk(Q0)
    free = None if robot.n == 6 else [0.2, -0.4]
    batch = analytic.solve_batch(robot, T, free_values=free)
    assert batch.counts.shape == (3, 4)
    for t, Tt in enumerate(T.reshape(-1, 4, 4)):
        single = analytic.solve_all(robot, Tt, free_values=free)
        assert np.array_equal(batch.solutions(t), single)


# --------------------------------------------------------------------------- sub-problems
@settings(max_examples=200, deadline=None)
@given(
    st.floats(-5, 5),
    st.floats(-5, 5),
    st.floats(-math.pi, math.pi),
)
def test_trig_equation_solutions_satisfy_it(a, b, x):
    c = a * math.cos(x) + b * math.sin(x)
    count, x1, x2 = kernels._trig(a, b, c, 1.0)
    if math.hypot(a, b) > 1e-9:
        assert count in (1, 2)
        for y in (x1, x2)[:count]:
            assert abs(a * math.cos(y) + b * math.sin(y) - c) < 1e-9
        assert min(abs(wrapped(y - x)) for y in (x1, x2)[:count]) < 1e-6
    # Beyond the circle there is no solution.
    assert kernels._trig(a, b, math.hypot(a, b) * (1 + 1e-9) + 1e-9, 1.0)[0] == 0


def test_euler_wrist_solutions_rebuild_the_rotation():
    rng = np.random.default_rng(26)

    def rz(t):
        return Rotation.from_euler("z", t).as_matrix()

    for _ in range(200):
        A, B = Rotation.random(2, random_state=rng).as_matrix()
        a, b, c = rng.uniform(-np.pi, np.pi, 3)
        R = rz(a) @ A @ rz(b) @ B @ rz(c)
        n, *abc, flags = kernels._euler(tuple(A.ravel()), tuple(B.ravel()), tuple(R.ravel()), 0.0)
        assert n == 2 and flags == 0
        for s in (abc[:3], abc[3:]):
            assert np.abs(rz(s[0]) @ A @ rz(s[1]) @ B @ rz(s[2]) - R).max() < 1e-12
        assert (
            min(np.abs(wrapped(np.array(s) - (a, b, c))).max() for s in (abc[:3], abc[3:])) < 1e-9
        )
