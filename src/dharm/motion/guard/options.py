"""The guard's options: one frozen record, checked once when it is made.

`GuardOptions` holds every setting of `dharm.Guard`; `Guard(robot, **keywords)` builds one
from its keywords and `Guard.from_options(robot, options)` takes a ready one. Checks that
need no robot happen here, in `__post_init__`; joint names (`freeze`, `elbow`, `joints`)
are looked up on the robot by `resolve`, which also packs the numbers the compiled cycle
reads (`dharm.kernels.control.guard`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields

import numpy as np

from dharm.checks import check_pair
from dharm.errors import InputError
from dharm.motion.controllers.options import DAMPING, TASK_WEIGHTS, check_task_weights
from dharm.motion.guard.step_back import AUTO, STEP_BACK, elbow_index
from dharm.motion.path import check_positive
from dharm.singularity.measures import watched_pairs
from dharm.singularity.thresholds import Thresholds

__all__ = [
    "DAMPING_MIN",
    "GAIN_SCALE",
    "HYSTERESIS",
    "RECOVERIES",
    "STEP_BACK_AFTER",
    "GuardOptions",
    "Resolved",
]

#: Default smallest damping [m] (the normal state's).
DAMPING_MIN = 1e-3
#: Default hysteresis: (band below the P thresholds [-], factor above the σ thresholds [-]).
HYSTERESIS = (0.02, 1.2)
#: Default number of consecutive critical cycles before a step-back is recommended.
STEP_BACK_AFTER = 50
#: Default per-joint gain factor for frozen joints in critical.
GAIN_SCALE = 0.3
#: Recovery behaviours in critical.
RECOVERIES = ("freeze", "step_back")
#: Singular values at or below this fraction of σ_max count as zero in the cycle's solve.
RCOND = 1e-12


@dataclass(frozen=True, kw_only=True)
class GuardOptions:
    """Every setting of the real-time guard (see `dharm.motion.guard`), checked once.

    Args:
        thresholds: where the states begin (`dharm.singularity.Thresholds`).
        latency: the bus delay the configuration is predicted over [s], ≥ 0.
        freeze: joint names frozen in critical; None (default) freezes the later joint
            of the aligned watched pair, ``()`` freezes none.
        gain_scale: torque-loop gain factor for frozen joints, in (0, 1] [-].
        recovery: "freeze" (default) or "step_back" (step back at once on entering
            critical).
        step_back: (retreat along the tool's −x [m], elbow bend [rad]), both ≥ 0.
        step_back_after: critical cycles before a step-back is recommended, ≥ 0.
        elbow: the joint a step-back bends (default J4 on arms with 7 or more joints,
            else J3; None: no bend).
        hysteresis: (P band [-] in [0, 1), σ factor [-] ≥ 1): a state is left only
            once P is below its threshold minus the band and σ_min above the threshold
            times the factor.
        task_weights: (6,) weights [x y z rx ry rz] > 0 of the solve (position first).
        damping: the largest damping λ [m], reached at σ_min = 0.
        damping_min: the damping always applied [m].
        sigma_damping: σ_min where the scheduled damping starts [m/rad]; None: twice
            ``thresholds.sigma_warning``.
        joints: the pairs P watches (see `dharm.singularity.watched_groups`; None: the
            model's).
        on_cycle: a callable receiving every `GuardStep`, or None.

    Raises:
        InputError: naming the option, what was expected and what came.
    """

    thresholds: Thresholds = field(default_factory=Thresholds)
    latency: float = 0.0
    freeze: tuple[str, ...] | None = None
    gain_scale: float = GAIN_SCALE
    recovery: str = "freeze"
    step_back: tuple[float, float] = STEP_BACK
    step_back_after: int = STEP_BACK_AFTER
    elbow: object = AUTO
    hysteresis: tuple[float, float] = HYSTERESIS
    task_weights: tuple[float, ...] = TASK_WEIGHTS
    damping: float = DAMPING
    damping_min: float = DAMPING_MIN
    sigma_damping: float | None = None
    joints: object = None
    on_cycle: Callable | None = None

    def __post_init__(self):
        th = Thresholds() if self.thresholds is None else self.thresholds
        if not isinstance(th, Thresholds):
            raise InputError(f"thresholds: expected a Thresholds, got {type(th).__name__}")
        latency = self.latency
        if latency != 0:
            latency = check_positive(latency, name="latency", unit="s")
        gain_scale = check_positive(self.gain_scale, name="gain_scale", unit="-")
        if gain_scale > 1:
            raise InputError(f"gain_scale: expected a factor in (0, 1], got {gain_scale}")
        band, factor = check_pair(
            self.hysteresis, name="hysteresis", expected="two numbers (P band, σ factor)"
        )
        if not (0 <= band < 1 and factor >= 1):
            raise InputError(
                "hysteresis: expected a P band in [0, 1) and a σ factor ≥ 1, "
                f"got {self.hysteresis!r}"
            )
        dist, angle = check_pair(
            self.step_back,
            name="step_back",
            expected="two numbers (distance [m], elbow angle [rad])",
        )
        if dist < 0 or angle < 0:
            raise InputError(
                f"step_back: expected a distance and an angle ≥ 0, got {self.step_back!r}"
            )
        after = self.step_back_after
        if isinstance(after, bool) or not isinstance(after, (int, np.integer)):
            raise InputError(f"step_back_after: expected a number of cycles, got {after!r}")
        if after < 0:
            raise InputError(f"step_back_after: expected ≥ 0 cycles, got {after}")
        if not (isinstance(self.recovery, str) and self.recovery in RECOVERIES):
            raise InputError(f"recovery: expected one of {list(RECOVERIES)}, got {self.recovery!r}")
        if self.on_cycle is not None and not callable(self.on_cycle):
            raise InputError(f"on_cycle: expected a callable or None, got {self.on_cycle!r}")
        freeze = self.freeze
        if freeze is not None:
            if isinstance(freeze, str) or not hasattr(freeze, "__iter__"):
                raise InputError(f"freeze: expected a list of joint names, got {freeze!r}")
            freeze = tuple(freeze)
        weights = tuple(check_task_weights(self.task_weights).tolist())
        damping = check_positive(self.damping, name="damping", unit="m")
        damping_min = check_positive(self.damping_min, name="damping_min", unit="m")
        sigma_damping = (
            2.0 * th.sigma_warning
            if self.sigma_damping is None
            else check_positive(self.sigma_damping, name="sigma_damping", unit="m/rad")
        )
        checked = {
            "thresholds": th,
            "latency": float(latency),
            "freeze": freeze,
            "gain_scale": gain_scale,
            "step_back": (dist, angle),
            "step_back_after": int(after),
            "hysteresis": (band, factor),
            "task_weights": weights,
            "damping": damping,
            "damping_min": damping_min,
            "sigma_damping": sigma_damping,
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Return the option names, in order (the keywords of `dharm.Guard`)."""
        return tuple(f.name for f in fields(cls))

    def resolve(self, robot) -> Resolved:
        """Return the options looked up on `robot`: joint indices and the kernel's numbers.

        Raises InputError naming an unknown joint (`freeze`, `elbow`, `joints`).
        """
        from dharm.kernels.control.options import guard_options

        freeze = np.zeros(robot.n, dtype=np.bool_)
        for name in self.freeze or ():
            freeze[robot.joint_index(name)] = True
        band, factor = self.hysteresis
        record = guard_options(
            latency=self.latency,
            damping_min=self.damping_min,
            damping=self.damping,
            sigma_damping=self.sigma_damping,
            rcond=RCOND,
            p_band=band,
            s_factor=factor,
            freeze_pair=self.freeze is None,
            sw=np.sqrt(np.array(self.task_weights)),
            th=self.thresholds.as_array(),
        )
        return Resolved(
            pairs=watched_pairs(robot, self.joints),
            freeze=freeze,
            elbow=elbow_index(robot, self.elbow),
            record=record,
        )


@dataclass(frozen=True)
class Resolved:
    """`GuardOptions` looked up on one robot: what the cycle reads.

    pairs (m, 2) int64 watched joint pairs; freeze (n,) bool joints frozen in critical
    (when `GuardOptions.freeze` names them); elbow: 0-based index bent by a step-back or
    None; record: the compiled cycle's options, a one-element `GUARD_OPTIONS` array
    (`dharm.kernels.control.options`: the damping, hysteresis, task weights and the
    thresholds record of `Thresholds.as_array`).
    """

    pairs: np.ndarray
    freeze: np.ndarray
    elbow: int | None
    record: np.ndarray
