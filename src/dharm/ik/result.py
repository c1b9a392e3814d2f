"""IKResult: what an IK solve found, checked against the target and the limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr

_new, _set = object.__new__, object.__setattr__


@dataclass(frozen=True)
class IKResult:
    """The outcome of `robot.ik`; for a batch of targets every field is an array.

    `success` is True only when FK of `q` meets both tolerances (on the axes the mask
    keeps) and `q` lies inside the joint limits — verified after the solve.
    `pos_error` [m] and `rot_error` [rad] are the full 6-D residual of `q`.
    `reason` is empty on success, otherwise what went wrong, in words.
    `solver` names the method that answered: "analytic" (the closed form) or
    "numerical" (an array of them for a stack; "" where no solver ran).
    """

    __repr__ = short_repr

    q: np.ndarray
    success: bool | np.ndarray
    iterations: int | np.ndarray
    restarts: int | np.ndarray
    pos_error: float | np.ndarray
    rot_error: float | np.ndarray
    reason: str | np.ndarray
    solver: str | np.ndarray = ""

    @classmethod
    def make(cls, q, success, iterations, restarts, pos_error, rot_error, reason, solver):
        """Return an IKResult from values already checked (the hot path: no field checks)."""
        r = _new(cls)
        _set(
            r,
            "__dict__",
            {
                "q": q,
                "success": success,
                "iterations": iterations,
                "restarts": restarts,
                "pos_error": pos_error,
                "rot_error": rot_error,
                "reason": reason,
                "solver": solver,
            },
        )
        return r

    def __bool__(self) -> bool:
        return bool(np.all(self.success))

    @property
    def solve_rate(self) -> float:
        """Fraction of targets solved (1.0 or 0.0 for a single target)."""
        return float(np.mean(self.success))
