"""Singularity-crossing scenarios tracked at 1 kHz, and the guard/screen/scan timings.

Run from the repository root::

    python benchmarks/bench_tracking.py              # full run, under a minute on 2 cores
    python benchmarks/bench_tracking.py --quick      # fewer repeats
    python benchmarks/bench_tracking.py --json-only  # only the JSON lines on stdout

Scenarios (Cartesian straight lines, position linear and orientation slerp, minimum-jerk
timing, `dharm.motion.line` at dt = 1 ms; built-in models, their own joint speed limits):

- ``ur5_wrist`` / ``puma560_wrist``: a wrist crossing. From q_mid with J5 = 0 (the
  wrist singularity), the line's middle pose is fk(q_mid) moved by ε = 3e-4 along the
  Jacobian's lost direction (the left singular vector of σ_min = 0, in the mixed m/rad
  metric), and its ends are that pose moved by ∓ J(q_mid)·Δq with Δq = 0.3 rad on J5,
  over 2 s. The exact joint solution therefore sweeps J5 from about −0.3 to 0.3 rad past
  the singular pose at a distance ε: J5 comes within a few 1e-4 rad of 0 while J4 and J6
  must turn by about π within milliseconds (the wrist flip). ``ref`` figures: the exact
  solution's smallest |J5| (closed-form `ik_all` at every sample, on the start's arm
  branch; `ik_path` if ik_all is unavailable).
- ``lwr4_elbow``: a 7-axis elbow stretch. The tool moves 0.097 m radially outward from the
  shoulder (orientation fixed) until the elbow J4 has opened from −1.0 rad to −0.01 rad
  (the wrist-centre distance from the shoulder fixes |J4| on an S-R-S arm).
- ``humanoid7_insertion``: the built-in task (`load_task(builtin_task_path("humanoid7_insertion"))`),
  a 0.10 m insertion ending 4 mm short of the stretched elbow.

For each scenario × controller ("pinv", "dls", "guarded"; `dharm.track`): peak
|q̇_i|/q̇max_i over samples and joints, peak position and orientation tracking error,
whether the path completed, the smallest σ_min met, and the wall time of `track`
(median of repeats after a warm-up). Also timed: `Guard(robot).step(q, v, dt)` for a
7-axis arm (LWR4) in the normal and in the critical state, µs per call; `screen()` of a
500-sample LWR4 path, ms; a 100 × 100 × 100 `scan` of J2, J4, J6 of the LWR4, s.

Targets (PASS/FAIL): the guarded tracker keeps every joint within its speed limit
(peak ratio ≤ 1) in every scenario; on the wrist crossings the plain pseudo-inverse
exceeds them (peak ratio > 1); on the "avoid" scenarios the guarded peak P ≤ 0.99 and
its position error ≤ 0.1 mm wherever self-motion can avoid the alignment within the speed
limits (the replanner's avoiding joint path stays within them; else only the speed
target applies and the figures are reported); Guard.step ≤ 50 µs; screen ≤ 20 ms;
scan ≤ 2 s.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402

CONTROLLERS = ("pinv", "dls", "guarded")
SPEED_OK = 1.0 + 1e-9  # the trajectory's own tolerance on |q̇|/q̇max
P_OK = 0.99  # the critical threshold the avoidance must stay under
POS_OK = 1e-4  # [m] the avoidance's position tolerance (seed 000: 0.1 mm)
#: P-penalty settings of the "guarded+P" rows: λ_P [m²/s²], horizon [s].
P_PENALTY = (1000.0, 0.1)
#: Avoidance scenarios: key -> (robot, joint swept through 0, duration [s]).
AVOID = {
    "lwr4_J6": ("lwr4", "J6", 4.0),
    "iiwa14_J6": ("iiwa14", "J6", 4.0),
    "humanoid7_J6": ("humanoid7", "J6", 4.0),
    "lwr4_J2": ("lwr4", "J2", 4.0),
    "lwr4_J6_2s": ("lwr4", "J6", 2.0),
    "iiwa14_J6_2s": ("iiwa14", "J6", 2.0),
    "lwr4_J2_2s": ("lwr4", "J2", 2.0),
}
AVOID_Q = [0.2, 0.6, 0.3, -1.3, 0.2, 0.9, 0.1]
AVOID_SWEEP = 0.3  # [rad] each side of the aligned value
GUARD_US = 50.0
SCREEN_MS = 20.0
SCAN_S = 2.0
#: Wrist crossings: robot -> (q_mid with J5 = 0 [rad], swept joint).
WRIST = {
    "ur5": ([0.3, -1.3, 1.6, -1.4, 0.0, 0.5], "J5"),
    "puma560": ([0.3, 0.6, -2.2, 0.4, 0.0, 0.5], "J5"),
}
WRIST_SWEEP = 0.3  # [rad] each side of the singular value
WRIST_OFFSET = 3e-4  # ε: distance of the line from the singular pose, lost direction
WRIST_DURATION = 2.0  # [s]
ELBOW_Q0 = [0.2, 0.6, 0.3, -1.0, 0.2, -0.8, 0.1]  # lwr4 start [rad]
ELBOW_END = -0.01  # [rad] J4 at the end of the stretch
ELBOW_DURATION = 2.0  # [s]


@dataclass
class Config:
    repeat: int = 5  # timed repeats of `track`, screen, guard
    scan_repeat: int = 3
    min_time: float = 0.2  # seconds per repeat of Guard.step

    @classmethod
    def quick(cls) -> Config:
        return cls(repeat=3, scan_repeat=2, min_time=0.05)


@dataclass
class Scenario:
    key: str
    robot: object
    path: object
    q0: np.ndarray
    kind: str  # "wrist" | "elbow" | "task"
    description: str
    ref: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- scenarios
def moved(T, twist) -> np.ndarray:
    """Return T moved by a base-frame twist (v [m], ω [rad]): p + v, Exp(ω)·R."""
    from scipy.spatial.transform import Rotation

    out = np.array(T, dtype=float)
    out[:3, :3] = Rotation.from_rotvec(twist[3:]).as_matrix() @ out[:3, :3]
    out[:3, 3] = out[:3, 3] + twist[:3]
    return out


def _wrapped(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def reference_min_joint(robot, poses, q0, j, arm=(0, 1, 2)) -> tuple[float, str]:
    """Smallest |q_j| of the exact joint solution along `poses`, and how it was found.

    Closed form: at each sample every solution of `ik_all`, kept on the start's arm
    branch (J1–J3 followed sample to sample); the wrist's two flips share |q_j|.
    """
    arm = list(arm)
    try:
        prev = np.asarray(q0)[arm]
        best = math.inf
        for T in poses:
            S = robot.ik_all(T)
            S = getattr(S, "q", S)  # an IKSolutions (older dharm: a bare array)
            if len(S) == 0:
                raise RuntimeError("a sample without solution")
            d = np.abs(_wrapped(S[:, arm] - prev)).max(axis=1)
            near = S[d <= d.min() + 1e-6]
            best = min(best, float(np.abs(_wrapped(near[:, j])).min()))
            prev = near[0, arm]
        return best, "ik_all"
    except Exception as exc:
        sol = robot.ik_path(poses, q0)
        ok = np.asarray(sol.success)
        best = float(np.abs(_wrapped(sol.q[ok, j])).min()) if ok.any() else math.nan
        return best, f"ik_path ({int((~ok).sum())} samples unsolved; ik_all: {exc})"


def wrist_crossing(key: str) -> Scenario:
    import dharm
    from dharm.motion.path import line

    robot = dharm.load(key)
    q_mid, joint = WRIST[key]
    q_mid = np.asarray(q_mid, dtype=float)
    j = robot.joint_index(joint)
    J = robot.jacobian(q_mid)
    U, s, _ = np.linalg.svd(J)
    dq = np.zeros(robot.n)
    dq[j] = WRIST_SWEEP
    xi = J @ dq
    T_mid = moved(robot.fk(q_mid), WRIST_OFFSET * U[:, -1])
    T_a, T_b = moved(T_mid, -xi), moved(T_mid, xi)
    start = robot.ik(T_a, q_mid - dq)
    if not start.success:
        raise RuntimeError(f"{key}: no IK for the start of the wrist crossing: {start.reason}")
    path = line(T_a, T_b, WRIST_DURATION)
    ref_min, how = reference_min_joint(robot, path.poses, start.q, j)
    return Scenario(
        f"{key}_wrist",
        robot,
        path,
        start.q,
        "wrist",
        f"{joint} from {start.q[j]:+.3f} rad past the wrist singularity ({joint} = 0), the line "
        f"{WRIST_OFFSET:g} from the singular pose, {WRIST_DURATION:g} s",
        {
            "joint": joint,
            "ref_min_abs": ref_min,
            "ref_method": how,
            "offset": WRIST_OFFSET,
            "sigma_min_at_singular_pose": float(s[-1]),
            "second_sigma_at_singular_pose": float(s[-2]),
        },
    )


def _axes_point(frames, idx) -> np.ndarray:
    """Least-squares point closest to the joint axes `idx` (origin, z of each frame)."""
    A, b = np.zeros((3, 3)), np.zeros(3)
    for i in idx:
        o, z = frames[i, :3, 3], frames[i, :3, 2]
        P = np.eye(3) - np.outer(z, z)
        A += P
        b += P @ o
    return np.linalg.solve(A, b)


def elbow_stretch() -> Scenario:
    import dharm
    from dharm.motion.path import line

    robot = dharm.load("lwr4")
    q0 = np.asarray(ELBOW_Q0, dtype=float)
    j4 = robot.joint_index("J4")

    def centres(q):
        F = robot.joint_frames(q)
        return _axes_point(F, (0, 1, 2)), _axes_point(F, (4, 5, 6))

    S, W = centres(q0)
    q_end = q0.copy()
    q_end[j4] = ELBOW_END
    S2, W2 = centres(q_end)
    D0, D1 = np.linalg.norm(W - S), np.linalg.norm(W2 - S2)
    u = (W - S) / D0
    T_a = robot.fk(q0)
    T_b = T_a.copy()
    T_b[:3, 3] += (D1 - D0) * u
    path = line(T_a, T_b, ELBOW_DURATION)
    end = robot.ik(T_b, q0)
    return Scenario(
        "lwr4_elbow",
        robot,
        path,
        q0,
        "elbow",
        f"tool {1e3 * (D1 - D0):.1f} mm radially out, J4 from {q0[j4]:.2f} to "
        f"{ELBOW_END:g} rad (stretched at 0), {ELBOW_DURATION:g} s",
        {
            "joint": "J4",
            "ref_end_abs": float(abs(end.q[j4])) if end.success else math.nan,
            "move_m": float(D1 - D0),
        },
    )


def avoid_scenario(key: str) -> Scenario:
    import dharm
    from dharm.motion.path import line
    from dharm.motion.replanning import replan

    name, joint, duration = AVOID[key]
    robot = dharm.load(name)
    j = robot.joint_index(joint)
    qa = np.asarray(AVOID_Q, dtype=float)
    qa[j] = AVOID_SWEEP
    qb = qa.copy()
    qb[j] = -AVOID_SWEEP
    path = line(robot.fk(qa), robot.fk(qb), duration)
    plan = replan(robot, path, qa, strategy="nullspace").candidates[0]
    Q = plan.report.q
    return Scenario(
        key,
        robot,
        path,
        qa,
        "avoid",
        f"{joint} from {AVOID_SWEEP:+g} to {-AVOID_SWEEP:+g} rad through the alignment at "
        f"{joint} = 0, {duration:g} s",
        {
            "joint": joint,
            "replan_peak_P": float(plan.report.summary()["peak_parallel_index"]),
            "replan_peak_speed_ratio": float(
                (np.abs(np.diff(Q, axis=0)) / path.dt / robot.qd_max).max()
            ),
        },
    )


def task_scenario() -> Scenario:
    from dharm.app.task import builtin_task_path, load_task

    task = load_task(builtin_task_path("humanoid7_insertion"))
    return Scenario(
        task.name,
        task.robot,
        task.path,
        np.asarray(task.q_start, dtype=float),
        "task",
        "built-in task: 0.10 m insertion ending 4 mm short of the stretched elbow",
    )


# --------------------------------------------------------------------------- benches
def bench_scenario(sc: Scenario, cfg: Config, rep: C.Report) -> None:
    from dharm.motion.tracking import track

    rep.status(f"{sc.key}: {len(sc.path):,} samples, tracking with {', '.join(CONTROLLERS)}")
    rep.add(
        "scenario",
        robot=sc.robot.name,
        impl="dharm",
        model="builtin",
        scenario=sc.key,
        kind=sc.kind,
        samples=len(sc.path),
        path_duration=sc.path.duration,
        description=sc.description,
        **sc.ref,
    )
    runs = [(c, c, {}) for c in CONTROLLERS]
    if sc.kind == "wrist":
        lam, horizon = P_PENALTY
        runs.append(("guarded+P", "guarded", {"p_penalty": lam, "p_horizon": horizon}))
    plain_P = None
    for label, controller, options in runs:
        result = {}

        def run(controller=controller, options=options, result=result):
            result["t"] = track(sc.robot, sc.path, sc.q0, controller=controller, **options)

        t = C.time_call(run, repeat=cfg.repeat, warmup=1)
        traj = result["t"]
        s = traj.summary()
        ratio = traj.speed_ratio
        k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        target = None
        if label == "pinv":
            plain_P = s["peak_parallel_index"]
        feasible = sc.ref.get("replan_peak_speed_ratio", math.inf) <= SPEED_OK
        if label == "guarded" and sc.kind == "avoid" and feasible:
            ok = s["peak_pos_error"] <= POS_OK and s["peak_speed_ratio"] <= SPEED_OK
            target = C.target(
                s["peak_parallel_index"] if ok else math.inf,
                "<=",
                P_OK,
                text="guarded self-motion: peak P ≤ 0.99, pos err ≤ 0.1 mm, speeds in limits"
                + (f" (pinv peak P {plain_P:.4f})" if plain_P is not None else ""),
                metric="peak_parallel_index",
            )
        elif label == "guarded":
            target = C.target(
                s["peak_speed_ratio"],
                "<=",
                SPEED_OK,
                text="guarded keeps every joint within its speed limit",
                metric="peak_speed_ratio",
            )
        elif label == "pinv" and sc.kind == "wrist":
            target = C.target(
                s["peak_speed_ratio"],
                ">=",
                SPEED_OK,
                text="pinv exceeds the speed limits on a wrist crossing",
                metric="peak_speed_ratio",
            )
        watch = sc.ref.get("joint")
        extra = {}
        if watch is not None:
            extra["min_abs_watched"] = float(
                np.abs(_wrapped(traj.q[:, sc.robot.joint_index(watch)])).min()
            )
        rep.add(
            "track",
            robot=sc.robot.name,
            impl="dharm",
            model="builtin",
            mode="api",
            metric="s",
            **t.scaled(1.0),
            repeats=len(t.samples),
            per_repeat=1,
            n=sc.robot.n,
            cpu_s_per_call=t.cpu_median,
            scenario=sc.key,
            controller=label,
            options=options,
            completed=bool(s["completed"]),
            peak_speed_ratio=s["peak_speed_ratio"],
            peak_speed_joint=sc.robot.joint_names[i],
            peak_speed_time=float(traj.t[k]),
            peak_pos_error=s["peak_pos_error"],
            peak_rot_error=s["peak_rot_error"],
            min_sigma=s["min_sigma"],
            peak_parallel_index=s["peak_parallel_index"],
            jitter=s["peak_jitter"],
            jitter_per_joint=s["jitter"],
            speed_violations=s["speed_violations"],
            limit_violations=s["limit_violations"],
            duration=s["duration"],
            samples=len(traj.t),
            reason=s["reason"],
            **extra,
            target=target,
        )


def bench_guard(cfg: Config, rep: C.Report) -> None:
    import dharm
    from dharm.motion.guard import Guard

    robot = dharm.load("lwr4")
    v = np.array([0.05, -0.02, 0.03, 0.0, 0.1, 0.0])
    cases = {
        "normal": np.array([0.2, 0.6, 0.3, -1.0, 0.2, -0.8, 0.1]),
        "critical": np.array([0.2, 0.6, 0.3, -0.003, 0.2, -0.8, 0.1]),  # elbow stretched
    }
    for label, q in cases.items():
        g = Guard(robot)
        for _ in range(3):
            step = g.step(q, v, 0.001)
        rep.status(f"Guard.step, lwr4, {label} configuration (state {step.state})")
        t = C.time_stmt(
            "g.step(q, v, dt)",
            {"g": g, "q": q, "v": v, "dt": 0.001},
            repeat=cfg.repeat,
            min_time=cfg.min_time,
        )
        us = t.median * 1e6
        rep.add(
            "guard_step",
            robot="lwr4",
            impl="dharm",
            model="builtin",
            mode="api",
            metric="us_per_call",
            **t.scaled(1e6),
            repeats=len(t.samples),
            per_repeat=t.per_repeat,
            n=robot.n,
            case=label,
            state=str(g.step(q, v, 0.001).state),
            target=C.target(
                us, "<=", GUARD_US, text="Guard.step ≤ 50 µs (7-axis)", metric="us_per_call"
            ),
        )


def bench_screen(cfg: Config, rep: C.Report) -> None:
    import dharm
    from dharm.motion.path import line
    from dharm.motion.screening import screen

    robot = dharm.load("lwr4")
    q0 = np.asarray(ELBOW_Q0, dtype=float)
    T_a = robot.fk(q0)
    T_b = moved(T_a, np.array([0.08, -0.05, 0.06, 0.0, 0.2, 0.1]))
    path = line(T_a, T_b, 0.499)
    assert len(path) == 500, len(path)
    import numba

    threads = numba.get_num_threads()
    # Default threads (the figure users see), then one numba thread: a diagnostic of the
    # parallel kernels' per-call overhead on small batches (a busy machine inflates it).
    for label, count in (("default", threads), ("1 thread", 1)):
        if label != "default" and threads == 1:
            continue
        result = {}

        def run(result=result):
            result["r"] = screen(robot, path, q0)

        rep.status(f"screen, lwr4, 500 samples, {count} numba thread(s)")
        numba.set_num_threads(count)
        try:
            t = C.time_call(run, repeat=cfg.repeat, warmup=1)
        finally:
            numba.set_num_threads(threads)
        ms = t.median * 1e3
        r = result["r"]
        target = None
        if label == "default":
            target = C.target(ms, "<=", SCREEN_MS, text="screen, 500 samples ≤ 20 ms", metric="ms")
        rep.add(
            "screen",
            robot="lwr4",
            impl="dharm",
            model="builtin",
            mode="api",
            metric="ms",
            **t.scaled(1e3),
            repeats=len(t.samples),
            per_repeat=1,
            n=robot.n,
            cpu_s_per_call=t.cpu_median,
            samples=len(path),
            verdict=r.verdict,
            numba_threads=count,
            case=label,
            target=target,
        )


def bench_scan(cfg: Config, rep: C.Report) -> None:
    import dharm
    from dharm.singularity.scan import scan

    robot = dharm.load("lwr4")
    ranges = {}
    for name in ("J2", "J4", "J6"):
        lo, hi = robot.qlim[robot.joint_index(name)]
        ranges[name] = (float(lo), float(hi), 100)
    fixed = np.asarray(ELBOW_Q0, dtype=float)
    result = {}

    def run():
        result["m"] = scan(robot, ranges, fixed=fixed)

    rep.status("scan, lwr4, 100 × 100 × 100 of J2, J4, J6 (warm-up, then timed)")
    t = C.time_call(run, repeat=cfg.scan_repeat, warmup=1)
    m = result["m"]
    rep.add(
        "scan",
        robot="lwr4",
        impl="dharm",
        model="builtin",
        mode="api",
        metric="s",
        **t.scaled(1.0),
        repeats=len(t.samples),
        per_repeat=1,
        n=robot.n,
        cpu_s_per_call=t.cpu_median,
        points=int(np.prod(m.shape)),
        joints=list(ranges),
        cpu_ns_per_item=None if t.cpu_median is None else t.cpu_median * 1e9 / np.prod(m.shape),
        target=C.target(t.median, "<=", SCAN_S, text="scan 100³ ≤ 2 s (7-axis)", metric="s"),
    )


# --------------------------------------------------------------------------- output
def _yes(x):
    return "yes" if x else "[red]no[/red]"


def _ref(row):
    if row.get("ref_min_abs") is not None:
        return f"exact: min |{row['joint']}| = {row['ref_min_abs']:.2e} rad ({row['ref_method']})"
    if row.get("ref_end_abs") is not None:
        return f"exact: |{row['joint']}| = {row['ref_end_abs']:.3g} rad at the end"
    if row.get("replan_peak_P") is not None:
        return (
            f"replan (null space): peak P {row['replan_peak_P']:.4f}, "
            f"peak speed {row['replan_peak_speed_ratio']:.3g}× q̇max"
        )
    return ""


def print_tables(rep: C.Report, cfg: Config) -> None:
    rows = rep.rows
    rep.table(
        "Scenarios (built-in models, dt = 1 ms, minimum-jerk timing)",
        [r for r in rows if r["bench"] == "scenario"],
        [
            ("scenario", lambda r: r["scenario"], "left"),
            ("robot", lambda r: r["robot"], "left"),
            ("samples", lambda r: f"{r['samples']:,}", "right"),
            ("what", lambda r: r["description"], "left"),
            ("reference", _ref, "left"),
        ],
    )
    rep.table(
        f"Tracking: dharm.track per scenario × controller — wall time median of {cfg.repeat}; "
        "speed = max |q̇_i|/q̇max_i (> 1 breaks a limit)",
        [r for r in rows if r["bench"] == "track"],
        [
            ("scenario", lambda r: r["scenario"], "left"),
            ("controller", lambda r: r["controller"], "left"),
            ("done", lambda r: _yes(r["completed"]), "left"),
            ("peak speed", lambda r: C.fmt_num(r["peak_speed_ratio"]), "right"),
            ("at", lambda r: f"{r['peak_speed_joint']} {r['peak_speed_time']:.3f} s", "left"),
            ("over-limit samples", lambda r: f"{r['speed_violations']:,}", "right"),
            ("peak pos err (mm)", lambda r: C.fmt_num(r["peak_pos_error"] * 1e3), "right"),
            ("peak rot err (mrad)", lambda r: C.fmt_num(r["peak_rot_error"] * 1e3), "right"),
            ("jitter (rad/s²)", lambda r: C.fmt_num(r["jitter"]), "right"),
            ("min σ_min", lambda r: C.fmt_num(r["min_sigma"]), "right"),
            ("peak P", lambda r: f"{r['peak_parallel_index']:.4f}", "right"),
            ("min |watched|", lambda r: C.fmt_num(r.get("min_abs_watched")), "right"),
            ("end (s)", lambda r: f"{r['duration']:.3f}", "right"),
            ("track (ms)", lambda r: C.fmt_num(r["value"] * 1e3), "right"),
            ("target", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    micro = [r for r in rows if r["bench"] in ("guard_step", "screen", "scan")]
    rep.table(
        "Guard, screening, scan (LWR4, 7 axes) — median of repeats after a warm-up; CPU = "
        "process CPU time per call (user + sys, all threads), which other processes' load does not inflate",
        micro,
        [
            ("bench", lambda r: r["bench"], "left"),
            (
                "case",
                lambda r: {
                    "guard_step": lambda: f"{r['case']} (state {r['state']})",
                    "screen": lambda: (
                        f"{r['samples']} samples, {r['numba_threads']} numba thread(s), "
                        f"verdict {r['verdict']}"
                    ),
                    "scan": lambda: f"{r['points']:,} points ({', '.join(r['joints'])})",
                }[r["bench"]](),
                "left",
            ),
            ("value", lambda r: C.fmt_num(r["value"]), "right"),
            ("unit", lambda r: {"us_per_call": "µs/call"}.get(r["metric"], r["metric"]), "left"),
            ("min–max", lambda r: f"{C.fmt_num(r['min'])}–{C.fmt_num(r['max'])}", "right"),
            ("CPU s/call", lambda r: C.fmt_num(r.get("cpu_s_per_call")), "right"),
            ("target", lambda r: C.pass_mark(r.get("target")), "left"),
        ],
    )
    rep.table(
        "Targets",
        [r for r in rows if r.get("target")],
        [
            ("target", lambda r: r["target"]["text"], "left"),
            ("bench", lambda r: r["bench"], "left"),
            ("case", lambda r: r.get("scenario") or r.get("case") or r["robot"], "left"),
            ("value", lambda r: C.fmt_num(r["target"]["value"]), "right"),
            ("op", lambda r: r["target"]["op"], "left"),
            ("threshold", lambda r: C.fmt_num(r["target"]["threshold"]), "right"),
            ("", lambda r: C.pass_mark(r["target"]), "left"),
        ],
    )
    rep.print_notes()


# --------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--json-only", action="store_true", help="print only the JSON lines")
    args = ap.parse_args(argv)
    cfg = Config.quick() if args.quick else Config()
    rep = C.Report("tracking", json_only=args.json_only)
    rep.add_env(config=cfg.__dict__)
    t_start = time.perf_counter()

    builders = [
        ("ur5_wrist", lambda: wrist_crossing("ur5")),
        ("puma560_wrist", lambda: wrist_crossing("puma560")),
        ("lwr4_elbow", elbow_stretch),
        ("humanoid7_insertion", task_scenario),
    ]
    builders += [(key, lambda key=key: avoid_scenario(key)) for key in AVOID]
    for name, build in builders:
        try:
            sc = build()
        except Exception as exc:
            rep.note(f"{name}: scenario unavailable ({type(exc).__name__}: {exc}); skipped")
            continue
        if sc.kind == "wrist" and not sc.ref.get("ref_min_abs", math.inf) <= 1e-3:
            rep.note(
                f"{sc.key}: the exact solution's smallest |{sc.ref['joint']}| is "
                f"{sc.ref.get('ref_min_abs'):.3g} rad, not within 1e-3 of the singularity"
            )
        bench_scenario(sc, cfg, rep)
    for bench in (bench_guard, bench_screen, bench_scan):
        try:
            bench(cfg, rep)
        except Exception as exc:
            rep.note(f"{bench.__name__}: failed ({type(exc).__name__}: {exc}); skipped")

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    if load is not None and load > 0.5 * (os.cpu_count() or 1):
        rep.note(
            f"machine busy: 1-min load average {load:.1f} on {os.cpu_count()} CPUs at the end; "
            "absolute times are pessimistic"
        )
    rep.note(f"total run time {time.perf_counter() - t_start:.0f} s")
    print_tables(rep, cfg)
    rep.print_json()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
