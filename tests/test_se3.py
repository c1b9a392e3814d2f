"""Pose helpers at the API edge: conversions against scipy, round trips, and rejected input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import dharm
from dharm import se3

SETTINGS = settings(max_examples=75, deadline=None)

# Roll and yaw strictly inside (-π, π) and pitch away from ±π/2, where rpy is unique.
ROLL = st.floats(-math.pi + 1e-6, math.pi - 1e-6)
PITCH = st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3)
COORD = st.floats(-10.0, 10.0)
XYZ = st.tuples(COORD, COORD, COORD)
RPY = st.tuples(ROLL, PITCH, ROLL)
RPY_DEG = st.tuples(st.floats(-179.9, 179.9), st.floats(-89.9, 89.9), st.floats(-179.9, 179.9))
QUAT = st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(lambda v: np.linalg.norm(v) > 0.1)
ROTVEC = st.tuples(*[st.floats(-3.0, 3.0)] * 3)


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _homogeneous(T):
    assert T.shape[-2:] == (4, 4)
    np.testing.assert_array_equal(
        T[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], T[..., 3, :].shape)
    )
    R = T[..., :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def _random_poses(k, seed=0):
    rng = np.random.default_rng(seed)
    T = np.zeros((k, 4, 4))
    T[:, :3, :3] = Rotation.random(k, random_state=rng).as_matrix()
    T[:, :3, 3] = rng.uniform(-2, 2, (k, 3))
    T[:, 3, 3] = 1.0
    return T


# ----------------------------------------------------------------------------- pose vs scipy
@SETTINGS
@given(XYZ, RPY)
def test_pose_rpy_matches_scipy_and_fixed_axis_convention(xyz, rpy):
    T = se3.pose(xyz, rpy=rpy)
    _homogeneous(T)
    np.testing.assert_allclose(T[:3, 3], xyz, atol=0)
    np.testing.assert_allclose(T[:3, :3], Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)
    roll, pitch, yaw = rpy
    np.testing.assert_allclose(T[:3, :3], _rz(yaw) @ _ry(pitch) @ _rx(roll), atol=1e-12)


@SETTINGS
@given(XYZ, RPY_DEG)
def test_pose_rpy_degrees_keyword(xyz, rpy_deg):
    T = se3.pose(xyz, rpy=rpy_deg, degrees=True)
    np.testing.assert_allclose(T, se3.pose(xyz, rpy=np.radians(rpy_deg)), atol=1e-12)
    expected = Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()
    np.testing.assert_allclose(T[:3, :3], expected, atol=1e-12)


@SETTINGS
@given(XYZ, QUAT)
def test_pose_quat_matches_scipy(xyz, quat):
    T = se3.pose(xyz, quat=quat)
    _homogeneous(T)
    np.testing.assert_allclose(T[:3, :3], Rotation.from_quat(quat).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], xyz, atol=0)


@SETTINGS
@given(XYZ, ROTVEC, st.booleans())
def test_pose_rotvec_matches_scipy(xyz, rotvec, degrees):
    v = np.degrees(rotvec) if degrees else np.asarray(rotvec)
    T = se3.pose(xyz, rotvec=v, degrees=degrees)
    _homogeneous(T)
    expected = Rotation.from_rotvec(v, degrees=degrees).as_matrix()
    np.testing.assert_allclose(T[:3, :3], expected, atol=1e-12)
    np.testing.assert_allclose(T, se3.pose(xyz, rotvec=rotvec), atol=1e-12)


@SETTINGS
@given(XYZ, QUAT)
def test_pose_from_rotation_matrix(xyz, quat):
    R = Rotation.from_quat(quat).as_matrix()
    T = se3.pose(xyz, R=R)
    np.testing.assert_allclose(T[:3, :3], R, atol=0)
    np.testing.assert_allclose(T[:3, 3], xyz, atol=0)
    _homogeneous(T)


def test_pose_default_is_identity_and_translation_only():
    np.testing.assert_array_equal(se3.pose(), np.eye(4))
    T = se3.pose([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(T[:3, :3], np.eye(3))
    np.testing.assert_array_equal(T[:3, 3], [1.0, 2.0, 3.0])
    assert T.dtype == np.float64


def test_pose_stacks_match_one_at_a_time():
    rng = np.random.default_rng(3)
    xyz = rng.uniform(-1, 1, (2, 5, 3))
    rpy = rng.uniform(-1, 1, (2, 5, 3))
    quat = rng.uniform(-1, 1, (2, 5, 4))
    rotvec = rng.uniform(-1, 1, (2, 5, 3))
    for kw, value in (("rpy", rpy), ("quat", quat), ("rotvec", rotvec)):
        T = se3.pose(xyz, **{kw: value})
        assert T.shape == (2, 5, 4, 4)
        for idx in np.ndindex(2, 5):
            np.testing.assert_allclose(T[idx], se3.pose(xyz[idx], **{kw: value[idx]}), atol=1e-15)
    # One translation broadcast against a stack of rotations.
    T = se3.pose([1.0, 2.0, 3.0], rpy=rpy)
    assert T.shape == (2, 5, 4, 4)
    np.testing.assert_array_equal(T[..., :3, 3], np.broadcast_to([1.0, 2.0, 3.0], (2, 5, 3)))


def test_pose_does_not_mutate_its_arguments():
    xyz = np.array([1.0, 2.0, 3.0])
    rpy = np.array([0.1, 0.2, 0.3])
    quat = np.array([0.0, 0.0, 2.0, 2.0])  # not unit: pose normalises a copy
    xyz0, rpy0, quat0 = xyz.copy(), rpy.copy(), quat.copy()
    se3.pose(xyz, rpy=rpy)
    se3.pose(xyz, quat=quat)
    np.testing.assert_array_equal(xyz, xyz0)
    np.testing.assert_array_equal(rpy, rpy0)
    np.testing.assert_array_equal(quat, quat0)


@pytest.mark.parametrize(
    "kwargs, exc, words",
    [
        ({"xyz": [1.0, 2.0]}, dharm.ShapeError, ["xyz", "(2,)"]),
        ({"rpy": [0.1, 0.2]}, dharm.ShapeError, ["rpy"]),
        ({"quat": [0.0, 0.0, 1.0]}, dharm.ShapeError, ["quat"]),
        ({"rotvec": np.zeros((3, 2))}, dharm.ShapeError, ["rotvec"]),
        ({"R": np.eye(4)}, dharm.ShapeError, ["R"]),
        ({"rpy": [0, 0, 0], "quat": [0, 0, 0, 1]}, dharm.InputError, ["rpy", "quat"]),
        ({"quat": [0.0, 0.0, 0.0, 0.0]}, dharm.InputError, ["quat"]),
        ({"rpy": [0.0, math.nan, 0.0]}, dharm.InputError, ["rpy[1]"]),
        ({"xyz": [0.0, 0.0, math.inf]}, dharm.InputError, ["xyz[2]"]),
        ({"xyz": "abc"}, dharm.InputError, ["xyz"]),
        ({"R": 2.0 * np.eye(3)}, dharm.PoseError, ["R", "orthonormal"]),
        ({"R": np.diag([1.0, 1.0, -1.0])}, dharm.PoseError, ["R", "determinant"]),
    ],
)
def test_pose_rejects_bad_arguments(kwargs, exc, words):
    with pytest.raises(exc) as info:
        se3.pose(**kwargs)
    assert isinstance(info.value, dharm.DharmError)
    for w in words:
        assert w in str(info.value)


def test_pose_rejects_stacks_that_do_not_broadcast():
    # Was a bug: numpy's broadcast ValueError escaped.
    with pytest.raises(dharm.ShapeError, match="xyz"):
        se3.pose(np.zeros((2, 3)), rpy=np.zeros((5, 3)))


# ----------------------------------------------------------------------------- round trips
@SETTINGS
@given(XYZ, RPY)
def test_as_xyz_rpy_inverts_pose(xyz, rpy):
    xyz2, rpy2 = se3.as_xyz_rpy(se3.pose(xyz, rpy=rpy))
    np.testing.assert_allclose(xyz2, xyz, atol=0)
    np.testing.assert_allclose(rpy2, rpy, atol=1e-9)


@SETTINGS
@given(XYZ, RPY_DEG)
def test_as_xyz_rpy_inverts_pose_in_degrees(xyz, rpy_deg):
    xyz2, rpy2 = se3.as_xyz_rpy(se3.pose(xyz, rpy=rpy_deg, degrees=True), degrees=True)
    np.testing.assert_allclose(xyz2, xyz, atol=0)
    np.testing.assert_allclose(rpy2, rpy_deg, atol=1e-7)


@SETTINGS
@given(XYZ, QUAT)
def test_pose_of_as_xyz_rpy_gives_the_pose_back(xyz, quat):
    # Any rotation, gimbal lock included: the angles may differ, the pose may not.
    T = se3.pose(xyz, quat=quat)
    xyz2, rpy2 = se3.as_xyz_rpy(T)
    np.testing.assert_allclose(se3.pose(xyz2, rpy=rpy2), T, atol=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("off", [0.0, 1e-12, 1e-9, 1e-6, 1e-4])
def test_as_xyz_rpy_is_exact_near_gimbal_lock(sign, off):
    # Was a bug: through scipy, rotations within ~1e-7 rad of pitch ±90° came back ~1e-8 off
    # and scipy warned "Gimbal lock detected".
    T = se3.pose([0.1, 0.2, 0.3], rpy=[37.0, sign * (90.0 - off), -61.0], degrees=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        xyz, rpy = se3.as_xyz_rpy(T)
        xyz_deg, rpy_deg = se3.as_xyz_rpy(T, degrees=True)
    np.testing.assert_allclose(se3.pose(xyz, rpy=rpy), T, atol=1e-12)
    np.testing.assert_allclose(se3.pose(xyz_deg, rpy=rpy_deg, degrees=True), T, atol=1e-12)
    assert abs(rpy[1]) <= math.pi / 2


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_as_xyz_rpy_at_gimbal_lock_folds_roll_into_yaw(sign):
    # FK leaves rounding noise in R's first column at pitch ±90°; the split of the one
    # turn between roll and yaw followed it (roll 144.9°, yaw 154.9° for a turn of 10°).
    T = se3.pose([0.1, 0.2, 0.3], rpy=[20.0, sign * 90.0, 30.0], degrees=True)
    rng = np.random.default_rng(3)
    for _ in range(20):
        noisy = T.copy()
        noisy[:2, 0] = rng.normal(scale=1e-15, size=2)
        _, rpy = se3.as_xyz_rpy(noisy, degrees=True)
        assert rpy[0] == 0.0 and rpy[1] == pytest.approx(sign * 90.0, abs=1e-9)
        assert rpy[2] == pytest.approx(30.0 - sign * 20.0, abs=1e-9)
        np.testing.assert_allclose(se3.pose(rpy=rpy, degrees=True)[:3, :3], T[:3, :3], atol=1e-12)
    # A looser tolerance folds a pitch that only reads as 90° too.
    near = se3.pose(rpy=[20.0, sign * (90.0 - 1e-8), 30.0], degrees=True)
    assert se3.as_xyz_rpy(near, degrees=True)[1][0] == pytest.approx(20.0, abs=1e-3)
    assert se3.as_xyz_rpy(near, degrees=True, gimbal_lock=1e-8)[1][0] == 0.0


@SETTINGS
@given(XYZ, QUAT)
def test_as_quat_inverts_pose(xyz, quat):
    q = np.asarray(quat) / np.linalg.norm(quat)
    q2 = se3.as_quat(se3.pose(xyz, quat=quat))
    np.testing.assert_allclose(np.linalg.norm(q2), 1.0, atol=1e-12)
    # q and -q are the same rotation.
    np.testing.assert_allclose(abs(np.dot(q, q2)), 1.0, atol=1e-9)


def test_as_xyz_rpy_and_as_quat_keep_stack_shapes():
    T = _random_poses(12).reshape(3, 4, 4, 4)
    xyz, rpy = se3.as_xyz_rpy(T)
    assert xyz.shape == (3, 4, 3) and rpy.shape == (3, 4, 3)
    assert se3.as_quat(T).shape == (3, 4, 4)
    np.testing.assert_allclose(se3.pose(xyz, rpy=rpy), T, atol=1e-9)
    np.testing.assert_allclose(se3.pose(xyz, quat=se3.as_quat(T)), T, atol=1e-12)


def test_as_xyz_rpy_and_as_quat_check_their_input():
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(dharm.PoseError):
        se3.as_xyz_rpy(bad)
    with pytest.raises(dharm.PoseError):
        se3.as_quat(bad)
    with pytest.raises(dharm.ShapeError):
        se3.as_quat(np.eye(3))


# ----------------------------------------------------------------------------- check_pose
def _bad_last_row():
    T = np.eye(4)
    T[3, 0] = 0.1
    return T


def _not_orthonormal():
    T = np.eye(4)
    T[:3, :3] = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    return T


def _scaled():
    T = np.eye(4)
    T[:3, :3] *= 1.01
    return T


def _reflection():
    return np.diag([1.0, 1.0, -1.0, 1.0])


BAD_POSES = {
    "last row": (_bad_last_row, "last row"),
    "not orthonormal": (_not_orthonormal, "orthonormal"),
    "scaled rotation": (_scaled, "orthonormal"),
    "reflection": (_reflection, "determinant"),
}


@pytest.mark.parametrize("case", sorted(BAD_POSES))
def test_check_pose_rejects_a_bad_pose_naming_the_argument(case):
    make, words = BAD_POSES[case]
    with pytest.raises(dharm.PoseError) as info:
        se3.check_pose(make(), name="T_world_target")
    assert isinstance(info.value, dharm.DharmError)
    msg = str(info.value)
    assert "T_world_target" in msg
    assert words in msg


@pytest.mark.parametrize("case", sorted(BAD_POSES))
@pytest.mark.parametrize("lead, bad_index", [((5,), (3,)), ((2, 3), (1, 2)), ((4,), (0,))])
def test_check_pose_names_the_bad_pose_of_a_stack(case, lead, bad_index):
    make, words = BAD_POSES[case]
    T = np.broadcast_to(np.eye(4), lead + (4, 4)).copy()
    T[bad_index] = make()
    with pytest.raises(dharm.PoseError) as info:
        se3.check_pose(T, name="T_goal")
    msg = str(info.value)
    assert f"T_goal[{', '.join(map(str, bad_index))}]" in msg
    assert words in msg


@pytest.mark.parametrize(
    "shape", [(), (4,), (3, 3), (4, 3), (3, 4), (5, 4, 3), (4, 4, 3), (16,), (1, 16)]
)
def test_check_pose_rejects_wrong_shapes(shape):
    with pytest.raises(dharm.ShapeError) as info:
        se3.check_pose(np.zeros(shape), name="T_base_tool")
    msg = str(info.value)
    assert "T_base_tool" in msg
    assert str(shape) in msg


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_check_pose_rejects_non_finite_entries_with_their_index(value):
    T = np.eye(4)
    T[1, 2] = value
    with pytest.raises(dharm.InputError) as info:
        se3.check_pose(T, name="T_a")
    assert "T_a[1, 2]" in str(info.value)
    stack = np.broadcast_to(np.eye(4), (6, 4, 4)).copy()
    stack[4, 0, 3] = value
    with pytest.raises(dharm.InputError) as info:
        se3.check_pose(stack, name="T_a")
    assert "T_a[4, 0, 3]" in str(info.value)


@pytest.mark.parametrize("value", ["pose", [["a"] * 4] * 4, [[1, 2], [3]], None, {"R": 1}])
def test_check_pose_rejects_things_that_are_not_numbers(value):
    with pytest.raises(dharm.InputError) as info:
        se3.check_pose(value, name="T_x")
    assert "T_x" in str(info.value)


def test_check_pose_accepts_and_returns_float64_without_touching_input():
    T = _random_poses(4)
    T[..., :3, :3] += 1e-9  # within tolerance
    T0 = T.copy()
    out = se3.check_pose(T)
    assert out.dtype == np.float64 and out.shape == (4, 4, 4)
    np.testing.assert_array_equal(T, T0)
    ints = se3.check_pose(np.eye(4, dtype=int))
    assert ints.dtype == np.float64
    assert se3.check_pose(np.zeros((0, 4, 4))).shape == (0, 4, 4)


def test_error_classes_are_dharm_errors():
    for cls in (dharm.PoseError, dharm.ShapeError, dharm.InputError):
        assert issubclass(cls, dharm.DharmError)
        assert issubclass(cls, ValueError)
    assert issubclass(dharm.PoseError, dharm.InputError)
    assert issubclass(dharm.ShapeError, dharm.InputError)


# ----------------------------------------------------------------------------- inverse, error
@SETTINGS
@given(XYZ, QUAT)
def test_inverse_gives_identity(xyz, quat):
    T = se3.pose(xyz, quat=quat)
    Ti = se3.inverse(T)
    _homogeneous(Ti)
    np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(T @ Ti, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(se3.inverse(Ti), T, atol=1e-12)


def test_inverse_of_a_stack_and_no_mutation():
    T = _random_poses(10).reshape(2, 5, 4, 4)
    T0 = T.copy()
    Ti = se3.inverse(T)
    assert Ti.shape == T.shape
    np.testing.assert_allclose(Ti @ T, np.broadcast_to(np.eye(4), T.shape), atol=1e-12)
    np.testing.assert_allclose(Ti, np.linalg.inv(T), atol=1e-12)
    np.testing.assert_array_equal(T, T0)


@pytest.mark.parametrize("bad", [np.eye(3), "T", np.zeros((4, 3)), _reflection(), _bad_last_row()])
def test_inverse_and_pose_error_reject_non_poses(bad):
    # Was a bug: no input check, so IndexError / numpy's ValueError escaped.
    with pytest.raises(dharm.InputError):
        se3.inverse(bad)
    with pytest.raises(dharm.InputError, match="T_a"):
        se3.pose_error(bad, np.eye(4))
    with pytest.raises(dharm.InputError, match="T_b"):
        se3.pose_error(np.eye(4), bad)


def test_pose_error_rejects_stacks_that_do_not_broadcast():
    with pytest.raises(dharm.ShapeError):
        se3.pose_error(_random_poses(3), _random_poses(4))
    dp, angle = se3.pose_error(_random_poses(3), np.eye(4))
    assert dp.shape == (3,) and angle.shape == (3,)


@SETTINGS
@given(XYZ, QUAT)
def test_pose_error_is_zero_for_equal_poses(xyz, quat):
    T = se3.pose(xyz, quat=quat)
    dp, angle = se3.pose_error(T, T.copy())
    assert dp == 0.0
    assert angle == pytest.approx(0.0, abs=1e-12)


@SETTINGS
@given(st.floats(-math.pi, math.pi), XYZ)
def test_pose_error_of_rz_is_its_angle(theta, xyz):
    T_a = se3.pose(xyz)
    T_b = se3.pose(xyz, R=_rz(theta))
    dp, angle = se3.pose_error(T_a, T_b)
    assert dp == 0.0
    assert angle == pytest.approx(abs(theta), abs=1e-12)
    # Symmetric, and independent of a common frame change.
    assert se3.pose_error(T_b, T_a)[1] == pytest.approx(abs(theta), abs=1e-12)
    T_c = se3.pose([0.3, -0.2, 0.1], rpy=[0.4, -0.5, 0.6])
    assert se3.pose_error(T_c @ T_a, T_c @ T_b)[1] == pytest.approx(abs(theta), abs=1e-9)


@SETTINGS
@given(XYZ, QUAT, ROTVEC.filter(lambda v: np.linalg.norm(v) < math.pi - 1e-6), XYZ)
def test_pose_error_measures_rotation_angle_and_distance(xyz, quat, rotvec, dxyz):
    # A rotation vector of norm below π is the shortest rotation, so its norm is the angle.
    angle = float(np.linalg.norm(rotvec))
    T_a = se3.pose(xyz, quat=quat)
    T_b = T_a @ se3.pose(rotvec=rotvec)
    T_b[:3, 3] += dxyz
    dp, err = se3.pose_error(T_a, T_b)
    assert dp == pytest.approx(np.linalg.norm(dxyz), rel=1e-9, abs=1e-12)
    assert err == pytest.approx(angle, abs=1e-9)


def test_pose_error_of_stacks():
    T_a = _random_poses(8).reshape(2, 4, 4, 4)
    thetas = np.linspace(0.0, math.pi, 8).reshape(2, 4)
    R = Rotation.from_rotvec(np.stack([np.zeros(8), np.zeros(8), thetas.ravel()], -1))
    T_b = T_a.copy()
    T_b[..., :3, :3] = T_a[..., :3, :3] @ R.as_matrix().reshape(2, 4, 3, 3)
    dp, angle = se3.pose_error(T_a, T_b)
    assert dp.shape == (2, 4) and angle.shape == (2, 4)
    np.testing.assert_allclose(angle, thetas, atol=1e-12)
    np.testing.assert_array_equal(dp, 0.0)
