"""Animation frame time: moving the artists of one figure against redrawing it from scratch.

    python benchmarks/bench_viz.py [--quick] [--json-only]

The default task (`dharm check`'s) is checked once; its executed trajectory is animated
with `dharm.viz.animate` (100 frames, GIF) and, frame by frame, drawn two ways on the
same Agg canvas: `update` (ArmArtists.update, then canvas.draw — what animate does) and
`redraw` (clear the Axes, draw the arm again, then canvas.draw). Medians of per-frame
times; the ratio update / redraw is what to read (< 1: updating is faster).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: Process CPU time per frame [s] by mode (other processes' load does not inflate it).
CPU: dict[str, list[float]] = {}


def _frames(args):
    from dharm.app.pipeline import run_check
    from dharm.app.task import builtin_task_path, load_task
    from dharm.viz.animation import frame_times
    from dharm.viz.geometry import arm_geometry

    task = load_task(builtin_task_path())
    result = run_check(task)
    traj = result.trajectory
    index = frame_times(traj.t, 30, args.frames)
    return task, traj, index, arm_geometry(task.robot, traj.q[index])


def _time_update(robot, g, count):
    from dharm.viz.arm import ArmArtists, set_equal_limits

    fig = plt.figure(figsize=(6.0, 5.6), dpi=80)
    ax = fig.add_subplot(projection="3d")
    arm = ArmArtists(ax, robot, g, k=0)
    set_equal_limits(ax, g.points)
    fig.canvas.draw()
    times = []
    for k in range(count):
        t0, c0 = time.perf_counter(), time.process_time()
        arm.update(g, k)
        fig.canvas.draw()
        times.append(time.perf_counter() - t0)
        CPU.setdefault("update", []).append(time.process_time() - c0)
    plt.close(fig)
    return times


def _time_redraw(robot, g, count):
    from dharm.viz.arm import ArmArtists, set_equal_limits

    fig = plt.figure(figsize=(6.0, 5.6), dpi=80)
    ax = fig.add_subplot(projection="3d")
    fig.canvas.draw()
    times = []
    for k in range(count):
        t0, c0 = time.perf_counter(), time.process_time()
        ax.cla()
        ArmArtists(ax, robot, g, k=k)
        set_equal_limits(ax, g.points)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        fig.canvas.draw()
        times.append(time.perf_counter() - t0)
        CPU.setdefault("redraw", []).append(time.process_time() - c0)
    plt.close(fig)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="30 frames instead of 100")
    parser.add_argument("--json-only", action="store_true")
    args = parser.parse_args()
    args.frames = 30 if args.quick else 100
    log = sys.stderr if args.json_only else sys.stdout
    from dharm.viz.animation import animate

    task, traj, index, g = _frames(args)
    robot = task.robot
    _time_update(robot, g, 3)  # warm-up: fonts, the first draw
    CPU.clear()
    update = _time_update(robot, g, len(index))
    redraw = _time_redraw(robot, g, len(index))
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        path = animate(robot, traj, os.path.join(tmp, "motion.gif"), frames=args.frames)
        whole = time.perf_counter() - t0
        size = os.path.getsize(path)
    load = os.getloadavg()[0]
    rows = [
        ("update (artists moved)", statistics.median(update), min(update), max(update)),
        ("redraw (from scratch)", statistics.median(redraw), min(redraw), max(redraw)),
        (
            "animate() to GIF, per frame",
            whole / args.frames,
            whole / args.frames,
            whole / args.frames,
        ),
    ]
    print(f"{task.name}: {robot.name}, {args.frames} frames, load average {load:.2f}", file=log)
    for name, med, lo, hi in rows:
        print(
            f"  {name:30s} {med * 1e3:8.1f} ms/frame (min {lo * 1e3:.1f}, max {hi * 1e3:.1f})",
            file=log,
        )
    ratio = statistics.median(u / r for u, r in zip(update, redraw, strict=True))
    print(
        f"  update / redraw (median of per-frame ratios): {ratio:.2f}; GIF {size / 1e6:.2f} MB",
        file=log,
    )
    cpu = {m: statistics.median(v) * 1e3 for m, v in CPU.items()}
    print(
        f"  CPU time per frame: update {cpu['update']:.1f} ms, redraw {cpu['redraw']:.1f} ms",
        file=log,
    )
    for (_name, med, lo, hi), mode in zip(rows, ("update", "redraw", "animate_gif"), strict=True):
        row = {"schema": "dharm-bench/1", "suite": "viz", "bench": "animate_frame", "robot": robot.name,
               "impl": "dharm", "mode": mode, "metric": "s_per_frame", "value": med, "min": lo,
               "max": hi, "frames": args.frames, "load": load}  # fmt: skip
        if mode in CPU:
            row["cpu_s_per_frame"] = statistics.median(CPU[mode])
        if mode == "update":
            row["ratio_vs"] = {"redraw": ratio}
        print(json.dumps(row))


if __name__ == "__main__":
    main()
