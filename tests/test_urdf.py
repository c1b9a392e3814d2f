"""URDF import/export: FK and Jacobians against pinocchio, round trips, bad files."""

from __future__ import annotations

import math
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dharm
from dharm.io.urdf import load_urdf, write_urdf
from dharm.robot import DEFAULT_SPEED
from dharm.se3 import pose, pose_error

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"

# (file under ROBOTS, tip link); None picks the single leaf.
ARMS = {
    "panda-link8": ("panda_description/urdf/panda.urdf", "panda_link8"),
    "panda-hand": ("panda_description/urdf/panda.urdf", "panda_hand"),
    "panda-tcp": ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    "ur5-tool0": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "ur5-ee_link": ("ur_description/urdf/ur5_robot.urdf", "ee_link"),
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None),
    "z1": ("z1_description/urdf/z1.urdf", None),
}


def _arm_file(key: str) -> tuple[Path, str | None]:
    rel, tip = ARMS[key]
    path = ROBOTS / rel
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {rel}")
    return path, tip


class PinChain:
    """Pinocchio's model of the same chain: joints off the chain locked, q mapped."""

    def __init__(self, path: Path, robot: dharm.Robot, tip: str):
        pin = pytest.importorskip("pinocchio")
        self.pin = pin
        full = pin.buildModelFromUrdf(str(path))
        off_chain = [j for j in range(1, full.njoints) if full.names[j] not in robot.joint_names]
        self.model = (
            pin.buildReducedModel(full, off_chain, pin.neutral(full)) if off_chain else full
        )
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(tip, pin.FrameType.BODY)
        assert self.frame < self.model.nframes, f"pinocchio has no frame {tip}"
        ids = [self.model.getJointId(name) for name in robot.joint_names]
        self.idx_q = [self.model.idx_qs[j] for j in ids]
        self.nq = [self.model.nqs[j] for j in ids]
        self.idx_v = [self.model.idx_vs[j] for j in ids]
        assert self.model.nv == robot.n

    def q(self, q: np.ndarray) -> np.ndarray:
        out = self.pin.neutral(self.model)
        for value, i, nq in zip(q, self.idx_q, self.nq, strict=True):
            if nq == 2:  # continuous joint: (cos q, sin q)
                out[i], out[i + 1] = math.cos(value), math.sin(value)
            else:
                out[i] = value
        return out

    def fk(self, q: np.ndarray) -> np.ndarray:
        self.pin.forwardKinematics(self.model, self.data, self.q(q))
        self.pin.updateFramePlacements(self.model, self.data)
        return self.data.oMf[self.frame].homogeneous.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = self.pin.computeFrameJacobian(
            self.model, self.data, self.q(q), self.frame, self.pin.LOCAL_WORLD_ALIGNED
        )
        return J[:, self.idx_v]


def _assert_same_fk(robot: dharm.Robot, fk_other, Q: np.ndarray, tol: float = 1e-12):
    T_dharm = robot.fk(Q)
    T_other = np.array([fk_other(q) for q in Q])
    dp, dr = pose_error(T_dharm, T_other)
    assert dp.max() < tol, f"position error {dp.max():.3g} m"
    assert dr.max() < tol, f"rotation error {dr.max():.3g} rad"


# ----------------------------------------------------------------------------- vs pinocchio
@pytest.mark.parametrize("key", list(ARMS))
def test_fk_matches_pinocchio(key):
    path, tip = _arm_file(key)
    robot = load_urdf(path, tip_link=tip)
    tip = tip or robot.source.rsplit("→ ", 1)[1].rstrip(")")
    chain = PinChain(path, robot, tip)
    Q = robot.random_q(1000, seed=7)
    _assert_same_fk(robot, chain.fk, Q)
    # The batch and the single-configuration paths agree too.
    assert np.allclose(robot.fk(Q[3]), robot.fk(Q)[3], atol=1e-15, rtol=0)


