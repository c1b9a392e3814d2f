"""Resolved-rate tracking of a Cartesian path at its servo period, with three controllers.

Every servo cycle k the controller compares the tool pose of q with the path's pose k,
e = [p* − p; log(R* Rᵀ)] (base axes, [m] and [rad]), asks for the twist
v = twist_k + K·e (feed-forward plus error feedback) and integrates
q ← q + q̇·dt with q̇ from one of the controllers of `dharm.motion.controllers`:

- ``"pinv"``: the plain pseudo-inverse J⁺ v, the naive baseline. Limits are recorded
  (see `Trajectory.speed_violations`, `limit_violations`), not enforced.
- ``"dls"``: damped least squares Jᵀ(J Jᵀ + λ² I)⁻¹ v with a fixed λ (`damping`,
  default 0.05 [m]). Limits recorded, not enforced.
- ``"guarded"`` (default): damping scheduled by σ_min, task weights, self-motion on
  redundant arms, an optional P-penalty, and the joint speed and position limits
  enforced (`dharm.motion.controllers.guarded`).

When the guarded controller falls behind (scaled speeds, damping), the error feedback
catches up later; if the tool has not reached the path's last pose when the path's time
is over, tracking continues towards it for up to `overrun` seconds and the result says
whether it got there. The whole loop runs in one compiled call per controller
(`dharm.kernels.control`), so a run compiles only the controllers it uses.
"""

from __future__ import annotations

import functools
import inspect
import math
import warnings
from dataclasses import replace

import numpy as np

from dharm.errors import InputError
from dharm.motion import controllers as _controllers
from dharm.motion.controllers import Controller, TrackOptions
from dharm.motion.controllers import options as _options
from dharm.motion.controllers.options import (
    DAMPING,
    NULLSPACE_GAIN,
    SIGMA_DAMPING,
    TASK_WEIGHTS,
    TOL_POS,
    TOL_ROT,
)
from dharm.motion.path import Path
from dharm.motion.trajectory import Trajectory
from dharm.se3 import check_finite
from dharm.singularity.measures import watched_pairs

__all__ = [
    "CONTROLLERS",
    "TrackOptions",
    "Trajectory",
    "check_start",
    "track",
    "trajectory_from_joints",
    "watched_pairs",
]


