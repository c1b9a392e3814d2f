"""The IK method family: one small base class, one file per kind, one table (`methods`).

A method is prepared once for one robot and one `IKOptions` (what can be computed ahead
is computed in `__init__`) and then solves targets that the front end (`dharm.ik.front`)
has already checked: one target, or a flat stack. Adding a kind is adding one file with
a subclass and one line in `dharm.ik.methods.METHODS`.
"""

from __future__ import annotations

import weakref
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from dharm.ik.options import IKOptions
from dharm.ik.result import IKResult

# Layout of a stats row (the kernels' own, `dharm.kernels.ik`; repeated here so that
# the front end need not import numba).
S_ITERATIONS, S_RESTARTS, S_STATUS, S_POS, S_ROT, S_MPOS, S_MROT, S_INSIDE = range(8)
N_STATS = 8


@dataclass
class Batch:
    """A method's answers for a flat stack of N targets (merged and shaped by the front end).

    `q` (N, n), `stats` (N, 8) in the layout above, `success` (N,) verified,
    `reason` (N,) object: empty on success.
    """

    q: np.ndarray
    stats: np.ndarray
    success: np.ndarray
    reason: np.ndarray


class IKMethod(ABC):
    """One kind of IK solver prepared for one robot and one set of options."""

    #: The `method=` value that selects this kind.
    name: ClassVar[str]

    def __init__(self, robot, options: IKOptions):
        # Weak: a method cached for `robot.ik` calls must not keep its robot alive.
        self._robot = weakref.ref(robot)
        self.options = options

    @property
    def robot(self):
        """The robot this method was prepared for."""
        return self._robot()

    @classmethod
    def unsuitable(cls, robot, options: IKOptions) -> str:
        """Return why this kind cannot serve (robot, options), in words; "" when it can."""
        return ""

    @abstractmethod
    def solve_one(self, T: np.ndarray, q0: np.ndarray) -> IKResult | None:
        """Solve one target T (4, 4) [m] from q0 (n,) [rad, m], both float64, contiguous.

        The one entry that may see unchecked values (the front end's fast path): it
        returns None when T is not a finite homogeneous transform or q0 not finite,
        and the front end's checks explain.
        """

    @abstractmethod
    def solve_batch(self, T: np.ndarray, Q0: np.ndarray) -> Batch:
        """Solve checked targets T (N, 4, 4) from Q0 (N, n)."""

    def result(self, q, stats: list, success: bool, reason: str = "") -> IKResult:
        """Return the IKResult of one target from its q and stats row (Python floats)."""
        return IKResult.make(
            q,
            success,
            int(stats[S_ITERATIONS]),
            int(stats[S_RESTARTS]),
            stats[S_POS],
            stats[S_ROT],
            reason,
            self.name,
        )