@pytest.mark.parametrize("key", ["panda-tcp", "ur5-tool0", "kinova", "xarm7"])
def test_jacobian_matches_pinocchio_and_finite_differences(key):
    path, tip = _arm_file(key)
    robot = load_urdf(path, tip_link=tip)
    tip = tip or robot.source.rsplit("→ ", 1)[1].rstrip(")")
    chain = PinChain(path, robot, tip)
    h = 1e-6
    for q in robot.random_q(50, seed=11):
        J = robot.jacobian(q)
        assert np.abs(J - chain.jacobian(q)).max() < 1e-10
        J_fd = np.empty_like(J)
        for i in range(robot.n):
            dq = np.zeros(robot.n)
            dq[i] = h
            Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
            J_fd[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            J_fd[3:, i] = Rotation.from_matrix(Tp[:3, :3] @ Tm[:3, :3].T).as_rotvec() / (2 * h)
        assert np.abs(J - J_fd).max() < 1e-7


def test_metadata_from_the_file():
    path, _ = _arm_file("panda-tcp")
    robot = dharm.Robot.from_urdf(path, tip_link="panda_hand_tcp")
    assert robot.name == "panda"
    assert robot.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert robot.qlim[3].tolist() == [-3.0718, -0.0698]
    assert robot.qd_max.tolist() == [2.175] * 4 + [2.61] * 3
    assert "panda_link0 → panda_hand_tcp" in robot.source
    same = dharm.load(path, tip="panda_hand_tcp")
    q = robot.random_q(seed=1)
    assert np.array_equal(robot.fk(q), same.fk(q))


# ----------------------------------------------------------------------------- axes
def _urdf(joints: str, links: list[str], name: str = "test") -> str:
    body = "".join(f'  <link name="{k}"/>\n' for k in links)
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}{joints}</robot>\n'


def _joint(name, kind, parent, child, *, xyz="0 0 0", rpy="0 0 0", axis=None, limit=True, extra=""):
    lines = [f'  <joint name="{name}" type="{kind}">']
    lines.append(f'    <origin xyz="{xyz}" rpy="{rpy}"/>')
    lines.append(f'    <parent link="{parent}"/>\n    <child link="{child}"/>')
    if axis is not None:
        lines.append(f'    <axis xyz="{axis}"/>')
    if limit and kind in ("revolute", "prismatic"):
        lines.append('    <limit lower="-2.5" upper="2.5" effort="1" velocity="1.5"/>')
    lines.append(extra)
    lines.append("  </joint>\n")
    return "\n".join(lines)


AXES_URDF = _urdf(
    _joint("j1", "revolute", "base", "l1", xyz="0 0 0.3", axis="0 0 -1")
    + _joint("j2", "revolute", "l1", "l2", xyz="0.1 0.2 0.3", rpy="0.3 -0.4 1.2", axis=".3 -.5 .81")
    + _joint("j3", "fixed", "l2", "l3", xyz="0 0.05 0.2", rpy="1.0 0.2 -0.3")
    + _joint("j4", "prismatic", "l3", "l4", xyz="0.1 0 0", rpy="0 1.2 0", axis="-1 2 0.5")
    + _joint("j5", "continuous", "l4", "l5", xyz="0 0.1 0.1", rpy="-0.7 0 0.4", axis="0 -1 0")
    + _joint("j6", "revolute", "l5", "l6", xyz="0.02 0 0.1", axis="0 0 1")
    + _joint("j7", "revolute", "l6", "l7", xyz="0 0 0.1", rpy="0.1 0.2 0.3", axis="-0.001 0 -1")
    + _joint("tool", "fixed", "l7", "tip", xyz="0 0 0.05", rpy="0 0.5 0"),
    ["base", *(f"l{i}" for i in range(1, 8)), "tip"],
)


