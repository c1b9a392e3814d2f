"""Small dense linear algebra of the kernels: the one SVD, Cholesky and pose residual (numba).

- **SVD**: a one-sided (Hestenes) Jacobi SVD. It rotates p vectors (the rows of a
  p × L block) by plane rotations until they are mutually orthogonal; the singular
  values are their final norms. It is accurate to a few ulps of σ_max even for tiny
  singular values, which the square root of a Gram-matrix eigenvalue is not.
  `jacobi` works on one block and can accumulate the rotation (for solves);
  `jacobi_lanes` rotates K blocks in lockstep (element-wise over the last axis) so
  that the long dependency chains of the rotations (divisions, square roots) overlap
  across configurations and the compiler can use SIMD. Both apply the same rotations.
- **Cholesky**: `cholesky` factors a symmetric positive definite n × n matrix in
  place, `substitute` solves with the factor, `cholesky_solve` does both, and
  `damped_solve` solves the damped normal equations (Jw Jwᵀ + λ² I) y = b of a
  weighted Jacobian Jw = W^½ J with some columns blocked, whose normal matrix Jw Jwᵀ
  `gram` forms.
- **Pose residual**: `pose_residual` the error e = [p* − p; log(R* Rᵀ)] between a
  target pose and a reached one, `masked_errors` its position and rotation norms over
  the axes a task weights.

Units: whatever the caller's arrays carry (Jacobians: linear rows [m/rad], angular rows
[rad/rad]); pose errors [m] and [rad].
"""

from __future__ import annotations

import math

import numpy as np

from dharm.kernels._jit import njit

__all__ = [
    "cholesky",
    "cholesky_solve",
    "damped_solve",
    "gram",
    "jacobi",
    "jacobi_lanes",
    "masked_errors",
    "pose_residual",
    "substitute",
]

# Stop sweeping once a whole sweep met no pair whose cosine exceeded this: Jacobi
# converges quadratically, so the sweep just done left cosines of about its square.
STOP_COS = 1e-8
# Pairs whose cosine is below this are already orthogonal to rounding: not rotated.
SKIP_COS2 = 1e-30
# A vector shorter than this fraction of ‖W‖_F is rounding noise: rotating it against a
# long one never settles its direction, and leaving it moves no singular value by more
# than that fraction of ‖W‖_F.
FLOOR2 = 1e-30
MAX_SWEEPS = 40


@njit(cache=True, inline="always")
def _rotation(a, b, g, floor2):
    # Plane rotation (t, c, s) that makes vectors of squared norms a, b and inner
    # product g orthogonal, and whether the pair was still far from orthogonal (busy).
    gg = g * g
    ab = a * b
    small = min(a, b) <= floor2
    busy = gg > STOP_COS * STOP_COS * ab and not small
    if gg <= SKIP_COS2 * ab or small or g == 0.0:
        return 0.0, 1.0, 0.0, busy
    # The smaller of the two angles that zero g (|t| <= 1), for stability.
    zeta = (b - a) / (2.0 * g)
    t = 1.0 / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
    if zeta < 0.0:
        t = -t
    c = 1.0 / math.sqrt(1.0 + t * t)
    return t, c, c * t, busy


@njit(cache=True)
def _row_norms(W, p, L, sig2):
    # Squared norms of the rows of W[:p, :L] into sig2; return (their sum, the largest).
    total = 0.0
    top = 0.0
    for i in range(p):
        a = 0.0
        for k in range(L):
            a += W[i, k] * W[i, k]
        sig2[i] = a
        total += a
        top = max(top, a)
    return total, top


@njit(cache=True)
def jacobi(W, p, L, sig2, Q, accumulate):
    """Orthogonalise the p rows of W[:p, :L] in place (one-sided Jacobi); return σ_max².

    sig2 (≥ p,) receives the squared final row norms, the squared singular values (in no
    particular order). With `accumulate`, Q (p, p) receives the rotation applied
    (W_after = Q · W_before, Q orthogonal); otherwise Q is not touched (pass any array).
    """
    floor2 = FLOOR2 * _row_norms(W, p, L, sig2)[0]
    if accumulate:
        for i in range(p):
            for k in range(p):
                Q[i, k] = 1.0 if i == k else 0.0
    for _sweep in range(MAX_SWEEPS):
        busy = False
        for i in range(p - 1):
            for j in range(i + 1, p):
                g = 0.0
                for k in range(L):
                    g += W[i, k] * W[j, k]
                t, c, s, b = _rotation(sig2[i], sig2[j], g, floor2)
                busy |= b
                if t == 0.0:
                    continue
                # New norms summed from the rotated vectors: the cheap update a - t·g
                # cancels for a short vector, and a wrong norm stops the sweeps early.
                ai = 0.0
                aj = 0.0
                for k in range(L):
                    x = W[i, k]
                    y = W[j, k]
                    xi = c * x - s * y
                    yj = s * x + c * y
                    W[i, k] = xi
                    W[j, k] = yj
                    ai += xi * xi
                    aj += yj * yj
                sig2[i] = ai
                sig2[j] = aj
                if accumulate:
                    for k in range(p):
                        x = Q[i, k]
                        y = Q[j, k]
                        Q[i, k] = c * x - s * y
                        Q[j, k] = s * x + c * y
        if not busy:
            break
    # Final norms recomputed from the vectors, not the running updates.
    return _row_norms(W, p, L, sig2)[1]


