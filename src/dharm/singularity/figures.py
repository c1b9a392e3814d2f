"""How close a configuration is to a singularity: σ_min, condition, manipulability, P.

All four figures come from the world-frame Jacobian (linear rows [m/rad], angular rows
[rad/rad]) and the joint axes in the base frame, computed in compiled code
(`dharm.kernels.measures`). Thresholds turn them into a state per configuration:
0 normal, 1 warning, 2 critical.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from types import ModuleType

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.kernels import PARALLEL_FROM
from dharm.se3 import check_finite

__all__ = [
    "CRITICAL",
    "NORMAL",
    "WARNING",
    "Measures",
    "Thresholds",
    "measures",
    "parallel_index",
    "state",
    "watched_groups",
    "watched_pairs",
]


#: State codes returned by `state`.
NORMAL, WARNING, CRITICAL = 0, 1, 2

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

    def state(self, thresholds: Thresholds | None = None):
        """Return `state(self, thresholds)`: 0 normal, 1 warning, 2 critical."""
        return state(self, thresholds)


@dataclass(frozen=True)
class Thresholds:
    """Where a configuration turns from normal to warning (1) and critical (2).

    p_warning, p_critical: on the parallel index P [-]; the defaults 0.95 and 0.99 are
        watched axes within about 18° and 8° of parallel.
    sigma_warning, sigma_critical: on σ_min [mixed m/rad and rad/rad]. σ_min is the
        smallest Cartesian speed (m/s and rad/s combined) that 1 rad/s of joint speed can
        produce, so a Cartesian command of v in the worst direction needs v/σ_min of joint
        speed. The defaults 0.02 and 0.005 make 0.1 m/s (or 0.1 rad/s) cost 5 and 20
        rad/s, above any arm's joint speed limits; on a UR5 they are the wrist J5 about
        10° and 2.5° from 0. σ_min scales with the arm's size (its linear rows are in
        metres), so an arm much smaller or larger than about 1 m reach wants its own.
    condition_warning, condition_critical: optional limits on σ_max/σ_min [-]; None
        (the default) leaves the condition number out of the state.

    A figure at a threshold counts as past it (P ≥ p_*, σ_min ≤ sigma_*, condition ≥ *).
    """

    p_warning: float = 0.95
    p_critical: float = 0.99
    sigma_warning: float = 0.02
    sigma_critical: float = 0.005
    condition_warning: float | None = None
    condition_critical: float | None = None

    def __post_init__(self):
        for name in ("p_warning", "p_critical", "sigma_warning", "sigma_critical"):
            value = getattr(self, name)
            if not _is_real(value) or not math.isfinite(value) or value < 0:
                raise InputError(f"thresholds.{name}: expected a finite number ≥ 0, got {value!r}")
            object.__setattr__(self, name, float(value))
        for name in ("condition_warning", "condition_critical"):
            value = getattr(self, name)
            if value is None:
                continue
            if not _is_real(value) or not value >= 1:
                raise InputError(f"thresholds.{name}: expected None or a number ≥ 1, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not self.p_warning <= self.p_critical <= 1.0:
            raise InputError(
                "thresholds: expected p_warning ≤ p_critical ≤ 1, "
                f"got p_warning={self.p_warning}, p_critical={self.p_critical}"
            )
        if not self.sigma_critical <= self.sigma_warning:
            raise InputError(
                "thresholds: expected sigma_critical ≤ sigma_warning, "
                f"got sigma_critical={self.sigma_critical}, sigma_warning={self.sigma_warning}"
            )
        cw, cc = self.condition_warning, self.condition_critical
        if cw is not None and cc is not None and not cw <= cc:
            raise InputError(
                "thresholds: expected condition_warning ≤ condition_critical, "
                f"got condition_warning={cw}, condition_critical={cc}"
            )

    def to_dict(self) -> dict:
        """Return the thresholds as a plain dict (for JSON)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Thresholds:
        """Return thresholds from `to_dict` output; unknown keys raise InputError."""
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise InputError(
                f"thresholds: expected keys from {sorted(cls.__dataclass_fields__)}, "
                f"got {sorted(unknown)}"
            )
        return cls(**data)


