"""Cartesian paths sampled at a servo period: the poses a tool should follow in time.

Constructors: `line` (straight, orientation slerp), `arc` (circle through three points),
`dharm.motion.blend.waypoints` (straight segments with blended corners) and
`concatenate` (paths end to start on one time axis). Every constructor checks its input
here, at the edge, and raises `InputError` (a `DharmError`) naming the argument.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError, ShapeError
from dharm.se3 import check_array, check_pose

#: Default servo period [s].
SERVO_PERIOD = 0.001
#: Most samples one path may hold (5000 s at 1 kHz): a guard against a dt far too small.
MAX_SAMPLES = 5_000_000
#: Largest ds/dτ of each timing law: a move of length L at peak speed v lasts peak·L/v.
PEAK_RATE = {"minjerk": 1.875, "trapezoid": 1.25, "linear": 1.0}
#: Two points closer than this [m] (relative to their size) count as one.
COINCIDENT = 1e-9
#: Three points whose chords make an angle with |sin| below this are collinear [-].
COLLINEAR = 1e-9
#: Largest gap [m, and -] between one path's last pose and the next one's first.
CONTINUITY = 1e-9


@dataclass(frozen=True)
class Path:
    """A timed Cartesian path.

    t (N,) [s], starting at 0, spaced by dt; poses (N, 4, 4) T_base_tool;
    twists (N, 6) the desired tool velocity [vx vy vz wx wy wz] in base axes [m/s, rad/s]
    (the linear part is the velocity of the tool origin).
    """

    __repr__ = short_repr

    t: np.ndarray
    poses: np.ndarray
    twists: np.ndarray
    dt: float

    def __post_init__(self):
        N = len(self.t)
        if N < 2 or self.poses.shape != (N, 4, 4) or self.twists.shape != (N, 6):
            raise InputError(
                f"path: expected t (N,), poses (N, 4, 4), twists (N, 6) with N ≥ 2, got "
                f"{np.shape(self.t)}, {np.shape(self.poses)}, {np.shape(self.twists)}"
            )
        for name in ("t", "poses", "twists"):
            a = np.array(getattr(self, name), dtype=np.float64)
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    @property
    def duration(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    def resample(self, n: int) -> Path:
        """Return the path at `n` samples evenly spaced over the same duration (n ≥ 2).

        Positions and twists are interpolated linearly between neighbouring samples,
        orientations by slerp; dt becomes duration / (n − 1). Raises InputError for a bad n.
        """
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or not 2 <= n <= MAX_SAMPLES:
            raise InputError(f"n: expected an integer in [2, {MAX_SAMPLES}], got {n!r}")
        from scipy.spatial.transform import Rotation, Slerp

        t = np.linspace(0.0, self.duration, int(n))
        poses = np.zeros((len(t), 4, 4))
        poses[:, :3, :3] = Slerp(self.t, Rotation.from_matrix(self.poses[:, :3, :3]))(t).as_matrix()
        for k in range(3):
            poses[:, k, 3] = np.interp(t, self.t, self.poses[:, k, 3])
        poses[:, 3, 3] = 1.0
        twists = np.stack([np.interp(t, self.t, self.twists[:, k]) for k in range(6)], axis=1)
        return Path(t, poses, twists, self.duration / (len(t) - 1))

    def __len__(self) -> int:
        return len(self.t)


def timing_law(tau: np.ndarray, law: str) -> tuple[np.ndarray, np.ndarray]:
    """Return (s, ds/dτ) of a timing law on τ ∈ [0, 1].

    "minjerk": 10τ³ − 15τ⁴ + 6τ⁵ (zero speed and acceleration at both ends);
    "trapezoid": constant acceleration over the first and last 20 %, cruise between;
    "linear": s = τ (constant speed, for segments inside a longer motion).
    """
    if law == "minjerk":
        return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2
    if law == "trapezoid":
        ta = 0.2  # acceleration phase, fraction of the duration
        vmax = 1.0 / (1.0 - ta)
        s = np.where(
            tau < ta,
            0.5 * vmax / ta * tau**2,
            np.where(tau > 1 - ta, 1 - 0.5 * vmax / ta * (1 - tau) ** 2, vmax * (tau - ta / 2)),
        )
        ds = np.where(
            tau < ta, vmax / ta * tau, np.where(tau > 1 - ta, vmax / ta * (1 - tau), vmax)
        )
        return s, ds
    if law == "linear":
        return tau.copy(), np.ones_like(tau)
    raise InputError(f"timing: expected 'minjerk', 'trapezoid' or 'linear', got {law!r}")


def peak_rate(law: str) -> float:
    """Return the largest ds/dτ of a timing law (minjerk 1.875, trapezoid 1.25, linear 1)."""
    if not isinstance(law, str) or law not in PEAK_RATE:
        raise InputError(f"timing: expected 'minjerk', 'trapezoid' or 'linear', got {law!r}")
    return PEAK_RATE[law]


def check_positive(value, *, name: str, unit: str) -> float:
    """Return `value` as a float after checking it is a finite number > 0 [unit]."""
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not math.isfinite(value)
        or value <= 0
    ):
        raise InputError(f"{name}: expected a positive number [{unit}], got {value!r}")
    return float(value)


def _check_timing(duration, dt) -> int:
    # Returns the number of samples; the last one falls within dt/2 of the duration.
    duration = check_positive(duration, name="duration", unit="s")
    dt = check_positive(dt, name="dt", unit="s")
    if dt > duration:
        raise InputError(f"dt: expected a servo period ≤ the duration {duration} s, got {dt}")
    if duration / dt >= MAX_SAMPLES:
        raise InputError(
            f"dt: {dt} s over {duration} s gives more than {MAX_SAMPLES} samples; "
            "expected a servo period such as 0.001 s"
        )
    return int(round(duration / dt)) + 1


def timed_samples(duration, dt, timing) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (t [s], s, ds/dt [1/s]): the sample times and the path parameter s ∈ [0, 1].

    Raises InputError for a duration or period that is not positive, or an unknown timing.
    """
    peak_rate(timing)
    N = _check_timing(duration, dt)
    t = np.arange(N) * float(dt)
    s, ds = timing_law(t / t[-1], timing)
    return t, s, ds / t[-1]


