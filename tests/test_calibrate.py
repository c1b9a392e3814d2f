"""Calibration on synthetic measurements: the perturbation is found, to the noise level."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import dharm
from _robots import irb120_table, ur5_table
from dharm.calibrate import identify, tcp
from dharm.errors import CalibrationWarning

DEG = math.pi / 180
NOISE = 5e-5  # 0.05 mm per coordinate


def _perturbed(convention="standard", seed=7):
    tool = dharm.se3.pose([0.08, 0.05, 0.12])
    nominal = dharm.Robot.from_dh(ur5_table(), tool=tool, name="ur5")
    if convention == "modified":
        nominal = nominal.to_dh("modified")
    rows = nominal.dh.rows.copy()
    rng = np.random.default_rng(seed)
    rows[:, 0] += rng.uniform(-0.4, 0.4, 6) * DEG  # encoder zero offsets
    # Lengths off by millimetres where they are identifiable (not along parallel axes).
    changes = {"J1 d": 0.002, "J2 a": -0.0015, "J3 a": 0.0012, "J5 d": 0.001, "J4 α": 0.1 * DEG}
    if convention == "modified":
        changes = {"J1 d": 0.002, "J3 a": -0.0015, "J4 a": 0.0012, "J5 d": 0.001, "J5 α": 0.1 * DEG}
    for name, v in changes.items():
        rows[int(name[1]) - 1, "θdaα".index(name.split()[1])] += v
    true = dharm.Robot.from_dh(
        rows, convention=convention, base=nominal.base, tool=nominal.tool, qlim=nominal.qlim
    )
    return nominal, true, rows - nominal.dh.rows, rng


@pytest.mark.parametrize("convention,m", [("standard", 50), ("standard", 40), ("modified", 45)])
def test_identify_recovers_offsets_and_lengths(convention, m):
    nominal, true, delta, rng = _perturbed(convention)
    Q = nominal.random_q(m, seed=3)
    measured = true.fk(Q)[:, :3, 3] + rng.normal(0, NOISE, (m, 3))
    res = identify(nominal, Q, measured)
    level = NOISE * math.sqrt(3)  # RMS of a 3-D noise vector
    assert res.rms_before > 20 * level
    assert res.holdout_rms_after < 1.3 * level and res.rms_after < 1.3 * level
    # Not identifiable from positions: the tool's orientation and the base's turn about J1.
    assert {"tool rx", "tool ry", "tool rz", "base rz"} <= set(res.dropped)
    for j in range(6):
        for f, field in enumerate("θdaα"):
            name = next((p for p in res.parameters if p.startswith(f"J{j + 1} {field}")), None)
            if name is None:
                assert abs(delta[j, f]) < 1e-15 or (j, field) == (5, "θ"), (j, field)
                continue
            err = res.correction(name) - delta[j, f]
            bound = 0.05 * DEG if field in "θα" else 1e-4
            assert abs(err) < bound, (name, err)
    assert "±" in str(res) and "held-out" in str(res)
    # The corrected robot is a robot: its FK meets the held-out measurements.
    h = res.holdout
    err = np.linalg.norm(res.robot.fk(Q[h])[:, :3, 3] - measured[h], axis=1)
    assert math.sqrt(np.mean(err**2)) == pytest.approx(res.holdout_rms_after)


def test_identify_from_poses_finds_the_last_offset():
    nominal, true, delta, rng = _perturbed()
    Q = nominal.random_q(40, seed=5)
    T = true.fk(Q)
    T[:, :3, 3] += rng.normal(0, NOISE, (40, 3))
    res = identify(nominal, Q, T)
    assert "tool rz" not in res.parameters or "J6 θ (zero offset)" in res.parameters
    assert abs(res.correction("J6 θ (zero offset)") - delta[5, 0]) < 0.05 * DEG
    assert res.holdout_rms_after < 1.3 * NOISE * math.sqrt(3)


def test_identify_bad_input():
    nominal, *_ = _perturbed()
    Q = nominal.random_q(40, seed=1)
    with pytest.raises(dharm.ShapeError, match="measured"):
        identify(nominal, Q, np.zeros((39, 3)))
    with pytest.raises(dharm.ShapeError, match="Q"):
        identify(nominal, Q[:, :5], np.zeros((40, 3)))
    with pytest.raises(dharm.InputError, match="fit poses"):
        identify(nominal, Q[:4], nominal.fk(Q[:4])[:, :3, 3])
    with pytest.raises(dharm.InputError, match="holdout"):
        identify(nominal, Q, nominal.fk(Q)[:, :3, 3], holdout=1.5)
    bad = nominal.fk(Q)[:, :3, 3]
    bad[3, 1] = np.nan
    with pytest.raises(dharm.InputError, match="measured"):
        identify(nominal, Q, bad)


def _pivot_poses(t_tool, c, m, rng, spread_deg=35.0):
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(rng.normal(0, np.radians(spread_deg) / 2, (m, 3))).as_matrix()
    T = np.tile(np.eye(4), (m, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = c - R @ t_tool
    return T


def test_tcp_recovers_tool_offset_from_20_noisy_poses():
    rng = np.random.default_rng(4)
    t_tool = np.array([0.012, -0.034, 0.156])
    T = _pivot_poses(t_tool, np.array([0.5, 0.1, 0.3]), 20, rng)
    T[:, :3, 3] += rng.normal(0, NOISE, (20, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error", CalibrationWarning)
        res = tcp(T)
    assert np.linalg.norm(res.offset - t_tool) < 1e-4
    assert res.residuals.shape == (20,) and res.rms < 3 * NOISE * math.sqrt(3)
    assert np.allclose(res.tool[:3, :3], np.eye(3))
    assert "tool offset" in str(res)


def test_tcp_warns_when_poses_are_alike_and_refuses_too_few():
    rng = np.random.default_rng(1)
    T = _pivot_poses(np.array([0, 0, 0.1]), np.zeros(3), 20, rng, spread_deg=2.0)
    with pytest.warns(CalibrationWarning, match="span only"):
        tcp(T)
    with pytest.raises(dharm.InputError, match="at least 4"):
        tcp(T[:3])
    with pytest.raises(dharm.InputError, match="stack"):
        tcp(T[0])
    bad = T.copy()
    bad[2, :3, :3] *= 2
    with pytest.raises(dharm.PoseError):
        tcp(bad)


def _worst_recovery(nominal, delta, res):
    # Worst error [rad, m] of the recovered corrections; every perturbed entry must be fitted.
    worst = {"angle": 0.0, "length": 0.0}
    for j, joint in enumerate(nominal.joint_names):
        for f, field in enumerate("θdaα"):
            if abs(delta[j, f]) < 1e-15:
                continue
            name = next(p for p in res.parameters if p.startswith(f"{joint} {field}"))
            kind = "angle" if field in "θα" else "length"
            worst[kind] = max(worst[kind], abs(res.correction(name) - delta[j, f]))
    return worst


@pytest.mark.parametrize("arm", ["xarm7-urdf", "irb120-typed"])
def test_identify_on_arms_not_tuned_for(arm):
    import sysconfig
    from pathlib import Path

    from dharm.calibrate.params import rebuild

    if arm == "xarm7-urdf":
        robots = (
            Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
        )
        urdf = dharm.Robot.from_urdf(robots / "xarm_description/urdf/xarm7.urdf", tip_link="link7")
        nominal = urdf.to_dh()
    else:
        nominal = dharm.Robot.from_dh(irb120_table(), tool=dharm.se3.pose([0.06, 0.04, 0.1]))
    rng = np.random.default_rng(11)
    rows = nominal.dh.rows.copy()
    rows[:, 0] += rng.uniform(-0.4, 0.4, nominal.n) * DEG
    links = np.flatnonzero(np.abs(rows[:, 2]) > 0.01)
    rows[links, 2] += rng.uniform(-2e-3, 2e-3, len(links))
    true = rebuild(nominal, rows=rows)
    Q = nominal.random_q(45, seed=4)
    T = true.fk(Q)
    T[:, :3, 3] += rng.normal(0, NOISE, (45, 3))
    # The xArm's flange lies on J7: its offset shows only in the measured orientation.
    res = identify(nominal, Q, T if arm == "xarm7-urdf" else T[:, :3, 3])
    worst = _worst_recovery(nominal, rows - nominal.dh.rows, res)
    assert worst["angle"] < 0.05 * DEG and worst["length"] < 1e-4, worst
    assert res.holdout_rms_after < 1.3 * NOISE * math.sqrt(3)


def test_identify_warns_when_the_poses_barely_move_the_arm():
    nominal, true, _, rng = _perturbed()
    Q = nominal.random_q(1, seed=0) + rng.normal(0, 0.01, (40, 6))  # all within ~1° of one pose
    with pytest.warns(CalibrationWarning, match="poorly determined"):
        res = identify(nominal, Q, true.fk(Q)[:, :3, 3])
    assert res.condition > 1e4 and len(res.dropped) > 11
