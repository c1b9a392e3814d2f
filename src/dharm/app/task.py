"""The task file: a path-checking job — robot, start configuration, Cartesian path, limits.

A task file is YAML (or JSON with the same keys). Units are declared, not guessed::

    name: my_insertion              # optional; default the file name without suffix
    description: "…"                # optional text
    robot: humanoid7                # a built-in name, or a robot file (.yaml/.yml/.json/.urdf)
                                    # whose path is relative to the task file
    base_link: base_link            # optional, a URDF robot only: the chain's end links
    tip_link: tool0
    joint_names: [shoulder_pan_joint, …]   # optional: the names the controller knows the
                                    # joints by (base to tool), used in reports and in the
                                    # exported trajectory (ROS JointTrajectory, CSV)
    tool: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}   # optional extra transform after the robot's tool
    units: {length: m, angle: deg}  # length: m | mm ; angle: rad | deg  (required)
    start: [0, 80, 0, -20, 0, 80, 0]   # start configuration: angle unit (length unit for prismatic)
    servo_period: 0.001             # optional, [s] (default 0.001)
    timing: minjerk                 # optional default law per segment: minjerk | trapezoid | linear
    path:                           # segments in order, from the tool pose at `start`
      - {type: line, to: {xyz: [0.35, 0.0, 0.25], rpy: [180, 0, 0]}, speed: 0.05}
      - {type: line, by: {xyz: [0, 0, -0.10]}, duration: 2.0, name: insert}
      - {type: arc, via: [0.30, 0.05, 0.20], to: {xyz: [0.25, 0.0, 0.20]}, speed: 0.05}
    thresholds: {p_warning: 0.95, p_critical: 0.99, sigma_warning: 0.02, sigma_critical: 0.005}
    strategy: auto                  # auto | nullspace | offset | detour | none  (replanning)
    controller: guarded             # pinv | dls | guarded  (tracking)
    max_pos_error: 0.0001           # optional tolerances of the verdict [length]: tracking
    max_rot_error: 0.057            #   error (default 0.1 mm), rotation error [angle]
    max_deviation: 0.001            #   (default 1e-3 rad), executed path from this path (1 mm)
    accept: {critical_seconds: 0.2, findings: true}   # optional exposures accepted (default none)

Segments (one mapping per row; `type` is required):

- ``type: line`` — a straight move; ``type: arc`` — a circular arc through ``via``.
- exactly one of ``to`` (an absolute pose in base axes: ``xyz`` [length], ``rpy`` [angle];
  a key left out keeps the current position or orientation) and ``by`` (a relative move:
  ``xyz`` added to the position in base axes, ``rpy`` a rotation about base axes through
  the tool point, R_new = R(rpy) · R_old).
- arcs need ``via`` [length]: an absolute point with ``to``, an offset from the segment's
  start with ``by``.
- exactly one of ``speed`` (the segment's peak tool speed [length/s]; with the optional
  ``angular_speed`` [angle/s] bounding the turn as well, the segment lasts the longer of
  the two) and ``duration`` [s]. A segment that neither moves nor turns is a pause and
  needs a ``duration``; one that only turns needs ``angular_speed`` or ``duration``.
- optional ``timing`` (overrides the file's default) and ``name`` (shown in errors).

Thresholds are in SI whatever the units (P is unitless; σ_min in m/rad and rad/rad), and
keys left out take the defaults of `dharm.singularity.Thresholds`. A path that leaves the
workspace is not an error here: screening finds it, except what a wrong length unit
gives (`dharm.app.task_scale`), refused as the file is read: a tool longer than twice
the arm's reach, a target or via point beyond the reach, or, in mm, a path that moves
less than 1 mm with every length below 1. The tolerances and `accept` feed the
verdict (`dharm.app.judge`): `accept.critical_seconds` [s] is how long the executed
trajectory may spend in the critical zone, `accept.findings: true` lets a model with
`Robot.check` findings pass (the report says so).

Errors raise `TaskFileError` naming the file, the field and the path row, saying what was
expected and what came.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field, replace

import numpy as np

from dharm.app.judge import Accept, Tolerances
from dharm.app.task_path import read_path
from dharm.app.task_scale import check_tool, check_travel, reach_check
from dharm.errors import DharmError, TaskFileError
from dharm.io.fields import (
    Where,
    read_choice,
    read_fields,
    read_number,
    read_text,
    read_transform,
    read_units,
    shown,
)
from dharm.motion import controllers as _controllers
from dharm.motion.path import PEAK_RATE, SERVO_PERIOD, Path
from dharm.motion.replanning import STRATEGIES as _REPLANNERS
from dharm.robot import PRISMATIC, Robot
from dharm.todh import rebuild


def strategies() -> tuple[str, ...]:
    """Return the task file's `strategy` choices: "auto", the replanning table's, "none"."""
    return ("auto", *_REPLANNERS, "none")


def controllers() -> tuple[str, ...]:
    """Return the task file's `controller` choices: `dharm.motion.controllers.CONTROLLERS`."""
    return _controllers.names()


