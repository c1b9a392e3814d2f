"""The judge of a path check: the criteria a trajectory must meet, and the verdict."""

from __future__ import annotations

import numpy as np

from dharm.motion.tracking import Trajectory

#: Largest position tracking error of a safe trajectory [m].
MAX_POS_ERROR = 1e-3


def judge(traj: Trajectory) -> list[str]:
    """Return why a tracked trajectory is not safe (empty when it is)."""
    out = []
    if not (np.isfinite(traj.q).all() and np.isfinite(traj.qd).all()):
        out.append("the trajectory holds NaN or inf")
    if traj.speed_violations:
        out.append(
            f"{traj.speed_violations} samples exceed a joint speed limit (peak {traj.peak_speed_ratio:.2f}× the limit)"
        )
    if traj.limit_violations:
        out.append(f"{traj.limit_violations} samples outside the joint limits")
    if not traj.completed:
        out.append(f"the path was not completed: {traj.reason}")
    if traj.peak_pos_error > MAX_POS_ERROR:
        out.append(
            f"position tracking error reached {traj.peak_pos_error * 1e3:.3g} mm (limit {MAX_POS_ERROR * 1e3:g} mm)"
        )
    return out
