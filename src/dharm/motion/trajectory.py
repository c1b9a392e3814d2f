"""`Trajectory`: a tracked (or executed) joint trajectory and its headline figures."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm._views import view

__all__ = ["Trajectory"]


def _extreme(of: str, doc: str, reduce=np.max) -> property:
    """Return a read-only property: `reduce` (largest by default) of the array `of`, a float."""

    def get(self) -> float:
        return float(reduce(getattr(self, of)))

    return property(get, doc=doc)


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

    # The headline extremes: one reduction of an array above, as a float.
    peak_speed_ratio = _extreme(
        "speed_ratio",
        "Largest |q̇_i| / q̇max_i over samples and joints [-]; > 1 breaks a speed limit.",
    )
    peak_pos_error = _extreme("pos_error", "Largest position tracking error [m].")
    peak_rot_error = _extreme("rot_error", "Largest orientation tracking error [rad].")
    peak_jitter = _extreme(
        "jitter", "Largest per-joint RMS joint acceleration (`jitter`) [rad/s²]."
    )
    peak_parallel_index = _extreme(
        "parallel_index", "Largest parallel index P met along the trajectory [-]."
    )
    min_sigma = _extreme(
        "sigma_min", "Smallest σ_min met along the trajectory [mixed m/rad, rad/rad].", np.min
    )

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
        """A notebook shows the figures and the profiles (drawn by `dharm.viz.views`)."""
        return view(self, "text/html")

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
