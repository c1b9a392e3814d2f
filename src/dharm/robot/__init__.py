"""The robot model: `Robot`, the immutable arm and the kinematics methods users call on it.

Its parts, one concept per module:

- `model`: the `Robot` class (the model's fields, its checks and kinematics methods).
- `joints`: joint kinds ("revolute", "prismatic"), their kernel codes, default speeds.
- `build`: checks of the numbers a model is built from (DH table, limits, poses, names)
  and the fields `Robot.from_dh` builds from them.
- `calls`: how a kinematics method reaches its kernel (a stack of configurations, the
  caller's `out=` array, the non-finite check).
- `links`: each link's transform, for checking a table by hand.
"""

from __future__ import annotations

from dharm.robot.build import DHTable
from dharm.robot.joints import DEFAULT_SPEED, PRISMATIC, REVOLUTE
from dharm.robot.model import Robot

__all__ = ["DEFAULT_SPEED", "PRISMATIC", "REVOLUTE", "DHTable", "Robot"]
