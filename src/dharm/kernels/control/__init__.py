"""Resolved-rate control kernels: the rate solver, the tracking loops, one guard cycle (numba).

Every cycle solves ``J q̇ ≈ v`` (v a tool twist [vx vy vz wx wy wz] in base axes) from
the cycle's one Jacobian. Modules:

- `rate`: the weighted, damped solve (one-sided Jacobi SVD, or Cholesky of the 6×6
  normal equations, or the P-penalised normal equations), the self-motion added on
  redundant arms, the joint speed and position limits, and the cycle's figures;
- `options`: the tracking kernels' options as one numba record (`TRACK_OPTIONS`), their
  status codes and the figure columns of a row;
- `tracking`: the cycle's shared pieces and the plain loop `track_plain` (pinv, dls);
- `guarded`: the guarded loop `track_guarded` (scheduled damping, task weights, limits,
  self-motion, P-penalty);
- `guard`: one guard cycle (`guard_step`) and the state rule `classify`.

Each controller has its own loop kernel, so a run compiles only the loops it uses.

Units: Jacobian linear rows [m/rad], angular rows [rad/rad]; λ and σ in the same mixed
units; q̇ [rad/s, m/s]; dt [s].
"""

from dharm.kernels.control.guard import (
    BAD_INPUT,
    CRITICAL,
    G_C_CRITICAL,
    G_C_WARNING,
    G_DEFAULT_FREEZE,
    G_LAMBDA_MAX,
    G_LAMBDA_MIN,
    G_LATENCY,
    G_P_BAND,
    G_P_CRITICAL,
    G_P_WARNING,
    G_RCOND,
    G_S_CRITICAL,
    G_S_FACTOR,
    G_S_WARNING,
    G_SIGMA_DAMPING,
    GUARD_FIGURES,
    GUARD_PARAMS,
    HUGE,
    NORMAL,
    O_COND,
    O_DAMPING,
    O_MANIP,
    O_P,
    O_PAIR,
    O_SCALE,
    O_SIGMA,
    OK,
    OVERFLOW,
    WARNING,
    classify,
    guard_step,
)
from dharm.kernels.control.guarded import track_guarded
from dharm.kernels.control.options import (
    COMPLETED,
    F_COND,
    F_DAMPING,
    F_P,
    F_POS,
    F_ROT,
    F_SCALE,
    F_SIGMA,
    NON_FINITE,
    OVERRUN,
    TRACK_FIGURES,
    TRACK_OPTIONS,
    track_options,
)
from dharm.kernels.control.rate import damping2
from dharm.kernels.control.tracking import track_plain

__all__ = [
    "BAD_INPUT",
    "COMPLETED",
    "CRITICAL",
    "F_COND",
    "F_DAMPING",
    "F_P",
    "F_POS",
    "F_ROT",
    "F_SCALE",
    "F_SIGMA",
    "GUARD_FIGURES",
    "GUARD_PARAMS",
    "G_C_CRITICAL",
    "G_C_WARNING",
    "G_DEFAULT_FREEZE",
    "G_LAMBDA_MAX",
    "G_LAMBDA_MIN",
    "G_LATENCY",
    "G_P_BAND",
    "G_P_CRITICAL",
    "G_P_WARNING",
    "G_RCOND",
    "G_SIGMA_DAMPING",
    "G_S_CRITICAL",
    "G_S_FACTOR",
    "G_S_WARNING",
    "HUGE",
    "NON_FINITE",
    "NORMAL",
    "OK",
    "OVERFLOW",
    "OVERRUN",
    "O_COND",
    "O_DAMPING",
    "O_MANIP",
    "O_P",
    "O_PAIR",
    "O_SCALE",
    "O_SIGMA",
    "TRACK_FIGURES",
    "TRACK_OPTIONS",
    "WARNING",
    "classify",
    "damping2",
    "guard_step",
    "track_guarded",
    "track_options",
    "track_plain",
]
