"""Learned IK warm start (dharm.learn) against the default seeding, same targets, same run.

Run from the repository root (needs the ``learn`` extra, torch 2.13 CPU)::

    python benchmarks/bench_learned_ik.py              # default data set, 1,000 targets
    python benchmarks/bench_learned_ik.py --quick      # 30,000 samples, 300 targets
    python benchmarks/bench_learned_ik.py --robots panda --samples 50000

Per robot (humanoid7, panda):

- ``train``: `dharm.learn.make_dataset(robot, samples)` then `dharm.learn.train` with the
  P penalty (dharm's default w = 100), with the seed article's w = 0.1 and without it
  (w = 0); seconds of each, on this machine.
- ``network``: the proposal alone, ``model.propose(T, q_current)``: position [m] and
  rotation [rad] error of its FK against the target (median, 90th percentile).
- ``inference``: one proposal through the public API (µs per call, wall and CPU) and a
  batch of 10,000 (µs per pose).
- ``ik``: the BENCHMARK.md protocol (q* uniform inside the limits, T = fk(q*), current
  configuration q_c uniform and independent), one ``robot.ik`` call per query, three
  seedings in the same blocks, round-robin: ``current`` (``robot.ik(T, q_c)``, the
  default use), ``mid`` (``robot.ik(T)``, the default q0), ``learned``
  (``robot.ik(T, q_c, warm_start=model)``; the proposal's cost is inside the timed
  call). Wall time and the calling thread's CPU time (``thread_time``, what a query
  costs without the waits of a loaded machine) per query. Success re-checked here by FK: |Δp| ≤ 1e-6 m, angle ≤ 1e-6 rad, inside the
  limits. Mean iterations (restarts' included) and mean time per query.
- ``p_share``: the share of proposals and of refined solutions with P > 0.95, for the
  model with and without the P penalty, and of the default seeding's solutions.

Targets: learned success ≥ 99.9%; its mean time (the calling thread's CPU time: on a
machine shared by many processes the wall-clock mean is dominated by waits for a core,
so wall mean and median are printed beside it) and mean iterations below both default
seedings; the penalty lowers the share of proposals with P > 0.95; inference ≤ 10 µs
per pose; training of the default set ≤ 600 s.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
from bench_ik import pose_errors  # noqa: E402

ROBOTS = ("humanoid7", "panda")
TOL = 1e-6
SEED_TARGETS, SEED_CURRENT = 20240601, 20240602


def verified(robot, T, Q) -> np.ndarray:
    ep, er = pose_errors(robot.fk(Q), T)
    return (ep <= TOL) & (er <= TOL) & robot.within_limits(Q)


def run_robot(key, args, rep, learn):
    robot = C.builtin_robot(key)[0]
    rep.status(f"{key}: data set of {args.samples} samples")
    t0 = time.perf_counter()
    data = learn.make_dataset(robot, args.samples, progress=not args.json_only)
    t_data = time.perf_counter() - t0
    models = {}
    for w in (learn.P_WEIGHT, learn.SEED_P_WEIGHT, 0.0):
        rep.status(f"{key}: training, P weight {w}")
        models[w] = learn.train(robot, data, p_weight=w, progress=not args.json_only)
        if args.save:
            models[w].save(Path(args.save) / f"{key}_p{w:g}.npz")
    model = models[learn.P_WEIGHT]
    for w, m in models.items():
        i = m.info
        rep.add(
            "train",
            robot=key,
            impl="dharm",
            mode="batch",
            metric="s",
            value=i["seconds"] + t_data,
            data_s=t_data,
            train_s=i["seconds"],
            samples=i["samples"],
            epochs=i["epochs"],
            stopped_by=i["stopped_by"],
            val_mse=i["val_mse"],
            p_weight=w,
            hidden=i["hidden"],
            loadavg_1min=os.getloadavg()[0],
            target=C.target(
                i["seconds"] + t_data, "<=", 600.0, text="data set + training ≤ 10 min", metric="s"
            ),
        )

    N = args.targets
    qs = robot.random_q(N, seed=SEED_TARGETS)
    T = robot.fk(qs)
    qc = robot.random_q(N, seed=SEED_CURRENT)

    prop = {w: m.propose(T, qc) for w, m in models.items()}
    ep, er = pose_errors(robot.fk(prop[learn.P_WEIGHT]), T)
    rep.add(
        "network",
        robot=key,
        impl="dharm",
        mode="batch",
        metric="m",
        value=float(np.median(ep)),
        pos_p90=float(np.quantile(ep, 0.9)),
        rot_median=float(np.median(er)),
        rot_p90=float(np.quantile(er, 0.9)),
    )

    # Inference: one pose through the public API, and a batch.
    m = model
    TB = robot.fk(robot.random_q(10_000, seed=3))
    QB = robot.random_q(10_000, seed=4)
    single = C.time_call(lambda: [m.propose(TB[i], QB[i]) for i in range(200)], items=200, repeat=7)
    batch = C.time_call(lambda: m.propose(TB, QB), items=10_000, repeat=5)
    rep.add(
        "inference",
        robot=key,
        impl="dharm",
        mode="api",
        metric="us_per_pose",
        **single.scaled(1e6),
        cpu_us=single.cpu_median * 1e6,
        batch_us_per_pose=batch.median * 1e6,
        batch_cpu_us_per_pose=batch.cpu_median * 1e6,
        repeats=7,
        per_repeat=200,
        # Judged on CPU time: on a shared machine the wall time is mostly waiting for a core.
        target=C.target(
            single.cpu_median * 1e6, "<=", 10.0, text="inference ≤ 10 µs CPU per pose", metric="us"
        ),
    )

    # IK: three seedings on the same targets, blocks round-robin, every query timed.
    seedings = {
        "current": lambda i: robot.ik(T[i], qc[i]),
        "mid": lambda i: robot.ik(T[i]),
        "learned": lambda i: robot.ik(T[i], qc[i], warm_start=model),
    }
    for f in seedings.values():  # warm-up (compilation, caches)
        f(0)
    out = {
        k: {"t": np.zeros(N), "cpu": np.zeros(N), "it": np.zeros(N), "q": np.zeros((N, robot.n))}
        for k in seedings
    }
    blocks = np.array_split(np.arange(N), args.blocks)
    for b, idx in enumerate(blocks):
        order = list(seedings)[b % 3 :] + list(seedings)[: b % 3]
        for k in order:
            f = seedings[k]
            for i in idx:
                c0 = time.thread_time()
                t0 = time.perf_counter()
                res = f(i)
                out[k]["t"][i] = time.perf_counter() - t0
                out[k]["cpu"][i] = time.thread_time() - c0
                out[k]["it"][i] = res.iterations
                out[k]["q"][i] = res.q
    ok = {k: verified(robot, T, v["q"]) for k, v in out.items()}
    mean_t = {k: float(v["t"].mean()) for k, v in out.items()}
    # The calling thread's CPU time: what the solve cost, without the waits of a loaded machine.
    mean_cpu = {k: float(v["cpu"].mean()) for k, v in out.items()}
    mean_it = {k: float(v["it"].mean()) for k, v in out.items()}
    for k in seedings:
        targets = [
            C.target(float(ok[k].mean()), ">=", 0.999, text="success ≥ 99.9%", metric="rate")
        ]
        if k == "learned":
            for base in ("current", "mid"):
                targets.append(
                    C.target(
                        mean_cpu[k], "<=", mean_cpu[base], text=f"mean CPU < {base}", metric="s"
                    )
                )
                targets.append(
                    C.target(
                        mean_it[k], "<=", mean_it[base], text=f"iterations < {base}", metric="it"
                    )
                )
        rep.add(
            "ik",
            robot=key,
            impl="dharm",
            mode="api",
            seeding=k,
            metric="us_per_query",
            value=mean_t[k] * 1e6,
            median_us=float(np.median(out[k]["t"]) * 1e6),
            cpu_us=mean_cpu[k] * 1e6,
            success=float(ok[k].mean()),
            iterations=mean_it[k],
            p_share=float((robot.parallel_index(out[k]["q"]) > 0.95).mean()),
            targets=targets,
            target=C.combine_targets(targets),
        )

    # Batch solves (all targets in one call), the same three seedings.
    batch_jobs = {
        "current": C.call_job(lambda: robot.ik(T, qc), items=N),
        "mid": C.call_job(lambda: robot.ik(T), items=N),
        "learned": C.call_job(lambda: robot.ik(T, qc, warm_start=model), items=N),
    }
    timings = C.interleave(batch_jobs, repeat=3)
    for k, tm in timings.items():
        rep.add(
            "ik_batch",
            robot=key,
            impl="dharm",
            mode="batch",
            seeding=k,
            metric="us_per_solve",
            **tm.scaled(1e6),
            cpu_us=tm.cpu_median * 1e6,
        )

    # The P penalty: proposals and refined solutions of each model.
    for w, mdl in models.items():
        refined = robot.ik(T, qc, warm_start=mdl)
        share_prop = float((robot.parallel_index(prop[w]) > 0.95).mean())
        rep.add(
            "p_share",
            robot=key,
            impl="dharm",
            mode="batch",
            metric="share",
            value=share_prop,
            p_weight=w,
            refined_share=float((robot.parallel_index(refined.q) > 0.95).mean()),
            refined_success=float(verified(robot, T, refined.q).mean()),
        )
    shares = {
        r["p_weight"]: r["value"] for r in rep.rows if r["bench"] == "p_share" and r["robot"] == key
    }
    rep.rows[-3]["target"] = C.target(
        shares[learn.P_WEIGHT],
        "<=",
        shares[0.0] - 1e-9,
        text="penalty lowers P > 0.95 share",
        metric="share",
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="30,000 samples, 300 targets")
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--samples", type=int, default=None)
    ap.add_argument("--targets", type=int, default=None)
    ap.add_argument("--save", default=None, help="folder to keep the trained models in")
    ap.add_argument("--json-only", action="store_true")
    args = ap.parse_args()
    from dharm import learn

    args.samples = args.samples or (30_000 if args.quick else learn.DEFAULT_SAMPLES)
    args.targets = args.targets or (300 if args.quick else 1000)
    args.blocks = 5 if args.quick else 10
    rep = C.Report("learned_ik", json_only=args.json_only)
    rep.add_env(samples=args.samples, targets=args.targets)
    for key in args.robots.split(","):
        run_robot(key.strip(), args, rep, learn)
    rows = rep.rows
    f = C.fmt_num
    rep.table(
        "Training (data set + training, this machine)",
        [r for r in rows if r["bench"] == "train"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("P weight", lambda r: f(r["p_weight"]), "right"),
            ("samples", lambda r: f(r["samples"]), "right"),
            ("epochs", lambda r: f"{r['epochs']} ({r['stopped_by']})", "right"),
            ("val mse \\[rad²]", lambda r: f(r["val_mse"]), "right"),
            ("data \\[s]", lambda r: f(r["data_s"]), "right"),
            ("train \\[s]", lambda r: f(r["train_s"]), "right"),
            ("load", lambda r: f(r["loadavg_1min"]), "right"),
            ("", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    rep.table(
        "Network alone: FK of the proposal against the target",
        [r for r in rows if r["bench"] == "network"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("pos median \\[m]", lambda r: f(r["value"]), "right"),
            ("pos p90 \\[m]", lambda r: f(r["pos_p90"]), "right"),
            ("rot median \\[rad]", lambda r: f(r["rot_median"]), "right"),
            ("rot p90 \\[rad]", lambda r: f(r["rot_p90"]), "right"),
        ],
    )
    rep.table(
        "Inference without torch (numba)",
        [r for r in rows if r["bench"] == "inference"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("single \\[µs/pose]", lambda r: f(r["value"]), "right"),
            ("single CPU \\[µs]", lambda r: f(r["cpu_us"]), "right"),
            ("batch \\[µs/pose]", lambda r: f(r["batch_us_per_pose"]), "right"),
            ("batch CPU \\[µs/pose]", lambda r: f(r["batch_cpu_us_per_pose"]), "right"),
            ("", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    rep.table(
        "IK, same targets, same run (numerical solver, |e| ≤ 1e-6, FK re-checked)",
        [r for r in rows if r["bench"] == "ik"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("seeding", lambda r: r["seeding"], "left"),
            ("success", lambda r: f"{100 * r['success']:.2f}%", "right"),
            ("mean iterations", lambda r: f(r["iterations"]), "right"),
            ("mean \\[µs]", lambda r: f(r["value"]), "right"),
            ("median \\[µs]", lambda r: f(r["median_us"]), "right"),
            ("mean CPU \\[µs]", lambda r: f(r["cpu_us"]), "right"),
            ("P > 0.95", lambda r: f"{100 * r['p_share']:.1f}%", "right"),
            ("", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    rep.table(
        "Share with P > 0.95, with and without the P penalty",
        [r for r in rows if r["bench"] == "p_share"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("P weight", lambda r: f(r["p_weight"]), "right"),
            ("proposals", lambda r: f"{100 * r['value']:.1f}%", "right"),
            ("refined", lambda r: f"{100 * r['refined_share']:.1f}%", "right"),
            ("refined success", lambda r: f"{100 * r['refined_success']:.2f}%", "right"),
            ("", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    rep.table(
        "Batch IK (one call on every target), per solve",
        [r for r in rows if r["bench"] == "ik_batch"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("seeding", lambda r: r["seeding"], "left"),
            ("wall \\[µs]", lambda r: f(r["value"]), "right"),
            ("CPU \\[µs]", lambda r: f(r["cpu_us"]), "right"),
        ],
    )
    rep.note(f"load average (1, 5, 15 min) at the end: {os.getloadavg()}")
    rep.print_notes()
    rep.print_json()


if __name__ == "__main__":
    main()
