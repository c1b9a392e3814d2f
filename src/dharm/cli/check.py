"""`dharm check` (the main job) and `dharm tasks` (the built-in tasks it can run)."""

from __future__ import annotations

import sys

import typer

from dharm.cli._common import app, on_cluster, option_names, print_json
from dharm.cli.options import DASK, JSON


@app.command()
@option_names(dask="--dask")
def check(
    tasks: list[str] = typer.Argument(
        None,
        help="Built-in task names (see `dharm tasks`) or task files (.yaml/.json); "
        "default: the built-in iiwa14_transfer. Several tasks run as a fleet.",
    ),
    out: str = typer.Option(
        None,
        "--out",
        help="Directory for report.json, trajectory CSV/ROS JSON and plots "
        "(one sub-folder per task for several).",
    ),
    as_json: bool = JSON,
    dask: str = DASK,
) -> None:
    """Screen a planned Cartesian path for singularities, replan it, track it, judge it.

    Prints the verdict (safe / needs_guard / unsafe), the criteria that fail, advice and
    the plain pseudo-inverse baseline beside dharm's figures. Exit code 0 only when the
    verdict is safe (for several tasks: every verdict), 1 otherwise, 2 on bad input.
    """
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from dharm.app import run_check, write_outputs
    from dharm.app.task import resolve_task

    if out is not None:
        from dharm.io.atomic import check_folder

        check_folder(out)  # a bad --out fails now, not after the check's work
    if len(tasks or []) > 1 or dask is not None:
        _check_fleet(tasks or [None], out, as_json, dask)
        return
    t = resolve_task(tasks[0] if tasks else None)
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


def _check_fleet(names, out, as_json: bool, dask) -> None:
    # Many tasks (here or on a Dask cluster): a table, one folder of outputs per task.
    import pathlib

    from dharm.app import write_outputs
    from dharm.app.fleet import check_many

    progress = not as_json and sys.stderr.isatty()
    fleet = on_cluster(dask, lambda client: check_many(names, client, progress=progress))
    files = {}
    if out is not None:
        used: set[str] = set()
        for k, r in enumerate(fleet.results):
            name = r.task.name if r.task.name not in used else f"{r.task.name}_{k + 1}"
            used.add(name)
            files[k] = write_outputs(r, pathlib.Path(out) / name)
    rows = fleet.rows()
    if as_json:
        for k, row in enumerate(rows):
            row["files"] = [str(f) for f in files.get(k, [])]
        print_json({"tasks": rows, "all_safe": fleet.all_safe})
    else:
        from rich.console import Console
        from rich.table import Table

        table = Table("task", "robot", "verdict", "peak q̇/q̇max", "pos. error [mm]", "critical [s]")
        for row in rows:
            table.add_row(
                row["task"],
                row["robot"],
                row["verdict"],
                _fmt(row["peak_speed_ratio"]),
                _fmt(row["peak_pos_error_m"], 1e3),
                f"{row['critical_seconds']:.3f}",
            )
        Console().print(table)
        safe = sum(r.safe for r in fleet.results)
        print(f"{safe} of {len(rows)} tasks safe")
        for paths in files.values():
            for f in paths:
                print(f"wrote {f}")
    if not fleet.all_safe:
        raise typer.Exit(1)


@app.command()
def tasks(as_json: bool = JSON) -> None:
    """List the built-in tasks that `dharm check NAME` runs."""
    from dharm.app.task import DEFAULT_TASK, list_tasks, task_description

    rows = [(n, task_description(n)) for n in list_tasks()]
    if as_json:
        print_json([{"name": n, "description": d, "default": n == DEFAULT_TASK} for n, d in rows])
        return
    for n, d in rows:
        print(f"{n}{' (default)' if n == DEFAULT_TASK else ''}: {d}")


def _fmt(x: float, scale: float = 1.0, digits: str = ".3g") -> str:
    import math

    return format(x * scale, digits) if math.isfinite(x) else str(x)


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
    j = result.judgement
    b = result.baseline_summary()
    print(
        f"executed ({tr.controller}) beside the plain pseudo-inverse on the original plan (pinv):"
    )
    print(
        f"  peak joint speed   {_fmt(tr.peak_speed_ratio):>9}×  | pinv {_fmt(b['peak_speed_ratio'])}× the limit"
    )
    print(
        f"  position error     {_fmt(tr.peak_pos_error, 1e3):>9} mm | pinv {_fmt(b['peak_pos_error'], 1e3)} mm"
    )
    print(
        f"  critical zone      {j.critical_seconds:>9.3f} s  | pinv {b['critical_seconds']:.3f} s"
        f"  (warning or worse: {j.warning_seconds:.3f} s | pinv {b['warning_seconds']:.3f} s)"
    )
    print(f"  {tr.reason}")
    notes = [str(f) for f in result.findings if not getattr(f, "blocking", True)]
    if notes:
        print("model notes (not blocking): " + "; ".join(notes))
    if j.accepted:
        print("accepted by the task: " + "; ".join(j.accepted))
    verdict = {"safe": "SAFE", "needs_guard": "NEEDS GUARD", "unsafe": "UNSAFE"}[j.verdict]
    if j.verdict == "safe":
        print(f"verdict: {verdict} — all {len(j.criteria)} criteria hold")
        executed_plan = result.screen if result.replan is None else result.replan.report
        if not executed_plan.safe:
            # Said here so that a failed screen above does not read as a contradiction.
            print(
                "  (the screen judges the plan before it runs, by its own rule; the verdict "
                "judges the executed trajectory: it never entered the critical zone, and "
                "speeds, errors, limits and deviation hold)"
            )
    else:
        print(f"verdict: {verdict} — failing criteria:")
        for c in j.failing:
            print(f"  - {c.name}: {c.text}")
        if j.verdict == "needs_guard":
            print("  (speeds and errors hold only because the guard acted in the critical zone)")
    for a in result.advice:
        print(f"advice: {a.text}")
    for f in files:
        print(f"wrote {f}")
