"""dharm's self-checks (`dharm.diagnostics.self_checks`) pass on sound models and fail on broken ones.

A Robot's kinematics all come from one chain, so a broken model is made by overriding
one method in a subclass: the check that watches that property must fail, naming it.
"""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm.diagnostics import self_checks


def _fields(robot):
    return {f: getattr(robot, f) for f in robot.__dataclass_fields__ if not f.startswith("_")}


class SwappedColumns(dharm.Robot):
    def jacobian(self, q, frame="world"):
        J = np.array(super().jacobian(q, frame=frame))
        J[..., [1, 2]] = J[..., [2, 1]]  # two joints' columns exchanged
        return J


class DroppedLink(dharm.Robot):
    def link_transforms(self, q):
        A = np.array(super().link_transforms(q))
        A[..., 2, :, :] = np.eye(4)  # one link's transform lost
        return A


class TiltedAxis(dharm.Robot):
    def joint_frames(self, q):
        frames = np.array(super().joint_frames(q))
        c, s = np.cos(0.05), np.sin(0.05)
        R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        frames[..., 1, :3, :3] = frames[..., 1, :3, :3] @ R  # J2's axis reported 3° off
        return frames


def _by_name(results):
    return {r.name: r for r in results}


@pytest.mark.parametrize("name", ["ur5", "panda", "stanford"])
def test_sound_models_pass_every_check(name):
    results = self_checks(dharm.load(name))
    assert len(results) == 3 and all(r.passed for r in results)
    assert all(r.worst <= r.bound for r in results)


@pytest.mark.parametrize(
    "broken, failing",
    [
        (SwappedColumns, "jacobian vs finite differences"),
        (DroppedLink, "link transforms multiply to fk"),
        (TiltedAxis, "single-joint sweeps are circles"),
    ],
)
def test_a_broken_model_fails_the_check_that_watches_it(broken, failing):
    robot = broken(**_fields(dharm.load("ur5")))
    results = _by_name(self_checks(robot))
    assert not results[failing].passed and results[failing].worst > results[failing].bound
    assert all(r.passed for n, r in results.items() if n != failing)


def test_info_exits_1_when_a_self_check_fails(monkeypatch, capsys, tmp_path):
    import sys

    from dharm import cli

    robot = SwappedColumns(**_fields(dharm.load("ur5")))
    monkeypatch.setattr("dharm.io.files.load", lambda name, tip=None, base=None: robot)
    monkeypatch.setattr(sys, "argv", ["dharm", "info", "ur5", "--json"])
    with pytest.raises(SystemExit) as exit_info:
        cli.main()
    assert exit_info.value.code == 1
    import json

    checks = {c["name"]: c for c in json.loads(capsys.readouterr().out)["self_checks"]}
    assert not checks["jacobian vs finite differences"]["passed"]