def test_negative_and_tilted_axes_match_pinocchio(tmp_path):
    path = tmp_path / "axes.urdf"
    path.write_text(AXES_URDF)
    robot = load_urdf(path)
    assert robot.joint_names == ("j1", "j2", "j4", "j5", "j6", "j7")
    assert robot.joint_types[2] == "prismatic"
    chain = PinChain(path, robot, "tip")
    Q = robot.random_q(1000, seed=3)
    _assert_same_fk(robot, chain.fk, Q)
    for q in Q[:20]:
        assert np.abs(robot.jacobian(q) - chain.jacobian(q)).max() < 1e-10


def test_axis_alignment_is_identity_for_z_and_rx_pi_for_minus_z(tmp_path):
    joints = (
        _joint("up", "revolute", "a", "b", xyz="0 0 0.3", rpy="0.1 0.2 0.3", axis="0 0 1")
        + _joint("down", "revolute", "b", "c", xyz="0.1 0 0", rpy="0 -0.4 0", axis="0 0 -2")
        + _joint("tip", "fixed", "c", "d", xyz="0 0.2 0", rpy="0.5 0 0")
    )
    path = tmp_path / "signs.urdf"
    path.write_text(_urdf(joints, ["a", "b", "c", "d"]))
    robot = load_urdf(path)
    rx_pi = np.diag([1.0, -1.0, -1.0, 1.0])
    O1 = pose([0, 0, 0.3], rpy=[0.1, 0.2, 0.3])
    O2 = pose([0.1, 0, 0], rpy=[0, -0.4, 0])
    O3 = pose([0, 0.2, 0], rpy=[0.5, 0, 0])
    assert np.array_equal(robot.F[0], O1)
    assert np.allclose(robot.F[1], O2 @ rx_pi, atol=1e-15, rtol=0)
    assert np.allclose(robot.F[2], rx_pi @ O3, atol=1e-15, rtol=0)
    q = np.array([0.4, 0.7])
    expected = O1 @ pose(rpy=[0, 0, 0.4]) @ O2 @ pose(rpy=[0, 0, -0.7]) @ O3
    assert np.allclose(robot.fk(q), expected, atol=1e-15, rtol=0)


def test_defaults_for_continuous_joint_and_missing_velocity(tmp_path):
    path = tmp_path / "defaults.urdf"
    no_velocity = '<limit lower="0" upper="0.3" effort="1"/>'
    joints = _joint("spin", "continuous", "a", "b", axis="0 1 0")
    joints += _joint("slide", "prismatic", "b", "c", axis="1 0 0", limit=False, extra=no_velocity)
    path.write_text(_urdf(joints, ["a", "b", "c"]))
    robot = load_urdf(path)
    assert robot.qlim.tolist() == [[-math.pi, math.pi], [0.0, 0.3]]
    assert robot.qd_max.tolist() == [DEFAULT_SPEED["revolute"], DEFAULT_SPEED["prismatic"]]
    assert np.allclose(robot.fk([0.0, 0.2])[:3, 3], [0.2, 0, 0], atol=1e-15)


