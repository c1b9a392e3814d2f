"""Kinematics throughput of dharm against roboticstoolbox-python and pinocchio.

Run from the repository root::

    python benchmarks/bench_kinematics.py            # full run, a few minutes on 2 cores
    python benchmarks/bench_kinematics.py --quick    # short run (smaller batch, shorter repeats)
    python benchmarks/bench_kinematics.py --json-only  # only the JSON lines on stdout

Robots: Panda (7, modified DH), UR5 (6), LWR4 (7), Puma560 (6).

Models. Each timed dharm model is checked to compute the same thing as the peer it is
compared with (FK and world Jacobian at 5 configurations, max difference < 1e-9) before
anything is timed:

- ``builtin``: ``dharm.load(key)``, compared with the Robotics Toolbox model when they
  happen to agree, and with pinocchio on example-robot-data's URDF (Panda: panda_link0 ->
  panda_link8; UR5: base -> tool0) when dharm cannot import that URDF itself.
- ``rtb-dh``: built with ``dharm.Robot.from_dh`` from the Robotics Toolbox model's own DH
  table, base and tool, when the built-in model differs from the toolbox's (e.g. the
  toolbox's Panda carries the Franka Hand as its tool).
- ``urdf``: ``dharm.load(urdf, base=..., tip=...)`` on the same URDF pinocchio reads
  (Panda: panda_link0 -> panda_link8; UR5: base_link -> tool0), when dharm's URDF import
  is available; preferred over ``builtin`` for the pinocchio ratio.

A ratio against a peer is only reported on the dharm row whose model passed that check.

Benches (the ``bench`` field; row schema in ``_common.py``):

- ``fk_single`` / ``jac_single``: one configuration through the public API,
  ``robot.fk(q)`` / ``robot.jacobian(q)``, µs per call (``us_per_call``). Peers:
  ``ets().eval(q)`` / ``ets().jacob0(q)`` (impl ``rtb``); ``framesForwardKinematics`` +
  ``data.oMf[tip].homogeneous`` / ``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)``
  (impl ``pinocchio``); for FK also ``forwardKinematics`` + ``updateFramePlacement``
  (impl ``pinocchio-lean``, the cheaper way to get one frame). Each side does the whole
  job from q and returns a new array: ``computeFrameJacobian`` is pinocchio's one call
  that runs the forward pass and the tip's Jacobian (origin at the tip, world axes, as
  dharm's ``frame="world"``), not ``computeJointJacobians`` + ``getFrameJacobian``;
  ``framesForwardKinematics`` also places every other frame of the URDF, which the lean
  row does not. Besides wall time (median of paired rounds) every single-call row
  carries the process CPU time per call (``cpu_ns_per_item``) and CPU-time ratios
  (``ratio_cpu_vs``): on a loaded machine CPU time leaves out the time the process
  waited for a core, so it is the steadier figure.
- ``fk_batch`` / ``jac_batch``: dharm ``robot.fk(Q)`` / ``robot.jacobian(Q)`` on
  ``Q`` of shape (1_000_000, n) (mode ``batch``), poses per second (``poses_per_s``);
  peers in a Python loop over a 20,000-row sample, result stored (mode ``loop``).
- ``import``: ``python -c "import dharm"`` minus ``python -c pass``, seconds; the row also
  carries ``-X importtime``'s cumulative figure for ``dharm`` and whether numba was imported.
- ``cli_warm`` / ``cli_cold``: the ``dharm`` command (``dharm robots``, or ``--help``),
  seconds; cold runs a copy of the package with numba's on-disk cache removed.
- ``first_use_warm`` / ``first_use_cold``: a fresh process that imports dharm, builds a
  Panda from its DH table and makes its first fk/jacobian calls (single and batch);
  seconds, with the phases in ``phases``. Cold: numba cache removed (compilation).

Targets (printed PASS/FAIL): single FK ≤ 0.5× the Robotics Toolbox's ``eval``; batch FK
of a 7-axis arm ≥ 5e6 poses/s; batch Jacobian ≥ 5e6 poses/s (every arm).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
import _startup as S  # noqa: E402

ROBOTS = ("panda", "ur5", "lwr4", "puma560")
SINGLE_FK_RATIO = 0.5  # dharm fk(q) time / rtb eval(q) time
BATCH_FK_RATE = 5e6  # poses/s, 7-axis arm
BATCH_JAC_RATE = 5e6  # Jacobians/s


@dataclass
class Config:
    repeat: int = 15  # timed rounds of single-call figures (paired round by round)
    min_time: float = 0.05  # seconds per repeat of a single-call figure
    batch_n: int = 1_000_000
    batch_repeat: int = 5
    loop_n: int = 20_000
    sub_repeat: int = 5  # subprocess timings
    cold_repeat: int = 3

    @classmethod
    def quick(cls) -> Config:
        return cls(
            repeat=9,
            min_time=0.01,
            batch_n=200_000,
            batch_repeat=5,
            loop_n=2_000,
            sub_repeat=3,
            cold_repeat=1,
        )


@dataclass
class Subject:
    """One robot: the dharm models to time and the peers checked against them."""

    key: str
    n: int
    models: dict = field(default_factory=dict)  # label -> dharm Robot
    rtb: object = None  # roboticstoolbox ETS
    rtb_label: str | None = None  # dharm model label that matches the toolbox
    pin: C.PinArm | None = None
    pin_label: str | None = None  # dharm model label that matches pinocchio

    def peers_of(self, label: str) -> list[str]:
        out = []
        if self.rtb is not None and self.rtb_label == label:
            out.append("rtb")
        if self.pin is not None and self.pin_label == label:
            out += ["pinocchio", "pinocchio-lean"]
        return out


# --------------------------------------------------------------------------- setup
def _agree_rtb(robot, ets, qs) -> float:
    return max(
        C.max_difference(robot.fk, ets.eval, qs), C.max_difference(robot.jacobian, ets.jacob0, qs)
    )


def _agree_pin(robot, arm: C.PinArm, qs, frame=None) -> float:
    fk = lambda q: arm.fk_rel(q, frame)  # noqa: E731
    jac = lambda q: arm.jac_rel(q, frame)  # noqa: E731
    return max(C.max_difference(robot.fk, fk, qs), C.max_difference(robot.jacobian, jac, qs))


def prepare(key: str, rep: C.Report, have_rtb: bool, have_pin: bool) -> Subject | None:
    import dharm

    builtin, why = C.builtin_robot(key)
    if builtin is None:
        rep.note(f"{key}: {why}; dharm is timed on the Robotics Toolbox's DH table instead")
    subject = Subject(key, builtin.n if builtin is not None else 0)
    if builtin is not None:
        subject.models["builtin"] = builtin

    if have_rtb:
        r = C.rtb_robot(key)
        subject.rtb = r.ets()
        subject.n = r.n
        if builtin is not None:
            err = _agree_rtb(builtin, subject.rtb, builtin.random_q(5, seed=11))
            if err < C.SAME_MODEL_TOL:
                subject.rtb_label = "builtin"
            else:
                rep.status(
                    f"{key}: built-in model differs from the toolbox's (max {err:.2e}); "
                    "using the toolbox's DH table for the comparison"
                )
        if subject.rtb_label is None:
            twin = C.dharm_from_rtb(r, name=key)
            err = _agree_rtb(twin, subject.rtb, twin.random_q(5, seed=12))
            if not err < C.SAME_MODEL_TOL:
                raise AssertionError(
                    f"{key}: dharm from the toolbox's DH table differs by {err:.3e}"
                )
            subject.models["rtb-dh"] = twin
            subject.rtb_label = "rtb-dh"

    if have_pin and key in C.PIN_URDFS:
        arm = C.pin_arm(key)
        subject.pin = arm
        try:
            urdf_robot = dharm.load(arm.urdf, tip=arm.tip_link, base=arm.root_link)
        except Exception as exc:
            rep.note(
                f"{key}: dharm.load(URDF) unavailable ({type(exc).__name__}: {exc}); "
                "comparing pinocchio with dharm's built-in model instead"
            )
            urdf_robot = None
        if urdf_robot is not None:
            err = _agree_pin(urdf_robot, arm, urdf_robot.random_q(5, seed=13), frame=arm.root)
            if err < C.SAME_MODEL_TOL:
                subject.models["urdf"] = urdf_robot
                subject.pin_label = "urdf"
            else:
                rep.note(f"{key}: dharm's URDF import differs from pinocchio by {err:.2e}")
        if subject.pin_label is None and builtin is not None:
            err = _agree_pin(builtin, arm, builtin.random_q(5, seed=14))
            if err < C.SAME_MODEL_TOL:
                subject.pin_label = "builtin"
            else:
                rep.note(f"{key}: built-in model differs from {arm.urdf.name} by {err:.2e}")
        if subject.pin_label is None:
            rep.note(f"{key}: pinocchio timed alone on its own model (no matching dharm model)")
    if not subject.models:
        rep.note(f"{key}: skipped (no built-in model and no Robotics Toolbox to copy it from)")
        return None
    return subject


# --------------------------------------------------------------------------- single calls
def _add_rows(rep, subject, bench, timings, *, mode_of, metric, values, target_of):
    """One row per timed job; dharm rows get paired ratios against the peers of their model."""
    for (impl, model), t in timings.items():
        ratio = ratio_cpu = None
        if impl == "dharm":
            peers = {p: tp for (p, _), tp in timings.items() if p in subject.peers_of(model)}
            ratio = {p: C.paired_ratio(t, tp) for p, tp in peers.items()}
            if t.cpu_samples:
                ratio_cpu = {p: _paired_cpu_ratio(t, tp) for p, tp in peers.items()}
        rep.add(
            bench,
            robot=subject.key,
            impl=impl,
            model=model,
            mode=mode_of(impl),
            metric=metric,
            **values(t),
            repeats=len(t.samples),
            per_repeat=t.per_repeat,
            n=subject.n,
            cpu_ns_per_item=None if t.cpu_median is None else t.cpu_median * 1e9,
            ratio_vs=ratio or None,
            ratio_cpu_vs=ratio_cpu or None,
            target=target_of(impl, t, ratio) if impl == "dharm" else None,
        )


def _paired_cpu_ratio(a, b) -> float:
    """Median over rounds of a's CPU time / b's CPU time (both from `C.interleave`)."""
    return statistics.median(x / y for x, y in zip(a.cpu_samples, b.cpu_samples, strict=True))


def _cpu_stmt_job(stmt: str, ns: dict, *, min_time: float):
    """`C.stmt_job` that also reports the process CPU time: (wall, CPU) seconds per run."""
    wall = C.stmt_job(stmt, ns, min_time=min_time)

    def run() -> tuple[float, float]:
        c0 = time.process_time()
        w = wall()
        return w, (time.process_time() - c0) / wall.per_repeat

    run.per_repeat = wall.per_repeat
    return run


def bench_single(subject: Subject, cfg: Config, rep: C.Report) -> None:
    key = subject.key
    q = next(iter(subject.models.values())).random_q(seed=1)
    fk_jobs, jac_jobs = {}, {}
    job = lambda stmt, ns: _cpu_stmt_job(stmt, ns, min_time=cfg.min_time)  # noqa: E731
    for label, robot in subject.models.items():
        ns = {"fk": robot.fk, "jac": robot.jacobian, "q": q}
        fk_jobs["dharm", label] = job("fk(q)", ns)
        jac_jobs["dharm", label] = job("jac(q)", ns)
    if subject.rtb is not None:
        ns = {"e": subject.rtb, "q": q}
        fk_jobs["rtb", "rtb"] = job("e.eval(q)", ns)
        jac_jobs["rtb", "rtb"] = job("e.jacob0(q)", ns)
    if subject.pin is not None:
        arm = subject.pin
        pin = arm.pin
        ns = {
            "pin": pin,
            "m": arm.model,
            "d": arm.data,
            "q": q,
            "fid": arm.tip,
            "LWA": pin.LOCAL_WORLD_ALIGNED,
        }
        fk_jobs["pinocchio", "urdf"] = job(
            "pin.framesForwardKinematics(m, d, q); d.oMf[fid].homogeneous", ns
        )
        fk_jobs["pinocchio-lean", "urdf"] = job(
            "pin.forwardKinematics(m, d, q); pin.updateFramePlacement(m, d, fid).homogeneous", ns
        )
        jac_jobs["pinocchio", "urdf"] = job("pin.computeFrameJacobian(m, d, q, fid, LWA)", ns)

    def fk_target(impl, t, ratio):
        if ratio and "rtb" in ratio:
            return C.target(
                ratio["rtb"],
                "<=",
                SINGLE_FK_RATIO,
                text="single fk ≤ 0.5× rtb eval",
                metric="ratio_vs.rtb",
            )
        return None

    for bench, jobs, tgt in (
        ("fk_single", fk_jobs, fk_target),
        ("jac_single", jac_jobs, lambda *a: None),
    ):
        rep.status(f"{key}: {bench}: " + ", ".join(f"{i} ({m})" for i, m in jobs))
        timings = C.interleave(jobs, repeat=cfg.repeat)
        _add_rows(
            rep,
            subject,
            bench,
            timings,
            mode_of=lambda impl: "api",
            metric="us_per_call",
            values=lambda t: t.scaled(1e6),
            target_of=tgt,
        )


# --------------------------------------------------------------------------- batches
def _rtb_loop(fn, rows, out):
    def run():
        for k, q in enumerate(rows):
            out[k] = fn(q)

    return run


def _pin_fk_loop(arm: C.PinArm, rows, out):
    pin, m, d, fid = arm.pin, arm.model, arm.data, arm.tip
    ffk = pin.framesForwardKinematics

    def run():
        oMf = d.oMf
        for k, q in enumerate(rows):
            ffk(m, d, q)
            out[k] = oMf[fid].homogeneous

    return run


def _pin_jac_loop(arm: C.PinArm, rows, out):
    pin, m, d, fid = arm.pin, arm.model, arm.data, arm.tip
    cfj, lwa = pin.computeFrameJacobian, pin.LOCAL_WORLD_ALIGNED

    def run():
        for k, q in enumerate(rows):
            out[k] = cfj(m, d, q, fid, lwa)

    return run


def bench_batch(subject: Subject, cfg: Config, rep: C.Report) -> None:
    key, n = subject.key, subject.n
    first = next(iter(subject.models.values()))
    Q = first.random_q(cfg.batch_n, seed=2)
    rows = list(Q[: cfg.loop_n])
    sample = Q[:64]
    for label, robot in subject.models.items():
        # Batch equals loop (the same kernel arithmetic), on a small sample.
        assert np.abs(robot.fk(sample) - np.array([robot.fk(q) for q in sample])).max() < 1e-12, (
            label
        )
        assert (
            np.abs(robot.jacobian(sample) - np.array([robot.jacobian(q) for q in sample])).max()
            < 1e-12
        ), label

    specs = {"fk_batch": (4, 4), "jac_batch": (6, n)}
    for bench, shape in specs.items():
        jobs = {}
        rep.status(f"{key}: {bench}: warm-up (full-size calls) and loops of {len(rows)} rows")
        for label, robot in subject.models.items():
            fn = robot.fk if bench == "fk_batch" else robot.jacobian
            jobs["dharm", label] = C.call_job(lambda fn=fn, Q=Q: fn(Q), items=cfg.batch_n, warmup=1)
        out = np.empty((len(rows), *shape))
        if subject.rtb is not None:
            e = subject.rtb
            loop = _rtb_loop(e.eval if bench == "fk_batch" else e.jacob0, rows, out)
            jobs["rtb", "rtb"] = C.call_job(loop, items=len(rows), warmup=1)
        if subject.pin is not None:
            loop = (_pin_fk_loop if bench == "fk_batch" else _pin_jac_loop)(subject.pin, rows, out)
            jobs["pinocchio", "urdf"] = C.call_job(loop, items=len(rows), warmup=1)
        timings = C.interleave(jobs, repeat=cfg.batch_repeat)

        def target_of(impl, t, ratio, bench=bench):
            rate = 1.0 / t.median
            if bench == "fk_batch" and n == 7:
                return C.target(
                    rate,
                    ">=",
                    BATCH_FK_RATE,
                    text="batch fk, 7-axis ≥ 5e6 poses/s",
                    metric="poses_per_s",
                )
            if bench == "jac_batch":
                return C.target(
                    rate, ">=", BATCH_JAC_RATE, text="batch jacobian ≥ 5e6 /s", metric="poses_per_s"
                )
            return None

        _add_rows(
            rep,
            subject,
            bench,
            timings,
            mode_of=lambda impl: "batch" if impl == "dharm" else "loop",
            metric="poses_per_s",
            values=lambda t: t.rate(),
            target_of=target_of,
        )


# --------------------------------------------------------------------------- output
def _scaled(x, factor):
    return None if x is None else x * factor


def _ratio_cell(row, peer, key="ratio_vs"):
    r = (row.get(key) or {}).get(peer)
    return "" if r is None else f"{r:.2f}×"


def _spread(row):
    return f"{C.fmt_num(row['min'])}–{C.fmt_num(row['max'])}"


def print_tables(rep: C.Report, cfg: Config) -> None:
    rows = rep.rows
    single_cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("impl", lambda r: r["impl"], "left"),
        ("model", lambda r: r["model"], "left"),
        ("µs/call", lambda r: C.fmt_num(r["value"]), "right"),
        ("min–max", _spread, "right"),
        ("÷ rtb", lambda r: _ratio_cell(r, "rtb"), "right"),
        ("÷ pin", lambda r: _ratio_cell(r, "pinocchio"), "right"),
        ("÷ pin-lean", lambda r: _ratio_cell(r, "pinocchio-lean"), "right"),
        ("CPU µs", lambda r: C.fmt_num(_scaled(r.get("cpu_ns_per_item"), 1e-3)), "right"),
        ("CPU ÷ pin", lambda r: _ratio_cell(r, "pinocchio", "ratio_cpu_vs"), "right"),
        ("CPU ÷ lean", lambda r: _ratio_cell(r, "pinocchio-lean", "ratio_cpu_vs"), "right"),
        ("target", lambda r: C.pass_mark(r.get("target")), "left"),
    ]
    note = f"median of {cfg.repeat} repeats; ratio = dharm time / peer time (< 1: dharm faster)"
    for bench, title in (("fk_single", "Single-call FK"), ("jac_single", "Single-call Jacobian")):
        rep.table(
            f"{title} [µs per call] — {note}", [r for r in rows if r["bench"] == bench], single_cols
        )
    batch_cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("impl", lambda r: r["impl"], "left"),
        ("model", lambda r: r["model"], "left"),
        ("mode", lambda r: r["mode"], "left"),
        ("N", lambda r: f"{r['per_repeat']:,}", "right"),
        ("poses/s", lambda r: C.fmt_num(r["value"]), "right"),
        ("min–max", _spread, "right"),
        ("CPU ns/pose", lambda r: C.fmt_num(r.get("cpu_ns_per_item")), "right"),
        ("÷ rtb", lambda r: _ratio_cell(r, "rtb"), "right"),
        ("÷ pin", lambda r: _ratio_cell(r, "pinocchio"), "right"),
        ("target", lambda r: C.pass_mark(r.get("target")), "left"),
    ]
    note = (
        f"median of {cfg.batch_repeat}; 'loop' = Python loop over single calls, scaled; "
        "ratio = wall time per pose; CPU = process CPU time per pose, all threads"
    )
    for bench, title in (("fk_batch", "Batch FK"), ("jac_batch", "Batch Jacobian")):
        rep.table(
            f"{title} [poses per second] — {note}",
            [r for r in rows if r["bench"] == bench],
            batch_cols,
        )
    S.print_table(rep)
    targets = [r for r in rows if r.get("target")]
    rep.table(
        "Targets",
        targets,
        [
            ("target", lambda r: r["target"]["text"], "left"),
            ("bench", lambda r: r["bench"], "left"),
            ("robot", lambda r: f"{r['robot']} ({r['model']})", "left"),
            ("value", lambda r: C.fmt_num(r["target"]["value"]), "right"),
            ("threshold", lambda r: C.fmt_num(r["target"]["threshold"]), "right"),
            ("", lambda r: C.pass_mark(r["target"]), "left"),
        ],
    )
    rep.print_notes()


# --------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--quick", action="store_true", help="short run: smaller batch, shorter repeats"
    )
    ap.add_argument("--json-only", action="store_true", help="print only the JSON lines")
    ap.add_argument(
        "--robots", default=",".join(ROBOTS), help="comma-separated subset of " + ",".join(ROBOTS)
    )
    ap.add_argument(
        "--no-startup", action="store_true", help="skip the import/CLI/first-use subprocess figures"
    )
    args = ap.parse_args(argv)
    cfg = Config.quick() if args.quick else Config()
    rep = C.Report("kinematics", json_only=args.json_only)

    rtb, why = C.optional_import("roboticstoolbox")
    if rtb is None:
        rep.note(f"Robotics Toolbox peer skipped: {why}")
    pin, why = C.optional_import("pinocchio")
    if pin is not None and not C.robots_dir().is_dir():
        pin, why = None, f"example-robot-data URDFs not found under {C.robots_dir()}"
    if pin is None:
        rep.note(f"pinocchio peer skipped: {why}")
    rep.add_env(config=cfg.__dict__)

    for key in args.robots.split(","):
        if key not in ROBOTS:
            ap.error(f"--robots: expected names from {ROBOTS}, got {key!r}")
        subject = prepare(key, rep, rtb is not None, pin is not None)
        if subject is None:
            continue
        bench_single(subject, cfg, rep)
        bench_batch(subject, cfg, rep)
    if not args.no_startup:
        S.bench_startup(rep, repeat=cfg.sub_repeat, cold_repeat=cfg.cold_repeat)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if load is not None and load > 0.5 * (os.cpu_count() or 1):
        rep.note(
            f"machine busy: 1-min load average {load:.1f} on {os.cpu_count()} CPUs at the end "
            "(other processes were running); absolute figures are pessimistic, ratios less so"
        )
    print_tables(rep, cfg)
    rep.print_json()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
