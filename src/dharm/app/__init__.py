"""The application layer: task files, the check pipeline and its judge, report writing."""

from dharm.app.pipeline import CheckResult, run_check
from dharm.app.report import write_outputs
from dharm.app.task import Task, builtin_task_path, list_tasks, load_task, task_from_dict

__all__ = [
    "CheckResult",
    "Task",
    "builtin_task_path",
    "list_tasks",
    "load_task",
    "run_check",
    "task_from_dict",
    "write_outputs",
]
