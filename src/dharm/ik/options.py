"""IKOptions: every option of `robot.ik`, typed, frozen and checked in one place."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from dharm._repr import short_repr
from dharm.checks import check_count, shown
from dharm.errors import InputError

#: Iterations per descent before a restart is drawn.
MAX_ITERATIONS = 30
#: Random restarts after the first descent fails.
RESTARTS = 50
#: The values `method` takes: "auto" and the names in `dharm.ik.methods.METHODS`.
METHOD_NAMES = ("auto", "analytic", "numerical")


@dataclass(frozen=True)
class IKOptions:
    """Options of an IK solve, checked when made; equal options always take the same path.

    Args:
        tol_pos: position tolerance [m] of a success (> 0).
        tol_rot: rotation tolerance [rad] of a success (> 0).
        mask: 6 booleans [x y z rx ry rz] (base axes): the axes a success must meet
            (None: all six).
        weights: 6 non-negative weights [vx vy vz wx wy wz] of the residual in the
            descent (None: all 1). An axis with weight 0 is not solved for.
        joint_limits: a solution must lie inside the joint limits (and the search stays
            inside them).
        restarts: random restarts (inside the limits) after the first descent fails.
        seed: seed of the restarts' random stream (an integer ≥ 0).
        max_iterations: iterations per descent (≥ 1).
        time_budget: wall-clock budget [s] for the restarts of one call, or None.
        method: "auto" (the closed form where the arm has a 6-axis one and every axis is
            solved within the limits, the numerical solver for the rest and for the
            targets the closed form misses), "analytic" (the closed form only: an arm or
            options it cannot serve raise `NoClosedFormError`; a target it cannot reach
            inside the limits is a failure with its reason, never handed to another
            solver) or "numerical" (Levenberg–Marquardt with restarts).

    Raises:
        InputError: an option out of its range, naming it, what was expected and what came.
    """

    __repr__ = short_repr

    tol_pos: float = 1e-6
    tol_rot: float = 1e-6
    mask: tuple[bool, ...] | None = None
    weights: tuple[float, ...] | None = None
    joint_limits: bool = True
    restarts: int = RESTARTS
    seed: int = 0
    max_iterations: int = MAX_ITERATIONS
    time_budget: float | None = None
    method: str = "auto"

    def __post_init__(self):
        put = object.__setattr__  # frozen: the checked values replace the given ones
        for name in ("tol_pos", "tol_rot"):
            tol = getattr(self, name)
            if isinstance(tol, bool) or not (
                isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0
            ):
                raise InputError(f"{name}: expected a positive tolerance [m or rad], got {tol!r}")
            put(self, name, float(tol))
        w = np.ones(6)
        if self.weights is not None:
            try:
                w = np.array(self.weights, dtype=np.float64)
            except (TypeError, ValueError):
                w = None
            if w is None or w.shape != (6,) or not np.isfinite(w).all() or (w < 0).any():
                raise InputError(
                    "weights: expected 6 non-negative numbers for [vx vy vz wx wy wz], "
                    f"got {self.weights!r}"
                )
            put(self, "weights", tuple(float(x) for x in w))
        if self.mask is not None:
            m = np.asarray(self.mask)
            if m.shape != (6,) or not np.isin(m, (0, 1)).all():
                raise InputError(
                    f"mask: expected 6 booleans for [x y z rx ry rz], got {self.mask!r}"
                )
            put(self, "mask", tuple(bool(x) for x in m))
            w = w * m.astype(np.float64)
        if not (w > 0).any():
            raise InputError("mask/weights: nothing left to solve (every axis has weight 0)")
        w.flags.writeable = False
        put(self, "_axis_weights", w)
        put(self, "joint_limits", bool(self.joint_limits))
        put(self, "restarts", check_count(self.restarts, name="restarts", lo=0))
        put(self, "max_iterations", check_count(self.max_iterations, name="max_iterations", lo=1))
        put(self, "seed", check_count(self.seed, name="seed", lo=0))
        b = self.time_budget
        if b is not None:
            if isinstance(b, bool) or not isinstance(b, (int, float)) or not b > 0:
                raise InputError(f"time_budget: expected a positive number of seconds, got {b!r}")
            put(self, "time_budget", float(b))
        if not isinstance(self.method, str) or self.method not in METHOD_NAMES:
            raise InputError(
                f"method: expected one of {', '.join(map(repr, METHOD_NAMES))}, "
                f"got {shown(self.method)}"
            )
        # Hashed once: every `robot.ik` call looks its solver up by its options.
        put(self, "_hash", hash(tuple(getattr(self, f.name) for f in fields(self))))

    def __hash__(self) -> int:
        return self._hash

    @property
    def axis_weights(self) -> np.ndarray:
        """(6,) weights [vx vy vz wx wy wz] of the descent: `weights` times `mask` (read-only)."""
        return self._axis_weights

    @property
    def full_pose(self) -> bool:
        """True when every axis of the pose is solved (no weight or mask entry is 0)."""
        return bool((self._axis_weights > 0).all())

    def replace(self, **changes) -> IKOptions:
        """Return a copy with `changes` applied (checked like any IKOptions)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(values)
        if unknown:
            raise InputError(
                f"IKOptions: unknown options {sorted(unknown)}; expected some of {sorted(values)}"
            )
        values.update(changes)
        return IKOptions(**values)


#: The options of a call that changes none.
DEFAULT = IKOptions()