def _is_real(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def watched_groups(robot, joints=None) -> tuple[tuple[str, ...], ...]:
    """Return the groups of joint names whose axes the parallel index watches.

    `joints` is None (the model's `robot.watched`), one group of names such as
    ``["J4", "J6"]``, or a list of groups such as ``[["J1", "J3"], ["J5", "J7"]]``; a
    group is a pair or more (every two of its axes are compared). Raises InputError
    naming an unknown joint and the valid names, and for an empty list (it would watch
    nothing, and P would read 0 whatever the arm does).
    """
    if joints is None:
        return tuple(tuple(g) for g in robot.watched)
    expected = "a list of joint names such as ['J4', 'J6'] or a list of such lists"
    if isinstance(joints, str) or not isinstance(joints, (Sequence, np.ndarray)):
        raise InputError(f"joints: expected {expected}, got {joints!r}")
    items = list(joints)
    if not items:
        raise InputError(
            f"joints: expected at least one group of ≥ 2 joint names such as "
            f"{list(robot.joint_names[:2])}, got an empty list (P of no axes would be 0)"
        )
    if all(isinstance(j, str) for j in items):
        groups = [items]
    elif all(not isinstance(g, str) and isinstance(g, (Sequence, np.ndarray)) for g in items):
        groups = [list(g) for g in items]
    else:
        raise InputError(f"joints: expected {expected}, got {joints!r}")
    out = []
    for group in groups:
        for j in group:
            if not isinstance(j, str) or j not in robot.joint_names:
                raise InputError(
                    f"joints: expected names from {list(robot.joint_names)} of {robot.name}, "
                    f"got {j!r}"
                )
        if len(group) < 2 or len(set(group)) != len(group):
            raise InputError(f"joints: expected a group of ≥ 2 distinct joint names, got {group}")
        out.append(tuple(group))
    return tuple(out)


_default_pairs: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def watched_pairs(robot, joints=None) -> np.ndarray:
    """Return the watched joint pairs as 0-based indices (m, 2) int64 (see `watched_groups`)."""
    # The model's own pairs are looked up once per robot (robots are immutable): a
    # control loop calling measures at 1 kHz should not re-parse names every cycle.
    if joints is not None:
        return _pairs(robot, watched_groups(robot, joints))
    pairs = _default_pairs.get(robot)
    if pairs is None:
        pairs = _pairs(robot, watched_groups(robot, None))
        _default_pairs[robot] = pairs
    return pairs


def _pairs(robot, groups) -> np.ndarray:
    # Every two joints of every group, as 0-based indices (m, 2).
    idx = [
        (robot.joint_names.index(g[a]), robot.joint_names.index(g[b]))
        for g in groups
        for a in range(len(g))
        for b in range(a + 1, len(g))
    ]
    return np.array(idx, dtype=np.int64).reshape(-1, 2)


def measures(robot, q, *, joints=None) -> Measures:
    """Return σ_min, σ_max, condition, manipulability and P for q (n,) or (..., n).

    q in [rad] for revolute and [m] for prismatic joints. `joints` picks the axes P
    watches (see `watched_groups`; default the model's). Raises ShapeError for a q of
    the wrong shape and InputError for a NaN or infinite entry.

    Returns: a `Measures` of floats for q (n,), of arrays (...) for q (..., n).
    """
    pairs = watched_pairs(robot, joints)
    a = robot.check_q(q)
    k = _k()
    if a.ndim == 1:
        out, ok = k.measures(robot.F, robot.joint_codes, a, pairs)
        if not ok:
            check_finite(a, name="q")
        return Measures(*out.tolist())
    check_finite(a, name="q")
    flat = np.ascontiguousarray(a.reshape(-1, robot.n))
    kernel = k.measures_batch if len(flat) >= PARALLEL_FROM else k.measures_batch_serial
    out = kernel(robot.F, robot.joint_codes, flat, pairs).reshape((5,) + a.shape[:-1])
    return Measures(*out)


def parallel_index(robot, q, joints=None):
    """Return P, the largest |cos| between two watched joint axes in the world frame [-].

    q (n,) or (..., n) [rad, m]. `joints` as in `watched_groups`: None for the model's
    pairs (``robot.watched``), ``["J4", "J6"]`` for one group, ``[["J1", "J3"], ["J5",
    "J7"]]`` for several. P is 0 when nothing is watched (an arm none of whose axis pairs
    can line up at a cost; `watched_axes(robot).note` says so).

    Returns: a float for q (n,), an array (...) for q (..., n).
    """
    pairs = watched_pairs(robot, joints)
    a = robot.check_q(q)
    k = _k()
    if a.ndim == 1:
        value, ok = k.parallel_index(robot.F, robot.joint_codes, a, pairs)
        if not ok:
            check_finite(a, name="q")
        return float(value)
    check_finite(a, name="q")
    flat = np.ascontiguousarray(a.reshape(-1, robot.n))
    kernel = k.parallel_index_batch if len(flat) >= PARALLEL_FROM else k.parallel_index_batch_serial
    return kernel(robot.F, robot.joint_codes, flat, pairs).reshape(a.shape[:-1])


def state(m, thresholds: Thresholds | None = None):
    """Return 0 (normal), 1 (warning) or 2 (critical) per configuration.

    `m` is a `Measures` (or anything with sigma_min, condition and parallel_index, such
    as a `SingularityMap`); `thresholds` defaults to `Thresholds()`. A configuration is
    critical when any figure is past its critical threshold, else warning when any is
    past its warning threshold.

    Returns: an int for one configuration, an int8 array (...) for a stack.
    """
    th = Thresholds() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise InputError(f"thresholds: expected a Thresholds, got {type(th).__name__}")
    P = np.asarray(m.parallel_index)
    smin = np.asarray(m.sigma_min)
    cond = np.asarray(m.condition)
    critical = (P >= th.p_critical) | (smin <= th.sigma_critical)
    warning = (P >= th.p_warning) | (smin <= th.sigma_warning)
    if th.condition_critical is not None:
        critical |= cond >= th.condition_critical
    if th.condition_warning is not None:
        warning |= cond >= th.condition_warning
    out = np.where(critical, CRITICAL, np.where(warning, WARNING, NORMAL)).astype(np.int8)
    return int(out) if out.ndim == 0 else out