def __getattr__(name: str):
    # The option defaults live in `dharm.motion.controllers.options` (their one home);
    # old imports from here still work, with a DeprecationWarning.
    if name in _options.__all__:
        warnings.warn(
            f"dharm.motion.tracking.{name} moved to dharm.motion.controllers.options.{name}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(_options, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: Controller names accepted by `track` (`dharm.motion.controllers.CONTROLLERS`).
CONTROLLERS = _controllers.names()
_DEFAULTS = TrackOptions()


def check_start(robot, q0, *, name: str = "q0") -> np.ndarray:
    """Return q0 checked by `Robot.check_start` (shape, finite, inside the limits)."""
    return robot.check_start(q0, name=name)


def _options_as_input_errors(func):
    # A keyword track does not know is an InputError naming it (as every bad option is),
    # not a bare TypeError; the signature itself stays the real one.
    sig = inspect.signature(func)

    @functools.wraps(func)
    def checked(*args, **kwargs):
        try:
            sig.bind(*args, **kwargs)
        except TypeError as exc:
            raise InputError(
                f"track: {exc}; expected options {list(TrackOptions.names())}"
            ) from None
        return func(*args, **kwargs)

    return checked


@_options_as_input_errors
def track(
    robot,
    path: Path,
    q0,
    controller: str | Controller = "guarded",
    *,
    options: TrackOptions | None = None,
    gain: float | None = None,
    damping: float = DAMPING,
    sigma_damping: float = SIGMA_DAMPING,
    task_weights=TASK_WEIGHTS,
    nullspace: str | None = "parallel",
    nullspace_gain: float = NULLSPACE_GAIN,
    nullspace_from: float = _DEFAULTS.nullspace_from,
    p_penalty: float = 0.0,
    p_horizon: float | None = None,
    overrun: float | None = None,
    tol_pos: float = TOL_POS,
    tol_rot: float = TOL_ROT,
    joints=None,
) -> Trajectory:
    """Track `path` from joint configuration q0 (n,) [rad, m]; return the `Trajectory`.

    Args:
        robot: the `dharm.Robot`.
        path: a `dharm.motion.Path` (its poses, twists and servo period dt).
        q0: the start (n,) [rad, m], inside the joint limits.
        controller: "pinv", "dls" or "guarded" (see the module docstring), or a
            `dharm.motion.controllers.Controller`.
        options: every option below as one `TrackOptions`; then leave the keywords out.
        gain: feedback K [1/s] (default 0.1/dt: 100 s⁻¹ at 1 kHz).
        damping: λ [m] (0.05: fixed for "dls", largest for "guarded").
        sigma_damping: σ_min where the guarded damping starts [m/rad] (0.04).
        task_weights: (6,) [x y z rx ry rz] > 0 (guarded; default position first,
            `TASK_WEIGHTS`; e.g. (1, 1, 10, 0.1, 0.1, 0.1) to keep an insertion along z).
        nullspace: "parallel" (default: keep the watched pairs apart),
            "manipulability" or None (guarded, n > 6).
        nullspace_gain: [rad²/s] (10), guarded, n > 6.
        nullspace_from: the P where the alignment objective switches on [-] (0.9).
        p_penalty: λ_P [m²/s²] (0: off) of the P-penalty λ_P·(P(q + τ q̇) − 0.9)₊²
            (guarded).
        p_horizon: τ [s] (one servo period).
        overrun: [s] (default half the path's duration; 0 for none).
        tol_pos: [m] = 1e-4, and tol_rot [rad] = 1e-3: when the last pose counts as
            reached.
        joints: the pairs the parallel index watches (default the model's).

    Returns:
        The `Trajectory` (one sample per servo cycle, the overrun included).

    Raises:
        InputError: naming the option, for an unknown controller or option, a
            non-positive gain, damping or tolerance, or both `options` and keywords.
        ShapeError, InputError: for a q0 of the wrong shape, with a NaN, or outside
            the joint limits (naming the joint).
    """
    ctl = _controllers.get(controller)
    if not isinstance(path, Path):
        raise InputError(f"path: expected a dharm.motion.Path, got {type(path).__name__}")
    given = {
        "gain": gain,
        "damping": damping,
        "sigma_damping": sigma_damping,
        "task_weights": task_weights,
        "nullspace": nullspace,
        "nullspace_gain": nullspace_gain,
        "nullspace_from": nullspace_from,
        "p_penalty": p_penalty,
        "p_horizon": p_horizon,
        "overrun": overrun,
        "tol_pos": tol_pos,
        "tol_rot": tol_rot,
        "joints": joints,
    }
    if options is None:
        o = TrackOptions(**given)
    elif not isinstance(options, TrackOptions):
        raise InputError(f"options: expected a TrackOptions, got {type(options).__name__}")
    else:
        changed = [k for k, v in given.items() if not _same(v, getattr(_DEFAULTS, k))]
        if changed:
            raise InputError(f"track: give either options= or the keywords {changed}, not both")
        o = options
    q0 = check_start(robot, q0)
    pairs = watched_pairs(robot, o.joints)
    N = len(path)
    extra = int(math.ceil(o.overrun_for(path) / path.dt - 1e-9))
    n = robot.n
    from dharm.kernels.control import options as kopt

    out = np.empty((N + extra, 2 * n + kopt.TRACK_FIGURES))
    M, status = ctl.run(robot, path, q0, o, pairs, out)
    fig = out[:M, 2 * n :]
    traj = Trajectory(
        t=np.arange(M) * path.dt,
        q=out[:M, :n].copy(),
        qd=out[:M, n : 2 * n].copy(),
        **{name: fig[:, i].copy() for i, name in enumerate(kopt.ROW_FIGURES)},
        completed=status == kopt.COMPLETED,
        reason="",
        controller=ctl.name,
        qd_max=robot.qd_max,
        qlim=robot.qlim,
    )
    return _with_reason(traj, status, path, o, ctl, robot.joint_names)


def _same(a, b) -> bool:
    # Whether a keyword was left at its default (arrays and tuples compare by value).
    if a is b:
        return True
    try:
        return bool(np.array_equal(np.asarray(a, dtype=object), np.asarray(b, dtype=object)))
    except (TypeError, ValueError):
        return False


def _with_reason(
    traj: Trajectory, status: int, path: Path, o: TrackOptions, ctl: Controller, names
) -> Trajectory:
    # Say in words how tracking ended, plus what the baselines broke.
    from dharm.kernels.control.options import COMPLETED, NON_FINITE

    end = traj.duration
    late = end - path.duration
    if status == COMPLETED:
        words = (
            f"completed at t = {end:.3f} s"
            + (f", {late:.3f} s after the path's end" if late > 0.5 * path.dt else "")
            + f" (final error {traj.pos_error[-1] * 1e3:.3g} mm, "
            f"{math.degrees(traj.rot_error[-1]):.3g}°)"
        )
    elif status == NON_FINITE:
        words = f"stopped at t = {end:.3f} s: the joint values stopped being finite (diverged)"
    else:
        sigma = traj.sigma_min[-1]
        words = (
            f"not completed: {o.overrun_for(path):.3f} s after the path's end the tool is still "
            f"{traj.pos_error[-1] * 1e3:.3g} mm and {math.degrees(traj.rot_error[-1]):.3g}° "
            f"from the last pose (tolerances {o.tol_pos * 1e3:.3g} mm, "
            f"{math.degrees(o.tol_rot):.3g}°)"
        )
        if sigma <= 0.5 * o.sigma_damping:
            words += (
                f"; σ_min = {sigma:.3g} there: stuck at a singularity, the last pose is "
                "probably out of reach (the tool stopped at the reachable end)"
            )
        elif (traj.speed_scale[-20:] < 1).any():
            words += "; the joint speed limits held it back"
        if ctl.enforces_limits:
            q_end, (lo, hi) = traj.q[-1], traj.qlim.T
            stopped = [
                names[i] for i in np.flatnonzero((q_end <= lo + 1e-9) | (q_end >= hi - 1e-9))
            ]
            if stopped:
                words += f"; {', '.join(stopped)} stopped at a position limit"
    if not ctl.enforces_limits:
        broken = []
        if traj.speed_violations:
            broken.append(
                f"{traj.speed_violations} samples over the joint speed limits "
                f"(peak {traj.peak_speed_ratio:.3g}× q̇max)"
            )
        if traj.limit_violations:
            broken.append(f"{traj.limit_violations} samples outside the joint limits")
        if broken:
            words += f"; {' and '.join(broken)}, not enforced by {traj.controller!r}"
    return replace(traj, reason=words)


def trajectory_from_joints(robot, path: Path, Q, *, controller: str = "joint plan") -> Trajectory:
    """Return the Trajectory of executing a joint plan Q (N, n) sampled on `path`'s times.

    q̇ is the step to the next sample over dt (zero at the last); errors are the tool's
    distance from each path pose; measures are evaluated at every sample.
    """
    from dharm.se3 import pose_error
    from dharm.singularity.measures import measures

    Q = robot.check_q(Q, name="Q")
    if Q.shape != (len(path), robot.n):
        raise InputError(f"Q: expected shape ({len(path)}, {robot.n}) for this path, got {Q.shape}")
    check_finite(Q, name="Q")
    qd = np.zeros_like(Q)
    qd[:-1] = np.diff(Q, axis=0) / path.dt
    dp, dr = pose_error(robot.fk(Q), path.poses)
    m = measures(robot, Q)
    completed = bool(dp[-1] <= 1e-4 and dr[-1] <= 1e-3)
    return Trajectory(
        t=path.t.copy(),
        q=Q.copy(),
        qd=qd,
        pos_error=dp,
        rot_error=dr,
        sigma_min=np.asarray(m.sigma_min),
        condition=np.asarray(m.condition),
        parallel_index=np.asarray(m.parallel_index),
        damping=np.zeros(len(path)),
        speed_scale=np.ones(len(path)),
        completed=completed,
        reason=("completed" if completed else "not completed")
        + f": the joint plan ends {dp[-1] * 1e3:.3g} mm and {math.degrees(dr[-1]):.3g}° from the last pose",
        controller=controller,
        qd_max=robot.qd_max.copy(),
        qlim=robot.qlim.copy(),
    )
