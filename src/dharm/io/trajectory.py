"""Joint trajectory export: CSV and the ROS `trajectory_msgs/JointTrajectory` layout as JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from dharm.errors import InputError
from dharm.io.atomic import atomic_path, write_text


def _check(t, q, qd):
    t = np.asarray(t, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    qd = np.asarray(qd, dtype=np.float64)
    if t.ndim != 1 or q.ndim != 2 or q.shape[0] != t.shape[0] or qd.shape != q.shape:
        raise InputError(
            f"trajectory: expected t (N,), q (N, n), qd (N, n), got {t.shape}, {q.shape}, {qd.shape}"
        )
    if not (np.isfinite(t).all() and np.isfinite(q).all() and np.isfinite(qd).all()):
        raise InputError("trajectory: expected finite values, got NaN or inf")
    return t, q, qd


def write_csv(path, t, q, qd, joint_names) -> Path:
    """Write columns t [s], q_<joint> [rad or m], qd_<joint> [rad/s or m/s]; return the path."""
    t, q, qd = _check(t, q, qd)
    header = ["t"] + [f"q_{j}" for j in joint_names] + [f"qd_{j}" for j in joint_names]
    data = np.column_stack([t, q, qd])
    p = Path(path)
    with atomic_path(p) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
    return p


def joint_trajectory_message(t, q, qd, joint_names, frame_id: str = "base_link") -> dict:
    """Return a dict in the layout of ROS trajectory_msgs/JointTrajectory.

    Each point has positions [rad, m], velocities [rad/s, m/s] and time_from_start
    as {sec, nanosec}.
    """
    t, q, qd = _check(t, q, qd)
    points = []
    for k in range(len(t)):
        sec = math.floor(t[k])
        points.append(
            {
                "positions": q[k].tolist(),
                "velocities": qd[k].tolist(),
                "accelerations": [],
                "effort": [],
                "time_from_start": {"sec": int(sec), "nanosec": int(round((t[k] - sec) * 1e9))},
            }
        )
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame_id},
        "joint_names": list(joint_names),
        "points": points,
    }


def write_ros_json(path, t, q, qd, joint_names) -> Path:
    """Write the JointTrajectory message as JSON; return the path."""
    message = joint_trajectory_message(t, q, qd, joint_names)
    return write_text(path, json.dumps(message, allow_nan=False))
