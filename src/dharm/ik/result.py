"""IKResult: what an IK solve found, checked against the target and the limits."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import cached_property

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


# ndarray attributes an `IKSolutions` still answers for its `q` (with a warning).
_ARRAY_NAMES = frozenset(name for name in dir(np.ndarray) if not name.startswith("_"))


def _array_use(what: str) -> None:
    warnings.warn(
        f"robot.ik_all returns an IKSolutions now; {what} on it is deprecated: use its `.q` "
        "(k, n) array",
        DeprecationWarning,
        stacklevel=3,
    )


@dataclass(frozen=True, eq=False)
class IKSolutions:
    """Every distinct verified solution of one target (`robot.ik_all`), nearest first.

    `q` (k, n) [rad, m]: the solutions, each inside the joint limits and verified by FK,
    sorted by (weighted) joint distance from `q_ref`, nearest first; `distance` (k,) that
    distance; `q_ref` (n,) the reference (the zero configuration when none was given);
    `solver`: "analytic" (the closed form) or "numerical" (a multi-start search);
    `target` (4, 4) the pose solved. `residuals` (k, 2) [m, rad] and the whole-turn
    grouping (`fold`, `distinct`, `copies`) are computed on first use.

    `len()` is the number of solutions. Array use of the object itself (`np.asarray`,
    indexing, iteration, `.shape`, …) still works, as `robot.ik_all` returned a bare
    array before, but is deprecated: use `.q`.
    """

    __repr__ = short_repr

    q: np.ndarray
    distance: np.ndarray
    q_ref: np.ndarray
    solver: str
    target: np.ndarray

    @property
    def count(self) -> int:
        """Number of solutions k."""
        return self.q.shape[0]

    def __len__(self) -> int:
        return self.q.shape[0]

    @cached_property
    def residuals(self) -> np.ndarray:
        """(k, 2): each solution's position error [m] and rotation error [rad] by FK."""
        from dharm.se3 import pose_error

        out = np.zeros((self.count, 2))
        if self.count:
            robot = self.__dict__["_robot"]
            T = np.broadcast_to(self.target, (self.count, 4, 4))
            out[:, 0], out[:, 1] = pose_error(robot.fk(self.q), T)
        out.flags.writeable = False
        return out

    @property
    def pos_error(self) -> np.ndarray:
        """(k,) position error [m] of each solution."""
        return self.residuals[:, 0]

    @property
    def rot_error(self) -> np.ndarray:
        """(k,) rotation error [rad] of each solution."""
        return self.residuals[:, 1]

    def fold(self, tol: float | None = None) -> tuple[np.ndarray, list[np.ndarray]]:
        """Group solutions that differ only by whole turns; see `dharm.ik.multi.fold_turns`.

        Returns ``(distinct, copies)``: one row per group, the copy nearest `q_ref`, groups
        nearest first; ``copies[i]`` (k_i, n) is group i, nearest first.
        """
        from dharm.ik.multi import DISTINCT, fold_turns

        return fold_turns(
            self.__dict__["_robot"], self.q, self.q_ref, DISTINCT if tol is None else tol
        )

    @cached_property
    def distinct(self) -> np.ndarray:
        """(m, n): one solution per group of whole-turn copies, nearest `q_ref` first."""
        return self._folded[0]

    @cached_property
    def copies(self) -> list[np.ndarray]:
        """Per group of `distinct`, its whole-turn copies (k_i, n), nearest first."""
        return self._folded[1]

    @cached_property
    def _folded(self):
        return self.fold()

    # The bare array `robot.ik_all` used to return: still served, with a warning.
    def __array__(self, dtype=None, copy=None):
        _array_use("np.asarray")
        q = self.q if dtype is None else self.q.astype(dtype)
        return q.copy() if copy else q

    def __getitem__(self, index):
        _array_use("indexing")
        return self.q[index]

    def __iter__(self):
        _array_use("iteration")
        return iter(self.q)

    def __getattr__(self, name):
        if name in _ARRAY_NAMES:
            _array_use(f"`.{name}`")
            return getattr(self.q, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


def solutions(robot, q, distance, q_ref, solver, target) -> IKSolutions:
    """Return the IKSolutions of checked values (q sorted nearest first), bound to `robot`."""
    # Copies: the lazy residuals and folding must not follow a caller who reuses T or q.
    r = IKSolutions(q, distance, np.array(q_ref), solver, np.array(target))
    r.__dict__["_robot"] = robot  # for the lazy residuals and folding; not a field
    return r
