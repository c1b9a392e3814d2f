"""The closed-form IK method: every solution of a 6R arm's family, then the one nearest q0.

Serves 6R arms whose geometry has a closed form (spherical wrist, UR type) when the full
pose is asked for within the joint limits. One compiled call per target (or stack)
checks the target, lists the candidates, verifies them by FK, shifts each revolute
joint by whole turns to its reading nearest q0 inside the limits and measures the
residual (`dharm.kernels.closed_form.solvers.nearest_one`). A target without such a
solution is a failure with its reason: under ``method="auto"`` the front end hands it to
the numerical solver (a near-singular target the closed form rounds away is still
searched); under ``method="analytic"`` it stays a failure.
"""

from __future__ import annotations

import numpy as np

from dharm.errors import NoClosedFormError
from dharm.ik import analytic
from dharm.ik.base import S_POS, S_ROT, S_STATUS, Batch, IKMethod
from dharm.ik.options import IKOptions
from dharm.ik.result import IKResult
from dharm.kernels import PARALLEL_IK_FROM
from dharm.se3 import POSE_TOLERANCE

#: The families whose closed form `robot.ik` uses (a 7R arm's has a free parameter).
SIX_AXIS_FAMILIES = ("spherical_6r", "ur_6r")
# Status codes of the compiled call (`dharm.kernels.ik` and `…closed_form.solvers`).
_CONVERGED, _MISSED, _NON_FINITE, _NO_SOLUTION = 0, 1, 2, 3


class ClosedForm(IKMethod):
    """The closed form of a 6R arm (family found from its joint axes), nearest q0."""

    name = "analytic"

    @classmethod
    def unsuitable(cls, robot, options: IKOptions) -> str:
        family = analytic.detect_family(robot)
        if family not in SIX_AXIS_FAMILIES:
            what = "no closed-form family" if family is None else f"the {family!r} family"
            return (
                f"{robot.name} has {what}; robot.ik's closed form serves 6-axis arms with a "
                f"spherical wrist or a UR-type wrist ({', '.join(SIX_AXIS_FAMILIES)})"
            )
        if not options.full_pose:
            return "the closed form solves the full pose; mask/weights leave axes out"
        if not options.joint_limits:
            return "the closed form returns solutions inside the joint limits (joint_limits=True)"
        return ""

    def __init__(self, robot, options: IKOptions):
        why = self.unsuitable(robot, options)
        if why:
            raise NoClosedFormError(f"method 'analytic': {why}; use method='numerical' or 'auto'")
        super().__init__(robot, options)
        from dharm.kernels.closed_form import select, solvers

        plan = analytic._plan(robot)
        self._family = select.SPHERICAL_6R if plan.family == "spherical_6r" else select.UR_6R
        self._pack = solvers.pack(
            robot.F,
            robot.qlim,
            plan.geo,
            options.tol_pos,
            options.tol_rot,
            analytic.TOL_POS,
            analytic.TOL_ROT,
            analytic.DEDUP,
            POSE_TOLERANCE,
        )
        self._types = robot.joint_codes
        self._n = robot.n
        self._width = robot.n + 8
        self._kernel = solvers.nearest_solver(self._family)
        self._batch = solvers.nearest_batch

    def solve_one(self, T, q0) -> IKResult | None:
        n = self._n
        out = np.empty(self._width)
        self._kernel(self._pack, self._types, T, q0, out)
        s = out[n:].tolist()
        if s[S_STATUS] == _CONVERGED:
            return self.result(out[:n], s, True)
        if s[S_STATUS] == _NON_FINITE:
            return None  # refused: the front end's checks explain
        return self.result(out[:n], s, False, self._reason(s))

    def solve_batch(self, T, Q0) -> Batch:
        out = self._batch(
            self._family, self._pack, self._types, T, Q0, parallel=len(T) >= PARALLEL_IK_FROM
        )
        n = self._n
        S = out[:, n:]
        ok = S[:, S_STATUS] == _CONVERGED
        reasons = np.full(len(T), "", dtype=object)
        for i in np.flatnonzero(~ok):
            reasons[i] = self._reason(S[i].tolist())
        return Batch(np.ascontiguousarray(out[:, :n]), np.ascontiguousarray(S), ok, reasons)

    def _reason(self, s) -> str:
        if s[S_STATUS] == _NON_FINITE:
            return "the target is not a finite homogeneous transform (or q0 not finite)"
        if s[S_STATUS] == _NO_SOLUTION:
            return (
                "closed form: no solution inside the joint limits (the target may be out of "
                "reach, or each of its solutions needs a joint outside its limits)"
            )
        return (
            f"closed form: the solution nearest q0 is {s[S_POS]:.3g} m and {s[S_ROT]:.3g} rad "
            "away, beyond the tolerances (a near-singular target loses digits)"
        )
