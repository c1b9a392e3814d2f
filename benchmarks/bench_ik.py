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
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
from _ik_more import bench_batch, bench_ik_all  # noqa: E402
from _ik_queries import (  # noqa: E402, F401  (pose_errors: bench_learned_ik imports it here)
    LWR4_LIMITS_DEG,
    PIN_WITHIN,
    ROBOTS,
    RTB_LOOSE,
    RTB_STRICT,
    SEED_Q0,
    SEED_TARGETS,
    SINGULAR,
    SOLVE_RATE,
    TIME_RATIO,
    Solver,
    _rtb_fk_rows,
    dharm_solver,
    judge,
    pose_errors,
    recheck,
    rtb_solver,
    run_queries,
)
from _ik_tables import print_tables  # noqa: E402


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
