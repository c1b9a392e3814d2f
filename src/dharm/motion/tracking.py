"""Resolved-rate tracking of a Cartesian path at its servo period, with three controllers.

Every servo cycle k the controller compares the tool pose of q with the path's pose k,
e = [p* − p; log(R* Rᵀ)] (base axes, [m] and [rad]), asks for the twist
v = twist_k + K·e (feed-forward plus error feedback) and integrates
q ← q + q̇·dt with q̇ from one of

- ``"pinv"``: the plain pseudo-inverse J⁺ v, the naive baseline. Limits are recorded
  (see `Trajectory.speed_violations`, `limit_violations`), not enforced.
- ``"dls"``: damped least squares Jᵀ(J Jᵀ + λ² I)⁻¹ v with a fixed λ (`damping`,
  default 0.05 [m]). Limits recorded, not enforced.
- ``"guarded"`` (default): damping scheduled by σ_min (λ² = 0 for σ_min ≥ `sigma_damping`,
  rising smoothly to `damping`² at σ_min = 0), task weights W (`task_weights`) so that
  the heavily weighted axes keep their accuracy when the damping trades error for speed,
  self-motion on redundant arms (n > 6) that keeps the watched axis pairs apart
  (`nullspace="parallel"`, from P = `nullspace_from`; `dharm.kernels.nullspace`) at up
  to half the speed limits and never at the task's expense (inside the damping zone,
  σ_min < `sigma_damping`, it climbs the manipulability instead: near a rank loss the
  arm's own σ_min matters more than a spent redundancy), an optional P-penalty
  (`p_penalty`, seed 000 §3.2: holds the arm back from an alignment, trading accuracy),
  and the joint speed
  and position limits enforced: q̇ is scaled uniformly (its direction kept) so that
  max |q̇_i|/q̇max_i ≤ 1, and a joint at a position limit stops there while the others
  take over its share of the task.

When the guarded controller falls behind (scaled speeds, damping), the error feedback
catches up later; if the tool has not reached the path's last pose when the path's time
is over, tracking continues towards it for up to `overrun` seconds and the result says
whether it got there. The whole loop runs in one compiled call
(`dharm.kernels.control.track`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError, ShapeError
from dharm.motion.path import Path, check_positive
from dharm.se3 import as_real_array, check_finite
from dharm.singularity.measures import watched_pairs

__all__ = [
    "CONTROLLERS",
    "Trajectory",
    "check_start",
    "check_task_weights",
    "track",
    "watched_pairs",
]

#: Controller names accepted by `track`.
CONTROLLERS = ("pinv", "dls", "guarded")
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

_OPTIONS = (
    "gain",
    "damping",
    "sigma_damping",
    "task_weights",
    "nullspace",
    "nullspace_gain",
    "nullspace_from",
    "p_penalty",
    "p_horizon",
    "overrun",
    "tol_pos",
    "tol_rot",
    "joints",
)


@dataclass(frozen=True)
class Trajectory:
    """A tracked joint trajectory, sample k at time t[k] = k·dt.

    t (M,) [s]; q (M, n) [rad, m]; qd (M, n) the joint velocity commanded from sample k to
    k + 1 [rad/s, m/s] (zero at the last sample: the arm is told to stop); pos_error (M,)
    [m] and rot_error (M,) [rad]: the tool's distance and rotation angle from the path's
    pose k (its last pose after the path's end); sigma_min, condition, parallel_index (M,)
    the singularity measures of q[k]; damping (M,) the λ used [m]; speed_scale (M,) the
    uniform factor applied to keep the speed limits (1: none). M exceeds the path's N
    when tracking ran into the overrun. completed: the tool reached the last pose within
    the tolerances; reason says how tracking ended, in words; controller: its name;
    qd_max (n,) and qlim (n, 2): the robot's limits, for the summary figures.
    """

    __repr__ = short_repr

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    pos_error: np.ndarray
    rot_error: np.ndarray
    sigma_min: np.ndarray
    condition: np.ndarray
    parallel_index: np.ndarray
    damping: np.ndarray
    speed_scale: np.ndarray
    completed: bool
    reason: str
    controller: str
    qd_max: np.ndarray
    qlim: np.ndarray

    @property
    def speed_ratio(self) -> np.ndarray:
        """|q̇_i| / q̇max_i per sample and joint (M, n) [-]."""
        return np.abs(self.qd) / self.qd_max

    @property
    def peak_speed_ratio(self) -> float:
        """Largest |q̇_i| / q̇max_i over samples and joints [-]; > 1 breaks a speed limit."""
        return float(self.speed_ratio.max())

    @property
    def peak_pos_error(self) -> float:
        """Largest position tracking error [m]."""
        return float(self.pos_error.max())

    @property
    def peak_rot_error(self) -> float:
        """Largest orientation tracking error [rad]."""
        return float(self.rot_error.max())

    @property
    def jitter(self) -> np.ndarray:
        """RMS joint acceleration per joint (n,) [rad/s², m/s²]: how smoothly q̇ changes.

        From the commanded velocities, (q̇[k+1] − q̇[k]) / dt over the commands (the final
        stop command, q̇ = 0 at the last sample, left out); zeros when fewer than three
        samples.
        """
        qd = self.qd[:-1]
        if len(qd) < 2:
            return np.zeros(self.qd.shape[1])
        dt = float(self.t[1] - self.t[0])
        return np.sqrt(np.mean((np.diff(qd, axis=0) / dt) ** 2, axis=0))

    @property
    def peak_jitter(self) -> float:
        """Largest per-joint RMS joint acceleration (`jitter`) [rad/s²]."""
        return float(self.jitter.max())

    @property
    def peak_parallel_index(self) -> float:
        """Largest parallel index P met along the trajectory [-]."""
        return float(self.parallel_index.max())

    @property
    def min_sigma(self) -> float:
        """Smallest σ_min met along the trajectory [mixed m/rad, rad/rad]."""
        return float(self.sigma_min.min())

    @property
    def speed_violations(self) -> int:
        """Number of samples where some joint exceeds its speed limit (by more than 1e-9)."""
        return int((self.speed_ratio > 1.0 + 1e-9).any(axis=1).sum())

    @property
    def limit_violations(self) -> int:
        """Number of samples where some joint is outside its position limits (by 1e-9)."""
        lo, hi = self.qlim[:, 0] - 1e-9, self.qlim[:, 1] + 1e-9
        return int(((self.q < lo) | (self.q > hi)).any(axis=1).sum())

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    def _repr_html_(self) -> str:
        """A notebook shows the figures and the profiles (`dharm.viz.notebook`)."""
        from dharm.viz.notebook import trajectory_html

        return trajectory_html(self)

    def summary(self) -> dict:
        """Return the headline figures as plain Python values (for tables and JSON)."""
        return {
            "controller": self.controller,
            "completed": self.completed,
            "peak_speed_ratio": self.peak_speed_ratio,
            "peak_pos_error": self.peak_pos_error,
            "peak_rot_error": self.peak_rot_error,
            "min_sigma": self.min_sigma,
            "peak_parallel_index": self.peak_parallel_index,
            "jitter": self.jitter.tolist(),
            "peak_jitter": self.peak_jitter,
            "speed_violations": self.speed_violations,
            "limit_violations": self.limit_violations,
            "duration": self.duration,
            "reason": self.reason,
        }


def check_start(robot, q0, *, name: str = "q0") -> np.ndarray:
    """Return q0 checked by `Robot.check_start` (shape, finite, inside the limits)."""
    return robot.check_start(q0, name=name)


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


def _options(path: Path, options: dict) -> dict:
    unknown = sorted(set(options) - set(_OPTIONS))
    if unknown:
        raise InputError(f"track: unknown option(s) {unknown}; expected some of {list(_OPTIONS)}")
    dt = path.dt
    o = {}
    gain = options.get("gain")
    o["gain"] = (
        GAIN_PER_CYCLE / dt if gain is None else check_positive(gain, name="gain", unit="1/s")
    )
    o["damping"] = check_positive(options.get("damping", DAMPING), name="damping", unit="m")
    o["sigma_damping"] = check_positive(
        options.get("sigma_damping", SIGMA_DAMPING), name="sigma_damping", unit="m/rad"
    )
    o["task_weights"] = check_task_weights(options.get("task_weights", TASK_WEIGHTS))
    kind = options.get("nullspace", "parallel")
    if not (kind is None or (isinstance(kind, str) and kind in NULLSPACE)):
        raise InputError(f"nullspace: expected 'parallel', 'manipulability' or None, got {kind!r}")
    o["nullspace"] = NULLSPACE[kind]
    o["nullspace_gain"] = check_positive(
        options.get("nullspace_gain", NULLSPACE_GAIN), name="nullspace_gain", unit="rad/s"
    )
    from dharm.kernels.nullspace import P_ON

    p_on = options.get("nullspace_from", P_ON)
    if not (_is_number(p_on) and 0.0 <= p_on < 1.0):
        raise InputError(f"nullspace_from: expected a parallel index in [0, 1), got {p_on!r}")
    o["nullspace_from"] = float(p_on)
    penalty = options.get("p_penalty", 0.0)
    if not (_is_number(penalty) and 0.0 <= penalty < math.inf):
        raise InputError(f"p_penalty: expected a weight ≥ 0 [m²/s²], got {penalty!r}")
    o["p_penalty"] = float(penalty)
    o["p_horizon"] = check_positive(
        options.get("p_horizon", P_HORIZON_CYCLES * dt), name="p_horizon", unit="s"
    )
    overrun = options.get("overrun")
    if overrun is None:
        o["overrun"] = OVERRUN_FRACTION * path.duration
    elif overrun == 0 and not isinstance(overrun, bool):
        o["overrun"] = 0.0
    else:
        o["overrun"] = check_positive(overrun, name="overrun", unit="s")
    o["tol_pos"] = check_positive(options.get("tol_pos", TOL_POS), name="tol_pos", unit="m")
    o["tol_rot"] = check_positive(options.get("tol_rot", TOL_ROT), name="tol_rot", unit="rad")
    o["joints"] = options.get("joints")
    return o


def track(robot, path: Path, q0, controller: str = "guarded", **options) -> Trajectory:
    """Track `path` from joint configuration q0 (n,) [rad, m]; return the `Trajectory`.

    controller: "pinv", "dls" or "guarded" (see the module docstring). Options:
    gain K [1/s] (default 0.1/dt: 100 s⁻¹ at 1 kHz); damping λ [m] (0.05: fixed for
    "dls", largest for "guarded"); sigma_damping [m/rad] (0.04: σ_min where the guarded
    damping starts); task_weights (6,) [x y z rx ry rz] > 0 (guarded; default position
    first, `TASK_WEIGHTS`; e.g. (1, 1, 10, 0.1, 0.1, 0.1) to keep an insertion along z);
    nullspace "parallel" (default: keep the watched pairs apart) | "manipulability" |
    None, nullspace_gain [rad²/s] (10) and nullspace_from [-] (0.9: the P where the
    alignment objective switches on) (guarded, n > 6); p_penalty λ_P [m²/s²] (0: off)
    and p_horizon τ [s] (one servo period): the P-penalty λ_P·(P(q + τ q̇) − 0.9)₊²
    (guarded);
    overrun [s] (default half the path's duration; 0 for none); tol_pos [m] = 1e-4 and
    tol_rot [rad] = 1e-3 (when the last pose counts as reached); joints: the pairs the
    parallel index watches (default the model's).

    Raises InputError (naming the option) for an unknown controller or option, a
    non-positive gain, damping or tolerance, and ShapeError/InputError for a q0 of the
    wrong shape, with a NaN, or outside the joint limits (naming the joint).
    """
    from dharm.kernels import control, nullspace

    if not isinstance(controller, str) or controller not in CONTROLLERS:
        raise InputError(f"controller: expected one of {list(CONTROLLERS)}, got {controller!r}")
    if not isinstance(path, Path):
        raise InputError(f"path: expected a dharm.motion.Path, got {type(path).__name__}")
    o = _options(path, options)
    q0 = check_start(robot, q0)
    mode = CONTROLLERS.index(controller)
    weights = o["task_weights"] if controller == "guarded" else np.ones(6)
    params = np.zeros(control.TRACK_PARAMS)
    params[control.T_GAIN] = o["gain"]
    params[control.T_DAMPING] = o["damping"]
    params[control.T_SIGMA_DAMPING] = o["sigma_damping"]
    params[control.T_NULL_GAIN] = o["nullspace_gain"]
    params[control.T_TOL_POS] = o["tol_pos"]
    params[control.T_TOL_ROT] = o["tol_rot"]
    params[control.T_RCOND] = RCOND
    params[control.T_NULL_ALPHA], params[control.T_NULL_BETA] = o["nullspace"]
    params[control.T_P_ON] = o["nullspace_from"]
    params[control.T_NULL_SHARE] = nullspace.SPEED_SHARE
    params[control.T_P_PENALTY] = o["p_penalty"]
    params[control.T_P_HORIZON] = o["p_horizon"]
    N = len(path)
    extra = int(math.ceil(o["overrun"] / path.dt - 1e-9))
    n = robot.n
    out = np.empty((N + extra, 2 * n + control.TRACK_FIGURES))
    M, status = control.track(
        robot.F,
        robot.joint_codes,
        watched_pairs(robot, o["joints"]),
        np.ascontiguousarray(path.poses),
        np.ascontiguousarray(path.twists),
        float(path.dt),
        q0,
        mode,
        params,
        np.sqrt(weights),
        robot.qd_max,
        robot.qlim,
        out,
    )
    t = np.arange(M) * path.dt
    fig = out[:M, 2 * n :]
    completed = status == control.COMPLETED
    traj = Trajectory(
        t=t,
        q=out[:M, :n].copy(),
        qd=out[:M, n : 2 * n].copy(),
        pos_error=fig[:, control.F_POS].copy(),
        rot_error=fig[:, control.F_ROT].copy(),
        sigma_min=fig[:, control.F_SIGMA].copy(),
        condition=fig[:, control.F_COND].copy(),
        parallel_index=fig[:, control.F_P].copy(),
        damping=fig[:, control.F_DAMPING].copy(),
        speed_scale=fig[:, control.F_SCALE].copy(),
        completed=completed,
        reason="",
        controller=controller,
        qd_max=robot.qd_max,
        qlim=robot.qlim,
    )
    return _with_reason(traj, status, path, o, control, robot.joint_names)


def _with_reason(traj: Trajectory, status: int, path: Path, o: dict, control, names) -> Trajectory:
    # Say in words how tracking ended, plus what the baselines broke.
    from dataclasses import replace

    end = traj.duration
    late = end - path.duration
    if status == control.COMPLETED:
        words = (
            f"completed at t = {end:.3f} s"
            + (f", {late:.3f} s after the path's end" if late > 0.5 * path.dt else "")
            + f" (final error {traj.pos_error[-1] * 1e3:.3g} mm, "
            f"{math.degrees(traj.rot_error[-1]):.3g}°)"
        )
    elif status == control.NON_FINITE:
        words = f"stopped at t = {end:.3f} s: the joint values stopped being finite (diverged)"
    else:
        sigma = traj.sigma_min[-1]
        words = (
            f"not completed: {o['overrun']:.3f} s after the path's end the tool is still "
            f"{traj.pos_error[-1] * 1e3:.3g} mm and {math.degrees(traj.rot_error[-1]):.3g}° "
            f"from the last pose (tolerances {o['tol_pos'] * 1e3:.3g} mm, "
            f"{math.degrees(o['tol_rot']):.3g}°)"
        )
        if sigma <= 0.5 * o["sigma_damping"]:
            words += (
                f"; σ_min = {sigma:.3g} there: stuck at a singularity, the last pose is "
                "probably out of reach (the tool stopped at the reachable end)"
            )
        elif (traj.speed_scale[-20:] < 1).any():
            words += "; the joint speed limits held it back"
        if traj.controller == "guarded":
            q_end, (lo, hi) = traj.q[-1], traj.qlim.T
            stopped = [
                names[i] for i in np.flatnonzero((q_end <= lo + 1e-9) | (q_end >= hi - 1e-9))
            ]
            if stopped:
                words += f"; {', '.join(stopped)} stopped at a position limit"
    if traj.controller != "guarded":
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
