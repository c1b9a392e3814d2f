"""The numerical IK method: Levenberg–Marquardt with restarts inside a time budget.

The descent itself is `dharm.kernels.ik` (one compiled call per target or stack); this
file prepares its arguments once per (robot, options), runs the restarts in rounds when
a time budget is set, and gives every failure its reason (`dharm.ik.diagnose`).
"""

from __future__ import annotations

import time

import numpy as np

from dharm.ik.base import (
    N_STATS,
    S_INSIDE,
    S_ITERATIONS,
    S_MPOS,
    S_MROT,
    S_POS,
    S_RESTARTS,
    S_ROT,
    S_STATUS,
    Batch,
    IKMethod,
)
from dharm.ik.diagnose import diagnose, kernels
from dharm.ik.options import IKOptions
from dharm.ik.result import IKResult
from dharm.kernels import PARALLEL_IK_FROM
from dharm.kernels.ik_options import ik_options
from dharm.se3 import POSE_TOLERANCE

_make = IKResult.make


class Numerical(IKMethod):
    """Levenberg–Marquardt over the canonical chain, random restarts inside the limits."""

    name = "numerical"

    def __init__(self, robot, options: IKOptions):
        super().__init__(robot, options)
        self._k = kernels()
        self._w = options.axis_weights.copy()
        self._chain = robot.chain
        self._qlim = np.ascontiguousarray(robot.qlim, dtype=np.float64)
        self._reach = robot.reach
        self._opts = self._record(options.restarts, options.seed)
        self._converged = self._k.CONVERGED
        self._non_finite = self._k.NON_FINITE
        # One compiled call per target when no time budget splits the restarts in rounds;
        # the entry skips numba's typing of the arguments (the front end has checked them).
        from dharm.kernels import ik_entry

        self._one = ik_entry.direct()
        self._n = robot.n
        self._width = robot.n + N_STATS

    def _record(self, restarts: int, seed: int, restart_mid: bool = True) -> np.ndarray:
        # The kernels' options record (`dharm.kernels.ik_options`) with these restarts.
        o = self.options
        return ik_options(
            tol_pos=o.tol_pos, tol_rot=o.tol_rot, weights=self._w,
            max_iterations=o.max_iterations, restarts=restarts, seed=seed,
            joint_limits=o.joint_limits, reach=self._reach, pose_tol=POSE_TOLERANCE,
            restart_mid=restart_mid,
        )  # fmt: skip

    def _deadline(self):
        b = self.options.time_budget
        return None if b is None else time.perf_counter() + b

    def solve_one(self, T, q0) -> IKResult | None:
        o = self.options
        if o.time_budget is None:
            n = self._n
            out = np.empty(self._width)
            ok, it, restarts, pos, rot = self._one(self._chain, self._qlim, self._opts, T, q0, out)
            if ok:  # verified in the kernel
                return _make(out[:n], True, it, restarts, pos, rot, "", "numerical")
            q, st = out[:n], out[n:]
            deadline = None
        else:
            if self._k.pose_status(T, POSE_TOLERANCE) != 0:
                return None  # refused: the front end's checks explain
            deadline = self._deadline()
            Q, S = self._rounds(self._call_one, T[None], q0[None], deadline)
            q, st = Q[0], S[0]
        s = st.tolist()
        if s[S_STATUS] == self._non_finite:
            return None  # refused (T not a pose, q0 not finite): the front end's checks explain
        ok = (
            s[S_MPOS] <= o.tol_pos
            and s[S_MROT] <= o.tol_rot
            and (s[S_INSIDE] > 0 or not o.joint_limits)
        )
        if ok:
            return self.result(q, s, True)
        ran_out = deadline is not None and time.perf_counter() >= deadline
        q, st, reason = self._diagnose(T, q.copy(), st.copy(), ran_out)
        return self.result(q, st.tolist(), not reason, reason)

    def _diagnose(self, T, q, st, ran_out):
        o = self.options
        return diagnose(
            self.robot, T, q, st, self._w, o.tol_pos, o.tol_rot, o.joint_limits, ran_out
        )

    def _call(self, kernel, T, q, restarts, seed, restart_mid=True):
        # One solve kernel (single or batch) on this robot and these options.
        return kernel(self._chain, self._qlim, self._record(restarts, seed, restart_mid), T, q)

    def _call_one(self, T, Q0, restarts, seed, restart_mid=True):
        # The single-target kernel on a stack of one: (1, 4, 4), (1, n) -> (1, n), (1, N_STATS).
        q, st = self._call(self._k.solve, T[0], Q0[0], restarts, seed, restart_mid)
        return q[None], st[None]

    def _call_batch(self, T, Q0, restarts, seed, restart_mid=True):
        k = self._k
        kernel = k.solve_batch if len(T) >= PARALLEL_IK_FROM else k.solve_batch_serial
        return self._call(kernel, T, Q0, restarts, seed, restart_mid)

    def _rounds(self, call, T, Q0, deadline):
        # Solve the stack T (N, 4, 4) from Q0 (N, n) with `call` (`_call_one` or
        # `_call_batch`); return (Q, S).
        restarts = self.options.restarts
        seed = self.options.seed
        if deadline is None:
            return call(T, Q0, restarts, seed)
        # With a time budget, restarts run in small rounds over the unsolved targets and
        # the clock is read between them; each round starts from the best q so far, and
        # only the first starts a restart from the middle of the limits.
        Q, S = call(T, Q0, 0, seed)
        done = 0
        while done < restarts and time.perf_counter() < deadline:
            todo = np.flatnonzero(S[:, S_STATUS] != self._converged)
            if todo.size == 0:
                break
            step = min(4, restarts - done)
            Q2, S2 = call(T[todo], Q[todo], step, seed + done + 1, done == 0)
            done += step
            iterations = S[todo, S_ITERATIONS] + S2[:, S_ITERATIONS]
            better = (S2[:, S_STATUS] == self._converged) | (
                S2[:, S_POS] + S2[:, S_ROT] < S[todo, S_POS] + S[todo, S_ROT]
            )
            Q[todo[better]] = Q2[better]
            S[todo[better]] = S2[better]
            S[todo, S_ITERATIONS] = iterations
            S[todo, S_RESTARTS] = done
        return Q, S

    def solve_batch(self, T, Q0) -> Batch:
        deadline = self._deadline()
        Q, S = self._rounds(self._call_batch, T, Q0, deadline)
        o = self.options
        ok = (
            (S[:, S_MPOS] <= o.tol_pos)
            & (S[:, S_MROT] <= o.tol_rot)
            & ((S[:, S_INSIDE] > 0) | (not o.joint_limits))
        )
        ran_out = deadline is not None and time.perf_counter() >= deadline
        reasons = np.full(len(ok), "", dtype=object)
        for i in np.flatnonzero(~ok):  # failures only: each needs its own diagnosis
            Q[i], S[i], reasons[i] = self._diagnose(T[i], Q[i], S[i], ran_out)
            ok[i] = not reasons[i]
        return Batch(Q, S, ok, reasons)
