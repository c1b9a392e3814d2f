"""`dharm check`: the main job."""

from __future__ import annotations

import sys

import typer

from dharm.cli._common import JSON, app, print_json


@app.command()
def check(
    task: str = typer.Argument(
        None, help="Task file (.yaml); default: the built-in humanoid7 insertion."
    ),
    out: str = typer.Option(
        None, "--out", help="Directory for report.json, trajectory CSV/ROS JSON and plots."
    ),
    as_json: bool = JSON,
) -> None:
    """Screen a planned Cartesian path for singularities, replan it, track it, report.

    Exit code 0 when the final joint trajectory is safe, 1 when it is not, 2 on bad input.
    """
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from dharm.app import run_check, write_outputs
    from dharm.app.task import builtin_task_path, load_task

    t = load_task(task if task is not None else builtin_task_path())
    if out is not None:
        from dharm.io.atomic import check_folder

        check_folder(out)  # a bad --out fails now, not after the check's work
    quiet = as_json or not sys.stderr.isatty()
    with Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        TimeElapsedColumn(),
        transient=True,
        disable=quiet,
    ) as bar:
        job = bar.add_task("loading", total=None)
        result = run_check(
            t, progress=lambda stage: bar.update(job, description=f"{stage} {t.name}")
        )
        files = []
        if out is not None:
            bar.update(job, description=f"writing {out}")
            files = write_outputs(result, out)
    if as_json:
        print_json({**result.summary(), "files": [str(f) for f in files]})
    else:
        _print_check(result, files)
    if not result.safe:
        raise typer.Exit(1)


def _print_check(result, files) -> None:
    s = result.screen.summary()
    t = result.task
    print(
        f"task {t.name}: {t.robot.name}, {len(t.path)} samples over {t.path.duration:.3f} s ({t.controller} controller)"
    )
    print(f"screen: {s['verdict']}" + ("" if not s["reasons"] else " — " + "; ".join(s["reasons"])))
    if s["first_warning"] >= 0:
        lead = (
            f", {s['lead_samples']} samples ({s['lead_seconds']:.3f} s) before the first critical/unreachable sample"
            if s["lead_samples"] >= 0
            else ", no critical sample follows"
        )
        print(
            f"first warning: sample {s['first_warning']} at t = {s['first_warning_time']:.3f} s{lead}"
        )
    print(
        f"worst along the plan: P {s['peak_parallel_index']:.4f}, σ_min {s['min_sigma_min']:.4g}, "
        f"condition {s['max_condition']:.4g}, joint speed {s['peak_speed_ratio']:.2f}× the limit"
    )
    if result.replan is not None:
        print(f"replan: {result.replan.message}")
    tr = result.trajectory
    print(
        f"tracked ({tr.controller}): peak joint speed {tr.peak_speed_ratio:.2f}× the limit, "
        f"position error ≤ {tr.peak_pos_error * 1e3:.3g} mm, rotation error ≤ {tr.peak_rot_error:.3g} rad, "
        f"smallest σ_min {tr.min_sigma:.4g}; {tr.reason}"
    )
    print("verdict: SAFE" if result.safe else "verdict: NOT SAFE — " + "; ".join(result.problems))
    for f in files:
        print(f"wrote {f}")
