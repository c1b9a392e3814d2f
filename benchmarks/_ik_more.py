"""The IK benchmark's batch and ik_all rows (see `bench_ik.py`)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
from _ik_queries import BATCH_RATE, IK_ALL_US, SEED_Q0, SEED_TARGETS, recheck  # noqa: E402


def _accepts_method(model, T, Q0) -> bool:
    """True when this dharm's `robot.ik` takes a `method` option (closed form vs numerical)."""
    try:
        model.ik(T, Q0, method="numerical")
        return True
    except TypeError:
        return False
    except Exception as exc:  # an InputError naming the option: not supported either
        return "method" not in str(exc)


def bench_batch(key: str, cfg, rep: C.Report) -> None:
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


def bench_ik_all(key: str, model, label: str, cfg, rep: C.Report) -> None:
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
        S = getattr(S, "q", S).reshape(-1, model.n)  # an IKSolutions (older dharm: an array)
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