@njit(cache=True)
def jacobi_lanes(W, p, L, sig2):
    """`jacobi` of each lane of W (p, L, K) in lockstep (W overwritten, no rotation kept).

    sig2 (p, K) receives the squared singular values of each lane. Every loop over the
    lane is element-wise, so the compiler vectorises it and the divisions and square
    roots of different configurations overlap. All-zero lanes are skipped by the rule.
    """
    K = W.shape[2]
    _lane_norms(W, p, L, sig2)
    floor2 = np.zeros(K)
    for i in range(p):
        for lane in range(K):
            floor2[lane] += sig2[i, lane]
    for lane in range(K):
        floor2[lane] *= FLOOR2
    g = np.empty(K)
    c = np.empty(K)
    s = np.empty(K)
    for _sweep in range(MAX_SWEEPS):
        busy = False
        for i in range(p - 1):
            for j in range(i + 1, p):
                for lane in range(K):
                    g[lane] = 0.0
                for k in range(L):
                    for lane in range(K):
                        g[lane] += W[i, k, lane] * W[j, k, lane]
                for lane in range(K):
                    _t, c[lane], s[lane], b = _rotation(
                        sig2[i, lane], sig2[j, lane], g[lane], floor2[lane]
                    )
                    busy |= b
                for lane in range(K):
                    sig2[i, lane] = 0.0
                    sig2[j, lane] = 0.0
                for k in range(L):
                    for lane in range(K):
                        x = W[i, k, lane]
                        y = W[j, k, lane]
                        xi = c[lane] * x - s[lane] * y
                        yj = s[lane] * x + c[lane] * y
                        W[i, k, lane] = xi
                        W[j, k, lane] = yj
                        sig2[i, lane] += xi * xi
                        sig2[j, lane] += yj * yj
        if not busy:
            break
    # Final norms recomputed from the vectors, not the running updates.
    _lane_norms(W, p, L, sig2)


@njit(cache=True)
def _lane_norms(W, p, L, sig2):
    # Squared norms of the rows of each lane of W[:p, :L, :] into sig2 (p, K).
    K = W.shape[2]
    for i in range(p):
        for lane in range(K):
            sig2[i, lane] = 0.0
        for k in range(L):
            for lane in range(K):
                sig2[i, lane] += W[i, k, lane] * W[i, k, lane]


@njit(cache=True)
def cholesky(H, n):
    """Factor the SPD H[:n, :n] = L Lᵀ in place (L in the lower triangle); False if not SPD.

    Only the lower triangle of H is read. A pivot ≤ 0 or not finite means H is not
    positive definite to rounding; H is then partly overwritten.
    """
    for j in range(n):
        s = H[j, j]
        for k in range(j):
            s -= H[j, k] * H[j, k]
        if s <= 0.0 or not math.isfinite(s):
            return False
        d = math.sqrt(s)
        H[j, j] = d
        for i in range(j + 1, n):
            t = H[i, j]
            for k in range(j):
                t -= H[i, k] * H[j, k]
            H[i, j] = t / d
    return True


@njit(cache=True)
def substitute(L, g, n, x):
    """Write x (n,) = (L Lᵀ)⁻¹ g for the factor L of `cholesky` (x may not alias g)."""
    for i in range(n):
        t = g[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]


@njit(cache=True)
def cholesky_solve(H, g, n, x):
    """Solve H x = g for the SPD H[:n, :n] (overwritten by its factor); False if not SPD."""
    if not cholesky(H, n):
        return False
    substitute(H, g, n, x)
    return True


