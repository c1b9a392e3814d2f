"""`TrackOptions`: every tracking option in one frozen dataclass, validated in one place.

Defaults that depend on the path (the feedback gain, the P-penalty's horizon, the
overrun) are None here and resolved against the path by `TrackOptions.record` and
`TrackOptions.overrun_for`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from dharm.errors import InputError, ShapeError
from dharm.kernels.defaults import P_ON, SPEED_SHARE
from dharm.motion.path import Path, check_positive
from dharm.se3 import as_real_array, check_finite

__all__ = [
    "DAMPING",
    "GAIN_PER_CYCLE",
    "NULLSPACE",
    "NULLSPACE_GAIN",
    "OVERRUN_FRACTION",
    "P_HORIZON_CYCLES",
    "RCOND",
    "SIGMA_DAMPING",
    "TASK_WEIGHTS",
    "TOL_POS",
    "TOL_ROT",
    "TrackOptions",
    "check_task_weights",
]

#: Self-motion objectives of the guarded controller on redundant arms: name -> weights
#: (α on the alignment of the watched pairs, β on the manipulability); see
#: `dharm.kernels.nullspace`.
NULLSPACE = {None: (0.0, 0.0), "parallel": (1.0, 0.0), "manipulability": (0.0, 1.0)}
#: Default feedback gain, as a fraction of the servo rate: K = 0.1 / dt (100 s⁻¹ at
#: 1 kHz). An error decays by 10 % per cycle (time constant 10 cycles): fast enough that
#: the feed-forward's residue stays at micrometres, slow enough to stay well inside the
#: discrete loop's stability limit K·dt < 2 when damping or scaling weakens the response.
GAIN_PER_CYCLE = 0.1
#: Default damping [m]: fixed λ of "dls", the largest λ of "guarded".
DAMPING = 0.05
#: Default σ_min below which the guarded controller starts to damp [mixed m/rad, rad/rad]:
#: twice `Thresholds().sigma_warning`, so the damping is already in when the warning is.
SIGMA_DAMPING = 0.04
#: Default task weights [x y z rx ry rz] of the guarded controller: position first. A
#: rotation weight of 0.1 counts 1 rad of orientation error like about 0.32 m of position
#: error, so near a singularity the guarded controller gives up orientation before position.
TASK_WEIGHTS = (1.0, 1.0, 1.0, 0.1, 0.1, 0.1)
#: Default null-space gain [rad/s per unit of slope]: the self-motion moves at
#: gain·|∇f| until it reaches its share of the speed limits (`nullspace.SPEED_SHARE`).
NULLSPACE_GAIN = 10.0
#: Default horizon of the P-penalty, in servo cycles: P is penalised where q̇ would take
#: it this far ahead.
P_HORIZON_CYCLES = 1
#: Default overrun, as a fraction of the path's duration.
OVERRUN_FRACTION = 0.5
#: Default completion tolerances [m], [rad].
TOL_POS = 1e-4
TOL_ROT = 1e-3
#: Singular values at or below RCOND·σ_max count as zero (the pseudo-inverse's cut-off).
RCOND = 1e-12


def check_task_weights(value) -> np.ndarray:
    """Return task weights (6,) [x y z rx ry rz] > 0 as float64, scaled so the largest is 1."""
    w = as_real_array(value, name="task_weights")
    if w.shape != (6,):
        raise ShapeError(f"task_weights: expected 6 weights [x y z rx ry rz], got shape {w.shape}")
    check_finite(w, name="task_weights")
    if (w <= 0).any():
        i = int(np.argmax(w <= 0))
        raise InputError(f"task_weights[{i}]: expected a positive weight, got {w[i]}")
    return w / w.max()


def _is_number(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)


@dataclass(frozen=True)
class TrackOptions:
    """Options of `dharm.track`, checked when made (InputError naming the option).

    Args:
        gain: error feedback K [1/s]; None: 0.1/dt (100 s⁻¹ at 1 kHz).
        damping: λ [m]: fixed for "dls", the largest for "guarded".
        sigma_damping: σ_min where the guarded damping starts [m/rad].
        task_weights: (6,) [x y z rx ry rz] > 0 of the guarded controller (stored
            scaled so the largest is 1), e.g. (1, 1, 10, 0.1, 0.1, 0.1) to keep an
            insertion along z.
        nullspace: self-motion objective of "guarded" on redundant arms: "parallel"
            (keep the watched pairs apart), "manipulability" or None.
        nullspace_gain: self-motion gain [rad²/s].
        nullspace_from: the P where the alignment objective switches on [-], in [0, 1).
        p_penalty: λ_P [m²/s²] of the P-penalty λ_P·(P(q + τ q̇) − p_on)₊² (0: off).
        p_horizon: τ [s]; None: one servo period.
        overrun: how long tracking may continue after the path's end [s]; None: half
            the path's duration; 0: none.
        tol_pos: when the last pose counts as reached [m].
        tol_rot: when the last pose counts as reached [rad].
        joints: the pairs the parallel index watches (None: the model's).
    """

    gain: float | None = None
    damping: float = DAMPING
    sigma_damping: float = SIGMA_DAMPING
    task_weights: tuple = TASK_WEIGHTS
    nullspace: str | None = "parallel"
    nullspace_gain: float = NULLSPACE_GAIN
    nullspace_from: float = P_ON
    p_penalty: float = 0.0
    p_horizon: float | None = None
    overrun: float | None = None
    tol_pos: float = TOL_POS
    tol_rot: float = TOL_ROT
    joints: object = None

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        if self.gain is not None:
            put("gain", check_positive(self.gain, name="gain", unit="1/s"))
        put("damping", check_positive(self.damping, name="damping", unit="m"))
        put(
            "sigma_damping",
            check_positive(self.sigma_damping, name="sigma_damping", unit="m/rad"),
        )
        put("task_weights", tuple(float(w) for w in check_task_weights(self.task_weights)))
        kind = self.nullspace
        if not (kind is None or (isinstance(kind, str) and kind in NULLSPACE)):
            raise InputError(
                f"nullspace: expected 'parallel', 'manipulability' or None, got {kind!r}"
            )
        put(
            "nullspace_gain",
            check_positive(self.nullspace_gain, name="nullspace_gain", unit="rad/s"),
        )
        p_on = self.nullspace_from
        if not (_is_number(p_on) and 0.0 <= p_on < 1.0):
            raise InputError(f"nullspace_from: expected a parallel index in [0, 1), got {p_on!r}")
        put("nullspace_from", float(p_on))
        penalty = self.p_penalty
        if not (_is_number(penalty) and 0.0 <= penalty < math.inf):
            raise InputError(f"p_penalty: expected a weight ≥ 0 [m²/s²], got {penalty!r}")
        put("p_penalty", float(penalty))
        if self.p_horizon is not None:
            put("p_horizon", check_positive(self.p_horizon, name="p_horizon", unit="s"))
        overrun = self.overrun
        if overrun is not None:
            zero = overrun == 0 and not isinstance(overrun, bool)
            put("overrun", 0.0 if zero else check_positive(overrun, name="overrun", unit="s"))
        put("tol_pos", check_positive(self.tol_pos, name="tol_pos", unit="m"))
        put("tol_rot", check_positive(self.tol_rot, name="tol_rot", unit="rad"))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Return the option names, in order."""
        return tuple(f.name for f in fields(cls))

    def overrun_for(self, path: Path) -> float:
        """Return the overrun [s] on `path` (the default: half its duration)."""
        return OVERRUN_FRACTION * path.duration if self.overrun is None else self.overrun

    def record(self, path: Path) -> np.void:
        """Return the tracking kernels' options record (`TRACK_OPTIONS`) for `path`."""
        from dharm.kernels.control.options import track_options

        dt = path.dt
        alpha, beta = NULLSPACE[self.nullspace]
        return track_options(
            gain=GAIN_PER_CYCLE / dt if self.gain is None else self.gain,
            damping=self.damping,
            sigma_damping=self.sigma_damping,
            rcond=RCOND,
            tol_pos=self.tol_pos,
            tol_rot=self.tol_rot,
            null_gain=self.nullspace_gain,
            null_alpha=alpha,
            null_beta=beta,
            p_on=self.nullspace_from,
            null_share=SPEED_SHARE,
            p_penalty=self.p_penalty,
            p_horizon=P_HORIZON_CYCLES * dt if self.p_horizon is None else self.p_horizon,
        )
