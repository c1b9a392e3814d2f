"""A few DH robots built in code, independent of the model files."""

from __future__ import annotations

import json
import math

import numpy as np
import yaml

import dharm

DEG = math.pi / 180


def ur5_table():
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    a = [0, -0.425, -0.39225, 0, 0, 0]
    alpha = np.array([90, 0, 0, 90, -90, 0]) * DEG
    return np.c_[np.zeros(6), d, a, alpha]


def irb120_table():
    """ABB IRB 120, standard DH as published (typed for the tests, not a built-in)."""
    return np.array(
        [
            [0, 0.290, 0, -90],
            [-90, 0, 0.270, 0],
            [0, 0, 0.070, -90],
            [0, 0.302, 0, 90],
            [0, 0, 0, -90],
            [0, 0.072, 0, 0],
        ]
    ) * [DEG, 1, 1, DEG]


def mixed_robot():
    """A 6-axis robot with a prismatic joint, offsets, a reversed joint, base and tool."""
    table = ur5_table()
    table[1, 0] = 0.3  # theta offset
    table[2, 1] = 0.05  # prismatic offset
    base = dharm.se3.pose([0.1, -0.2, 0.3], rpy=[0.1, 0.2, 0.3])
    tool = dharm.se3.pose([0.0, 0.02, 0.1], rpy=[0.0, 0.5, 0.0])
    return dharm.Robot.from_dh(
        table,
        joint_types="RRPRRR",
        qlim=[[-3, 3], [-3, 3], [0, 0.4], [-3, 3], [-3, 3], [-3, 3]],
        directions=[1, -1, 1, 1, -1, 1],
        base=base,
        tool=tool,
        name="mixed",
    )


#: A small valid robot file (three joints, m and degrees) that tests alter one field of
#: (``PROBE_YAML.replace("d: 0.3", …)``) to see a loader refuse it.
PROBE_YAML = """\
name: probe
convention: standard
units: {length: m, angle: deg}
joints:
  - {type: revolute, theta: 0, d: 0.3, a: 0, alpha: 90, limits: [-170, 170]}
  - {type: revolute, theta: 0, d: 0, a: 0.4, alpha: 0, limits: [-170, 170]}
  - {type: revolute, theta: 0, d: 0, a: 0.3, alpha: 0, limits: [-170, 170]}
"""
#: The same robot as JSON, on one line (``"d": 0.3`` as json writes it).
PROBE_JSON = json.dumps(yaml.safe_load(PROBE_YAML))


def alias_bomb(levels: int, item: str) -> str:
    """YAML of `levels` anchors, each a list of nine aliases of the one before: 9**levels
    values once expanded, from well under a kilobyte of text; `name:` holds the last."""
    names = "abcdefghijklmnopqrstuvwxyz"[:levels]
    first = f"{names[0]}: &{names[0]} [{','.join([json.dumps(item)] * 9)}]\n"
    rows = "".join(
        f"{b}: &{b} [{','.join(['*' + a] * 9)}]\n"
        for a, b in zip(names[:-1], names[1:], strict=True)
    )
    return first + rows + f"name: *{names[-1]}\n"
