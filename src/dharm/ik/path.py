"""IK along a sequence of poses, staying on one branch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.ik.diagnose import kernels
from dharm.ik.options import IKOptions
from dharm.se3 import check_finite, check_pose

#: A joint step larger than this between neighbouring samples [rad or m] is a branch jump.
JUMP = 0.5


@dataclass(frozen=True)
class PathIKResult:
    """Joint solution of a pose sequence.

    `q` (N, n); `success` (N,) verified per sample; `pos_error` [m], `rot_error` [rad]
    (N,); `jumps`: indices k where some joint moved more than `jump` from sample k-1
    (a branch change or a pass close to a singularity); `first_failure` the first
    index that failed (-1 if none); `reason` in words, empty when all is well.
    """

    __repr__ = short_repr

    q: np.ndarray
    success: np.ndarray
    pos_error: np.ndarray
    rot_error: np.ndarray
    jumps: np.ndarray
    first_failure: int
    reason: str

    def __bool__(self) -> bool:
        return bool(self.success.all()) and self.jumps.size == 0


def ik_path(
    robot,
    T_seq,
    q0,
    *,
    tol_pos=1e-6,
    tol_rot=1e-6,
    mask=None,
    weights=None,
    joint_limits=True,
    max_iterations=50,
    jump=JUMP,
) -> PathIKResult:
    """Solve T_seq (N, 4, 4) in order from q0 (n,), each sample warm-started from the last."""
    T = check_pose(T_seq, name="T_seq")
    if T.ndim != 3 or T.shape[0] == 0:
        raise InputError(
            f"T_seq: expected a sequence of poses (N, 4, 4) with N ≥ 1, got shape {T.shape}"
        )
    q0 = robot.check_q(q0, name="q0")
    if q0.shape != (robot.n,):
        raise InputError(f"q0: expected shape ({robot.n},), got {q0.shape}")
    check_finite(q0, name="q0")
    if not (isinstance(jump, (int, float)) and jump > 0):
        raise InputError(f"jump: expected a positive joint step [rad or m], got {jump!r}")
    o = IKOptions(
        tol_pos=tol_pos,
        tol_rot=tol_rot,
        mask=mask,
        weights=weights,
        joint_limits=joint_limits,
        max_iterations=max_iterations,
    )
    tol_pos, tol_rot, joint_limits = o.tol_pos, o.tol_rot, o.joint_limits
    k = kernels()
    from dharm.kernels.ik_options import ik_options

    opts = ik_options(
        tol_pos=tol_pos, tol_rot=tol_rot, weights=o.axis_weights, max_iterations=o.max_iterations,
        restarts=0, seed=0, joint_limits=joint_limits,
    )  # fmt: skip
    Q, S = k.solve_path(
        robot.chain, np.ascontiguousarray(robot.qlim), opts, np.ascontiguousarray(T), q0
    )
    ok = (
        (S[:, k.S_MPOS] <= tol_pos)
        & (S[:, k.S_MROT] <= tol_rot)
        & ((S[:, k.S_INSIDE] > 0) | (not joint_limits))
    )
    steps = np.abs(np.diff(np.vstack([q0, Q]), axis=0)).max(axis=1)
    jumps = np.flatnonzero(steps > jump)
    first = int(np.argmin(ok)) if not ok.all() else -1
    reason = ""
    if first >= 0:
        reason = (
            f"sample {first} not reached from {'q0' if first == 0 else f'sample {first - 1}'}: "
            f"closest pose {S[first, k.S_POS]:.3g} m, "
            f"{S[first, k.S_ROT]:.3g} rad away ({int((~ok).sum())} of {len(ok)} samples failed)"
        )
    elif jumps.size:
        j = int(jumps[0])
        reason = f"joint step of {steps[j]:.3g} at sample {j} (> {jump:g}): the path changes branch or passes near a singularity"
    return PathIKResult(
        q=Q,
        success=ok,
        pos_error=S[:, k.S_POS],
        rot_error=S[:, k.S_ROT],
        jumps=jumps,
        first_failure=first,
        reason=reason,
    )
