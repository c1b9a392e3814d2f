"""Singularity measures, the parallel index, states and maps: properties and behaviour."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dharm
from _robots import DEG, mixed_robot, ur5_table
from dharm.singularity import (
    Measures,
    SingularityMap,
    Thresholds,
    measures,
    parallel_index,
    scan,
    state,
    watched_groups,
)

HYPOTHESIS = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def dh(d, a, alpha_deg, **kw):
    table = np.c_[np.zeros(len(d)), d, a, np.asarray(alpha_deg) * DEG]
    return dharm.Robot.from_dh(table, **kw)


def ur5():
    return dharm.Robot.from_dh(ur5_table(), name="ur5", watched=[("J4", "J6")])


def puma560():
    return dh(
        [0.6718, 0, 0.15005, 0.4318, 0, 0],
        [0, 0.4318, 0.0203, 0, 0, 0],
        [90, 0, -90, 90, -90, 0],
        name="puma560",
        watched=[("J4", "J6")],
    )


def lwr4():
    return dh(
        [0.31, 0, 0.4, 0, 0.39, 0, 0.078],
        np.zeros(7),
        [90, -90, -90, 90, 90, -90, 0],
        name="lwr4",
        watched=[("J1", "J3"), ("J5", "J7"), ("J3", "J5")],
    )


def planar3():
    return dh([0, 0, 0], [0.4, 0.3, 0.2], [0, 0, 0], name="planar3")


ROBOTS = {"ur5": ur5, "puma560": puma560, "lwr4": lwr4, "planar3": planar3, "mixed": mixed_robot}


def svd(robot, q):
    return np.linalg.svd(robot.jacobian(q), compute_uv=False)


def axes_index(robot, q, groups):
    """P computed directly from joint_frames: max |z_i · z_j| over pairs of each group."""
    Z = robot.joint_frames(q)[:, :3, 2]
    best = 0.0
    for g in groups:
        idx = [robot.joint_index(j) for j in g]
        for a in range(len(idx)):
            for b in range(a + 1, len(idx)):
                best = max(best, abs(Z[idx[a]] @ Z[idx[b]]))
    return min(best, 1.0)


# ----------------------------------------------------------------- measures vs numpy


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_measures_match_numpy_svd(name):
    robot = ROBOTS[name]()
    Q = robot.random_q(300, seed=11)
    m = measures(robot, Q)
    s = svd(robot, Q)
    assert np.abs(m.sigma_min - s[:, -1]).max() < 1e-10
    assert np.abs(m.sigma_max - s[:, 0]).max() < 1e-10
    assert np.abs(m.manipulability - s.prod(axis=1)).max() < 1e-10
    assert np.abs(m.condition / (s[:, 0] / s[:, -1]) - 1).max() < 1e-10
    if robot.n >= 6:
        J = robot.jacobian(Q)
        yoshikawa = np.sqrt(np.linalg.det(J @ np.swapaxes(J, 1, 2)))
        assert np.abs(m.manipulability - yoshikawa).max() < 1e-10


@pytest.mark.parametrize("name", ["ur5", "lwr4", "planar3"])
def test_measures_accurate_near_singularities(name):
    # Tiny singular values are where a Gram-matrix shortcut would lose half the digits.
    robot = ROBOTS[name]()
    Q = robot.random_q(400, seed=12)
    j = {"ur5": 4, "lwr4": 3, "planar3": 1}[name]
    Q[:, j] = np.geomspace(1e-13, 1e-1, len(Q)) * np.where(np.arange(len(Q)) % 2, 1, -1)
    m = measures(robot, Q)
    s = svd(robot, Q)
    assert np.abs(m.sigma_min - s[:, -1]).max() < 1e-10
    assert np.abs(m.manipulability - s.prod(axis=1)).max() < 1e-10


def test_single_configuration_gives_floats(mixed):
    q = mixed.random_q(seed=3)
    m = measures(mixed, q)
    assert isinstance(m, Measures) and m.shape == ()
    for field in ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index"):
        assert isinstance(getattr(m, field), float)
    assert m.sigma_min == pytest.approx(svd(mixed, q)[-1], abs=1e-12)
    assert isinstance(parallel_index(mixed, q, ["J1", "J4"]), float)


@pytest.mark.parametrize("name", ["ur5", "lwr4", "mixed"])
def test_batch_equals_loop(name):
    robot = ROBOTS[name]()
    groups = [robot.joint_names[:2], robot.joint_names[-3:]]
    Q = robot.random_q((3, 41), seed=4)  # not a multiple of the kernels' lane count
    batch = measures(robot, Q, joints=groups)
    P = parallel_index(robot, Q, groups)
    assert batch.shape == (3, 41) and P.shape == (3, 41)
    for i in range(3):
        for k in range(41):
            one = measures(robot, Q[i, k], joints=groups)
            for field in ("sigma_min", "sigma_max", "condition", "manipulability"):
                assert abs(getattr(batch, field)[i, k] - getattr(one, field)) <= 1e-14 * max(
                    1.0, abs(getattr(one, field))
                )
            assert batch.parallel_index[i, k] == one.parallel_index
            assert abs(P[i, k] - one.parallel_index) < 1e-15


@given(shape=st.lists(st.integers(0, 4), max_size=3))
@HYPOTHESIS
def test_shapes_follow_the_input(shape):
    robot = ur5()
    Q = np.zeros((*shape, robot.n)) + 0.3
    m = measures(robot, Q)
    assert m.shape == tuple(shape)
    assert np.shape(parallel_index(robot, Q)) == tuple(shape)
    assert np.shape(state(m)) == tuple(shape)


# ----------------------------------------------------------------- singular behaviour


def test_singular_configuration_is_infinite_not_nan():
    robot = ur5()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        q = np.array([0.3, -0.7, 0.0, 0.4, 0.0, 0.2])  # stretched elbow and J5 = 0
        m = measures(robot, q)
        Q = np.tile(q, (50, 1))
        Q[:, 0] = np.linspace(-3, 3, 50)
        mb = measures(robot, Q)
        st_ = state(mb)
    assert m.sigma_min < 1e-12
    assert m.condition == math.inf or m.condition > 1e12
    for figures in (m, mb):
        for field in ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index"):
            assert not np.isnan(getattr(figures, field)).any()
    assert np.all(np.isinf(mb.condition) | (mb.condition > 1e12))
    assert (st_ == 2).all()


def test_zero_jacobian_row_count_is_handled():
    # A 3-joint planar arm: J is 6x3 with three empty rows; σ over its 3 singular values.
    robot = planar3()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        stretched = measures(robot, [0.2, 0.0, 0.0])
    assert stretched.sigma_min < 1e-12 and stretched.condition == math.inf
    assert stretched.parallel_index == 0.0  # nothing watched


@pytest.mark.parametrize("make", [ur5, puma560])
def test_wrist_alignment_on_six_axis_arm(make):
    robot = make()
    Q = robot.random_q(30, seed=5)
    Q[:, 4] = 0.0
    m = measures(robot, Q)
    assert np.allclose(m.parallel_index, 1.0, atol=1e-12)
    assert np.all(m.sigma_min < 1e-12)
    assert np.all(state(m) == 2)
    # Away from J5 = 0 the same configurations are regular and P = |cos J5|.
    Q[:, 4] = 0.6
    m = measures(robot, Q)
    assert np.allclose(m.parallel_index, math.cos(0.6), atol=1e-12)


def test_lwr4_shoulder_alignment_keeps_rank():
    robot = lwr4()
    rng = np.random.default_rng(6)
    Q = robot.random_q(30, seed=6)
    Q[:, 1] = 0.0  # J2 = 0 lines J1 up with J3
    Q[:, 3] = rng.uniform(0.6, 1.8, 30) * rng.choice([-1, 1], 30)  # elbow bent
    Q[:, 5] = rng.uniform(0.6, 1.8, 30) * rng.choice([-1, 1], 30)  # wrist J5, J7 apart
    Q[:, 2] = rng.uniform(-0.6, 0.6, 30)
    P13 = parallel_index(robot, Q, ["J1", "J3"])
    m = measures(robot, Q)
    J = robot.jacobian(Q)
    assert np.allclose(P13, 1.0, atol=1e-12)
    assert np.allclose(m.parallel_index, 1.0, atol=1e-12)  # the model watches J1-J3
    assert np.all(m.sigma_min > 1e-3)  # the redundant joint supplies the lost direction
    assert np.abs(J[:, :, 0] - J[:, :, 2]).max() < 1e-12  # but the two columns coincide


def test_parallel_index_matches_joint_frames(mixed):
    groups = [["J1", "J3", "J6"], ["J2", "J5"]]  # J3 is prismatic: its axis is its direction
    Q = mixed.random_q(40, seed=7)
    P = parallel_index(mixed, Q, groups)
    from_jacobian = measures(mixed, Q, joints=groups).parallel_index
    for q, p, pj in zip(Q, P, from_jacobian, strict=True):
        assert abs(p - axes_index(mixed, q, groups)) < 1e-14
        assert abs(pj - p) < 1e-14


# ----------------------------------------------------------------- watched joints


def test_watched_groups_forms():
    robot = lwr4()
    assert watched_groups(robot) == (("J1", "J3"), ("J5", "J7"), ("J3", "J5"))
    assert watched_groups(robot, ["J4", "J6"]) == (("J4", "J6"),)
    assert watched_groups(robot, [["J1", "J3"], ("J5", "J7")]) == (("J1", "J3"), ("J5", "J7"))
    assert watched_groups(robot, [["J1", "J3", "J5"]]) == (("J1", "J3", "J5"),)
    q = robot.random_q(seed=8)
    for empty in ([], (), np.array([], dtype=str)):
        with pytest.raises(dharm.InputError, match="empty list"):
            watched_groups(robot, empty)
        with pytest.raises(dharm.InputError, match="empty list"):
            parallel_index(robot, q, empty)
        with pytest.raises(dharm.InputError, match="empty list"):
            robot.parallel_index(q, joints=empty)
    assert parallel_index(robot, q) == pytest.approx(axes_index(robot, q, robot.watched), abs=1e-14)
    unwatched = robot.replace(watched=())
    assert parallel_index(unwatched, q) == 0.0 and measures(unwatched, q).parallel_index == 0.0


@pytest.mark.parametrize(
    "joints",
    ["J4", ["J4"], ["J4", "J9"], [["J1", "J3"], ["J5", "J8"]], ["J4", ["J5", "J6"]],
     ["J4", "J4"], [4, 6], 17],
)  # fmt: skip
def test_bad_joint_groups_raise(joints):
    robot = lwr4()
    with pytest.raises(dharm.InputError) as info:
        parallel_index(robot, np.zeros(7), joints)
    assert "joints" in str(info.value)
    with pytest.raises(dharm.InputError):
        measures(robot, np.zeros(7), joints=joints)


def test_unknown_joint_message_lists_valid_names():
    with pytest.raises(dharm.InputError) as info:
        parallel_index(ur5(), np.zeros(6), ["J4", "J9"])
    assert "'J1', 'J2'" in str(info.value) and "'J9'" in str(info.value)


def test_bad_q_raises():
    robot = ur5()
    with pytest.raises(dharm.ShapeError):
        measures(robot, np.zeros(5))
    with pytest.raises(dharm.InputError, match=r"q\[3\]"):
        measures(robot, [0, 0, 0, np.nan, 0, 0])
    with pytest.raises(dharm.InputError, match=r"q\[1, 2\]"):
        measures(robot, [[0] * 6, [0, 0, np.inf, 0, 0, 0]])
    with pytest.raises(dharm.InputError, match=r"q\[0\]"):
        parallel_index(robot, [np.nan, 0, 0, 0, 0, 0])


# ----------------------------------------------------------------- thresholds and state


def test_state_bands():
    m = Measures(
        sigma_min=np.array([0.5, 0.5, 0.5, 0.01, 0.004, 0.5, 0.02]),
        sigma_max=np.ones(7),
        condition=np.array([2.0, 2.0, 2.0, 100.0, 250.0, 2.0, 50.0]),
        manipulability=np.ones(7),
        parallel_index=np.array([0.2, 0.96, 0.995, 0.2, 0.2, 0.99, 0.0]),
    )
    assert state(m).tolist() == [0, 1, 2, 1, 2, 2, 1]
    assert m.state().tolist() == state(m).tolist()
    strict = Thresholds(condition_warning=1.5, condition_critical=200.0)
    assert state(m, strict).tolist() == [1, 1, 2, 1, 2, 2, 1]
    one = Measures(0.5, 1.0, 2.0, 1.0, 0.1)
    assert state(one) == 0 and isinstance(state(one), int)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"p_warning": 0.995},
        {"p_critical": 1.2},
        {"sigma_critical": 0.05},
        {"sigma_warning": -1.0},
        {"p_warning": float("nan")},
        {"condition_warning": 100.0, "condition_critical": 10.0},
        {"condition_critical": 0.5},
        {"sigma_warning": "0.1"},
    ],
)
def test_bad_thresholds_raise(kwargs):
    with pytest.raises(dharm.InputError, match="thresholds"):
        Thresholds(**kwargs)


def test_thresholds_round_trip():
    th = Thresholds(p_warning=0.9, sigma_critical=0.001, condition_critical=1e6)
    assert Thresholds.from_dict(th.to_dict()) == th
    with pytest.raises(dharm.InputError):
        Thresholds.from_dict({"p_warnings": 0.9})


# ----------------------------------------------------------------- scans


@pytest.fixture(scope="module")
def wrist_map():
    robot = ur5()
    fixed = [0.4, -1.1, 1.4, 0.3, 0.0, -0.5]  # elbow bent, shoulder away from singular
    return robot, scan(robot, {"J5": (-1.0, 1.0, 101), "J4": (-2.0, 2.0, 31)}, fixed)


def test_wrist_scan_puts_the_critical_region_at_j5_zero(wrist_map):
    _, m = wrist_map
    j5 = m.axes[0]
    assert m.shape == (101, 31) and m.joints == ("J5", "J4")
    critical = m.critical_region()
    zero = int(np.argmin(np.abs(j5)))
    assert j5[zero] == 0.0 and critical[zero].all()
    assert np.all(m.sigma_min[zero] < 1e-12) and np.allclose(m.parallel_index[zero], 1.0)
    # Critical exactly in a band around J5 = 0, normal far from it.
    rows = critical.any(axis=1)
    assert np.array_equal(rows, critical.all(axis=1))
    assert np.all(np.abs(j5[rows]) < 0.2) and rows.sum() >= 3
    far = np.abs(j5) > 0.5
    assert not critical[far].any() and not m.warning_region()[far].any()
    assert not (m.warning_region() & critical).any()
    assert m.warning_region()[~rows].any()  # a warning band between the two


def test_scan_equals_pointwise_measures(wrist_map):
    robot, m = wrist_map
    rng = np.random.default_rng(9)
    for index in zip(rng.integers(0, 101, 12), rng.integers(0, 31, 12), strict=True):
        q = m.q_at(index)
        assert q[4] == m.axes[0][index[0]] and q[3] == m.axes[1][index[1]]
        one = measures(robot, q)
        for field in ("sigma_min", "sigma_max", "manipulability", "parallel_index"):
            assert abs(getattr(m, field)[index] - getattr(one, field)) < 1e-13
        assert m.condition[index] == one.condition or math.isclose(
            m.condition[index], one.condition, rel_tol=1e-12
        )


def test_scan_of_three_joints_of_a_seven_axis_arm():
    robot = lwr4()
    q0 = robot.random_q(seed=10)
    ranges = {"J2": (-1.0, 1.0, 9), "J4": (-1.5, 1.5, 7), "J6": (0.0, 2.0, 5)}
    m = scan(robot, ranges, q0, joints=[["J1", "J3", "J5"]], chunk=13)
    whole = scan(robot, ranges, q0, joints=[["J1", "J3", "J5"]], chunk=None)
    grid = np.stack(np.meshgrid(*m.axes, indexing="ij"), axis=-1)
    Q = np.broadcast_to(q0, (9, 7, 5, 7)).copy()
    Q[..., [1, 3, 5]] = grid
    ref = measures(robot, Q, joints=[["J1", "J3", "J5"]])
    for field in ("sigma_min", "sigma_max", "manipulability", "parallel_index"):
        assert np.abs(getattr(m, field) - getattr(ref, field)).max() < 1e-13
        assert np.array_equal(getattr(m, field), getattr(whole, field))
    assert m.watched == (("J1", "J3", "J5"),)
    assert np.array_equal(m.fixed, q0)
    assert not m.sigma_min.flags.writeable


def test_scan_progress_bar_gives_the_same_map(capsys):
    robot = ur5()
    quiet = scan(robot, {"J5": (-1, 1, 50)}, chunk=16)
    shown = scan(robot, {"J5": (-1, 1, 50)}, chunk=16, progress=True)
    assert np.array_equal(quiet.sigma_min, shown.sigma_min)
    assert capsys.readouterr().out == ""  # the bar goes to stderr, never stdout


def test_map_save_load_round_trip(wrist_map, tmp_path):
    _, m = wrist_map
    path = m.save(tmp_path / "wrist.npz")
    back = SingularityMap.load(path)
    for field in ("robot", "joint_names", "joints", "units", "watched", "thresholds"):
        assert getattr(back, field) == getattr(m, field)
    for field in (
        "fixed",
        "sigma_min",
        "sigma_max",
        "condition",
        "manipulability",
        "parallel_index",
    ):
        assert np.array_equal(getattr(back, field), getattr(m, field))
    assert all(np.array_equal(a, b) for a, b in zip(back.axes, m.axes, strict=True))
    assert np.array_equal(back.critical_region(), m.critical_region())
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    np.save(tmp_path / "single.npy", np.zeros(3))
    (tmp_path / "text.npz").write_text("not a map")
    for bad in ("other.npz", "single.npy", "text.npz"):
        with pytest.raises(dharm.InputError, match="singularity map"):
            SingularityMap.load(tmp_path / bad)
    with pytest.raises(FileNotFoundError):
        SingularityMap.load(tmp_path / "missing.npz")


@pytest.mark.parametrize(
    "ranges, words",
    [
        ({"J9": (0, 1, 5)}, ["J9", "J1"]),
        ({"J4": (1.0, 0.0, 5)}, ["J4", "lo < hi"]),
        ({"J4": (0.5, 0.5, 5)}, ["J4", "lo < hi"]),
        ({"J4": (0, 1, 0)}, ["J4", "positive integer"]),
        ({"J4": (0, 1, -3)}, ["J4", "positive integer"]),
        ({"J4": (0, 1, 2.5)}, ["J4", "positive integer"]),
        ({"J4": (0, 1, 10.0)}, ["J4", "positive integer"]),
        ({"J4": (0, 1, True)}, ["J4", "positive integer"]),
        ({"J4": (np.nan, 1, 5)}, ["J4", "finite", "lo"]),
        ({"J4": (0, np.inf, 5)}, ["J4", "finite", "hi"]),
        ({"J4": (0, 1)}, ["J4", "(lo, hi, n)"]),
        ({"J4": "0:1"}, ["J4", "(lo, hi, n)"]),
        ({"J2": (0, 1, 3), "J4": (0, "x", 3)}, ["J4", "hi"]),
        ({}, ["ranges"]),
        ([("J4", (0, 1, 3))], ["ranges"]),
    ],
)
def test_bad_scan_ranges_raise(ranges, words):
    with pytest.raises(dharm.InputError) as info:
        scan(ur5(), ranges)
    for word in words:
        assert word in str(info.value)


def test_bad_scan_options_raise():
    robot = ur5()
    ok = {"J5": (-1, 1, 5)}
    with pytest.raises(dharm.ShapeError, match="fixed"):
        scan(robot, ok, fixed=np.zeros(5))
    with pytest.raises(dharm.InputError, match="fixed"):
        scan(robot, ok, fixed=np.zeros((2, 6)))
    with pytest.raises(dharm.InputError, match=r"fixed\[2\]"):
        scan(robot, ok, fixed=[0, 0, np.nan, 0, 0, 0])
    for chunk in (0, -5, 2.0):
        with pytest.raises(dharm.InputError, match="chunk"):
            scan(robot, ok, chunk=chunk)
    with pytest.raises(dharm.InputError, match="thresholds"):
        scan(robot, ok, thresholds={"p_warning": 0.9})
    with pytest.raises(dharm.InputError, match="joints"):
        scan(robot, ok, joints=["J4", "J7"])
    huge = {"J4": (-1, 1, 1000), "J5": (-1, 1, 1000), "J6": (-1, 1, 1000)}
    with pytest.raises(dharm.DharmError, match="max_points"):
        scan(robot, huge)
    with pytest.raises(dharm.DharmError, match="max_points"):
        scan(robot, ok, max_points=4)


@given(
    lo=st.floats(-10, 10),
    width=st.floats(-2, 2),
    n=st.integers(-3, 40),
    other=st.integers(1, 6),
)
@HYPOTHESIS
def test_scan_ranges_property(lo, width, n, other):
    robot = ur5()
    hi = lo + width
    ranges = {"J3": (lo, hi, n), "J6": (-1.0, 1.0, other)}
    valid = n >= 1 and (hi > lo or (hi == lo and n == 1))
    if not valid:
        with pytest.raises(dharm.InputError, match="J3"):
            scan(robot, ranges)
        return
    m = scan(robot, ranges)
    assert m.shape == (n, other)
    assert m.axes[0][0] == lo and (n == 1 or m.axes[0][-1] == pytest.approx(hi))
    assert np.isfinite(m.sigma_min).all() and not np.isnan(m.condition).any()
    assert ((m.parallel_index >= 0) & (m.parallel_index <= 1)).all()


# ----------------------------------------------------------------- plots and imports


def test_plot_slices_draws_every_kind_of_map(wrist_map):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dharm.viz.maps import plot_slices

    robot, m2 = wrist_map
    ax = plot_slices(m2, measure="sigma_min")
    assert ax.get_xlabel() == "J5 [rad]" and len(ax.collections) >= 1
    # Elbow bent (J3 = 0 stretches it: singular whatever J5 does, and scan warns so).
    m1 = scan(robot, {"J5": (-1, 1, 41)}, [0.0, -1.0, 1.5, -1.0, 0.0, 0.0])
    ax1 = plot_slices(m1, measure="condition")
    assert ax1.get_yscale() == "log" and len(ax1.lines) == 1  # no condition thresholds by default
    m3 = scan(lwr4(), {"J2": (-1, 1, 12), "J4": (-1, 1, 10), "J6": (-1, 1, 6)})
    axs = plot_slices(m3, at=[-1.0, 0.0, 1.0])
    assert len(axs) == 3 and "J6 = " in axs[1].get_title()
    with pytest.raises(dharm.InputError):
        plot_slices(m3, measure="volume")
    with pytest.raises(dharm.InputError):
        plot_slices(m3, along="J6", at=[5.0])
    plt.close("all")


def test_import_does_not_load_numba():
    code = "import sys, dharm.singularity; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
