"""The tracking kernels' options as one numba record, and the layout of their output.

`TRACK_OPTIONS` is a numpy structured dtype; `track_options(...)` returns one record
of it, which the kernels read by field name (``o.gain``), so adding an option is one
field here and one keyword of `track_options`, never a slot number. Status codes and
the figure columns of a tracking row (`F_*`) are defined here too, for the kernels and
`dharm.motion.tracking` alike.

Units: gain [1/s]; damping λ [m] (mixed units of the Jacobian); sigma_damping [m/rad];
rcond [-]; tol_pos [m]; tol_rot [rad]; null_gain [rad²/s]; null_alpha, null_beta,
p_on, null_share [-]; p_penalty λ_P [m²/s²]; p_horizon τ [s].
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "COMPLETED",
    "F_COND",
    "F_DAMPING",
    "F_P",
    "F_POS",
    "F_ROT",
    "F_SCALE",
    "F_SIGMA",
    "NON_FINITE",
    "OVERRUN",
    "TRACK_FIGURES",
    "TRACK_OPTIONS",
    "track_options",
]

#: Fields of the tracking kernels' options record (see the module docstring for units).
TRACK_OPTIONS = np.dtype(
    [
        ("gain", np.float64),
        ("damping", np.float64),
        ("sigma_damping", np.float64),
        ("rcond", np.float64),
        ("tol_pos", np.float64),
        ("tol_rot", np.float64),
        ("null_gain", np.float64),
        ("null_alpha", np.float64),
        ("null_beta", np.float64),
        ("p_on", np.float64),
        ("null_share", np.float64),
        ("p_penalty", np.float64),
        ("p_horizon", np.float64),
    ],
    align=True,
)

#: Status codes returned by the tracking kernels.
COMPLETED, OVERRUN, NON_FINITE = 0, 1, 2
#: Columns of a tracking row's figures, after [q | q̇]: position and rotation error,
#: σ_min, condition, P, the damping λ used and the uniform speed scale applied.
F_POS, F_ROT, F_SIGMA, F_COND, F_P, F_DAMPING, F_SCALE = range(7)
TRACK_FIGURES = 7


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
    rec = np.zeros(1, dtype=TRACK_OPTIONS)[0]
    for name, value in (
        ("gain", gain),
        ("damping", damping),
        ("sigma_damping", sigma_damping),
        ("rcond", rcond),
        ("tol_pos", tol_pos),
        ("tol_rot", tol_rot),
        ("null_gain", null_gain),
        ("null_alpha", null_alpha),
        ("null_beta", null_beta),
        ("p_on", p_on),
        ("null_share", null_share),
        ("p_penalty", p_penalty),
        ("p_horizon", p_horizon),
    ):
        rec[name] = value
    return rec
