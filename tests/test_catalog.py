"""The singularity catalogue finds each arm's known families."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.singularity.families import catalog
from dharm.singularity.measures import measures


def families(name):
    return catalog(dharm.load(name), seeds=160)


def test_every_family_example_is_singular():
    for name in ("ur5", "lwr4"):
        robot = dharm.load(name)
        for f in catalog(robot, seeds=64):
            # A spent redundancy keeps the rank; its test is below (columns coincide).
            assert f.kind == "redundancy spent" or measures(robot, f.q).sigma_min < 1e-6
            assert robot.within_limits(f.q)


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_wrist_family_is_j5_zero(name):
    wrist = [
        f
        for f in families(name)
        if ("J4", "J6") in f.aligned or ("J4", "J6") in [tuple(sorted(a)) for a in f.aligned]
    ]
    assert wrist, "no wrist family"
    q5 = wrist[0].q[4]
    assert abs(np.sin(q5)) < 1e-6  # J5 = 0 or a multiple of π


def test_ur5_elbow_and_shoulder():
    fams = families("ur5")
    elbow = [f for f in fams if f.joints == ("J3",)]
    assert elbow and abs(np.sin(elbow[0].q[2])) < 1e-6
    assert any(f.name.startswith("shoulder") for f in fams)


def test_lwr4_elbow_and_double_alignment():
    fams = families("lwr4")
    elbow = [f for f in fams if f.aligned == (("J3", "J5"),)]
    assert elbow and abs(np.sin(elbow[0].q[3])) < 1e-6
    double = [f for f in fams if ("J1", "J3") in f.aligned and ("J5", "J7") in f.aligned]
    assert double
    q = double[0].q
    assert abs(np.sin(q[1])) < 1e-6 and abs(np.sin(q[5])) < 1e-6


def test_bad_input():
    robot = dharm.load("ur5")
    for kwargs in ({"seeds": 0}, {"iterations": -1}, {"seeds": 2.5}):
        with pytest.raises(dharm.InputError):
            catalog(robot, **kwargs)


# ----------------------------------------------------------------- held-out arms

from _vendor_arms import VENDOR, urdf_arm  # noqa: E402

KINDS = {"wrist", "elbow", "shoulder", "workspace boundary", "redundancy spent"}
HELD_OUT = ["irb120", "kr6_r900", "tx2_60l", "gen3", "tiago_arm", "ur3", "talos_left"]


def held_out(key):
    return VENDOR[key]() if key in VENDOR else urdf_arm(key)


_families: dict = {}


def held_out_families(key):
    if key not in _families:
        _families[key] = (held_out(key), catalog(held_out(key), seeds=64))
    return _families[key]


@pytest.mark.parametrize("key", HELD_OUT)
def test_every_family_is_singular_where_its_condition_holds(key):
    robot, fams = held_out_families(key)
    assert fams
    for f in fams:
        assert set(f.kind.split(" + ")) <= KINDS, f.name
        assert f.name.startswith(f.kind), f.name
        if f.kind == "redundancy spent":
            i, j = (robot.joint_index(x) for x in f.aligned[0])
            J = robot.jacobian(f.q)
            assert min(np.abs(J[:, i] - J[:, j]).max(), np.abs(J[:, i] + J[:, j]).max()) < 1e-9
            continue
        assert measures(robot, f.q).sigma_min <= 1e-6, f.name
        if f.joints:
            # Hold the stated joints, draw the others afresh (not the catalogue's draws).
            held = [robot.joint_index(j) for j in f.joints]
            Q = robot.random_q(10, seed=99)
            Q[:, held] = f.values
            assert (measures(robot, Q).sigma_min <= 1e-6).all(), f.name


@pytest.mark.parametrize("key", ["irb120", "kr6_r900", "tx2_60l"])
def test_spherical_wrist_arms_have_wrist_elbow_and_shoulder(key):
    robot, fams = held_out_families(key)
    names = [f.name for f in fams]
    assert any(n.startswith("wrist: J5 = 0° (J4 ∥ J6)") for n in names), names
    assert any(n.startswith("elbow: J3 = ") and n.endswith("(stretched)") for n in names), names
    assert any(n.startswith("shoulder: wrist centre") for n in names), names


def test_irb120_elbow_is_where_the_forearm_lines_up():
    # Forearm 302 mm, elbow offset 70 mm: stretched at J3 = -atan(302 / 70) = -76.95°.
    robot, fams = held_out_families("irb120")
    (elbow,) = [f for f in fams if f.kind == "elbow"]
    assert elbow.name == "elbow: J3 = -76.95° (stretched)"
    assert np.degrees(elbow.values[0]) == pytest.approx(-np.degrees(np.arctan(302 / 70)), abs=1e-3)


def test_gen3_shoulder_alignment_is_caused_by_j2():
    robot, fams = held_out_families("gen3")
    for f in fams:
        if ("J1", "J3") in f.aligned and f.kind != "redundancy spent":
            # Where two alignments meet, σ_min is about the product of the two gaps:
            # the search ends with J2 within 1e-3 rad of 0 at σ_min ~ 1e-11.
            assert "J2" in f.joints and abs(np.sin(f.q[1])) < 1e-3, f.name


def test_redundancy_spent_families_on_srs_arms():
    fams = catalog(dharm.load("lwr4"), seeds=32)
    spent = {f.name for f in fams if f.kind == "redundancy spent"}
    assert spent == {
        "redundancy spent (shoulder): J2 = 0° (J1 ∥ J3)",
        "redundancy spent (wrist): J6 = 0° (J5 ∥ J7)",
    }


# ----------------------------------------------------------------- angles inside the limits

_DEGREES = __import__("re").compile(r"(\w+) = (-?[\d.]+)°")


def _shown_outside_limits(robot, text):
    out = []
    for name, deg in _DEGREES.findall(text):
        if name in robot.joint_names:
            lo, hi = np.degrees(robot.qlim[robot.joint_index(name)])
            if not lo - 1e-6 <= float(deg) <= hi + 1e-6:
                out.append(f"{name} = {deg}° outside [{lo:.4g}, {hi:.4g}]°")
    return out


def test_in_limits_picks_the_reachable_full_turn_copy():
    from dharm.singularity.angles import in_limits

    rng = np.random.default_rng(4)
    for x, lo, hi in zip(
        rng.uniform(-20, 20, 500), rng.uniform(-7, 3, 500), rng.uniform(0, 9, 500), strict=True
    ):
        lo, hi = min(lo, hi), max(lo, hi)
        r = in_limits(x, lo, hi)
        copies = [k for k in range(-6, 7) if lo - 1e-9 <= x + 2 * np.pi * k <= hi + 1e-9]
        assert (r is None) == (not copies)
        if r is not None:
            assert lo - 1e-9 <= r <= hi + 1e-9
            assert abs(np.remainder(r - x + np.pi, 2 * np.pi) - np.pi) < 1e-9
            if -np.pi < np.remainder(x + np.pi, 2 * np.pi) - np.pi <= hi and lo <= r <= np.pi:
                assert -np.pi - 1e-9 <= r <= np.pi + 1e-9  # the wrapped copy when reachable


def test_catalogue_shows_values_the_joints_can_reach():
    # Panda's J6 runs from -1° to 215°: a condition at 188° must not read -171.9°.
    robot = dharm.load("panda")
    fams = catalog(robot, seeds=64)
    assert any("J6 = 18" in f.name for f in fams)  # a J6 condition beyond 180° is shown
    for f in fams:
        assert not _shown_outside_limits(robot, f.name), f.name


def test_watched_conditions_show_values_the_joints_can_reach():
    # A UR5 whose J5 runs from -300° to -100°: its wrist lines up at J5 = -180° only.
    ur5 = dharm.load("ur5")
    qlim = ur5.qlim.copy()
    qlim[4] = np.radians([-300, -100])
    robot = dharm.Robot.from_dh(ur5.dh.rows, qlim=qlim, name="ur5-j5")
    from dharm.singularity.watched import find_watched

    wrist = [p for p in find_watched(robot) if p.set_by == ("J5",)]
    assert wrist, find_watched(robot)
    assert np.allclose(wrist[0].values, [[-np.pi]], atol=1e-8)
    assert "J5 = -180°" in str(wrist[0])
    for f in catalog(robot, seeds=32):
        assert not _shown_outside_limits(robot, f.name), f.name
