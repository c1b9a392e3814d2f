"""Self-motion of redundant arms: the one projector, alignment objective and gradient.

Replanning (`nullspace_path`) and tracking (`dharm.kernels.control.guarded`) share
every piece here, all computed from the world Jacobian J (6, n) of the cycle (its
angular column of a revolute joint is that joint's axis z_i, its linear column of a
prismatic one the sliding direction), so no extra forward kinematics is needed:

- the alignment objective over the watched pairs, with c_m = z_i · z_j,

      f(q) = Σ_m L_m²,   L_m = log((1 − p_on² + ε) / (1 − c_m² + ε))  where |c_m| > p_on,

  zero while every pair is below the activation `p_on` (no self-motion far from any
  alignment), with a continuous slope where it switches on, and a barrier that rises
  without bound as a pair lines up (|c| → 1), so its slope is dominated by the pair
  closest to alignment;
- its exact gradient: a joint k rotates both axes of a pair when it comes before
  both (their angle does not change) and neither when it comes after both, so only the
  revolute joints strictly between i and j move c:  ∂c/∂q_k = z_k · (z_j × z_i);
- ½ log det(J Jᵀ + εI) (the manipulability measure) and its exact gradient from the
  derivative of J's columns (∂J_c/∂q_k = [z_k × J_c] for c ≥ k, [J_ω,c × J_v,k; 0]
  for c < k);
- the one projector z ← (I − J⁺J) z, with blocked joints (at a limit, frozen) held
  out of both J and z;
- the one step rule: d = (I − J⁺J) ∇f, dq = −k d with k = min(gain, the largest k
  that keeps every |dq_i| ≤ budget_i). The budget is a share of the joint speed limits:
  per second when tracking, per sample when replanning.

Units: J linear rows [m/rad], angular rows [rad/rad]; gradients per [rad] or [m]; the
budget and dq in the caller's units ([rad/s] tracking, [rad] per sample replanning).
"""

from __future__ import annotations

import numpy as np

from dharm.kernels._jit import njit
from dharm.kernels.chain import _jacobian_into
from dharm.kernels.defaults import GRADIENT_GAIN, P_ON, SPEED_SHARE
from dharm.kernels.ik import N_STATS, _solve_verified
from dharm.kernels.ik_options import IK_OPTIONS
from dharm.kernels.linalg import cholesky_solve as _cholesky_solve
from dharm.kernels.linalg import gram
from dharm.kernels.measures import axis_cos, worst_pair  # noqa: F401  (worst_pair re-exported)

__all__ = [
    "GRADIENT_GAIN",
    "P_ON",
    "SPEED_SHARE",
    "alignment",
    "alignment_gradient",
    "cos_gradient",
    "descend",
    "manipulability_gradient",
    "nullspace_path",
    "objective_gradient",
    "project",
    "worst_pair",
]


_EPS = 1e-9  # regularises 1 − c² in the barrier and J Jᵀ in the manipulability
# Ridge of the projector's J Jᵀ, relative to its trace: singular values below about
# 3e-7·‖J‖ count as zero, and the projection is exact to rounding above that.
_RIDGE = 1e-13
_ONES6 = np.ones(6)  # unweighted rows for `linalg.gram`


@njit(cache=True)
def _axis_row(types, i):
    # Row of J where joint i's axis direction starts: angular rows for a revolute joint.
    return 3 if types[i] == 0 else 0


@njit(cache=True, inline="always")
def _pair_cos(J, types, i, j):
    # z_i · z_j from the world Jacobian: the one home is `dharm.kernels.measures.axis_cos`.
    return axis_cos(J, types, i, j, 3, 0)


@njit(cache=True)
def alignment(J, types, pairs, p_on):
    """Return the alignment objective f (see the module docstring) [-], ≥ 0."""
    u_on = 1.0 - p_on * p_on + _EPS
    f = 0.0
    for m in range(pairs.shape[0]):
        c = _pair_cos(J, types, pairs[m, 0], pairs[m, 1])
        u = max(1.0 - c * c, 0.0) + _EPS
        if u < u_on:
            L = np.log(u_on / u)
            f += L * L
    return f


