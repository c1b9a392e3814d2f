"""Thresholds and states: where a configuration turns from normal to warning and critical.

`Thresholds` holds the limits on the parallel index P, on σ_min and (optionally) on the
condition number; `State` is the one set of states every part of dharm reports (screen,
track, the guard, the check); `state` classifies figures with the rule. The compiled
twin of the rule (with the guard's hysteresis) is `dharm.kernels.measures.classify`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import IntEnum

import numpy as np

from dharm.errors import InputError
from dharm.kernels.defaults import P_CRITICAL, P_WARNING, SIGMA_CRITICAL, SIGMA_WARNING

__all__ = [
    "CRITICAL",
    "NORMAL",
    "STATE_NAMES",
    "UNREACHABLE",
    "WARNING",
    "State",
    "Thresholds",
    "state",
]


class State(IntEnum):
    """A configuration's state: NORMAL 0, WARNING 1, CRITICAL 2, UNREACHABLE 3.

    An int (so arrays of states, such as `ScreenReport.states`, hold these codes and
    compare with ``>=``) that also equals its label: ``State.CRITICAL == "critical"``
    and ``str(State.CRITICAL) == "critical"`` (the guard's states used to be strings).
    UNREACHABLE marks a sample the IK could not reach (screening only; beyond critical).
    """

    NORMAL = 0
    WARNING = 1
    CRITICAL = 2
    UNREACHABLE = 3

    @property
    def label(self) -> str:
        """The state's name in words: "normal", "warning", "critical" or "unreachable"."""
        return self.name.lower()

    @classmethod
    def of(cls, value) -> State:
        """Return the State for a State, a code (0-3) or a label ("critical")."""
        if isinstance(value, str):
            for s in cls:
                if s.label == value:
                    return s
        elif isinstance(value, (int, np.integer)) and not isinstance(value, bool):
            if 0 <= int(value) < len(cls):
                return cls(int(value))
        raise InputError(
            f"state: expected one of {[s.label for s in cls]} or a code 0-{len(cls) - 1}, "
            f"got {value!r}"
        )

    def __str__(self) -> str:
        return self.label

    def __format__(self, spec: str) -> str:
        return format(self.label, spec)

    def __eq__(self, other):
        if isinstance(other, str):
            return self.label == other
        return int.__eq__(self, other)

    def __ne__(self, other):
        if isinstance(other, str):
            return self.label != other
        return int.__ne__(self, other)

    __hash__ = int.__hash__


#: The states as module constants (ints, so ``states >= WARNING`` works on arrays).
NORMAL, WARNING, CRITICAL, UNREACHABLE = State
#: The state labels, indexed by code.
STATE_NAMES = tuple(s.label for s in State)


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

    p_warning: float = P_WARNING
    p_critical: float = P_CRITICAL
    sigma_warning: float = SIGMA_WARNING
    sigma_critical: float = SIGMA_CRITICAL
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

    def as_array(self) -> np.ndarray:
        """Return the thresholds as the compiled state rule's record (6,) float64.

        Order as `dharm.kernels.measures.TH_*`: p_warning, p_critical, sigma_warning,
        sigma_critical, condition_warning, condition_critical (0 for None: not used).
        """
        return np.array(
            [
                self.p_warning,
                self.p_critical,
                self.sigma_warning,
                self.sigma_critical,
                self.condition_warning or 0.0,
                self.condition_critical or 0.0,
            ]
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


def state(m, thresholds: Thresholds | None = None):
    """Return the `State` per configuration: NORMAL (0), WARNING (1) or CRITICAL (2).

    `m` is a `Measures` (or anything with sigma_min, condition and parallel_index, such
    as a `SingularityMap`); `thresholds` defaults to `Thresholds()`. A configuration is
    critical when any figure is past its critical threshold, else warning when any is
    past its warning threshold: the one compiled rule (`dharm.kernels.measures.classify`)
    the guard applies too, there with hysteresis.

    Returns: a `State` for one configuration, an int8 array (...) of its codes for a stack.
    """
    th = Thresholds() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise InputError(f"thresholds: expected a Thresholds, got {type(th).__name__}")
    from dharm.kernels.measures import classify_batch

    P = np.asarray(m.parallel_index, dtype=np.float64)
    smin = np.asarray(m.sigma_min, dtype=np.float64)
    cond = np.asarray(m.condition, dtype=np.float64)
    shape = np.broadcast_shapes(P.shape, smin.shape, cond.shape)
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1) for a in (P, smin, cond)]
    out = classify_batch(*flat, th.as_array()).reshape(shape)
    return State(int(out)) if out.ndim == 0 else out
