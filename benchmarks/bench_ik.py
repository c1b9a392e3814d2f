"""Inverse kinematics of dharm against the Robotics Toolbox's compiled ``ik_LM``.

Run from the repository root::

    python benchmarks/bench_ik.py              # full run (1,000 targets per robot), minutes
    python benchmarks/bench_ik.py --quick      # 200 targets, smaller batch
    python benchmarks/bench_ik.py --targets 5000 --robots panda,ur5
    python benchmarks/bench_ik.py --json-only  # only the JSON lines on stdout
    python benchmarks/bench_ik.py --single-only --no-batch   # only the protocol rows

The protocol is /work/shared/BENCHMARK.md's (TRAC-IK / Robotics Toolbox style):

- Targets: q* drawn uniformly inside the joint limits (fixed seed), T = fk(q*), so every
  target is reachable. Each side gets the target from its own FK of the same q*.
- Seeds: q0 drawn uniformly inside the limits, independent of q* (``seeds = random``),
  and a second variant seeding every query at the middle of the limits (``mid``).
- Success: position error ≤ 1e-6 m, rotation error ≤ 1e-6 rad and the solution inside
  the joint limits, re-checked here with FK of the returned q (dharm's ``robot.fk``,
  the toolbox's ``ets().eval``), on top of the solver's own success flag. dharm's
  solutions are also checked against the toolbox's FK (``cross_check_failures``).
- dharm: ``robot.ik(T_i, q0_i)`` once per query (the single-call API users see; its
  default 50 random restarts, 30 iterations per descent). Toolbox:
  ``ets().ik_LM(T_i, q0=q0_i, tol=5e-13, joint_limits=True, ilimit=30, slimit=100)``
  (``tol`` bounds E = ½ eᵀe, so 5e-13 means |e| ≤ 1e-6; up to 100 searches).
- Time: every query is timed alone, two ways of calling (``calling`` field): in
  ``blocks`` (dharm's and the toolbox's blocks alternating round-robin, the order
  rotating, so both see the same machine load) and ``interleaved`` (target by target:
  dharm, then the toolbox, on the same target, the order rotating — as a program that
  calls IK between other work). ``value`` is the median over blocks of the mean time per
  query (failures included), ``mean_us`` the mean over all queries; the ratio
  dharm/toolbox is the median of the per-block ratios. ``solver`` counts which of
  dharm's solvers answered (``closed_form`` or ``numerical``, the result's ``solver``).

Models (the ``model`` field): each robot uses one model that both sides solve. Where
dharm's built-in model computes the same FK, Jacobian and joint limits as the toolbox's
DH model it is used (``builtin``: Puma560); otherwise dharm is built from the toolbox's
DH table (``rtb-dh``: Panda with the toolbox's Franka Hand tool, UR5 with the toolbox's
d1 and ±π limits, LWR4), checked to agree to 1e-9. The toolbox's LWR4 carries a copy of
the Panda's joint limits (J4 ∈ [−3.07, −0.07] rad, which leaves out the stretched-elbow
singularity J4 = 0); both sides here use the KUKA LWR 4+ limits instead (±170°/±120°,
as in dharm's built-in ``lwr4``), set on the toolbox model before either side is built.

Benches (``bench`` field):

- ``ik_single``: the protocol above, per robot and seed variant; ``us_per_query``.
- ``ik_near_singular``: q* with one joint pinned within ±1e-2 or ±1e-4 rad of a
  singular value (clipped into the limits): UR5 and Puma560 J5 = 0, LWR4 J4 = 0 (the
  stretched elbow) and J6 = 0 (wrist alignment); random seeds. The toolbox is run at
  |e| ≤ 1e-6 (tol=5e-13) and at its loose default tol=1e-6 (``accuracy: loose``,
  E ≤ 1e-6 accepts |e| up to about 1.4e-3; success there is its own flag + the limits).
- ``ik_batch``: ``robot.ik(T_stack, Q0_stack)`` on 100,000 targets of the built-in Panda
  and UR5 (random seeds); ``solves_per_s`` (and CPU time per solve, all threads).
- ``ik_all``: ``robot.ik_all(T)`` for the 6-axis arms (Puma560, UR5 built-in with its
  ±2π limits, UR5 with the toolbox's ±π limits); ``us_per_call``, solutions per target
  (also counted modulo whole turns), whether q* was among them, whether every solution
  verifies.

Targets (PASS/FAIL): solve rate ≥ 99.9% and never below the toolbox's (same targets);
mean time ≤ 0.2× the toolbox's (aim 0.1×); LWR4 with J4 within 1e-2 of 0 solved ≥ 99.9%
at |e| ≤ 1e-6; batch ≥ 40,000 solves/s; ``ik_all`` ≤ 20 µs per call.
"""