_TOP_KEYS = (
    "name",
    "description",
    "robot",
    "base_link",
    "tip_link",
    "joint_names",
    "tool",
    "units",
    "start",
    "servo_period",
    "timing",
    "path",
    "thresholds",
    "strategy",
    "controller",
    "max_pos_error",
    "max_rot_error",
    "max_deviation",
    "accept",
)
_ROBOT_SUFFIXES = (".yaml", ".yml", ".json", ".urdf")
_TASKS = pathlib.Path(__file__).parent / "tasks"


@dataclass(frozen=True, eq=False)
class Task:
    """A loaded task: everything a path check needs, in SI units.

    robot: the arm with the task's extra tool applied; q_start (n,) [rad, m]; path: the
    timed Cartesian path of the tool (T_base_tool), starting at ``robot.fk(q_start)``;
    thresholds: a plain dict of `dharm.singularity.Thresholds` fields; strategy and
    controller: names (see `strategies()`, `controllers()`); name; source: the file it came
    from (None for a task built from a dict); description.
    """

    name: str
    robot: Robot
    q_start: np.ndarray
    path: Path
    thresholds: dict
    strategy: str
    controller: str
    source: pathlib.Path | None = None
    description: str = ""
    tolerances: Tolerances = field(default_factory=Tolerances)
    accept: Accept = field(default_factory=Accept)


#: The task `dharm check` runs when given none.
DEFAULT_TASK = "iiwa14_transfer"


def list_tasks() -> list[str]:
    """Return the names of the built-in task files, sorted."""
    return sorted(p.stem for p in _TASKS.glob("*.yaml"))


def task_description(name: str) -> str:
    """Return the `description:` of the built-in task `name` (without building it)."""
    from dharm.io.document import read_document

    data = read_document(builtin_task_path(name), TaskFileError)
    return str(data.get("description", "")) if isinstance(data, dict) else ""


def builtin_task_path(name: str = DEFAULT_TASK) -> pathlib.Path:
    """Return the file of the built-in task `name` (see `list_tasks`)."""
    p = _TASKS / f"{name}.yaml" if isinstance(name, str) else None
    if p is None or not p.is_file():
        raise TaskFileError(
            f"task: expected a built-in task name ({', '.join(list_tasks())}) or a task file "
            f"(.yaml/.yml/.json), got {name!r}"
        )
    return p


def resolve_task(name_or_path=None) -> Task:
    """Return the task named by a built-in name or a task file path (None: `DEFAULT_TASK`).

    A Task is returned as is. A name with a task-file suffix, or one naming an existing
    file, is a file; anything else must be a built-in task name.
    """
    if name_or_path is None:
        return load_task(builtin_task_path())
    if isinstance(name_or_path, Task):
        return name_or_path
    if not isinstance(name_or_path, (str, pathlib.Path)):
        raise TaskFileError(
            f"task: expected a task file, a built-in task name or a Task, got {name_or_path!r}"
        )
    p = pathlib.Path(str(name_or_path))
    if p.suffix.lower() in (".yaml", ".yml", ".json") or p.exists():
        return load_task(p)
    return load_task(builtin_task_path(str(name_or_path)))


