"""`robot.ik`'s front end: the reusable `IKSolver`, checks at the edge, batches, fallback.

An `IKSolver` binds one robot to one `IKOptions`; it prepares its methods once, so a
call only checks the target and q0 — a single float64 (4, 4) target with an (n,) q0
takes one compiled call and no other checks (the kernel validates the pose itself and
the checks here run only to explain a refusal).
"""

from __future__ import annotations

import weakref

import numpy as np

from dharm.errors import InputError
from dharm.ik.base import Batch
from dharm.ik.methods import METHODS
from dharm.ik.options import DEFAULT, IKOptions
from dharm.ik.result import IKResult
from dharm.se3 import check_finite, check_pose

_F64 = np.dtype(np.float64)


class IKSolver:
    """Inverse kinematics of one robot with fixed options; `solve` as often as needed.

    Made by `robot.ik_solver(**options)` (or ``IKSolver(robot, IKOptions(...))``); the
    options are checked once, here. ``solver.solve(T, q0)`` equals
    ``robot.ik(T, q0, **options)``.
    """

    def __init__(self, robot, options: IKOptions = DEFAULT, *, _cached: bool = False):
        if not isinstance(options, IKOptions):
            raise InputError(f"options: expected an IKOptions, got {type(options).__name__}")
        # A solver cached for `robot.ik` calls holds its robot weakly (the cache must not
        # keep robots alive); one handed to a user holds it.
        self._robot = weakref.ref(robot)
        self._keep = None if _cached else robot
        self.options = options
        method = options.method
        if method == "auto":
            method = (
                "analytic" if not METHODS["analytic"].unsuitable(robot, options) else "numerical"
            )
        # The first kind answers; under "auto" the numerical one takes what it misses.
        self._primary = METHODS[method](robot, options)
        self._fallback = None
        self._auto = options.method == "auto" and method != "numerical"
        self._n = robot.n
        q_mid = robot.qlim.mean(axis=1)
        q_mid.flags.writeable = False
        self._q_mid = q_mid
        self.method = method

    @property
    def robot(self):
        """The robot this solver solves for."""
        return self._robot()

    def __repr__(self) -> str:
        return f"IKSolver({self.robot.name}, method={self.method!r}, {self.options!r})"

    def _numerical(self):
        if self._fallback is None:
            self._fallback = METHODS["numerical"](self.robot, self.options)
        return self._fallback

    def solve(self, T, q0=None, *, warm_start=None) -> IKResult:
        """Solve IK for T_base_tool (4, 4) [m] or a stack (..., 4, 4) from q0.

        Args:
            T: target pose(s), homogeneous transforms in the base frame.
            q0: start (n,) or (..., n) [rad, m]; default the middle of the limits.
            warm_start: a `dharm.learn.LearnedIK` trained on this arm; its proposal for
                (T, q0) is the first seed, refined by the same verified solver.

        Returns:
            IKResult (arrays with T's leading shape for a stack); success verified by FK
            and the joint limits.

        Raises:
            InputError: T not a pose (stack), q0 of the wrong shape or not finite.
        """
        if (
            warm_start is None
            and type(T) is np.ndarray
            and T.shape == (4, 4)
            and T.dtype == _F64
            and T.flags.c_contiguous
        ):
            if q0 is None:
                q0 = self._q_mid
            if (
                type(q0) is np.ndarray
                and q0.shape == (self._n,)
                and q0.dtype == _F64
                and q0.flags.c_contiguous
            ):
                res = self._primary.solve_one(T, q0)
                if res is not None and (res.success or not self._auto):
                    return res
                if res is not None:  # missed by the closed form: the numerical solver's turn
                    res = self._numerical().solve_one(T, q0)
                    if res is not None:
                        return res
                # Refused (T not a pose, q0 not finite): the checks below explain.
        return self._general(T, q0, warm_start)

    def _general(self, T, q0, warm_start) -> IKResult:
        robot = self.robot
        T = check_pose(T, name="T")
        q0 = self._q_mid if q0 is None else robot.check_q(q0, name="q0")
        if q0.ndim > 1:
            try:
                np.broadcast_shapes(q0.shape[:-1], T.shape[:-2])
            except ValueError:
                raise InputError(
                    f"q0: expected shape ({robot.n},) or {T.shape[:-2] + (robot.n,)} to match T, got {q0.shape}"
                ) from None
            if q0.shape[:-1] != T.shape[:-2] and T.ndim == 2:
                raise InputError(
                    f"q0: one target T (4, 4) takes one q0 ({robot.n},), got shape {q0.shape}"
                )
        if warm_start is not None:
            q0 = _warm_start(robot, warm_start, T, q0)
        check_finite(q0, name="q0")
        if T.ndim == 2 and q0.ndim == 1:
            T, q0 = np.ascontiguousarray(T), np.ascontiguousarray(q0, dtype=np.float64)
            res = self._primary.solve_one(T, q0)
            if res is not None and not res.success and self._auto:
                res = self._numerical().solve_one(T, q0)
            if res is None:  # the checks passed a pose the kernel's own test refuses
                raise InputError("T: expected a finite homogeneous transform")
            return res
        lead = T.shape[:-2]
        try:
            Q0 = np.broadcast_to(q0, lead + (robot.n,)).reshape(-1, robot.n)
        except ValueError:
            raise InputError(
                f"q0: expected shape ({robot.n},) or {lead + (robot.n,)}, got {q0.shape}"
            ) from None
        Tf = np.ascontiguousarray(T.reshape(-1, 4, 4))
        Q0 = np.ascontiguousarray(Q0, dtype=np.float64)
        b = self._primary.solve_batch(Tf, Q0)
        solver = np.full(len(Tf), self._primary.name, dtype=object)
        if self._auto and not b.success.all():
            rest = np.flatnonzero(~b.success)
            r = self._numerical().solve_batch(Tf[rest], Q0[rest])
            b.q[rest], b.stats[rest], b.success[rest], b.reason[rest] = (
                r.q,
                r.stats,
                r.success,
                r.reason,
            )
            solver[rest] = "numerical"
        return _shaped(b, solver, lead, robot.n)


