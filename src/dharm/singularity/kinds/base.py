"""What every kind of singular family shares: the scene it reads and the reading it gives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from dharm.singularity.angles import degrees_text


@dataclass(frozen=True)
class Scene:
    """The geometry of one singular configuration, computed once for every kind.

    q (n,) [rad, m]; cause: 0-based indices of the joints whose values make the arm
    singular (empty when no such condition was found); aligned: 0-based index pairs of
    axes lined up at q that are not parallel by construction; Z, O (n, 3): each joint's
    axis and a point on it, in the base frame [m]; wrist: the wrist centre (the point
    nearest the last two axes) [m] or None; reach [m].
    """

    robot: object
    q: np.ndarray
    cause: tuple[int, ...]
    aligned: tuple[tuple[int, int], ...]
    Z: np.ndarray
    O: np.ndarray
    wrist: np.ndarray | None
    reach: float

    def value(self, i: int) -> str:
        """Joint i's value at q in words ("J5 = 0°", "J3 = 0.2 m")."""
        r = self.robot
        if r.joint_types[i] == "revolute":
            lo, hi = r.qlim[i]
            return f"{r.joint_names[i]} = {degrees_text(self.q[i], lo, hi)}"
        return f"{r.joint_names[i]} = {round(self.q[i], 7) + 0.0:.4g} m"

    def pair(self, i: int, j: int) -> str:
        """An axis pair in words ("J4 ∥ J6")."""
        return f"{self.robot.joint_names[i]} ∥ {self.robot.joint_names[j]}"

    @property
    def wrist_from(self) -> int:
        """Index of the first wrist joint: the last three of 6 or more, the last two of fewer."""
        n = self.robot.n
        return n - 3 if n >= 6 else max(n - 2, 1)

    def between(self, i: int, j: int) -> tuple[int, ...]:
        """The revolute joints strictly between i and j (those that line the two up)."""
        return tuple(k for k in range(i + 1, j) if self.robot.joint_types[k] == "revolute")


@dataclass(frozen=True)
class Reading:
    """What one kind says about a family: its label, the words, the joints it explains."""

    kind: str
    text: str
    explains: tuple[int, ...]


class Kind(Protocol):
    """One kind of singularity: explain part of a family's cause, or say nothing."""

    name: str

    def read(self, scene: Scene, left: tuple[int, ...]) -> Reading | None:
        """Return a Reading when this kind explains some of the joints `left`, else None."""
        ...


__all__ = ["Kind", "Reading", "Scene"]
