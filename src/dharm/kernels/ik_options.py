"""The numerical IK kernels' options as one numba record (`IK_OPTIONS`).

The kernels of `dharm.kernels.ik` read their options by field name (``o.tol_pos``), so
adding an option is one field here and one keyword of `ik_options`, never a slot number.
`ik_options(...)` returns a read-only array holding one record: the entries called from
Python take that array (a record array unboxes in a fraction of the time of a lone
record) and read its element 0; compiled callers pass the element.

Fields (units): tol_pos [m] and tol_rot [rad], the success test on the masked residual;
reach [m], the tool's largest distance from the first joint (no restarts beyond it;
inf: no bound); pose_tol [-], how far T may be from a homogeneous transform;
weights (6,) [-], the residual rows [vx vy vz wx wy wz] (0 leaves a row out);
max_iterations, iterations per descent; restarts, random restarts after the first;
seed, the restart stream's seed; joint_limits, whether the search and the answer stay
inside the limits; restart_mid, whether the first restart starts from the middle of the
limits (the others are random draws). Needs numpy only: the front end builds records without numba.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["IK_OPTIONS", "ik_options"]

#: Fields of the numerical IK kernels' options record (see the module docstring).
IK_OPTIONS = np.dtype(
    [
        ("tol_pos", np.float64),
        ("tol_rot", np.float64),
        ("reach", np.float64),
        ("pose_tol", np.float64),
        ("weights", np.float64, (6,)),
        ("max_iterations", np.int64),
        ("restarts", np.int64),
        ("seed", np.uint64),
        ("joint_limits", np.bool_),
        ("restart_mid", np.bool_),
    ],
    align=True,
)


def ik_options(
    *,
    tol_pos: float,
    tol_rot: float,
    weights,
    max_iterations: int,
    restarts: int,
    seed: int,
    joint_limits: bool,
    reach: float = math.inf,
    pose_tol: float = 1e-6,
    restart_mid: bool = True,
) -> np.ndarray:
    """Return a read-only (1,) `IK_OPTIONS` array holding these values (already validated)."""
    a = np.zeros(1, dtype=IK_OPTIONS)
    r = a[0]
    r["tol_pos"] = tol_pos
    r["tol_rot"] = tol_rot
    r["reach"] = reach
    r["pose_tol"] = pose_tol
    r["weights"] = weights
    r["max_iterations"] = max_iterations
    r["restarts"] = restarts
    r["seed"] = seed
    r["joint_limits"] = bool(joint_limits)
    r["restart_mid"] = bool(restart_mid)
    a.flags.writeable = False
    return a