from __future__ import annotations

import argparse
import functools
import os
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


@dataclass
class Config:
    targets: int = 1000
    blocks: int = 10
    batch_n: int = 100_000
    batch_repeat: int = 3
    batch_budget: float = 40.0  # [s] of timed batch calls per row, at most (slow paths)
    ik_all_targets: int = 200
    ik_all_repeat: int = 5

    @classmethod
    def quick(cls) -> Config:
        return cls(
            targets=200,
            blocks=5,
            batch_n=20_000,
            batch_repeat=3,
            batch_budget=15.0,
            ik_all_targets=50,
        )


@dataclass
class Subject:
    """One robot: the dharm model both sides solve and the toolbox's ETS (or None)."""

    key: str
    model: object  # dharm Robot
    label: str  # "builtin" | "rtb-dh"
    ets: object = None
    qlim_note: str = ""
    extra: dict = field(default_factory=dict)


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


def _agree(robot, ets, qs) -> float:
    fk = C.max_difference(robot.fk, ets.eval, qs)
    jac = C.max_difference(robot.jacobian, ets.jacob0, qs)
    lim = float(np.abs(np.asarray(ets.qlim).T - robot.qlim).max())
    return max(fk, jac, lim)


def prepare(key: str, rep: C.Report, have_rtb: bool) -> Subject | None:
    builtin, why = C.builtin_robot(key)
    if not have_rtb:
        if builtin is None:
            rep.note(f"{key}: skipped ({why}; no Robotics Toolbox to copy it from)")
            return None
        return Subject(key, builtin, "builtin")
    r = C.rtb_robot(key)
    note = ""
    if key == "lwr4":
        lim = np.radians(LWR4_LIMITS_DEG)
        for L, (lo, hi) in zip(r.links, lim, strict=True):
            L.qlim = np.array([lo, hi])
        note = "KUKA LWR 4+ limits on both sides (the toolbox's LWR4 copies the Panda's)"
    ets = r.ets()
    if (
        builtin is not None
        and _agree(builtin, ets, builtin.random_q(5, seed=11)) < C.SAME_MODEL_TOL
    ):
        return Subject(key, builtin, "builtin", ets, note)
    twin = C.dharm_from_rtb(r, name=key)
    err = _agree(twin, ets, twin.random_q(5, seed=12))
    if not err < C.SAME_MODEL_TOL:
        raise AssertionError(f"{key}: dharm from the toolbox's DH table differs by {err:.3e}")
    if builtin is not None:
        rep.status(f"{key}: built-in model differs from the toolbox's; solving the toolbox's arm")
    return Subject(key, twin, "rtb-dh", ets, note)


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


def dharm_solver(subject: Subject, T) -> Solver:
    return Solver("dharm", subject.model.ik, T, subject.model.fk)


def rtb_solver(subject: Subject, T, tol: float) -> Solver:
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


# --------------------------------------------------------------------------- benches
def _targets(model, N, *, pin=None, seed=SEED_TARGETS):
    Q = model.random_q(N, seed=seed)
    if pin is not None:
        j, value, within = pin
        rng = np.random.default_rng(seed + 17 + j)
        lo, hi = model.qlim[j]
        Q[:, j] = np.clip(value + rng.uniform(-within, within, N), lo, hi)
    return Q


