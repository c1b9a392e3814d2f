"""The application layer: task files, the check pipeline and its judge, report writing."""

from dharm.app.advice import Advice
from dharm.app.judge import Accept, Criterion, Judgement, Tolerances
from dharm.app.pipeline import CheckResult, run_check
from dharm.app.report import write_outputs
from dharm.app.task import (
    DEFAULT_TASK,
    Task,
    builtin_task_path,
    list_tasks,
    load_task,
    resolve_task,
    task_from_dict,
)

__all__ = [
    "DEFAULT_TASK",
    "Accept",
    "Advice",
    "CheckResult",
    "Criterion",
    "Judgement",
    "Tolerances",
    "Task",
    "builtin_task_path",
    "list_tasks",
    "load_task",
    "resolve_task",
    "run_check",
    "task_from_dict",
    "write_outputs",
]
