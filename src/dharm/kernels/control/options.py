"""The control kernels' options and guard state as numba records, and the tracking row.

A record is a numpy structured dtype that the kernels read by field name (``o.gain``),
so adding an option is one field here and one keyword of its maker, never a slot
number:

- `TRACK_OPTIONS` (`track_options`): the tracking loops' options, one record per run.
  Units: gain [1/s]; damping λ [m] (mixed units of the Jacobian); sigma_damping [m/rad];
  rcond [-]; tol_pos [m]; tol_rot [rad]; null_gain [rad²/s]; null_alpha, null_beta, p_on,
  null_share [-]; p_penalty λ_P [m²/s²]; p_horizon τ [s].
- `GUARD_OPTIONS` (`guard_options`): the guard cycle's options. Units: latency [s];
  damping_min, damping λ [m]; sigma_damping [m/rad]; rcond [-]; p_band, s_factor [-]
  (the hysteresis); freeze_pair: in critical, freeze the later joint of the aligned
  watched pair (else the joints of the cycle's freeze mask); sw (6,): square roots of the
  task weights [-]; th (6,): the thresholds record of the state rule
  (`dharm.singularity.Thresholds.as_array`, layout `dharm.kernels.measures.TH_*`).
- `GUARD_STATE` (`guard_state`): what a guard carries from cycle to cycle and what its
  last cycle found: state code and consecutive critical cycles; frozen (`FROZEN_NONE`,
  `FROZEN_MASK`: the freeze mask's joints, or the 0-based joint frozen); pair (the row
  of the worst watched pair, -1 for none); the figures at the predicted configuration;
  the damping λ used [m] and the uniform speed scale applied [-].

The guard's records travel as one-element arrays (``o[0]`` in the kernel): numba types
an array argument on its fast path, a lone record scalar costs microseconds per call.

`ROW_FIGURES` names the figure columns of a tracking row after [q | q̇] (`F_*` are
their indices); status codes of the tracking loops are here too.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "COMPLETED",
    "FROZEN_MASK",
    "FROZEN_NONE",
    "F_COND",
    "F_DAMPING",
    "F_P",
    "F_POS",
    "F_ROT",
    "F_SCALE",
    "F_SIGMA",
    "GUARD_OPTIONS",
    "GUARD_STATE",
    "NON_FINITE",
    "OVERRUN",
    "ROW_FIGURES",
    "TRACK_FIGURES",
    "TRACK_OPTIONS",
    "guard_options",
    "guard_state",
    "track_options",
]


def _floats(names: str, *extra) -> np.dtype:
    # An aligned record of float64 fields, then any extra (name, type[, shape]) fields.
    return np.dtype([(name, np.float64) for name in names.split()] + list(extra), align=True)


#: Fields of the tracking kernels' options record (see the module docstring for units).
TRACK_OPTIONS = _floats(
    "gain damping sigma_damping rcond tol_pos tol_rot null_gain null_alpha null_beta p_on "
    "null_share p_penalty p_horizon"
)
#: Fields of the guard cycle's options record.
GUARD_OPTIONS = _floats(
    "latency damping_min damping sigma_damping rcond p_band s_factor",
    ("freeze_pair", np.bool_),
    ("sw", np.float64, (6,)),
    ("th", np.float64, (6,)),
)
#: Fields of the guard's state record.
GUARD_STATE = np.dtype(
    [(name, np.int64) for name in ("state", "critical", "frozen", "pair")]
    + [
        (name, np.float64)
        for name in (
            "sigma_min",
            "condition",
            "manipulability",
            "parallel_index",
            "damping",
            "speed_scale",
        )
    ],  # fmt: skip
    align=True,
)
#: `GUARD_STATE.frozen` codes besides a joint index: nothing frozen; the freeze mask's joints.
FROZEN_NONE, FROZEN_MASK = -1, -2

#: Status codes returned by the tracking kernels.
COMPLETED, OVERRUN, NON_FINITE = 0, 1, 2
#: The figure columns of a tracking row after [q | q̇], named as `Trajectory` fields:
#: position and rotation error, σ_min, condition, P, the damping λ used and the uniform
#: speed scale applied.
ROW_FIGURES = (
    "pos_error", "rot_error", "sigma_min", "condition", "parallel_index", "damping",
    "speed_scale",
)  # fmt: skip
F_POS, F_ROT, F_SIGMA, F_COND, F_P, F_DAMPING, F_SCALE = range(len(ROW_FIGURES))
TRACK_FIGURES = len(ROW_FIGURES)


def _record(dtype: np.dtype, values: dict) -> np.ndarray:
    # A one-element array of `dtype` holding values[name] for every field of dtype.
    rec = np.zeros(1, dtype=dtype)
    for name in dtype.names:
        rec[0][name] = values[name]
    return rec


def track_options(
    *,
    gain: float,
    damping: float,
    sigma_damping: float,
    rcond: float,
    tol_pos: float,
    tol_rot: float,
    null_gain: float = 0.0,
    null_alpha: float = 0.0,
    null_beta: float = 0.0,
    p_on: float = 1.0,
    null_share: float = 0.0,
    p_penalty: float = 0.0,
    p_horizon: float = 0.0,
) -> np.void:
    """Return one `TRACK_OPTIONS` record holding these values (already validated)."""
    return _record(TRACK_OPTIONS, locals())[0]


def guard_options(
    *,
    latency: float,
    damping_min: float,
    damping: float,
    sigma_damping: float,
    rcond: float,
    p_band: float,
    s_factor: float,
    freeze_pair: bool,
    sw: np.ndarray,
    th: np.ndarray,
) -> np.ndarray:
    """Return a one-element `GUARD_OPTIONS` array holding these values (already validated)."""
    return _record(GUARD_OPTIONS, locals())


def guard_state() -> np.ndarray:
    """Return a fresh one-element `GUARD_STATE` array: normal, nothing frozen, no figures."""
    s = np.zeros(1, dtype=GUARD_STATE)
    s[0]["frozen"], s[0]["pair"], s[0]["speed_scale"] = FROZEN_NONE, -1, 1.0
    return s