def _query_rows(rep, subject, bench, solvers, timings, Qs, extra, target_of):
    """Judge each solver and add its row; the dharm row carries ratios and targets."""
    qlim = subject.model.qlim
    figures = {s.impl: judge(s, qlim) for s in solvers}
    dharm = next((s for s in solvers if s.impl == "dharm"), None)
    if dharm is not None and subject.ets is not None:
        # dharm's solutions against the toolbox's FK of the same q* (an independent FK).
        Tr = next(s.T for s in solvers if s.impl != "dharm")
        cross, _, _ = recheck(_rtb_fk_rows(subject.ets), dharm.q, Tr, qlim)
        figures["dharm"][0]["cross_check_failures"] = int((figures["dharm"][1] & ~cross).sum())
    rows = []
    for s in solvers:
        fig, _ = figures[s.impl]
        for f in fig.get("failures", []):
            f["q_star"] = [float(x) for x in Qs[f["index"]]]
        t = timings[s.impl]
        ratio = cpu_ratio = None
        if s.impl == "dharm":
            peers = {
                ("rtb" if p.impl == "rtb" else "rtb_loose"): p for p in solvers if p.impl != "dharm"
            }
            ratio = {k: C.paired_ratio(t, timings[p.impl]) for k, p in peers.items()}
            cpu_ratio = {
                k: C.paired_ratio(
                    C.Timing(t.cpu_samples, 1), C.Timing(timings[p.impl].cpu_samples, 1)
                )
                for k, p in peers.items()
                if t.cpu_samples and timings[p.impl].cpu_samples
            }
        row = rep.add(
            bench,
            robot=subject.key,
            impl=s.impl if s.impl != "rtb-loose" else "rtb",
            model=subject.label if s.impl == "dharm" else "rtb",
            mode="api",
            metric="us_per_query",
            **t.scaled(1e6),
            repeats=len(t.samples),
            per_repeat=t.per_repeat,
            n=subject.model.n,
            cpu_us_per_query=None if t.cpu_median is None else t.cpu_median * 1e6,
            ratio_vs=ratio or None,
            cpu_ratio_vs=cpu_ratio or None,
            **extra,
            **fig,
        )
        rows.append(row)
    rtb_row = next((r for r in rows if r["impl"] == "rtb" and r.get("tol") == RTB_STRICT), None)
    for row in rows:
        if row["impl"] == "dharm":
            recs = target_of(row, rtb_row)
            if recs:
                row["targets"] = recs
                row["target"] = C.combine_targets(recs)
    return rows


def _single_targets(row, rtb_row):
    need = SOLVE_RATE if rtb_row is None else max(SOLVE_RATE, rtb_row["solve_rate"])
    text = "solve rate ≥ 99.9%" + ("" if rtb_row is None else " and ≥ rtb's")
    recs = [C.target(row["solve_rate"], ">=", need, text=text, metric="solve_rate")]
    r = (row.get("ratio_vs") or {}).get("rtb")
    if r is not None:
        recs.append(
            C.target(
                r, "<=", TIME_RATIO, text="mean time ≤ 0.2× rtb (aim 0.1×)", metric="ratio_vs.rtb"
            )
        )
    return recs


def bench_single(subject: Subject, cfg: Config, rep: C.Report) -> None:
    m = subject.model
    Qs = _targets(m, cfg.targets)
    Td = m.fk(Qs)
    Tr = None if subject.ets is None else np.array([subject.ets.eval(q) for q in Qs])
    for variant, calling in (("random", "blocks"), ("mid", "blocks"), ("random", "interleaved")):
        Q0 = (
            m.random_q(cfg.targets, seed=SEED_Q0)
            if variant == "random"
            else np.tile(m.qlim.mean(axis=1), (cfg.targets, 1))
        )
        solvers = [dharm_solver(subject, Td)]
        if Tr is not None:
            solvers.append(rtb_solver(subject, Tr, RTB_STRICT))
        rep.status(f"{subject.key}: ik_single, {variant} seeds, {calling}, {cfg.targets} targets")
        timings = run_queries(solvers, Q0, cfg.blocks, interleaved=calling == "interleaved")
        extra = {"seeds": variant, "calling": calling}
        if subject.qlim_note:
            extra["note"] = subject.qlim_note
        _query_rows(rep, subject, "ik_single", solvers, timings, Qs, extra, _single_targets)


