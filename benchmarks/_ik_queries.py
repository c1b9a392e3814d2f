"""The IK benchmark's protocol pieces: constants, independent checks, timed queries.

Used by `bench_ik.py` (see its docstring for the protocol).
"""

from __future__ import annotations

import functools
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402

ROBOTS = ("panda", "ur5", "lwr4", "puma560")
TOL = 1e-6  # [m], [rad]: the protocol's accuracy
RTB_STRICT = 5e-13  # ½ eᵀe ≤ 5e-13  ⇔  |e| ≤ 1e-6
RTB_LOOSE = 1e-6  # the toolbox's default
RTB_OPTIONS = {"joint_limits": True, "ilimit": 30, "slimit": 100}
SOLVE_RATE = 0.999
TIME_RATIO = 0.2
TIME_RATIO_AIM = 0.1
BATCH_RATE = 40_000.0  # solves/s
IK_ALL_US = 20.0
#: Near-singular variants: robot -> [(joint, singular value)].
SINGULAR = {
    "ur5": [("J5", 0.0)],
    "puma560": [("J5", 0.0)],
    "lwr4": [("J4", 0.0), ("J6", 0.0)],
}
PIN_WITHIN = (1e-2, 1e-4)
#: KUKA LWR 4+ joint limits [deg] (the toolbox's LWR4 copies the Panda's).
LWR4_LIMITS_DEG = [(-170, 170), (-120, 120)] * 3 + [(-170, 170)]
SEED_TARGETS, SEED_Q0 = 20240601, 20240602


# --------------------------------------------------------------------------- checks
def pose_errors(T, T_ref) -> tuple[np.ndarray, np.ndarray]:
    """Return (position error [m], rotation angle of T_refᵀT [rad]) for stacks (..., 4, 4)."""
    T, T_ref = np.asarray(T), np.asarray(T_ref)
    dp = np.linalg.norm(T[..., :3, 3] - T_ref[..., :3, 3], axis=-1)
    A = np.swapaxes(T_ref[..., :3, :3], -1, -2) @ T[..., :3, :3]
    axis = np.stack(
        [A[..., 2, 1] - A[..., 1, 2], A[..., 0, 2] - A[..., 2, 0], A[..., 1, 0] - A[..., 0, 1]],
        axis=-1,
    )
    s = 0.5 * np.linalg.norm(axis, axis=-1)
    c = 0.5 * (np.trace(A, axis1=-2, axis2=-1) - 1.0)
    return dp, np.arctan2(s, c)


def inside(qlim, Q) -> np.ndarray:
    """True where each row of Q lies inside the limits (no tolerance)."""
    Q = np.asarray(Q)
    return np.isfinite(Q).all(-1) & ((Q >= qlim[:, 0]) & (Q <= qlim[:, 1])).all(-1)