# ----------------------------------------------------------------------------- round trip
def _dh_robots() -> list[dharm.Robot]:
    ur5 = np.c_[
        np.zeros(6),
        [0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
        [0, -0.425, -0.39225, 0, 0, 0],
        np.deg2rad([90, 0, 0, 90, -90, 0]),
    ]
    panda_mdh = np.c_[
        np.zeros(7),
        [0.333, 0, 0.316, 0, 0.384, 0, 0],
        [0, 0, 0, 0.0825, -0.0825, 0, 0.088],
        np.array([0, -1, 1, 1, -1, 1, 1]) * math.pi / 2,
    ]
    mixed = ur5.copy()
    mixed[1, 0] = 0.3
    mixed[2, 1] = 0.05
    robots = [
        dharm.Robot.from_dh(ur5, name="ur5-table"),
        dharm.Robot.from_dh(panda_mdh, convention="modified", tool=pose([0, 0, 0.107]), name="p"),
        dharm.Robot.from_dh(
            mixed,
            joint_types="RRPRRR",
            qlim=[[-3, 3], [-3, 3], [0, 0.4], [-3, 3], [-3, 3], [-3, 3]],
            directions=[1, -1, 1, 1, -1, 1],
            base=pose([0.1, -0.2, 0.3], rpy=[0.1, 0.2, 0.3]),
            tool=pose([0, 0.02, 0.1], rpy=[0, 0.5, 0]),
            name="mixed",
        ),
        # Base within 1e-9 rad of pitch = π/2, where rpy extraction is ill-conditioned.
        dharm.Robot.from_dh(ur5, base=pose(rpy=[0.3, math.pi / 2 - 1e-9, 0.2]), name="lock"),
    ]
    return robots + [dharm.load(name) for name in dharm.list_models()]


@pytest.mark.parametrize("robot", _dh_robots(), ids=lambda r: r.name)
def test_export_import_round_trip(robot, tmp_path):
    path = write_urdf(robot, tmp_path / f"{robot.name}.urdf")
    back = load_urdf(path)
    assert back.name == robot.name
    assert back.joint_names == robot.joint_names
    assert back.joint_types == robot.joint_types
    assert np.array_equal(back.qlim, robot.qlim)
    assert np.array_equal(back.qd_max, robot.qd_max)
    Q = robot.random_q(1000, seed=5)
    _assert_same_fk(back, robot.fk, Q)


@pytest.mark.parametrize("robot", _dh_robots()[:3], ids=lambda r: r.name)
def test_exported_file_matches_pinocchio(robot, tmp_path):
    path = dharm.save(robot, tmp_path / "out.urdf")
    chain = PinChain(path, robot, "tool0")
    _assert_same_fk(robot, chain.fk, robot.random_q(200, seed=9))


def test_round_trip_of_an_imported_urdf(tmp_path):
    path, tip = _arm_file("ur5-tool0")
    robot = load_urdf(path, tip_link=tip)
    back = load_urdf(write_urdf(robot, tmp_path / "ur5.urdf"))
    _assert_same_fk(back, robot.fk, robot.random_q(500, seed=2))


# ----------------------------------------------------------------------------- bad files
TWO = ["a", "b", "c"]
BAD = {
    "not-xml": ('<robot name="x"><link name="a">', {}, ["line"]),
    "not-robot": ('<sdf version="1.6"/>', {}, ["<robot>", "sdf"]),
    "missing-link": (
        _urdf(_joint("j1", "revolute", "a", "ghost", axis="0 0 1"), ["a"]),
        {},
        ["'j1'", "'ghost'"],
    ),
    "branching": (
        _urdf(
            _joint("j1", "revolute", "a", "b", axis="0 0 1")
            + _joint("j2", "revolute", "a", "c", axis="0 0 1"),
            TWO,
        ),
        {},
        ["'b'", "'c'", "tip_link"],
    ),
    "unknown-tip": (
        _urdf(_joint("j1", "revolute", "a", "b", axis="0 0 1"), ["a", "b"]),
        {"tip_link": "nowhere"},
        ["'nowhere'", "'a'", "'b'"],
    ),
    "unknown-base": (
        _urdf(_joint("j1", "revolute", "a", "b", axis="0 0 1"), ["a", "b"]),
        {"base_link": "nowhere"},
        ["'nowhere'", "'a'"],
    ),
    "tip-not-below-base": (
        _urdf(_joint("j1", "revolute", "a", "b", axis="0 0 1"), ["a", "b"]),
        {"base_link": "b", "tip_link": "a"},
        ["'a'", "'b'"],
    ),
    "zero-axis": (
        _urdf(_joint("elbow", "revolute", "a", "b", axis="0 0 0"), ["a", "b"]),
        {},
        ["'elbow'", "axis"],
    ),
    "floating": (
        _urdf(
            _joint("j1", "revolute", "a", "b", axis="0 0 1") + _joint("free", "floating", "b", "c"),
            TWO,
        ),
        {},
        ["'free'", "floating"],
    ),
    "planar": (_urdf(_joint("flat", "planar", "a", "b"), ["a", "b"]), {}, ["'flat'"]),
    "non-numeric-xyz": (
        _urdf(_joint("wrist", "revolute", "a", "b", xyz="0 zero 0.1", axis="0 0 1"), ["a", "b"]),
        {},
        ["'wrist'", "xyz", "0 zero 0.1"],
    ),
    "short-rpy": (
        _urdf(_joint("wrist", "revolute", "a", "b", rpy="0 0", axis="0 0 1"), ["a", "b"]),
        {},
        ["'wrist'", "rpy"],
    ),
    "bad-limit": (
        _urdf(
            _joint(
                "j1",
                "revolute",
                "a",
                "b",
                axis="0 0 1",
                limit=False,
                extra='<limit lower="-1" upper="one" effort="1" velocity="1"/>',
            ),
            ["a", "b"],
        ),
        {},
        ["'j1'", "upper", "'one'"],
    ),
    "zero-velocity": (
        _urdf(
            _joint(
                "j1",
                "revolute",
                "a",
                "b",
                axis="0 0 1",
                limit=False,
                extra='<limit lower="-1" upper="1" effort="1" velocity="0"/>',
            ),
            ["a", "b"],
        ),
        {},
        ["'j1'", "velocity"],
    ),
    "mimic": (
        _urdf(
            _joint("j1", "revolute", "a", "b", axis="0 0 1")
            + _joint("copy", "revolute", "b", "c", axis="0 0 1", extra='<mimic joint="j1"/>'),
            TWO,
        ),
        {"tip_link": "c"},  # by default the chain stops before a mimic joint
        ["'copy'", "mimic"],
    ),
    "two-parents": (
        _urdf(
            _joint("j1", "revolute", "a", "c", axis="0 0 1")
            + _joint("j2", "revolute", "b", "c", axis="0 0 1"),
            TWO,
        ),
        {},
        ["'c'", "'j1'", "'j2'", "two parents"],
    ),
    "cycle": (
        _urdf(
            _joint("j0", "revolute", "a", "b", axis="0 0 1")
            + _joint("j1", "revolute", "b", "c", axis="0 0 1")
            + _joint("j2", "revolute", "c", "b", axis="0 0 1"),
            TWO,
        ),
        {},
        ["two parents"],
    ),
    "pure-cycle": (
        _urdf(
            _joint("j1", "revolute", "b", "c", axis="0 0 1")
            + _joint("j2", "revolute", "c", "b", axis="0 0 1"),
            TWO,
        ),
        {"base_link": "a"},
        ["cycle", "'b'", "'c'"],
    ),
    "no-moving-joint": (
        _urdf(_joint("weld", "fixed", "a", "b"), ["a", "b"]),
        {},
        ["'a'", "'b'", "no moving joint"],
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_raises_urdf_error_naming_file_and_element(case, tmp_path):
    text, kwargs, expected = BAD[case]
    path = tmp_path / f"bad_{case}.urdf"
    path.write_text(text)
    with pytest.raises(dharm.URDFError) as info:
        load_urdf(path, **kwargs)
    message = str(info.value)
    assert path.name in message
    for fragment in expected:
        assert fragment in message, f"{fragment!r} not in {message!r}"


def test_unreadable_file_raises_urdf_error(tmp_path):
    path = tmp_path / "missing.urdf"
    with pytest.raises(dharm.URDFError, match="missing.urdf"):
        load_urdf(path)
    with pytest.raises(dharm.DharmError, match="missing.urdf"):
        dharm.load(path)


def test_export_survives_awkward_names(tmp_path):
    table = np.c_[np.zeros(2), [0.1, 0.0], [0.3, 0.2], [math.pi / 2, 0.0]]
    robot = dharm.Robot.from_dh(table, names=["tool0_joint", "a<&>b"], name="my--arm")
    back = load_urdf(write_urdf(robot, tmp_path / "awkward.urdf"))
    assert back.name == "my--arm"
    assert back.joint_names == ("tool0_joint", "a<&>b")
    _assert_same_fk(back, robot.fk, robot.random_q(100, seed=4))