def bench_near_singular(subject: Subject, cfg: Config, rep: C.Report) -> None:
    m = subject.model
    for joint, value in SINGULAR.get(subject.key, []):
        j = m.joint_index(joint)
        for within in PIN_WITHIN:
            Qs = _targets(m, cfg.targets, pin=(j, value, within))
            Td = m.fk(Qs)
            Q0 = m.random_q(cfg.targets, seed=SEED_Q0)
            solvers = [dharm_solver(subject, Td)]
            if subject.ets is not None:
                Tr = np.array([subject.ets.eval(q) for q in Qs])
                solvers += [
                    rtb_solver(subject, Tr, RTB_STRICT),
                    rtb_solver(subject, Tr, RTB_LOOSE),
                ]
            rep.status(f"{subject.key}: ik_near_singular, {joint} within {within:g} of {value:g}")
            timings = run_queries(solvers, Q0, cfg.blocks)
            extra = {
                "seeds": "random",
                "calling": "blocks",
                "pinned": {"joint": joint, "value": value, "within": within},
                "pinned_range": [float(Qs[:, j].min()), float(Qs[:, j].max())],
            }
            if subject.qlim_note:
                extra["note"] = subject.qlim_note

            def target_of(row, rtb_row, joint=joint, within=within):
                recs = []
                if subject.key == "lwr4" and joint == "J4" and within == 1e-2:
                    recs.append(
                        C.target(
                            row["solve_rate"],
                            ">=",
                            SOLVE_RATE,
                            text="LWR4 J4 within 1e-2 of 0: ≥ 99.9% at |e| ≤ 1e-6",
                            metric="solve_rate",
                        )
                    )
                if rtb_row is not None:
                    recs.append(
                        C.target(
                            row["solve_rate"],
                            ">=",
                            rtb_row["solve_rate"],
                            text="solve rate never below rtb's (|e| ≤ 1e-6)",
                            metric="solve_rate",
                        )
                    )
                return recs

            _query_rows(rep, subject, "ik_near_singular", solvers, timings, Qs, extra, target_of)


def _accepts_method(model, T, Q0) -> bool:
    """True when this dharm's `robot.ik` takes a `method` option (closed form vs numerical)."""
    try:
        model.ik(T, Q0, method="numerical")
        return True
    except TypeError:
        return False
    except Exception as exc:  # an InputError naming the option: not supported either
        return "method" not in str(exc)


