"""Watched axes found from the geometry: on the built-ins, vendor tables and URDF chains."""

from __future__ import annotations

import json
import re
import sys

import numpy as np
import pytest
from scipy.optimize import least_squares

import dharm
from _robots import ur5_table
from _vendor_arms import URDF, VENDOR, urdf_arm
from dharm.singularity.measures import measures, parallel_index
from dharm.singularity.thresholds import Thresholds, state
from dharm.singularity.watched import watched_axes

HELD_OUT = sorted(VENDOR) + sorted(URDF)


def arm(key):
    return VENDOR[key]() if key in VENDOR else urdf_arm(key)


def undeclared(name):
    return dharm.load(name).replace(watched=None)


@pytest.mark.parametrize("name", dharm.list_models())
def test_geometry_finds_what_each_model_declares(name):
    # Pairs of the same classes of axes parallel by construction give the same P (the
    # Stanford arm declares J1-J4, the geometry names J1-J3 of the same boom direction).
    robot = dharm.load(name)
    found = undeclared(name)
    assert watched_axes(found).origin == "geometry" and watched_axes(robot).origin == "declared"
    Q = robot.random_q(300, seed=3)
    assert np.allclose(parallel_index(found, Q), parallel_index(robot, Q), atol=1e-12), (
        found.watched,
        robot.watched,
    )


def _aligned(robot, i, j, seed):
    # Drive axes i and j parallel from a random start (all joints free, inside the limits).
    def gap(q):
        z = robot.joint_frames(q)[:, :3, 2]
        return np.cross(z[i], z[j])

    q0 = robot.random_q(seed=seed)
    # dogbox reaches an alignment that sits on a joint limit (Talos: J4 = 0 = its bound).
    res = least_squares(
        gap, q0, bounds=(robot.qlim[:, 0], robot.qlim[:, 1]), xtol=1e-15, method="dogbox"
    )
    z = robot.joint_frames(res.x)[:, :3, 2]
    return res.x if np.linalg.norm(np.cross(z[i], z[j])) < 1e-9 else None


@pytest.mark.parametrize("key", HELD_OUT)
def test_every_singular_alignment_is_critical_by_p(key):
    robot = arm(key)
    Z = robot.joint_frames(robot.random_q(5, seed=1))[..., :3, 2]
    structural = (np.abs(np.einsum("kia,kja->kij", Z, Z)) > 1 - 1e-9).all(axis=0)
    checked = 0
    for i in range(robot.n):
        for j in range(i + 1, robot.n):
            if structural[i, j]:
                continue
            for seed in range(4):
                q = _aligned(robot, i, j, seed=100 * i + 10 * j + seed)
                if q is None:
                    continue
                m = measures(robot, q)
                J = robot.jacobian(q)
                a, b = J[:, i], J[:, j]
                coincide = min(np.abs(a - b).max(), np.abs(a + b).max()) < 1e-6
                if m.sigma_min <= 1e-6 or coincide:
                    checked += 1
                    assert m.parallel_index >= 0.999, (key, i + 1, j + 1, q)
                    assert state(m, Thresholds()) == 2
    # Baxter's offsets keep each of its alignments from being exactly singular (its
    # w0-w2 pair, 10 mm apart, is watched as nearly spent): nothing to check there.
    # SO-101 (5 axes) loses rank only when its base and roll axes become collinear, a
    # condition beyond lining them up: nothing watched, nothing singular found here.
    assert checked > 0 or key in ("baxter_left", "so101")


@pytest.mark.parametrize("key", [k for k in HELD_OUT if arm(k).n == 6])
def test_p_rarely_critical_far_from_singular_on_six_axis_arms(key):
    robot = arm(key)
    m = measures(robot, robot.random_q(20000, seed=5))
    far = m.sigma_min > 0.1
    assert far.sum() > 200, f"{key}: only {far.sum()} configurations with σ_min > 0.1"
    assert (m.parallel_index[far] >= 0.99).mean() <= 0.01


def test_user_dh_table_watches_its_wrist():
    # The finding: a typed table had P = 0 at J5 = 0.
    robot = dharm.Robot.from_dh(ur5_table())
    q = np.array([0.3, -1.0, 1.2, 0.4, 0.0, 0.7])
    assert robot.watched == (("J4", "J6"),)
    m = measures(robot, q)
    assert m.parallel_index == pytest.approx(1.0) and state(m) == 2
    assert dharm.Robot.from_dh(ur5_table(), watched=()).watched == ()
    assert watched_axes(dharm.Robot.from_dh(ur5_table(), watched=())).origin == "declared"


