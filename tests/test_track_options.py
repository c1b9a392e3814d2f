"""Tracking controllers as a family, and TrackOptions: one table, one place of validation."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import dharm
from dharm.errors import InputError
from dharm.kernels.control.options import TRACK_OPTIONS, track_options
from dharm.motion import TrackOptions, controllers, line
from dharm.motion.controllers import CONTROLLERS, Controller
from dharm.motion.controllers.pinv import PseudoInverse
from dharm.motion.tracking import track


def short_move():
    robot = dharm.load("ur5")
    q0 = np.array([0.0, -1.2, 1.4, -1.6, 0.6, 0.3])
    A = robot.fk(q0)
    B = A.copy()
    B[:3, 3] += [0.01, -0.005, 0.01]
    return robot, line(A, B, 0.1), q0


def test_every_controller_is_registered_under_its_own_name():
    assert tuple(CONTROLLERS) == ("pinv", "dls", "guarded") == controllers.names()
    for name, c in CONTROLLERS.items():
        assert isinstance(c, Controller) and c.name == name
        assert controllers.get(name) is c
    assert [c.enforces_limits for c in CONTROLLERS.values()] == [False, False, True]
    with pytest.raises(InputError, match="controller"):
        controllers.get("jacobian")


def test_track_keywords_are_the_options_fields():
    # The typed keywords of track and the dataclass fields cannot drift apart.
    sig = inspect.signature(track)
    keywords = [p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY]
    assert keywords == ["options", *TrackOptions.names()]
    for name in TrackOptions.names():
        assert sig.parameters[name].default == getattr(TrackOptions(), name)


def test_the_kernel_record_has_one_field_per_keyword():
    fields = list(TRACK_OPTIONS.names)
    assert fields == list(inspect.signature(track_options).parameters)
    rec = track_options(gain=2.0, damping=0.1, sigma_damping=0.3, rcond=1e-9, tol_pos=1, tol_rot=2)
    assert rec["gain"] == 2.0 and rec["damping"] == 0.1 and rec["p_penalty"] == 0.0


def test_options_object_and_keywords_give_the_same_trajectory():
    robot, path, q0 = short_move()
    by_keywords = track(robot, path, q0, "dls", damping=0.1, overrun=0.02)
    by_options = track(robot, path, q0, "dls", options=TrackOptions(damping=0.1, overrun=0.02))
    np.testing.assert_array_equal(by_keywords.q, by_options.q)
    np.testing.assert_array_equal(by_keywords.damping[:-1], 0.1)
    default = track(robot, path, q0, "dls")
    assert not np.array_equal(default.q, by_options.q)  # the option did act


def test_options_and_keywords_together_are_refused():
    robot, path, q0 = short_move()
    with pytest.raises(InputError, match=r"\['damping'\]"):
        track(robot, path, q0, options=TrackOptions(), damping=0.1)
    with pytest.raises(InputError, match="TrackOptions"):
        track(robot, path, q0, options={"damping": 0.1})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"gain": 0.0}, "gain"),
        ({"damping": -1.0}, "damping"),
        ({"task_weights": [1, 1, 1, 0, 1, 1]}, r"task_weights\[3\]"),
        ({"nullspace": "wiggle"}, "nullspace"),
        ({"overrun": True}, "overrun"),
    ],
)
def test_track_options_check_each_value_when_made(kwargs, match):
    with pytest.raises(InputError, match=match):
        TrackOptions(**kwargs)


def test_task_weights_are_stored_scaled_and_frozen():
    o = TrackOptions(task_weights=[2, 2, 2, 1, 1, 1])
    assert o.task_weights == (1.0, 1.0, 1.0, 0.5, 0.5, 0.5)
    with pytest.raises(AttributeError):
        o.damping = 0.2  # type: ignore[misc]


def test_a_new_controller_is_one_class():
    class Mine(PseudoInverse):
        name = "mine"

    robot, path, q0 = short_move()
    traj = track(robot, path, q0, Mine())
    plain = track(robot, path, q0, "pinv")
    assert traj.controller == "mine"
    np.testing.assert_array_equal(traj.q, plain.q)