def recheck(fk_rows, Q, T_ref, qlim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Independent check of solutions Q (N, n): (ok, position error, rotation error)."""
    finite = np.isfinite(Q).all(-1)
    T = np.full((len(Q), 4, 4), np.nan)
    if finite.any():
        T[finite] = fk_rows(Q[finite])
    ep, er = pose_errors(T, T_ref)
    ok = finite & (ep <= TOL) & (er <= TOL) & inside(qlim, Q)
    return ok, ep, er


# --------------------------------------------------------------------------- queries
@dataclass
class Solver:
    """One IK implementation over a query set: its call, its FK for the re-check."""

    impl: str
    call: object  # (T (4, 4), q0 (n,)) -> object with .q, .success, .iterations
    T: np.ndarray  # (N, 4, 4) targets from this side's own FK
    fk_rows: object  # (k, n) -> (k, 4, 4)
    strict: bool = True  # success needs |e| ≤ TOL (False: the solver's own accuracy)
    tol: float | None = None
    # results
    q: np.ndarray | None = None
    flag: np.ndarray | None = None
    times: np.ndarray | None = None
    cpu: np.ndarray | None = None
    used: np.ndarray | None = None  # dharm: the solver that answered each query
    iterations: np.ndarray | None = None
    reasons: list = field(default_factory=list)


def _rtb_fk_rows(ets):
    def fk(Q):
        return np.array([ets.eval(q) for q in Q])

    return fk


def dharm_solver(subject, T) -> Solver:
    return Solver("dharm", subject.model.ik, T, subject.model.fk)


def rtb_solver(subject, T, tol: float) -> Solver:
    call = functools.partial(subject.ets.ik_LM, tol=tol, **RTB_OPTIONS)
    impl = "rtb" if tol == RTB_STRICT else "rtb-loose"
    return Solver(impl, call, T, _rtb_fk_rows(subject.ets), strict=tol == RTB_STRICT, tol=tol)


def _solver_of(res) -> str:
    """Which of dharm's solvers answered: the result's own `solver` field where it has one."""
    used = getattr(res, "solver", None)
    if used:
        return str(used)
    # Older results carry no field: the closed form reports no iterations.
    return "closed_form" if res.iterations == 0 and res.restarts == 0 else "numerical"


def _query(s: Solver, Q0, i) -> None:
    """Solve query i with s; record its wall and CPU time and its answer."""
    pc, cpu = time.perf_counter, time.process_time
    c0 = cpu()
    t0 = pc()
    res = s.call(s.T[i], Q0[i])
    dt = pc() - t0
    s.cpu[i] = cpu() - c0
    s.times[i] = dt
    s.q[i] = res.q
    s.flag[i] = bool(res.success)
    s.iterations[i] = res.iterations
    if s.impl == "dharm":
        s.used[i] = _solver_of(res)
        if not res.success and len(s.reasons) < 3:
            s.reasons.append({"index": int(i), "reason": res.reason})


def run_queries(solvers: list[Solver], Q0, blocks: int, *, interleaved: bool = False) -> dict:
    """Solve every query with every solver; return impl -> Timing.

    In blocks (``interleaved=False``) each solver runs a block of queries back to back,
    the blocks round-robin with the order rotating; interleaved, the solvers alternate
    target by target (dharm, then the peer, on the same target; the order rotating), as
    a program that calls IK between other work. Either way a Timing's samples are the
    blocks' mean wall time per query, its cpu_samples their process CPU time per query.
    """
    N, n = Q0.shape
    for s in solvers:
        s.q = np.full((N, n), np.nan)
        s.flag = np.zeros(N, dtype=bool)
        s.times = np.zeros(N)
        s.cpu = np.zeros(N)
        s.iterations = np.zeros(N)
        s.used = np.full(N, "", dtype=object)
        for i in range(min(3, N)):  # warm-up (numba loads or compiles its kernels)
            s.call(s.T[i], Q0[i])
    parts = np.array_split(np.arange(N), max(1, min(blocks, N)))
    for b, idx in enumerate(parts):
        if interleaved:
            for i in idx:
                k = int(i) % len(solvers)
                for s in solvers[k:] + solvers[:k]:
                    _query(s, Q0, i)
        else:
            order = solvers[b % len(solvers) :] + solvers[: b % len(solvers)]
            for s in order:
                for i in idx:
                    _query(s, Q0, i)
    return {
        s.impl: C.Timing(
            [float(s.times[idx].mean()) for idx in parts],
            len(parts[0]),
            [float(s.cpu[idx].mean()) for idx in parts],
        )
        for s in solvers
    }


def judge(s: Solver, qlim) -> tuple[dict, np.ndarray]:
    """Return (success figures, per-query success) of one solver after its queries ran."""
    ok_check, ep, er = recheck(s.fk_rows, s.q, s.T, qlim)
    lim_ok = inside(qlim, s.q)
    success = s.flag & (ok_check if s.strict else lim_ok)
    out = {
        "solve_rate": float(success.mean()),
        "solved": int(success.sum()),
        "queries": len(success),
        "flag_rate": float(s.flag.mean()),
        "flag_but_check_failed": int((s.flag & ~(ok_check if s.strict else lim_ok)).sum()),
        "mean_us": float(s.times.mean() * 1e6),
        "median_query_us": float(np.median(s.times) * 1e6),
        "p99_query_us": float(np.percentile(s.times, 99) * 1e6),
        "mean_iterations": float(s.iterations.mean()),
        "max_pos_error_solved": float(ep[success].max()) if success.any() else None,
        "max_rot_error_solved": float(er[success].max()) if success.any() else None,
    }
    if not s.strict:
        out["strict_rate"] = float((s.flag & ok_check).mean())
        out["accuracy"] = "loose: tol=1e-6 bounds ½eᵀe, |e| up to about 1.4e-3"
    if s.tol is not None:
        out["tol"] = s.tol
    if s.impl == "dharm":
        kinds, counts = np.unique(s.used.astype(str), return_counts=True)
        out["solver"] = {str(k): int(c) for k, c in zip(kinds, counts, strict=True)}
    if s.reasons:
        out["failures"] = s.reasons  # up to 3: target index and dharm's reason
    return out, success