def bench_batch(key: str, cfg: Config, rep: C.Report) -> None:
    model, why = C.builtin_robot(key)
    if model is None:
        rep.note(f"{key}: ik_batch skipped ({why})")
        return
    N = cfg.batch_n
    Qs = model.random_q(N, seed=SEED_TARGETS + 1)
    T = model.fk(Qs)
    Q0 = model.random_q(N, seed=SEED_Q0 + 1)
    variants = [("default", {})]
    if _accepts_method(model, T[:64], Q0[:64]):
        # Diagnostic: the same call forced onto the numerical solver (no closed form).
        variants.append(("numerical", {"method": "numerical"}))
    for label, options in variants:
        model.ik(T[:64], Q0[:64], **options)  # compile on a small stack first
        trial = min(N, 5000)
        t0 = time.perf_counter()
        model.ik(T[:trial], Q0[:trial], **options)
        estimate = (time.perf_counter() - t0) * N / trial
        result = {}

        def solve(options=options, result=result):
            result["r"] = model.ik(T, Q0, **options)

        if estimate <= cfg.batch_budget / (cfg.batch_repeat + 1):
            repeat, warmup, note = cfg.batch_repeat, 1, None
        else:
            repeat = max(1, min(cfg.batch_repeat, int(cfg.batch_budget // max(estimate, 1e-9))))
            warmup = 0
            note = (
                f"slow ({estimate:.0f} s per call estimated from {trial:,} targets): "
                f"{repeat} timed call(s), no full-size warm-up"
            )
        rep.status(
            f"{key}: ik_batch ({label}), {N:,} targets, ~{estimate:.1f} s per call, "
            f"{warmup} warm-up + {repeat} timed"
        )
        job = C.call_job(solve, items=N, warmup=warmup)
        t = C.interleave({"x": job}, repeat=repeat)["x"]
        r = result["r"]
        ok, _, _ = recheck(model.fk, r.q, T, model.qlim)
        success = np.asarray(r.success) & ok
        rate = 1.0 / t.median
        target = None
        if label == "default":
            target = C.target(
                rate, ">=", BATCH_RATE, text="batch ≥ 40,000 solves/s", metric="solves_per_s"
            )
        if note:
            rep.note(f"{key}: ik_batch ({label}) {note}")
        rep.add(
            "ik_batch",
            robot=key,
            impl="dharm",
            model="builtin",
            mode="batch",
            metric="solves_per_s",
            **t.rate(),
            repeats=len(t.samples),
            per_repeat=t.per_repeat,
            n=model.n,
            seeds="random",
            method=label,
            cpu_ns_per_item=None if t.cpu_median is None else t.cpu_median * 1e9,
            solve_rate=float(success.mean()),
            flag_rate=float(np.mean(r.success)),
            flag_but_check_failed=int((np.asarray(r.success) & ~ok).sum()),
            mean_iterations=float(np.mean(r.iterations)),
            note=note,
            target=target,
        )


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def bench_ik_all(key: str, model, label: str, cfg: Config, rep: C.Report) -> None:
    Qs = model.random_q(cfg.ik_all_targets, seed=SEED_TARGETS + 2)
    Ts = list(model.fk(Qs))
    rep.status(f"{key} ({label}): ik_all on {len(Ts)} targets")
    try:
        t_first = time.perf_counter()
        first = model.ik_all(Ts[0])
        t_first = time.perf_counter() - t_first
        sols = [first] + [model.ik_all(T) for T in Ts[1:]]
    except Exception as exc:
        rep.note(f"{key} ({label}): ik_all raised {type(exc).__name__}: {exc}; skipped")
        rep.add(
            "ik_all",
            robot=key,
            impl="dharm",
            model=label,
            mode="api",
            metric="us_per_call",
            error=f"{type(exc).__name__}: {exc}",
        )
        return
    counts = np.array([len(S) for S in sols])
    distinct = []
    found, verified = 0, 0
    for S, q, T in zip(sols, Qs, Ts, strict=True):
        S = np.asarray(S).reshape(-1, model.n)
        if len(S):
            ok, _, _ = recheck(model.fk, S, np.broadcast_to(T, (len(S), 4, 4)), model.qlim)
            verified += bool(ok.all())
            found += bool((np.abs(S - q).max(axis=1) < 1e-6).any())
            W = np.round(_wrap(S), 6)
            W[np.isclose(np.abs(W), np.pi, atol=1e-6)] = np.pi
            distinct.append(len({tuple(w) for w in W}))
        else:
            distinct.append(0)
    ik_all = model.ik_all

    def loop():
        for T in Ts:
            ik_all(T)

    t = C.interleave({"x": C.call_job(loop, items=len(Ts), warmup=1)}, repeat=cfg.ik_all_repeat)[
        "x"
    ]
    us = t.median * 1e6
    rep.add(
        "ik_all",
        robot=key,
        impl="dharm",
        model=label,
        mode="api",
        metric="us_per_call",
        **t.scaled(1e6),
        repeats=len(t.samples),
        per_repeat=t.per_repeat,
        n=model.n,
        cpu_us_per_call=None if t.cpu_median is None else t.cpu_median * 1e6,
        first_call_s=t_first,
        solutions_mean=float(counts.mean()),
        solutions_min=int(counts.min()),
        solutions_max=int(counts.max()),
        distinct_mod_2pi_mean=float(np.mean(distinct)),
        found_q_star=found / len(Ts),
        all_verified=verified / max(1, int((counts > 0).sum())),
        qlim_span_deg=float(np.degrees(model.qlim[:, 1] - model.qlim[:, 0]).max()),
        target=C.target(us, "<=", IK_ALL_US, text="ik_all ≤ 20 µs per call", metric="us_per_call"),
    )


# --------------------------------------------------------------------------- output
def _pct(x):
    return "—" if x is None else f"{100 * x:.2f}%"


def _ratio(row, peer="rtb", key="ratio_vs"):
    r = (row.get(key) or {}).get(peer)
    return "" if r is None else f"{r:.3f}×"


def _impl(row):
    if row["impl"] == "rtb":
        return "rtb ik_LM tol=1e-6 (loose)" if row.get("tol") == RTB_LOOSE else "rtb ik_LM"
    return row["impl"]


def _solver_mix(row):
    # dharm's solvers by share of the queries: "closed_form", "numerical 97% + closed_form 3%".
    mix = row.get("solver")
    if not mix:
        return ""
    total = sum(mix.values())
    parts = sorted(mix.items(), key=lambda kv: -kv[1])
    if len(parts) == 1:
        return parts[0][0]
    return " + ".join(f"{k} {100 * v / total:.0f}%" for k, v in parts)


def _marks(row):
    return " ".join(C.pass_mark(t) for t in C.row_targets(row))


def print_tables(rep: C.Report, cfg: Config) -> None:
    rows = rep.rows
    note = (
        f"value = median over {cfg.blocks} blocks of the mean time per query (failures "
        "included); ratio = dharm / rtb, median of per-block ratios of wall time (CPU ÷ rtb: of "
        "process CPU time); success re-checked: |e| ≤ 1e-6 m / rad and inside the limits"
    )
    cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("seeds", lambda r: r.get("seeds", ""), "left"),
        ("calling", lambda r: r.get("calling", ""), "left"),
        ("impl", _impl, "left"),
        ("solver", _solver_mix, "left"),
        ("model", lambda r: r["model"], "left"),
        ("N", lambda r: f"{r['queries']:,}", "right"),
        ("solved", lambda r: _pct(r["solve_rate"]), "right"),
        ("own flag", lambda r: _pct(r["flag_rate"]), "right"),
        ("µs/query", lambda r: C.fmt_num(r["value"]), "right"),
        ("mean µs (all)", lambda r: C.fmt_num(r["mean_us"]), "right"),
        ("median query µs", lambda r: C.fmt_num(r["median_query_us"]), "right"),
        ("CPU µs/query", lambda r: C.fmt_num(r.get("cpu_us_per_query")), "right"),
        ("iters", lambda r: f"{r['mean_iterations']:.1f}", "right"),
        ("÷ rtb", _ratio, "right"),
        ("CPU ÷ rtb", lambda r: _ratio(r, "rtb", "cpu_ratio_vs"), "right"),
        ("targets", _marks, "left"),
    ]
    rep.table(
        f"IK protocol, {cfg.targets:,} targets per robot — {note}",
        [r for r in rows if r["bench"] == "ik_single"],
        cols,
    )
    ns_cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("pinned", lambda r: f"{r['pinned']['joint']} ±{r['pinned']['within']:g}", "left"),
        ("impl", _impl, "left"),
        ("solver", _solver_mix, "left"),
        ("solved", lambda r: _pct(r["solve_rate"]), "right"),
        ("|e|≤1e-6", lambda r: _pct(r.get("strict_rate", r["solve_rate"])), "right"),
        ("own flag", lambda r: _pct(r["flag_rate"]), "right"),
        ("µs/query", lambda r: C.fmt_num(r["value"]), "right"),
        ("mean µs (all)", lambda r: C.fmt_num(r["mean_us"]), "right"),
        ("CPU µs/query", lambda r: C.fmt_num(r.get("cpu_us_per_query")), "right"),
        ("÷ rtb", _ratio, "right"),
        ("÷ rtb loose", lambda r: _ratio(r, "rtb_loose"), "right"),
        ("targets", _marks, "left"),
    ]
    rep.table(
        "Near-singular targets (q* joint pinned near its singular value, clipped into the "
        "limits; random seeds) — 'solved' for the loose row = its own flag + limits",
        [r for r in rows if r["bench"] == "ik_near_singular"],
        ns_cols,
    )
    rep.table(
        "Batch IK: robot.ik(T_stack, Q0_stack) [solves per second] — "
        "median of the timed repeats; CPU = process CPU time per solve, all threads; method "
        'numerical: the same call with method="numerical" (no closed form), a diagnostic',
        [r for r in rows if r["bench"] == "ik_batch"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("model", lambda r: r["model"], "left"),
            ("method", lambda r: r.get("method", ""), "left"),
            ("N", lambda r: f"{r['per_repeat']:,}", "right"),
            ("repeats", lambda r: str(r["repeats"]), "right"),
            ("solves/s", lambda r: C.fmt_num(r["value"]), "right"),
            ("min–max", lambda r: f"{C.fmt_num(r['min'])}–{C.fmt_num(r['max'])}", "right"),
            ("CPU µs/solve", lambda r: C.fmt_num((r.get("cpu_ns_per_item") or 0) / 1e3), "right"),
            ("solved", lambda r: _pct(r["solve_rate"]), "right"),
            ("target", _marks, "left"),
        ],
    )
    rep.table(
        "ik_all (every solution, closed form) [µs per call]",
        [r for r in rows if r["bench"] == "ik_all" and "value" in r],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("model", lambda r: r["model"], "left"),
            ("limits span", lambda r: f"{r['qlim_span_deg']:.0f}°", "right"),
            ("µs/call", lambda r: C.fmt_num(r["value"]), "right"),
            ("min–max", lambda r: f"{C.fmt_num(r['min'])}–{C.fmt_num(r['max'])}", "right"),
            ("CPU µs/call", lambda r: C.fmt_num(r.get("cpu_us_per_call")), "right"),
            (
                "solutions mean (min–max)",
                lambda r: f"{r['solutions_mean']:.1f} ({r['solutions_min']}–{r['solutions_max']})",
                "right",
            ),
            ("distinct mod 2π", lambda r: f"{r['distinct_mod_2pi_mean']:.2f}", "right"),
            ("q* found", lambda r: _pct(r["found_q_star"]), "right"),
            ("all verified", lambda r: _pct(r["all_verified"]), "right"),
            ("target", _marks, "left"),
        ],
    )
    summary = [(r, t) for r in rows for t in C.row_targets(r)]
    if summary and not rep.json_only:
        from rich.markup import escape
        from rich.table import Table

        tab = Table(title="Targets", title_justify="left", title_style="bold")
        for h, j in (
            ("target", "left"),
            ("bench", "left"),
            ("robot", "left"),
            ("variant", "left"),
            ("value", "right"),
            ("threshold", "right"),
            ("", "left"),
        ):
            tab.add_column(h, justify=j)
        for r, t in summary:
            variant = r.get("seeds", "")
            if r.get("pinned"):
                variant = f"{r['pinned']['joint']} ±{r['pinned']['within']:g}"
            tab.add_row(
                escape(t["text"]),
                r["bench"],
                f"{r['robot']} ({r['model']})",
                variant,
                C.fmt_num(t["value"]),
                C.fmt_num(t["threshold"]),
                C.pass_mark(t),
            )
        rep.out.print(tab)
    rep.print_notes()