def _shaped(b: Batch, solver, lead, n) -> IKResult:
    S = b.stats
    return IKResult.make(
        b.q.reshape(lead + (n,)),
        b.success.reshape(lead),
        S[:, 0].astype(np.int64).reshape(lead),
        S[:, 1].astype(np.int64).reshape(lead),
        S[:, 3].reshape(lead),
        S[:, 4].reshape(lead),
        b.reason.reshape(lead),
        solver.reshape(lead),
    )


def _warm_start(robot, model, T, q0):
    # The network's proposal replaces q0 as the first seed; the solve and its checks stay.
    if not (hasattr(model, "propose_one") and hasattr(model, "check_robot")):
        raise InputError(
            "warm_start: expected a dharm.learn.LearnedIK (from dharm.learn.train or "
            f"dharm.learn.load), got {type(model).__name__}"
        )
    model.check_robot(robot, name="warm_start")
    if T.ndim == 2 and q0.ndim == 1 and q0.dtype == np.float64:
        q = model.propose_one(T, q0)
        if q is not None:
            return q
    check_finite(q0, name="q0")
    return model.propose(T, q0)


# Solvers made by `robot.ik` calls, per robot and options: a repeated call reuses one.
# Keyed by id(robot) (a dict lookup, cheaper than a WeakKeyDictionary's); the weak
# reference tells a live robot from a dead one whose id was reused, and its callback
# drops the entry.
_SOLVERS: dict = {}
_PER_ROBOT = 16


def solver_for(robot, options: IKOptions = DEFAULT) -> IKSolver:
    """Return the cached `IKSolver` of (robot, options), made on first use."""
    entry = _SOLVERS.get(id(robot))
    if entry is None or entry[0]() is not robot:
        key = id(robot)
        entry = _SOLVERS[key] = (weakref.ref(robot, lambda _, key=key: _SOLVERS.pop(key, None)), {})
    per = entry[1]
    s = per.get(options)
    if s is None:
        if len(per) >= _PER_ROBOT:
            per.pop(next(iter(per)))
        s = per[options] = IKSolver(robot, options, _cached=True)
    return s


def options_of(
    tol_pos,
    tol_rot,
    mask,
    weights,
    joint_limits,
    restarts,
    seed,
    max_iterations,
    time_budget,
    method,
) -> IKOptions:
    """Return the IKOptions of `robot.ik`'s keywords (`DEFAULT`, unbuilt, for the defaults)."""
    if (
        type(tol_pos) is float
        and type(tol_rot) is float
        and type(restarts) is int
        and type(seed) is int
        and type(max_iterations) is int
        and mask is None
        and weights is None
        and joint_limits is True
        and time_budget is None
        and type(method) is str
        and tol_pos == 1e-6
        and tol_rot == 1e-6
        and restarts == 50
        and seed == 0
        and max_iterations == 30
        and method == "auto"
    ):
        return DEFAULT  # the common call: equal to IKOptions(), without building one
    return IKOptions(
        tol_pos, tol_rot, mask, weights, joint_limits, restarts, seed, max_iterations,
        time_budget, method,
    )  # fmt: skip


def robot_ik(
    robot, T, q0, warm_start, tol_pos, tol_rot, mask, weights, joint_limits, restarts, seed,
    max_iterations, time_budget, method,
) -> IKResult:  # fmt: skip
    """`Robot.ik` (its keywords in order, after T, q0 and warm_start)."""
    o = options_of(
        tol_pos, tol_rot, mask, weights, joint_limits, restarts, seed, max_iterations,
        time_budget, method,
    )  # fmt: skip
    entry = _SOLVERS.get(id(robot))  # `solver_for`'s lookup, inline: the common case
    s = entry[1].get(o) if entry is not None and entry[0]() is robot else None
    if s is None:
        s = solver_for(robot, o)
    return s.solve(T, q0, warm_start=warm_start)


def solve_ik(robot, T, q0=None, *, warm_start=None, **options) -> IKResult:
    """Solve IK for T (4, 4) or a stack (..., 4, 4); see `Robot.ik` (options as keywords)."""
    opts = IKOptions(**options) if options else DEFAULT
    return solver_for(robot, opts).solve(T, q0, warm_start=warm_start)
