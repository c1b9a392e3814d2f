"""Straight segments through waypoints with blended corners, timed as one motion.

The geometry is laid out on a "nominal time" u [s]: segment i lasts D_i, the time it
takes at the requested speeds (max of length/speed and rotation/angular_speed). A
corner of blend radius b is replaced by a quadratic Bézier from b_in before the corner
to b_out after it (b_in, b_out ≤ b, in the ratio of the two segments' speeds), laid over
u ∈ [U_k − τ, U_k + τ] with τ = b_in / v_in = b_out / v_out. That keeps the velocity
continuous in magnitude and direction at both ends of the blend, slows the tool in the
corner (it never exceeds the segment speed) and keeps the curve inside the triangle of
its control points, so within b of the corner. Orientation slerps along each segment
and, across a blend, follows the spherical analogue of the Bézier (De Casteljau's
construction with slerps between the entry, corner and exit orientations), whose
angular velocity also matches the segments' at both ends of the blend.
One timing law then maps real time onto u, so the whole motion starts and ends at rest
("minjerk", "trapezoid") and its peak speed is the requested one.
"""

from __future__ import annotations

import math

import numpy as np

from dharm.errors import InputError, ShapeError
from dharm.motion.path import (
    COINCIDENT,
    SERVO_PERIOD,
    Path,
    assemble_path,
    check_positive,
    peak_rate,
    rotation_between,
    slerp,
    timed_samples,
)
from dharm.se3 import check_pose


def waypoints(
    poses,
    *,
    speed: float,
    angular_speed: float | None = None,
    blend: float = 0.0,
    dt: float = SERVO_PERIOD,
    timing: str = "trapezoid",
) -> Path:
    """Return straight segments through poses (K, 4, 4), K ≥ 2, as one timed motion.

    speed: peak tool speed [m/s]; angular_speed: peak turning speed [rad/s] (needed when a
    segment only turns; when given, a segment lasts the longer of its two times);
    blend: corner radius [m], at most half the shortest segment (0: sharp corners, passed
    without stopping, where the velocity direction jumps); dt the servo period [s];
    `timing` a law of `timing_law` applied to the whole motion.

    Raises InputError (a DharmError) naming the bad argument.
    """
    T = check_pose(poses, name="poses")
    if T.ndim != 3 or T.shape[0] < 2:
        raise ShapeError(f"poses: expected a sequence (K, 4, 4) with K ≥ 2, got shape {T.shape}")
    v_max = check_positive(speed, name="speed", unit="m/s")
    w_max = (
        None
        if angular_speed is None
        else check_positive(angular_speed, name="angular_speed", unit="rad/s")
    )
    if (
        isinstance(blend, bool)
        or not isinstance(blend, (int, float, np.integer, np.floating))
        or not math.isfinite(blend)
        or blend < 0
    ):
        raise InputError(f"blend: expected a corner radius ≥ 0 [m], got {blend!r}")
    peak = peak_rate(timing)
    check_positive(dt, name="dt", unit="s")

    p, R = T[:, :3, 3], T[:, :3, :3]
    d = np.diff(p, axis=0)  # (K-1, 3)
    L = np.linalg.norm(d, axis=1)
    phi = rotation_between(R[:-1], R[1:])  # (K-1, 3), in the axes of each segment's start
    turn = np.linalg.norm(phi, axis=1)
    size = max(1.0, float(np.abs(p).max()))
    D = np.empty(len(L))
    for i in range(len(L)):
        moves = L[i] > COINCIDENT * size
        if not moves and turn[i] <= COINCIDENT:
            raise InputError(
                f"poses[{i + 1}]: the same pose as poses[{i}]; expected distinct neighbours"
            )
        if not moves and w_max is None:
            raise InputError(
                f"angular_speed: needed because the segment poses[{i}] → poses[{i + 1}] "
                "only turns; expected a positive number [rad/s]"
            )
        D[i] = max(L[i] / v_max, 0.0 if w_max is None else turn[i] / w_max)
    if blend > 0 and blend > 0.5 * L.min():
        raise InputError(
            f"blend: expected at most half the shortest segment ({0.5 * L.min():.6g} m, "
            f"poses[{int(L.argmin())}] → poses[{int(L.argmin()) + 1}]), got {blend}"
        )
    vel = L / D  # linear speed along each segment in nominal time [m/s]
    U = np.concatenate([[0.0], np.cumsum(D)])

    t, s, sdot = timed_samples(peak * U[-1], dt, timing)
    u, udot = U[-1] * s, U[-1] * sdot
    i = np.clip(np.searchsorted(U, u, side="right") - 1, 0, len(D) - 1)
    lam = np.clip((u - U[i]) / D[i], 0.0, 1.0)
    pos = p[i] + lam[:, None] * d[i]
    dpos = d[i] / D[i][:, None]  # d position / du
    rot, drot = slerp(R[i], phi[i], lam, 1.0 / D[i])  # drot: ω per unit of du

    if blend > 0:
        for k in range(1, len(D)):
            tau = blend / max(vel[k - 1], vel[k])
            zone = np.abs(u - U[k]) <= tau
            if not zone.any():
                continue
            e_in, e_out = d[k - 1] / L[k - 1], d[k] / L[k]
            a = p[k] - vel[k - 1] * tau * e_in
            c = p[k] + vel[k] * tau * e_out
            sig = (u[zone] - (U[k] - tau)) / (2 * tau)
            s1 = (1 - sig)[:, None]
            s2 = sig[:, None]
            pos[zone] = s1**2 * a + 2 * s1 * s2 * p[k] + s2**2 * c
            dpos[zone] = (2 * s1 * (p[k] - a) + 2 * s2 * (c - p[k])) / (2 * tau)
            R_a, _ = slerp(R[k - 1], phi[k - 1], np.array([1 - tau / D[k - 1]]), [0.0])
            R_c, _ = slerp(R[k], phi[k], np.array([tau / D[k]]), [0.0])
            rot[zone], drot[zone] = _spherical_bezier(R_a[0], R[k], R_c[0], sig, 0.5 / tau)
    pos[0], pos[-1] = p[0], p[-1]
    rot[0], rot[-1] = R[0], R[-1]
    return assemble_path(t, pos, rot, udot[:, None] * dpos, udot[:, None] * drot, dt)


