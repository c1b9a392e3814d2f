"""Many checks at once: every task of a production line, here or on a Dask cluster."""

from __future__ import annotations

import pathlib
from dataclasses import dataclass

from dharm.app.pipeline import CheckResult, run_check
from dharm.app.task import Task, resolve_task
from dharm.errors import InputError
from dharm.parallel import run_chunks

__all__ = ["FleetResult", "check_many"]


@dataclass(frozen=True)
class FleetResult:
    """One CheckResult per task, in the order given, and a summary table."""

    results: tuple[CheckResult, ...]

    def rows(self) -> list[dict]:
        """Return one summary row per task: name, robot, verdict, exit code, key figures."""
        out = []
        for r in self.results:
            tr = r.trajectory
            out.append(
                {
                    "task": r.task.name,
                    "source": str(r.task.source) if r.task.source else None,
                    "robot": r.task.robot.name,
                    "verdict": r.verdict,
                    "exit_code": 0 if r.safe else 1,
                    "peak_speed_ratio": float(tr.peak_speed_ratio),
                    "peak_pos_error_m": float(tr.peak_pos_error),
                    "critical_seconds": float(r.judgement.critical_seconds),
                    "screen": r.screen.verdict,
                }
            )
        return out

    @property
    def all_safe(self) -> bool:
        """True when every task's verdict is safe."""
        return all(r.safe for r in self.results)

    def __repr__(self) -> str:
        safe = sum(r.safe for r in self.results)
        return f"FleetResult({len(self.results)} tasks, {safe} safe)"


def check_many(tasks, client=None, *, progress: bool = False) -> FleetResult:
    """Run `dharm check` on every task; return a FleetResult (one CheckResult per task).

    tasks: task files, built-in task names or Task objects. Every file is read here
        first, so a bad file stops the run before any work, naming the file.
    client: a ``dask.distributed.Client`` (see `dharm.distributed`): one task per chunk
        on its workers; None runs them here, one after another. Results are the same.
    """
    if isinstance(tasks, (str, pathlib.Path, Task)):
        tasks = [tasks]
    loaded = [resolve_task(t) for t in tasks]
    if not loaded:
        raise InputError("tasks: expected at least one task")
    if client is None:
        return FleetResult(tuple(run_check(t) for t in loaded))
    results = run_chunks(
        client,
        run_check,
        [(t,) for t in loaded],
        label=f"check of {len(loaded)} tasks",
        describe=lambda i: f"task {loaded[i].source or loaded[i].name}",
        progress=progress,
    )
    return FleetResult(tuple(results))
