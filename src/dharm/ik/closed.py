"""`robot.ik` through the closed form: every solution, then the one nearest q0.

Used for 6R arms whose geometry has a closed form (spherical wrist, UR type) when the
full pose is asked for within the limits. The closed form lists the solutions with
each joint wrapped to (−π, π]; each joint is then shifted by whole turns to its reading
nearest q0 inside the limits (`dharm.kernels.nearest`). Targets without a closed-form
solution inside the limits (or within the tolerances) go back to the numerical solver,
so a near-singular target the closed form rounds away is still searched.
"""

from __future__ import annotations

import weakref

import numpy as np

from dharm.errors import InputError
from dharm.ik import analytic
from dharm.ik.result import IKResult
from dharm.kernels import PARALLEL_IK_FROM, nearest

SIX_AXIS_FAMILIES = ("spherical_6r", "ur_6r")
_WRAPPED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _one_turn(robot):
    # The same arm with every revolute joint limited to one turn: one reading per solution.
    shadow = _WRAPPED.get(robot)
    if shadow is None:
        lim = np.array(
            [
                [-np.pi, np.pi] if t == "revolute" else robot.qlim[i]
                for i, t in enumerate(robot.joint_types)
            ]
        )
        shadow = robot.replace(qlim=lim)
        _WRAPPED[robot] = shadow
    return shadow


def nearest_closed_form(robot, T, q0, tol_pos, tol_rot, *, required=False) -> IKResult | None:
    """Return the IKResult of the closed-form solution nearest q0, or None to fall back."""
    from dharm.ik.numerical import _ALL_AXES, _kernels, solve_ik

    family = analytic.detect_family(robot)
    if family not in SIX_AXIS_FAMILIES:
        if required:
            raise InputError(
                f"method 'analytic': {robot.name} has no 6-axis closed form (family {family})"
            )
        return None
    k = _kernels()
    shadow = _one_turn(robot)
    revolute = robot.joint_codes == 0
    if T.ndim == 2 and q0.ndim == 1:
        raw = analytic.solve_all(shadow, T, q_ref=q0)
        if raw is None or len(raw) == 0:
            return None
        q, found = nearest.nearest(raw, q0, robot.qlim, revolute)
        v = k.verify(robot.F, robot.joint_codes, T, q, _ALL_AXES)
        if not found or v[0] > tol_pos or v[1] > tol_rot:
            return None
        return IKResult(
            q=q,
            success=True,
            iterations=0,
            restarts=0,
            pos_error=float(v[0]),
            rot_error=float(v[1]),
            reason="",
        )
    lead = T.shape[:-2]
    Tf = np.ascontiguousarray(T.reshape(-1, 4, 4))
    Q0 = np.ascontiguousarray(np.broadcast_to(q0, lead + (robot.n,)).reshape(-1, robot.n))
    sols = analytic.solve_batch(shadow, Tf)
    parallel = len(Tf) >= PARALLEL_IK_FROM
    pick = nearest.nearest_batch if parallel else nearest.nearest_batch_serial
    Q, found = pick(sols.q, sols.offsets, Q0, robot.qlim, revolute)
    V = (k.verify_batch if parallel else k.verify_batch_serial)(
        robot.F, robot.joint_codes, Tf, Q, _ALL_AXES
    )
    ok = found & (V[:, 0] <= tol_pos) & (V[:, 1] <= tol_rot)
    iterations = np.zeros(len(Tf), dtype=np.int64)
    restarts = np.zeros(len(Tf), dtype=np.int64)
    reasons = np.full(len(Tf), "", dtype=object)
    pos, rot = V[:, 0].copy(), V[:, 1].copy()
    if not ok.all():
        rest = np.flatnonzero(~ok)
        num = solve_ik(
            robot, Tf[rest], Q0[rest], tol_pos=tol_pos, tol_rot=tol_rot, method="numerical"
        )
        Q[rest], ok[rest] = num.q, num.success
        iterations[rest], restarts[rest] = num.iterations, num.restarts
        pos[rest], rot[rest], reasons[rest] = num.pos_error, num.rot_error, num.reason
    return IKResult(
        q=Q.reshape(lead + (robot.n,)),
        success=ok.reshape(lead),
        iterations=iterations.reshape(lead),
        restarts=restarts.reshape(lead),
        pos_error=pos.reshape(lead),
        rot_error=rot.reshape(lead),
        reason=reasons.reshape(lead),
    )