def _pose_pair(T_start, T_end) -> tuple[np.ndarray, np.ndarray]:
    A = check_pose(T_start, name="T_start")
    B = check_pose(T_end, name="T_end")
    for name, T in (("T_start", A), ("T_end", B)):
        if T.shape != (4, 4):
            raise ShapeError(f"{name}: expected one pose (4, 4), got shape {T.shape}")
    return A, B


def rotation_between(R_a, R_b) -> np.ndarray:
    """Return the rotation vector φ (..., 3) [rad] with R_b = R_a · Exp(φ) (φ in R_a's axes)."""
    from scipy.spatial.transform import Rotation

    a = np.asarray(R_a, dtype=np.float64)
    b = np.asarray(R_b, dtype=np.float64)
    lead = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    ra = Rotation.from_matrix(np.broadcast_to(a, lead + (3, 3)).reshape(-1, 3, 3))
    rb = Rotation.from_matrix(np.broadcast_to(b, lead + (3, 3)).reshape(-1, 3, 3))
    return (ra.inv() * rb).as_rotvec().reshape(lead + (3,))


def slerp(R_a, phi, s, sdot) -> tuple[np.ndarray, np.ndarray]:
    """Return rotations R_a · Exp(s φ) (N, 3, 3) and their angular velocity in base axes (N, 3).

    R_a (3, 3) or (N, 3, 3), φ (3,) or (N, 3) [rad] in R_a's axes, s (N,) [-], sdot (N,)
    [1/s]. The angular velocity is R_a φ ṡ [rad/s]: the slerp turns about one fixed axis.
    """
    from scipy.spatial.transform import Rotation

    s = np.asarray(s, dtype=np.float64)
    phi = np.broadcast_to(phi, s.shape + (3,))
    R = np.asarray(R_a) @ Rotation.from_rotvec(s[:, None] * phi).as_matrix()
    w = np.asarray(sdot)[:, None] * (np.asarray(R_a) @ phi[..., None])[..., 0]
    return R, w


def assemble_path(t, p, R, v, w, dt) -> Path:
    """Return the Path of positions p (N, 3) [m], rotations R (N, 3, 3) and twists v, w (N, 3)."""
    poses = np.zeros((len(t), 4, 4))
    poses[:, :3, :3] = R
    poses[:, :3, 3] = p
    poses[:, 3, 3] = 1.0
    return Path(t=t, poses=poses, twists=np.concatenate([v, w], axis=1), dt=float(dt))


def line(
    T_start, T_end, duration: float, *, dt: float = SERVO_PERIOD, timing: str = "minjerk"
) -> Path:
    """Return a straight line from T_start to T_end: position linear, orientation slerp.

    duration [s], dt the servo period [s]; `timing` is a law of `timing_law`.
    """
    A, B = _pose_pair(T_start, T_end)
    t, s, sdot = timed_samples(duration, dt, timing)
    dp = B[:3, 3] - A[:3, 3]
    R, w = slerp(A[:3, :3], rotation_between(A[:3, :3], B[:3, :3]), s, sdot)
    return assemble_path(t, A[:3, 3] + s[:, None] * dp, R, sdot[:, None] * dp, w, dt)


@dataclass(frozen=True)
class Circle:
    """The circle through three points, travelled from the first through the second.

    center (3,) [m], radius [m], u1, u2 (3,) orthonormal in-plane axes (u1 towards the
    first point, u2 the direction of travel there), normal (3,) = u1 × u2, angle (0, 2π)
    [rad] swept from the first point to the third.
    """

    __repr__ = short_repr

    center: np.ndarray
    radius: float
    u1: np.ndarray
    u2: np.ndarray
    normal: np.ndarray
    angle: float

    @property
    def length(self) -> float:
        """Arc length from the first point to the third [m]."""
        return self.radius * self.angle

    def point(self, theta) -> np.ndarray:
        """Return the points (..., 3) [m] at angles θ (...) [rad] from the first point."""
        th = np.asarray(theta, dtype=np.float64)[..., None]
        return self.center + self.radius * (np.cos(th) * self.u1 + np.sin(th) * self.u2)


