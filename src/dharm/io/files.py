"""dharm.load / dharm.save: one entry point for built-in names, robot files and URDF."""

from __future__ import annotations

from pathlib import Path

from dharm.errors import InputError, UnknownRobotError

ROBOT_FILE_SUFFIXES = (".yaml", ".yml", ".json")


def load(name_or_path, *, tip=None, base=None):
    """Return a Robot from a built-in name ("ur5"), a robot file or a URDF file.

    `tip` and `base` pick the chain's end links in a URDF (needed for a branching tree).
    """
    from dharm.io.robotfile import read_robot_file
    from dharm.models import model_path

    text = str(name_or_path)
    p = Path(text)
    suffix = p.suffix.lower()
    if suffix == ".urdf":
        from dharm.io.urdf import load_urdf

        return load_urdf(p, base_link=base, tip_link=tip)
    if tip is not None or base is not None:
        which = "tip" if base is None else "base" if tip is None else "tip and base"
        raise InputError(
            f"load: {which} picks links of a URDF file, but {text!r} is not a .urdf "
            "(a built-in or robot file has one chain)"
        )
    if suffix in ROBOT_FILE_SUFFIXES:
        return read_robot_file(p)
    if p.exists():
        raise UnknownRobotError(
            f"robot: {text}: expected a .yaml/.yml/.json/.urdf file, got suffix {suffix or 'none'!r}"
        )
    return read_robot_file(model_path(text))


def save(robot, path) -> Path:
    """Write `robot` to `path`: .yaml/.yml/.json robot file (DH robots) or .urdf."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".urdf":
        from dharm.io.urdf_write import write_urdf

        write_urdf(robot, p)
    elif suffix in ROBOT_FILE_SUFFIXES:
        from dharm.io.robotfile import write_robot_file

        write_robot_file(robot, p)
    else:
        raise InputError(
            f"save: expected a path ending in .yaml, .yml, .json or .urdf, got {str(p)!r}"
        )
    return p
