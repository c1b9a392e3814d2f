"""The singularity catalogue finds each arm's known families."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.singularity.families import catalog
from dharm.singularity.figures import measures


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