def load_task(path) -> Task:
    """Return the task described by a .yaml/.yml/.json task file."""
    p = pathlib.Path(path)
    from dharm.io.document import read_document

    data = read_document(p, TaskFileError)
    task = task_from_dict(data, where=p, base_dir=p.parent)
    return replace(task, source=p)


def with_tool(robot: Robot, T_flange_extra) -> Robot:
    """Return `robot` with the transform T_flange_extra (4, 4) [m] appended to its tool."""
    from dharm.se3 import check_pose

    X = check_pose(T_flange_extra, name="tool")
    if robot.dh is not None:
        return rebuild(robot, tool=robot.tool @ X)
    fields = {f: getattr(robot, f) for f in robot.__dataclass_fields__ if not f.startswith("_")}
    F = np.array(robot.F)
    F[-1] = F[-1] @ X  # the tool is folded into the chain's last fixed transform
    fields.update(F=F, tool=robot.tool @ X)
    return Robot(**fields)


def task_from_dict(data, where="task", *, base_dir=None) -> Task:
    """Return the task of a parsed task file; `where` names it in errors.

    Robot files named in the task are looked up relative to `base_dir` (default: the
    current directory).
    """
    at = Where(where, TaskFileError)
    read_fields(data, at, _TOP_KEYS, required=("robot", "units", "start", "path"))
    length, angle = read_units(data["units"], at)
    text = {k: read_text(data.get(k, ""), at, k) for k in ("name", "description")}
    links = {k: read_text(data[k], at, k) for k in ("base_link", "tip_link") if k in data}
    robot = _robot(data["robot"], at, base_dir, links)
    if "joint_names" in data:
        robot = _renamed(robot, data["joint_names"], at)
    arm_reach, unit = robot.reach, data["units"]["length"]
    if "tool" in data:
        robot = with_tool(robot, read_transform(data["tool"], at, "tool", length, angle))
        check_tool(robot, arm_reach, at, unit)
    q_start = _start(data["start"], robot, at, length, angle, data["units"])
    dt = read_number(data.get("servo_period", SERVO_PERIOD), at, "servo_period")
    if dt <= 0:
        raise at.error("servo_period", f"expected a positive period [s], got {dt!r}")
    timing = read_choice(data.get("timing", "minjerk"), tuple(PEAK_RATE), at, "timing")
    names = (data["units"]["length"], data["units"]["angle"])
    check = reach_check(robot, at, unit)
    path = read_path(data["path"], robot.fk(q_start), at, length, angle, dt, timing, names, check)
    check_travel(path, data["path"], robot, at, unit)
    thresholds = _thresholds(data.get("thresholds"), at)
    return Task(
        name=text["name"] or (pathlib.Path(str(where)).stem if where else "task"),
        robot=robot,
        q_start=q_start,
        path=path,
        thresholds=thresholds,
        strategy=read_choice(data.get("strategy", "auto"), strategies(), at, "strategy"),
        controller=read_choice(data.get("controller", "guarded"), controllers(), at, "controller"),
        source=None,
        description=text["description"],
        tolerances=_tolerances(data, at, length, angle),
        accept=_accept(data.get("accept"), at),
    )


def _tolerances(data, at: Where, length: float, angle: float) -> Tolerances:
    values = {}
    for key, unit in (
        ("max_pos_error", length),
        ("max_rot_error", angle),
        ("max_deviation", length),
    ):
        if key in data:
            v = read_number(data[key], at, key)
            if v <= 0:
                raise at.error(key, f"expected a positive tolerance, got {shown(data[key])}")
            values[key] = v * unit
    return Tolerances(**values)


