"""Resolved-rate control kernels: the rate solver, the tracking loop, one guard cycle (numba).

Every cycle solves ``J q̇ ≈ v`` (v a tool twist [vx vy vz wx wy wz] in base axes) in
the task-weighted sense

    min ‖W^½ (J q̇ − v)‖² + λ² ‖q̇‖²        →  q̇ = Σ_i σ_i / (σ_i² + λ²) · v_i u_iᵀ W^½ v

through a one-sided (Hestenes) Jacobi SVD of W^½ J. The SVD makes every variant one
formula: λ = 0 with a cut-off at `rcond`·σ_max is the plain pseudo-inverse, a fixed λ
is damped least squares, and a λ that rises as σ_min falls (`damping2`) is the
singularity-robust inverse of Nakamura–Hanafusa and Chiaverini. A singular value of
exactly zero is skipped, so the result is finite at an exact singularity whatever λ.

Joints are "blocked" by zeroing their columns before the SVD: a joint stopped at a
position limit (tracking) or frozen by the guard gets q̇ = 0 and the others solve the
task alone. On a redundant arm (n > 6) the self-motion of `dharm.kernels.nullspace`
(the one projector, objective and gradient replanning uses too) is added: its gradient
once per cycle from the cycle's Jacobian, projected onto the null space of the joints
left free. The P-penalty (seed 000 §3.2) adds λ_P·(P(q + τ q̇) − p_on)₊² to the damped
least-squares cost (P of the worst watched pair, linearised: P + τ ∇P·q̇), solved by
the normal equations (`_penalised_solve`): it holds the arm back from the alignment at
the cost of task accuracy, and costs nothing while P < p_on.

The Jacobian is computed once per cycle; σ_min, condition, manipulability and P come
from it (`_figures`).

Units: Jacobian linear rows [m/rad], angular rows [rad/rad]; λ and σ in the same mixed
units; q̇ [rad/s, m/s]; dt [s].

Modules: `rate` (the weighted, damped solve with limits, and the cycle's figures),
`tracking` (the whole tracking loop, `track`), `guard` (one guard cycle, `guard_step`,
and the state rule `classify`). The names below are re-exported here.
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
from dharm.kernels.control.rate import damping2
from dharm.kernels.control.tracking import (
    COMPLETED,
    DLS,
    F_COND,
    F_DAMPING,
    F_P,
    F_POS,
    F_ROT,
    F_SCALE,
    F_SIGMA,
    GUARDED,
    NON_FINITE,
    OVERRUN,
    PINV,
    T_DAMPING,
    T_GAIN,
    T_NULL_ALPHA,
    T_NULL_BETA,
    T_NULL_GAIN,
    T_NULL_SHARE,
    T_P_HORIZON,
    T_P_ON,
    T_P_PENALTY,
    T_RCOND,
    T_SIGMA_DAMPING,
    T_TOL_POS,
    T_TOL_ROT,
    TRACK_FIGURES,
    TRACK_PARAMS,
    track,
)

__all__ = [
    "BAD_INPUT",
    "COMPLETED",
    "CRITICAL",
    "DLS",
    "F_COND",
    "F_DAMPING",
    "F_P",
    "F_POS",
    "F_ROT",
    "F_SCALE",
    "F_SIGMA",
    "GUARDED",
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
    "PINV",
    "TRACK_FIGURES",
    "TRACK_PARAMS",
    "T_DAMPING",
    "T_GAIN",
    "T_NULL_ALPHA",
    "T_NULL_BETA",
    "T_NULL_GAIN",
    "T_NULL_SHARE",
    "T_P_HORIZON",
    "T_P_ON",
    "T_P_PENALTY",
    "T_RCOND",
    "T_SIGMA_DAMPING",
    "T_TOL_POS",
    "T_TOL_ROT",
    "WARNING",
    "classify",
    "damping2",
    "guard_step",
    "track",
]
