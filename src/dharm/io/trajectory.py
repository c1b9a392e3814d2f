"""Joint trajectory files: CSV (written and read) and the ROS `trajectory_msgs/JointTrajectory` layout as JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass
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


def write_mat(path, t, q, qd, joint_names) -> Path:
    """Write a MATLAB .mat file with t (N×1) [s], q, qd (N×n) and joint_names (cell); return the path."""
    from dharm.io.matlab import write_mat as _write

    t, q, qd = _check(t, q, qd)
    return _write(path, {"t": t[:, None], "q": q, "qd": qd, "joint_names": list(joint_names)})


def joint_trajectory_message(t, q, qd, joint_names, frame_id: str = "base_link") -> dict:
    """Return a dict in the layout of ROS trajectory_msgs/JointTrajectory.

    Each point has positions [rad, m], velocities [rad/s, m/s] and time_from_start
    as {sec, nanosec}.
    """
    t, q, qd = _check(t, q, qd)
    points = []
    for k in range(len(t)):
        # Round to whole nanoseconds first, so 0.9999999999 s is (1, 0), never (0, 10**9).
        sec, nanosec = divmod(int(round(t[k] * 1e9)), 10**9)
        points.append(
            {
                "positions": q[k].tolist(),
                "velocities": qd[k].tolist(),
                "accelerations": [],
                "effort": [],
                "time_from_start": {"sec": sec, "nanosec": nanosec},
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


@dataclass(frozen=True)
class JointTrajectory:
    """A joint trajectory read from a file: t (N,) [s], q and qd (N, n), the joint names."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    joint_names: tuple[str, ...]
    source: str = ""


def read_csv(path) -> JointTrajectory:
    """Read a CSV written by `write_csv` (columns t, q_<joint>…, qd_<joint>…).

    The qd columns may be missing (then qd is the finite-difference rate of q). Raises
    InputError naming the file and what is wrong: no such file, a missing t or q column,
    a cell that is not a number, fewer than two rows, times that do not increase.
    """
    p = Path(path)
    where = str(p)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{where}: expected a trajectory CSV file, got no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: cannot read the trajectory CSV ({exc})") from None
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        raise InputError(f"{where}: expected a header line t,q_J1,…, got an empty file")
    header = [h.strip() for h in lines[0].split(",")]
    if header[0] != "t" or not any(h.startswith("q_") for h in header):
        raise InputError(
            f"{where}: header: expected columns t, q_<joint>…, qd_<joint>…, got {lines[0]!r}"
        )
    names = tuple(h[2:] for h in header if h.startswith("q_"))
    rows = []
    for k, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(f"{where}: line {k}: expected {len(header)} values, got {len(cells)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise InputError(f"{where}: line {k}: expected numbers, got {line!r}") from None
    if len(rows) < 2:
        raise InputError(f"{where}: expected at least two rows of samples, got {len(rows)}")
    data = np.array(rows)
    if not np.isfinite(data).all():
        k = int(np.argmax(~np.isfinite(data).all(axis=1))) + 2
        raise InputError(f"{where}: line {k}: expected finite numbers, got NaN or inf")
    t = data[:, 0]
    if (np.diff(t) <= 0).any():
        k = int(np.argmax(np.diff(t) <= 0)) + 3
        raise InputError(f"{where}: line {k}: expected increasing times t, got {t[k - 2]!r}")
    q = data[:, [header.index(f"q_{j}") for j in names]]
    if all(f"qd_{j}" in header for j in names):
        qd = data[:, [header.index(f"qd_{j}") for j in names]]
    else:
        qd = np.gradient(q, t, axis=0)
    return JointTrajectory(t, q, qd, names, where)