# --------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="200 targets, a 20,000-target batch")
    ap.add_argument("--json-only", action="store_true", help="print only the JSON lines")
    ap.add_argument("--targets", type=int, default=None, help="targets per robot and variant")
    ap.add_argument(
        "--robots", default=",".join(ROBOTS), help="comma-separated subset of " + ",".join(ROBOTS)
    )
    ap.add_argument("--no-batch", action="store_true", help="skip the 100,000-target batch")
    ap.add_argument(
        "--single-only",
        action="store_true",
        help="only ik_single (no near-singular, batch, ik_all)",
    )
    args = ap.parse_args(argv)
    cfg = Config.quick() if args.quick else Config()
    if args.targets is not None:
        if args.targets < 1:
            ap.error("--targets: expected a positive number")
        cfg.targets = args.targets
    keys = args.robots.split(",")
    for key in keys:
        if key not in ROBOTS:
            ap.error(f"--robots: expected names from {ROBOTS}, got {key!r}")
    rep = C.Report("ik", json_only=args.json_only)
    rtb, why = C.optional_import("roboticstoolbox")
    if rtb is None:
        rep.note(f"Robotics Toolbox peer skipped: {why}; dharm is timed alone on its built-ins")
    rep.add_env(config=cfg.__dict__)
    t_start = time.perf_counter()

    for key in keys:
        subject = prepare(key, rep, rtb is not None)
        if subject is None:
            continue
        if subject.qlim_note:
            rep.note(f"{key}: {subject.qlim_note}")
        bench_single(subject, cfg, rep)
        if not args.single_only:
            bench_near_singular(subject, cfg, rep)
    if args.single_only:
        keys = []
    if not args.no_batch:
        for key in ("panda", "ur5"):
            if key in keys:
                bench_batch(key, cfg, rep)
    for key in ("puma560", "ur5"):
        if key not in keys:
            continue
        builtin, why = C.builtin_robot(key)
        if builtin is None:
            rep.note(f"{key}: ik_all skipped ({why})")
        else:
            bench_ik_all(key, builtin, "builtin", cfg, rep)
        if key == "ur5" and rtb is not None:
            bench_ik_all(key, C.dharm_from_rtb(C.rtb_robot(key), name=key), "rtb-dh", cfg, rep)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if load is not None and load > 0.5 * (os.cpu_count() or 1):
        rep.note(
            f"machine busy: 1-min load average {load:.1f} on {os.cpu_count()} CPUs at the end; "
            "absolute times are pessimistic, the paired ratios less so"
        )
    rep.note(f"total run time {time.perf_counter() - t_start:.0f} s")
    print_tables(rep, cfg)
    rep.print_json()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