def circle_through(p_start, p_via, p_end) -> Circle:
    """Return the circle through three points (3,) [m], or raise InputError.

    Raises InputError when two points coincide or the three are collinear (no unique
    circle).
    """
    pts = [
        check_array(p, name=name, shape_tail=(3,))
        for name, p in (("p_start", p_start), ("p_via", p_via), ("p_end", p_end))
    ]
    for name, p in zip(("p_start", "p_via", "p_end"), pts, strict=True):
        if p.shape != (3,):
            raise ShapeError(f"{name}: expected one point (3,), got shape {p.shape}")
    p0, pv, p1 = pts
    size = max(1.0, *(float(np.abs(p).max()) for p in pts))
    for (na, a), (nb, b) in (
        (("start", p0), ("via", pv)),
        (("via", pv), ("end", p1)),
        (("start", p0), ("end", p1)),
    ):
        if np.linalg.norm(a - b) <= COINCIDENT * size:
            raise InputError(
                f"arc: the {na} and {nb} points coincide ({a.tolist()}); "
                "expected three distinct points"
            )
    a, b = pv - p0, p1 - p0
    n = np.cross(a, b)
    nn = float(np.linalg.norm(n))
    if nn <= COLLINEAR * np.linalg.norm(a) * np.linalg.norm(b):
        raise InputError(
            "arc: the start, via and end points are collinear; expected three points "
            "that fix one circle"
        )
    center = p0 + np.cross(a @ a * b - b @ b * a, n) / (2.0 * nn**2)
    radius = float(np.linalg.norm(p0 - center))
    normal = n / nn  # start → via → end runs counter-clockwise about this normal
    u1 = (p0 - center) / radius
    u2 = np.cross(normal, u1)
    e = p1 - center
    angle = float(np.arctan2(e @ u2, e @ u1)) % (2.0 * math.pi)
    return Circle(center, radius, u1, u2, normal, angle)


def arc(
    T_start,
    p_via,
    T_end,
    duration: float,
    *,
    dt: float = SERVO_PERIOD,
    timing: str = "minjerk",
) -> Path:
    """Return the circular arc from T_start's position through p_via (3,) [m] to T_end's.

    Orientation slerps from T_start to T_end with the same timing. duration [s], dt the
    servo period [s], `timing` a law of `timing_law`. Raises InputError when two of the
    three points coincide or they are collinear.
    """
    A, B = _pose_pair(T_start, T_end)
    c = circle_through(A[:3, 3], p_via, B[:3, 3])
    t, s, sdot = timed_samples(duration, dt, timing)
    theta = s * c.angle
    p = c.point(theta)
    p[0], p[-1] = A[:3, 3], B[:3, 3]  # exact ends; the circle passes them to rounding
    tangent = -np.sin(theta)[:, None] * c.u1 + np.cos(theta)[:, None] * c.u2
    v = (c.radius * c.angle * sdot)[:, None] * tangent
    R, w = slerp(A[:3, :3], rotation_between(A[:3, :3], B[:3, :3]), s, sdot)
    return assemble_path(t, p, R, v, w, dt)


def concatenate(*paths: Path) -> Path:
    """Return one path running `paths` one after another on a single time axis.

    Each path must start where the previous one ends (poses equal to 1e-9) and all must
    share one servo period dt. The joint sample keeps the earlier path's twist (a path
    timed with "minjerk" or "trapezoid" ends and starts at rest, so both agree).
    """
    if not paths:
        raise InputError("concatenate: expected at least one Path, got none")
    for k, p in enumerate(paths):
        if not isinstance(p, Path):
            raise InputError(f"paths[{k}]: expected a Path, got {type(p).__name__}")
    dt = paths[0].dt
    for k, p in enumerate(paths[1:], start=1):
        if abs(p.dt - dt) > 1e-12 * dt:
            raise InputError(f"paths[{k}]: expected the servo period dt = {dt} s, got {p.dt} s")
        gap = float(np.abs(p.poses[0] - paths[k - 1].poses[-1]).max())
        if not gap <= CONTINUITY:
            raise InputError(
                f"paths[{k}]: starts {gap:.3g} away from the end of paths[{k - 1}]; "
                f"expected the same pose to {CONTINUITY:g}"
            )
    poses = np.concatenate([paths[0].poses] + [p.poses[1:] for p in paths[1:]])
    twists = np.concatenate([paths[0].twists] + [p.twists[1:] for p in paths[1:]])
    return Path(t=np.arange(len(poses)) * dt, poses=poses, twists=twists, dt=dt)
