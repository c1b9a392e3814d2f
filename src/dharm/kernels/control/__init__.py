"""Resolved-rate control kernels: the rate solver, the tracking loops, one guard cycle (numba).

Every cycle solves ``J q̇ ≈ v`` (v a tool twist [vx vy vz wx wy wz] in base axes) from
the cycle's one Jacobian. Modules:

- `rate`: the weighted, damped solve (one-sided Jacobi SVD, or Cholesky of the 6×6
  normal equations, or the P-penalised normal equations), the self-motion added on
  redundant arms, the joint speed and position limits: the one solve step of the
  guarded tracking loop and the guard cycle;
- `options`: the kernels' records (`TRACK_OPTIONS`, `GUARD_OPTIONS`, `GUARD_STATE`),
  the status codes and the figure columns of a tracking row: callers read them there;
- `tracking`: the cycle's shared pieces and the plain loop `track_plain` (pinv, dls);
- `guarded`: the guarded loop `track_guarded` (scheduled damping, task weights, limits,
  self-motion, P-penalty);
- `guard`: one guard cycle (`guard_step`); its state rule is
  `dharm.kernels.measures.classify`, the one every state comes from.

This package exports the three entry kernels. Each controller has its own loop kernel,
so a run compiles only the loops it uses.

Units: Jacobian linear rows [m/rad], angular rows [rad/rad]; λ and σ in the same mixed
units; q̇ [rad/s, m/s]; dt [s].
"""

from dharm.kernels.control.guard import guard_step
from dharm.kernels.control.guarded import track_guarded
from dharm.kernels.control.tracking import track_plain

__all__ = ["guard_step", "track_guarded", "track_plain"]