@njit(cache=True)
def cos_gradient(J, types, i, j, scale, grad):
    """Add scale · ∇c (n,) to grad, c = z_i · z_j the cosine between joint axes i and j."""
    a, b = min(i, j), max(i, j)
    ra, rb = _axis_row(types, a), _axis_row(types, b)
    # w = z_b × z_a; ∂c/∂q_k = z_k · w for the revolute joints strictly between.
    wx = J[rb + 1, b] * J[ra + 2, a] - J[rb + 2, b] * J[ra + 1, a]
    wy = J[rb + 2, b] * J[ra, a] - J[rb, b] * J[ra + 2, a]
    wz = J[rb, b] * J[ra + 1, a] - J[rb + 1, b] * J[ra, a]
    for k in range(a + 1, b):
        if types[k] == 0:
            grad[k] += scale * (J[3, k] * wx + J[4, k] * wy + J[5, k] * wz)


@njit(cache=True)
def alignment_gradient(J, types, pairs, p_on, grad):
    """Write ∇f (n,) of the alignment objective into grad [1/rad]."""
    for k in range(grad.shape[0]):
        grad[k] = 0.0
    u_on = 1.0 - p_on * p_on + _EPS
    for m in range(pairs.shape[0]):
        i, j = pairs[m, 0], pairs[m, 1]
        c = _pair_cos(J, types, i, j)
        u = max(1.0 - c * c, 0.0) + _EPS
        if u < u_on:
            # f_m = L², L = log(u_on) − log(u), u = 1 − c² + ε: ∂f_m/∂c = 2L · 2c / u.
            L = np.log(u_on / u)
            cos_gradient(J, types, i, j, 4.0 * L * c / u, grad)


@njit(cache=True)
def _gram_solve(J, blocked, b, y, M, ridge):
    # y = (J_f J_fᵀ + ridge·tr I)⁻¹ b, J_f = J without the blocked columns; M (6, 6) scratch.
    tr = gram(J, _ONES6, blocked, M)
    for r in range(6):
        M[r, r] += ridge * tr + 1e-300
    return _cholesky_solve(M, b, 6, y)


@njit(cache=True)
def manipulability_gradient(J, types, grad, M):
    """Write ∇ ½ log det(J Jᵀ + εI) (n,) into grad: the exact derivative, no extra FK.

    With Y = (J Jᵀ + εI)⁻¹ J, ∂/∂q_k = Σ_c Y_cᵀ ∂J_c/∂q_k, where (z_k the axis of a
    revolute k, J_v/J_ω the linear/angular halves of a column) ∂J_c/∂q_k is
    [z_k × J_v,c; z_k × J_ω,c] for c ≥ k (zero for a prismatic k) and [J_ω,c × J_v,k; 0]
    for c < k.
    """
    n = J.shape[1]
    Y = np.empty((6, n))
    b = np.empty(6)
    y = np.empty(6)
    none = np.zeros(n, dtype=np.bool_)
    for c in range(n):
        for r in range(6):
            b[r] = J[r, c]
        if not _gram_solve(J, none, b, y, M, _EPS):
            for k in range(n):
                grad[k] = 0.0
            return
        for r in range(6):
            Y[r, c] = y[r]
    for k in range(n):
        g = 0.0
        rev = types[k] == 0
        zx, zy, zz = J[3, k], J[4, k], J[5, k]
        vx, vy, vz = J[0, k], J[1, k], J[2, k]
        for c in range(n):
            if c >= k:
                if rev:
                    for h in range(0, 6, 3):
                        x, yy, z = J[h, c], J[h + 1, c], J[h + 2, c]
                        g += Y[h, c] * (zy * z - zz * yy)
                        g += Y[h + 1, c] * (zz * x - zx * z)
                        g += Y[h + 2, c] * (zx * yy - zy * x)
            else:
                wx, wy, wz = J[3, c], J[4, c], J[5, c]
                g += Y[0, c] * (wy * vz - wz * vy)
                g += Y[1, c] * (wz * vx - wx * vz)
                g += Y[2, c] * (wx * vy - wy * vx)
        grad[k] = g