def _hat(v: np.ndarray) -> np.ndarray:
    # (N, 3) -> (N, 3, 3) cross-product matrices.
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def _left_jacobian(v: np.ndarray, *, inverse: bool = False) -> np.ndarray:
    # SO(3) left Jacobian J_l(v) (or its inverse), (N, 3) -> (N, 3, 3): the spatial angular
    # velocity of Exp(v(t)) is J_l(v) v̇. Series near θ = 0 avoid 0/0.
    th = np.linalg.norm(v, axis=-1)
    small = th < 1e-4
    t = np.where(small, 1.0, th)
    K = _hat(v)
    K2 = K @ K
    if inverse:
        a = np.full(th.shape, -0.5)
        b = np.where(small, 1 / 12 + th**2 / 720, 1 / t**2 - (1 + np.cos(t)) / (2 * t * np.sin(t)))
    else:
        a = np.where(small, 0.5 - th**2 / 24, (1 - np.cos(t)) / t**2)
        b = np.where(small, 1 / 6 - th**2 / 120, (t - np.sin(t)) / t**3)
    return np.eye(3) + a[:, None, None] * K + b[:, None, None] * K2


def _spherical_bezier(R_a, R_p, R_c, sig, sig_rate) -> tuple[np.ndarray, np.ndarray]:
    """Return R(σ) = slerp(slerp(R_a, R_p, σ), slerp(R_p, R_c, σ), σ) and its ω [rad/u].

    R_a, R_p, R_c (3, 3) entry, corner and exit orientations; sig (N,) ∈ [0, 1];
    sig_rate dσ/du. The angular velocity (base axes) is per unit of u.
    """
    a = rotation_between(R_a, R_p)
    c = rotation_between(R_p, R_c)
    rate = np.full(sig.shape, sig_rate)
    A, w_a = slerp(R_a, a, sig, rate)
    B, w_b = slerp(R_p, c, sig, rate)
    psi = rotation_between(A, B)  # (N, 3) in A's axes
    R, _ = slerp(A, psi, sig, np.zeros_like(sig))
    # ω = ω_A + A J_l(σψ) (ψ σ̇ + σ ψ̇), ψ̇ = J_l(ψ)⁻¹ Aᵀ (ω_B − ω_A)
    At = np.swapaxes(A, -1, -2)
    dpsi = (_left_jacobian(psi, inverse=True) @ (At @ (w_b - w_a)[..., None]))[..., 0]
    inner = psi * rate[:, None] + sig[:, None] * dpsi
    w = w_a + (A @ (_left_jacobian(sig[:, None] * psi) @ inner[..., None]))[..., 0]
    return R, w
