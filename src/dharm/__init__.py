"""dharm: serial robot arms from DH tables or URDF — kinematics, IK and singularity safety.

``import dharm`` is fast: numba, scipy and matplotlib load on first use.
"""

from dharm import _views, se3
from dharm._version import __version__
from dharm.dh import Convention, dh_transform
from dharm.errors import (
    CalibrationWarning,
    DataFileError,
    DharmError,
    InputError,
    ModelError,
    NoClosedFormError,
    OutputError,
    PoseError,
    RobotFileError,
    ShapeError,
    SingularityWarning,
    TaskFileError,
    UnknownRobotError,
    URDFError,
)
from dharm.ik import IKOptions, IKResult, IKSolutions, IKSolver
from dharm.io.files import load, save
from dharm.models import list_models
from dharm.robot import Robot
from dharm.singularity.measures import Measures, measures
from dharm.singularity.thresholds import Thresholds

# The composition root wires the layers: result types below `dharm.viz` show through
# the views it registers, loaded on the first view (`dharm._views`).
_views.provided_by("dharm.viz.views")

_SUBPACKAGES = (
    "bringup",
    "calibrate",
    "app",
    "distributed",
    "ik",
    "io",
    "learn",
    "motion",
    "singularity",
    "viz",
)


def check_many(tasks, client=None, *, progress: bool = False):
    """Check many task files or built-in tasks, here or on Dask; see `dharm.app.fleet.check_many`."""
    from dharm.app.fleet import check_many as _check_many

    return _check_many(tasks, client, progress=progress)


#: Screening, tracking and replanning, from `dharm.motion` (loaded on first use).
_MOTION = {
    "replan": "dharm.motion.replanning",
    "screen": "dharm.motion.screening",
    "track": "dharm.motion.tracking",
}

#: The path check, from `dharm.app` (loaded on first use).
_APP = ("CheckResult", "list_tasks", "load_task", "run_check")


def __getattr__(name):
    # Subpackages and the real-time guard load on first use, keeping `import dharm` fast.
    import importlib

    if name in _SUBPACKAGES:
        return importlib.import_module(f"dharm.{name}")
    if name == "Guard":
        from dharm.motion.guard import Guard

        return Guard
    if name in _MOTION:
        # The functions themselves, with their real signatures (`track`'s options=
        # TrackOptions and keywords), not forwarders taking **options.
        return getattr(importlib.import_module(_MOTION[name]), name)
    if name in _APP:
        import dharm.app

        return getattr(dharm.app, name)
    raise AttributeError(f"module 'dharm' has no attribute {name!r}")


__all__ = [
    "CalibrationWarning",
    "DataFileError",
    "bringup",
    "calibrate",
    "check_many",
    "app",
    "distributed",
    "CheckResult",
    "Convention",
    "dh_transform",
    "DharmError",
    "Guard",
    "ik",
    "IKOptions",
    "IKResult",
    "IKSolutions",
    "IKSolver",
    "InputError",
    "io",
    "learn",
    "list_models",
    "list_tasks",
    "load",
    "load_task",
    "measures",
    "Measures",
    "ModelError",
    "NoClosedFormError",
    "motion",
    "OutputError",
    "PoseError",
    "replan",
    "Robot",
    "run_check",
    "RobotFileError",
    "save",
    "screen",
    "se3",
    "ShapeError",
    "singularity",
    "SingularityWarning",
    "TaskFileError",
    "Thresholds",
    "track",
    "UnknownRobotError",
    "URDFError",
    "viz",
    "__version__",
]