def test_an_arm_whose_axes_cannot_line_up_says_so():
    planar = dharm.Robot.from_dh(np.c_[np.zeros(3), np.zeros(3), np.ones(3), np.zeros(3)])
    axes = watched_axes(planar)
    assert planar.watched == () and axes.origin == "geometry"
    assert "σ_min" in axes.note and "no two joint axes can line up" in axes.note


def test_found_pairs_describe_their_condition():
    axes = watched_axes(arm("irb120"))
    (pair,) = axes.found
    assert pair.joints == ("J4", "J6") and pair.set_by == ("J5",) and pair.effect == "rank"
    assert abs(np.sin(pair.values[0][0])) < 1e-9
    assert str(pair) == "J4 ∥ J6 at J5 = 0°: the arm loses rank"
    gen3 = {p.joints: p for p in watched_axes(arm("gen3")).found}
    assert set(gen3) == {("J1", "J3"), ("J3", "J5"), ("J5", "J7")}
    # Gen3's shoulder axes are 11.8 mm apart when parallel: nearly spent, not exactly.
    assert gen3["J1", "J3"].offset == pytest.approx(0.0118, abs=1e-6)
    assert gen3["J5", "J7"].offset == 0.0 and gen3["J5", "J7"].effect == "redundancy"


def test_saved_file_keeps_only_declared_pairs(tmp_path):
    robot = dharm.Robot.from_dh(ur5_table(), name="typed")
    dharm.save(robot, tmp_path / "typed.yaml")
    assert "singularity" not in (tmp_path / "typed.yaml").read_text()
    again = dharm.load(tmp_path / "typed.yaml")
    assert again.watched == robot.watched and watched_axes(again).origin == "geometry"


def test_info_lists_pairs_and_how_they_were_found(tmp_path, monkeypatch, capsys):
    from dharm import cli

    dharm.save(dharm.Robot.from_dh(ur5_table(), name="typed"), tmp_path / "typed.yaml")
    monkeypatch.setattr(sys, "argv", ["dharm", "info", str(tmp_path / "typed.yaml"), "--json"])
    code = 0
    try:
        cli.main()
    except SystemExit as exc:
        code = exc.code or 0
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["watched"] == [["J4", "J6"]] and data["watched_origin"] == "geometry"
    assert data["watched_found"][0]["condition"].startswith("J5 = 0")


def test_ik_failure_names_the_aligned_pair():
    # 2 cm beyond the stretched elbow of an LWR 4: unreachable, closest at J4 ≈ 0.
    robot = dharm.load("lwr4")
    q = np.array([0.3, 0.5, 0.2, 0.0, 0.3, 0.8, 0.2])
    T = robot.fk(q)
    out = T[:3, 3] - robot.F[0][:3, 3]
    T[:3, 3] += 0.02 * out / np.linalg.norm(out)
    res = robot.ik(T, q0=q, method="numerical", restarts=2)
    assert not res.success
    assert "near a singularity: J3 ∥ J5" in res.reason
    # With no watched pair, σ_min (below the default warning threshold) explains it.
    bare = robot.replace(watched=())
    res = bare.ik(T, q0=q, method="numerical", restarts=2)
    smin = float(re.search(r"near a singularity \(σ_min ([0-9.e-]+)\)", res.reason).group(1))
    assert 0 <= smin <= dharm.Thresholds().sigma_warning


def test_the_watched_accessors_have_one_home_below_ik():
    # The IK (below dharm.singularity) and the measures read the same functions.
    import importlib

    from dharm.robot import watch

    measures = importlib.import_module("dharm.singularity.measures")
    watched = importlib.import_module("dharm.singularity.watched")

    assert measures.watched_pairs is watch.watched_pairs
    assert measures.watched_groups is watch.watched_groups
    assert watched.alignment is watch.alignment
    t = dharm.Thresholds()
    assert (t.p_warning, t.p_critical, t.sigma_warning, t.sigma_critical) == (
        0.95,
        0.99,
        0.02,
        0.005,
    )


def test_screen_reason_names_the_aligned_pair():
    from dharm.motion.screening import screen_joints

    robot = dharm.Robot.from_dh(ur5_table())  # pairs found from the geometry
    t = np.linspace(0.0, 1.0, 50)
    q = np.tile([0.3, -1.0, 1.2, 0.4, 0.0, 0.7], (50, 1))
    q[:, 4] = np.linspace(-0.3, 0.3, 50)  # the wrist crosses J5 = 0
    report = screen_joints(robot, t, q)
    assert report.verdict == "unsafe"
    assert any("where J4 ∥ J6 (P 0.99" in r and "line up" in r for r in report.reasons)