@njit(cache=True)
def project(J, blocked, z, M):
    """Replace z (n,) by (I − J_f⁺ J_f) z on the free joints (zero on the blocked ones).

    J_f is J with the blocked columns removed; M (6, 6) is scratch. Returns False (z
    zeroed) when the projection could not be formed.
    """
    n = J.shape[1]
    b = np.empty(6)
    y = np.empty(6)
    for c in range(n):
        if blocked[c]:
            z[c] = 0.0
    for r in range(6):
        s = 0.0
        for c in range(n):
            s += J[r, c] * z[c]
        b[r] = s
    if not _gram_solve(J, blocked, b, y, M, _RIDGE):
        for c in range(n):
            z[c] = 0.0
        return False
    for c in range(n):
        if not blocked[c]:
            z[c] -= (
                J[0, c] * y[0]
                + J[1, c] * y[1]
                + J[2, c] * y[2]
                + (J[3, c] * y[3] + J[4, c] * y[4] + J[5, c] * y[5])
            )
    return True


@njit(cache=True)
def objective_gradient(J, types, pairs, p_on, alpha, beta, grad, M):
    """Write ∇ of α·f − β·½ log det(J Jᵀ + εI) into grad (n,); False when both are off.

    f is the alignment objective (activation p_on); lowering the sum spreads the watched
    axes (α > 0) and raises the manipulability (β > 0).
    """
    n = grad.shape[0]
    for i in range(n):
        grad[i] = 0.0
    if alpha > 0.0 and pairs.shape[0] > 0:
        alignment_gradient(J, types, pairs, p_on, grad)
        if alpha != 1.0:
            for i in range(n):
                grad[i] *= alpha
    if beta > 0.0:
        g = np.empty(grad.shape[0])
        manipulability_gradient(J, types, g, M)
        for i in range(grad.shape[0]):
            grad[i] -= beta * g[i]
    return alpha > 0.0 or beta > 0.0


@njit(cache=True)
def descend(J, blocked, grad, budget, gain, dq, M):
    """Write the self-motion dq = −k (I − J⁺J) grad into dq (n,); return k.

    k = min(gain, the largest k with every |dq_i| ≤ budget_i): `gain` slows the motion
    near the optimum, an infinite gain always moves at the budget. Blocked joints stay.
    """
    n = J.shape[1]
    for i in range(n):
        dq[i] = grad[i]
    if not project(J, blocked, dq, M):
        return 0.0
    worst = 0.0
    for i in range(n):
        worst = max(worst, abs(dq[i]) / budget[i])
    if not (worst > 0.0 and np.isfinite(worst)):
        for i in range(n):
            dq[i] = 0.0
        return 0.0
    k = min(gain, 1.0 / worst)
    for i in range(n):
        dq[i] *= -k
    return k


@njit(cache=True)
def nullspace_path(F, types, T, q0, qlim, step_max, pairs, p_on, alpha, beta, gain, tol):
    """Follow poses T (N, 4, 4) from q0 with self-motion at every sample.

    Each sample moves q by `descend` on `objective_gradient` (p_on, α, β; budget
    step_max (n,) [rad] per sample, `gain` [rad per unit of slope]), then the
    Levenberg–Marquardt solve pulls the tool onto the sample's pose exactly. Returns
    (Q (N, n), stats (N, N_STATS)) with the verified residual per sample.
    """
    N = T.shape[0]
    n = types.shape[0]
    Q = np.empty((N, n))
    st = np.zeros((N, N_STATS))
    J = np.empty((6, n))
    M = np.empty((6, 6))
    grad = np.empty(n)
    dq = np.empty(n)
    blocked = np.zeros(n, dtype=np.bool_)
    opts = np.zeros(1, dtype=IK_OPTIONS)
    o = opts[0]
    o.tol_pos = tol
    o.tol_rot = tol
    o.reach = np.inf
    o.max_iterations = 50
    o.joint_limits = True
    for r in range(6):
        o.weights[r] = 1.0
    q = q0.copy()
    for k in range(N):
        if k > 0:
            _jacobian_into(F, types, q, J, False)
            if objective_gradient(J, types, pairs, p_on, alpha, beta, grad, M):
                descend(J, blocked, grad, step_max, gain, dq, M)
                for i in range(n):
                    q[i] = min(max(q[i] + dq[i], qlim[i, 0]), qlim[i, 1])
        _solve_verified(F, types, qlim, o, T[k], q, Q[k], st[k])
        for i in range(n):
            q[i] = Q[k, i]
    return Q, st