@njit(cache=True)
def damped_solve(J, sw, blocked, b, lam2, y, M):
    """Solve (Jw Jwᵀ + λ² I) y = b for y (6,); False (y untouched) if not SPD.

    Jw = diag(sw) J (6, n) with the columns of the blocked joints (n,) removed; lam2 is
    λ² [units of J²]; M (6, 6) is scratch (it receives the factor).
    """
    gram(J, sw, blocked, M)
    for r in range(6):
        M[r, r] += lam2
    return cholesky_solve(M, b, 6, y)


@njit(cache=True)
def gram(J, sw, blocked, M):
    """Write Jw Jwᵀ into the lower triangle of M (6, 6); return its trace.

    Jw = diag(sw) J (6, n) with the columns of the blocked joints (n,) removed: the
    normal matrix of `damped_solve` and of the null-space projector.
    """
    n = J.shape[1]
    tr = 0.0
    for r in range(6):
        for c in range(r + 1):
            s = 0.0
            for k in range(n):
                if not blocked[k]:
                    s += J[r, k] * J[c, k]
            M[r, c] = sw[r] * sw[c] * s
        tr += M[r, r]
    return tr


@njit(cache=True, reads=("T", "A"))
def pose_residual(T, A, e):
    """Write e = [p* − p; log(R* Rᵀ)] (6,) and return (|Δp| [m], rotation angle [rad]).

    T (4, 4) is the target, A (≥ 3, 4) the pose reached (rows 0-2 are read).
    """
    e[0] = T[0, 3] - A[0, 3]
    e[1] = T[1, 3] - A[1, 3]
    e[2] = T[2, 3] - A[2, 3]
    # D = R* Rᵀ
    d00 = T[0, 0] * A[0, 0] + T[0, 1] * A[0, 1] + T[0, 2] * A[0, 2]
    d01 = T[0, 0] * A[1, 0] + T[0, 1] * A[1, 1] + T[0, 2] * A[1, 2]
    d02 = T[0, 0] * A[2, 0] + T[0, 1] * A[2, 1] + T[0, 2] * A[2, 2]
    d10 = T[1, 0] * A[0, 0] + T[1, 1] * A[0, 1] + T[1, 2] * A[0, 2]
    d11 = T[1, 0] * A[1, 0] + T[1, 1] * A[1, 1] + T[1, 2] * A[1, 2]
    d12 = T[1, 0] * A[2, 0] + T[1, 1] * A[2, 1] + T[1, 2] * A[2, 2]
    d20 = T[2, 0] * A[0, 0] + T[2, 1] * A[0, 1] + T[2, 2] * A[0, 2]
    d21 = T[2, 0] * A[1, 0] + T[2, 1] * A[1, 1] + T[2, 2] * A[1, 2]
    d22 = T[2, 0] * A[2, 0] + T[2, 1] * A[2, 1] + T[2, 2] * A[2, 2]
    sx = d21 - d12
    sy = d02 - d20
    sz = d10 - d01
    s = 0.5 * math.sqrt(sx * sx + sy * sy + sz * sz)
    c = 0.5 * (d00 + d11 + d22 - 1.0)
    angle = math.atan2(s, c)
    if s > 1e-8 or c > 0.0:
        # θ / sin θ, with its limit 1 at θ = 0.
        k = 0.5 * angle / s if s > 1e-300 else 0.5
        e[3] = k * sx
        e[4] = k * sy
        e[5] = k * sz
    else:
        # θ near π: the axis from the diagonal of (D + I) / 2 = a aᵀ.
        ax = math.sqrt(max(0.0, 0.5 * (d00 + 1.0)))
        ay = math.sqrt(max(0.0, 0.5 * (d11 + 1.0)))
        az = math.sqrt(max(0.0, 0.5 * (d22 + 1.0)))
        if ax >= ay and ax >= az:
            ay = math.copysign(ay, d01 + d10)
            az = math.copysign(az, d02 + d20)
        elif ay >= az:
            ax = math.copysign(ax, d01 + d10)
            az = math.copysign(az, d12 + d21)
        else:
            ax = math.copysign(ax, d02 + d20)
            ay = math.copysign(ay, d12 + d21)
        e[3] = angle * ax
        e[4] = angle * ay
        e[5] = angle * az
    return math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), angle


@njit(cache=True, inline="always")
def masked_errors(e, w):
    """Return (|Δp| [m], |rotation vector| [rad]) of e (6,) over the axes w (6,) keeps (w > 0)."""
    pe = 0.0
    re = 0.0
    for r in range(3):
        if w[r] > 0.0:
            pe += e[r] * e[r]
        if w[3 + r] > 0.0:
            re += e[3 + r] * e[3 + r]
    return math.sqrt(pe), math.sqrt(re)