def _accept(value, at: Where) -> Accept:
    if value is None:
        return Accept()
    keys = ("critical_seconds", "findings")
    if not isinstance(value, dict) or set(value) - set(keys):
        raise at.error(
            "accept", f"expected a mapping with keys from {list(keys)}, got {shown(value)}"
        )
    seconds = 0.0
    if "critical_seconds" in value:
        seconds = read_number(value["critical_seconds"], at, "accept.critical_seconds")
        if seconds < 0:
            raise at.error("accept.critical_seconds", f"expected a time ≥ 0 [s], got {seconds!r}")
    findings = value.get("findings", False)
    if not isinstance(findings, bool):
        raise at.error("accept.findings", f"expected true or false, got {shown(findings)}")
    return Accept(critical_seconds=seconds, findings=findings)


def _robot(value, at: Where, base_dir, links: dict) -> Robot:
    from dharm.io.files import load

    if not isinstance(value, str) or not value:
        raise at.error(
            "robot", f"expected a built-in robot name or a robot file, got {shown(value)}"
        )
    target = value
    suffix = pathlib.Path(value).suffix.lower()
    if links and suffix != ".urdf":
        raise at.error(
            ", ".join(links), f"names links of a URDF file, but the robot is {shown(value)}"
        )
    if suffix in _ROBOT_SUFFIXES:
        p = pathlib.Path(value)
        target = p if p.is_absolute() else pathlib.Path(base_dir or ".") / p
    try:
        return load(target, base=links.get("base_link"), tip=links.get("tip_link"))
    except DharmError as exc:
        raise at.error("robot", str(exc)) from None


def _renamed(robot: Robot, names, at: Where) -> Robot:
    # The names the controller knows the joints by (e.g. shoulder_pan_joint): they go
    # into the ROS JointTrajectory and the CSV header.
    if (
        not isinstance(names, list)
        or len(names) != robot.n
        or not all(isinstance(j, str) and j for j in names)
        or len(set(names)) != robot.n
    ):
        raise at.error(
            "joint_names",
            f"expected {robot.n} distinct joint names for {robot.name} (base to tool), "
            f"got {shown(names)}",
        )
    rename = dict(zip(robot.joint_names, names, strict=True))
    # Declared pairs follow the names; found ones are found again (and stay "found").
    declared = robot.watched_declared
    watched = None if declared is None else tuple(tuple(rename[j] for j in g) for g in declared)
    return robot.replace(joint_names=tuple(names), watched=watched)


def _start(value, robot: Robot, at: Where, length: float, angle: float, units) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != robot.n:
        got = f"{len(value)} values" if isinstance(value, (list, tuple)) else shown(value)
        raise at.error(
            "start",
            f"expected {robot.n} joint values for {robot.name} ({', '.join(robot.joint_names)}), "
            f"got {got}",
        )
    q = np.empty(robot.n)
    for i, (v, kind) in enumerate(zip(value, robot.joint_types, strict=True)):
        name = robot.joint_names[i]
        unit, label = (length, units["length"]) if kind == PRISMATIC else (angle, units["angle"])
        x = read_number(v, at, f"start[{i}] ({name})")
        q[i] = x * unit
        lo, hi = robot.qlim[i]
        if not lo - 1e-9 <= q[i] <= hi + 1e-9:
            raise at.error(
                f"start[{i}] ({name})",
                f"{x:g} {label} is outside the limits [{lo / unit:.6g}, {hi / unit:.6g}] {label} "
                f"of joint {name}",
            )
    return q


def _thresholds(value, at: Where) -> dict:
    from dharm.singularity.thresholds import Thresholds

    if value is None:
        return Thresholds().to_dict()
    fields = list(Thresholds.__dataclass_fields__)
    if not isinstance(value, dict):
        raise at.error(
            "thresholds", f"expected a mapping with keys from {fields}, got {shown(value)}"
        )
    unknown = sorted(str(k) for k in set(value) - set(fields))
    if unknown:
        raise at.error(f"thresholds.{unknown[0]}", f"unknown field; expected some of {fields}")
    values = {
        k: (None if v is None else read_number(v, at, f"thresholds.{k}", bound=None))
        for k, v in value.items()
    }
    try:
        return Thresholds(**values).to_dict()
    except DharmError as exc:
        raise at.error("thresholds", str(exc)) from None
