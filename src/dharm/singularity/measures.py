"""How close a configuration is to a singularity: σ_min, condition, manipulability, P.

All four figures come from the world-frame Jacobian (linear rows [m/rad], angular rows
[rad/rad]) and the joint axes in the base frame, computed in compiled code
(`dharm.kernels.measures`). `dharm.singularity.thresholds` turns them into a
`State` per configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np

from dharm._repr import short_repr
from dharm.kernels import PARALLEL_FROM
from dharm.robot.watch import watched_groups, watched_pairs
from dharm.se3 import check_finite
from dharm.singularity.thresholds import State, Thresholds

__all__ = [
    "Measures",
    "measures",
    "parallel_index",
    "watched_groups",
    "watched_pairs",
]


_kernels: ModuleType | None = None


def _k() -> ModuleType:
    # numba loads on the first measure, not at ``import dharm``.
    global _kernels
    if _kernels is None:
        from dharm.kernels import measures as kernels

        _kernels = kernels
    return _kernels


@dataclass(frozen=True)
class Measures:
    """Singularity figures of one configuration (floats) or a stack (arrays of shape (...)).

    sigma_min, sigma_max: smallest and largest singular value of the 6×n world Jacobian
        (of its min(6, n) singular values) [mixed: m/rad on the linear rows, rad/rad on
        the angular ones]. σ_min = 0 at a singularity.
    condition: σ_max / σ_min [-]; +inf when σ_min ≤ 1e-12 · σ_max (never NaN).
    manipulability: Yoshikawa's √det(J Jᵀ) for n ≥ 6, √det(Jᵀ J) for n < 6 (where
        det(J Jᵀ) is always 0); both are the product of the singular values [mixed].
    parallel_index: P, the largest |cos| of the angle between two watched joint axes in
        the world frame [-], in [0, 1]; 1 when two watched axes are parallel, 0 when the
        model watches no axes (`robot.watched` empty: no pair of its axes can line up
        at a cost, see `dharm.singularity.watched_axes`).
    """

    __repr__ = short_repr

    sigma_min: np.ndarray | float
    sigma_max: np.ndarray | float
    condition: np.ndarray | float
    manipulability: np.ndarray | float
    parallel_index: np.ndarray | float

    @property
    def shape(self) -> tuple[int, ...]:
        """Leading shape: () for one configuration, (...) for a stack."""
        return np.shape(self.sigma_min)

    def state(self, thresholds: Thresholds | None = None) -> State | np.ndarray:
        """Return `dharm.singularity.thresholds.state(self, thresholds)` (a `State` or codes)."""
        from dharm.singularity.thresholds import state

        return state(self, thresholds)


def _evaluate(robot, q, joints, kernel: str):
    # Run kernel `kernel` (single form) or its batch twins on q (n,) or (..., n): one
    # checking path for every figure. Returns (single?, output, leading shape).
    pairs = watched_pairs(robot, joints)
    a = robot.check_q(q)
    k = _k()
    if a.ndim == 1:
        out, ok = getattr(k, kernel)(robot.F, robot.joint_codes, a, pairs)
        if not ok:
            check_finite(a, name="q")
        return True, out, ()
    check_finite(a, name="q")
    flat = np.ascontiguousarray(a.reshape(-1, robot.n))
    batch = f"{kernel}_batch" if len(flat) >= PARALLEL_FROM else f"{kernel}_batch_serial"
    return False, getattr(k, batch)(robot.F, robot.joint_codes, flat, pairs), a.shape[:-1]


def measures(robot, q, *, joints=None) -> Measures:
    """Return σ_min, σ_max, condition, manipulability and P for q (n,) or (..., n).

    q in [rad] for revolute and [m] for prismatic joints. `joints` picks the axes P
    watches (see `watched_groups`; default the model's). Raises ShapeError for a q of
    the wrong shape and InputError for a NaN or infinite entry.

    Returns: a `Measures` of floats for q (n,), of arrays (...) for q (..., n).
    """
    single, out, lead = _evaluate(robot, q, joints, "measures")
    return Measures(*out.tolist()) if single else Measures(*out.reshape((5,) + lead))


def parallel_index(robot, q, joints=None):
    """Return P, the largest |cos| between two watched joint axes in the world frame [-].

    q (n,) or (..., n) [rad, m]. `joints` as in `watched_groups`: None for the model's
    pairs (``robot.watched``), ``["J4", "J6"]`` for one group, ``[["J1", "J3"], ["J5",
    "J7"]]`` for several. P is 0 when nothing is watched (an arm none of whose axis pairs
    can line up at a cost; `watched_axes(robot).note` says so).

    Returns: a float for q (n,), an array (...) for q (..., n).
    """
    single, out, lead = _evaluate(robot, q, joints, "parallel_index")
    return float(out) if single else out.reshape(lead)
