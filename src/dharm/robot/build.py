"""The numbers a model is built from, checked: DH table, limits, speeds, poses, names.

`dh_fields` turns `Robot.from_dh`'s arguments into the `Robot`'s fields; every problem
is a `ModelError` naming the argument (and the row) and saying what was expected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm.checks import MAX_LENGTH
from dharm.dh import Convention, compile_dh
from dharm.errors import InputError, ModelError
from dharm.robot.joints import DEFAULT_SPEED, PRISMATIC, REVOLUTE, TYPE_CODES, parse_types
from dharm.se3 import check_pose

__all__ = [
    "DHTable",
    "check_fields",
    "dh_fields",
    "frozen",
    "parse_watched",
    "reach",
    "replaced_fields",
]


@dataclass(frozen=True)
class DHTable:
    """The DH description a robot was built from, kept for display and saving.

    `rows` (n, 4) holds theta, d, a, alpha [rad, m, m, rad]; theta (revolute) or d
    (prismatic) is the joint's offset at q = 0.
    """

    convention: Convention
    rows: np.ndarray


def frozen(a) -> np.ndarray:
    """Return a read-only float64 copy of `a`."""
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False
    return a


def dh_fields(
    table,
    *,
    convention,
    joint_types,
    qlim,
    qd_max,
    directions,
    names,
    base,
    tool,
    name,
    watched,
    description: str,
    source: str,
) -> dict:
    """Return the `Robot` fields of a DH table and its metadata (see `Robot.from_dh`)."""
    conv = Convention.parse(convention)
    rows = _check_table(table)
    n = rows.shape[0]
    types = parse_types(joint_types, n)
    if qlim is None:
        qlim = [[-math.pi, math.pi] if t == REVOLUTE else [0.0, 1.0] for t in types]
    qlim = _check_model_array(qlim, (n, 2), "qlim")
    qd_max = (
        np.array([DEFAULT_SPEED[t] for t in types])
        if qd_max is None
        else _check_model_array(qd_max, (n,), "qd_max")
    )
    dirs = np.ones(n) if directions is None else _check_model_array(directions, (n,), "directions")
    if not np.isin(dirs, (-1.0, 1.0)).all():
        raise ModelError(f"directions: expected +1 or -1 per joint, got {dirs.tolist()}")
    base = _check_model_pose(base, "base")
    tool = _check_model_pose(tool, "tool")
    names = _names(names, n)
    watched = None if watched is None else parse_watched(watched)
    if len(names) != n:
        raise ModelError(f"names: expected {n} joint names, got {len(names)}")
    _check_sizes(rows, qlim, types, base, tool)
    F = compile_dh(rows, conv, [TYPE_CODES[t] for t in types], dirs, base, tool)
    return dict(
        name=name or f"dh{n}",
        joint_names=names,
        joint_types=types,
        qlim=qlim,
        qd_max=qd_max,
        F=F,
        base=base,
        tool=tool,
        directions=dirs,
        dh=DHTable(conv, frozen(rows)),
        watched_declared=watched,
        description=description,
        source=source,
    )


def check_fields(robot) -> None:
    """Raise ModelError unless a new robot's names, kinds, limits, speeds, groups and F hold.

    Names distinct, one known kind per joint, finite limits with lower ≤ upper, positive
    speeds, watched groups of ≥ 2 of its joint names, F a stack of rigid transforms.
    """
    n = len(robot.joint_names)
    if len(set(robot.joint_names)) != n:
        raise ModelError(f"joint names: expected distinct names, got {list(robot.joint_names)}")
    bad = [t for t in robot.joint_types if t not in TYPE_CODES]
    if bad or len(robot.joint_types) != n:
        raise ModelError(
            f"joint types: expected {n} of 'revolute'/'prismatic', got {list(robot.joint_types)}"
        )
    if not np.isfinite(robot.qlim).all() or (robot.qlim[:, 0] > robot.qlim[:, 1]).any():
        i = int(np.argmax(~np.isfinite(robot.qlim).all(1) | (robot.qlim[:, 0] > robot.qlim[:, 1])))
        raise ModelError(
            f"joint {robot.joint_names[i]} limits: expected finite [lower, upper] with lower ≤ upper, "
            f"got {robot.qlim[i].tolist()}"
        )
    if not (np.isfinite(robot.qd_max).all() and (robot.qd_max > 0).all()):
        i = int(np.argmax(~(np.isfinite(robot.qd_max) & (robot.qd_max > 0))))
        raise ModelError(
            f"joint {robot.joint_names[i]} speed: expected a positive number, got {robot.qd_max[i]}"
        )
    for group in robot.watched_declared or ():
        unknown = [j for j in group if j not in robot.joint_names]
        if unknown or len(group) < 2:
            raise ModelError(
                f"singularity pairs: expected groups of ≥ 2 joint names from {list(robot.joint_names)}, got {list(group)}"
            )
    check_pose(robot.F, name="robot chain transforms")


def replaced_fields(robot, changes: dict) -> dict:
    """Return `robot`'s fields with metadata `changes` (name, qlim, qd_max, watched, …) applied.

    Raises InputError for a field that cannot change (the chain, joint kinds, DH table).
    """
    allowed = {"name", "qlim", "qd_max", "watched", "description", "source", "joint_names"}
    if set(changes) - allowed:
        raise InputError(
            f"replace: can change {sorted(allowed)}, got {sorted(set(changes) - allowed)}"
        )
    fields = {f: getattr(robot, f) for f in robot.__dataclass_fields__ if not f.startswith("_")}
    changes = dict(changes)
    if "watched" in changes:
        w = changes.pop("watched")
        changes["watched_declared"] = None if w is None else parse_watched(w)
    fields.update(changes)
    return fields


def reach(robot) -> float:
    """Return an upper bound [m] on the tool's distance from the first joint's origin."""
    lengths = float(np.linalg.norm(robot.F[1:, :3, 3], axis=1).sum())
    prismatic = np.array([t == PRISMATIC for t in robot.joint_types])
    return lengths + float(np.abs(robot.qlim[prismatic]).max(axis=1, initial=0.0).sum())


def parse_watched(watched) -> tuple[tuple[str, ...], ...]:
    """Return joint-name groups such as (("J4", "J6"),) from a list of lists of names."""
    try:
        groups = tuple(tuple(str(j) for j in g) for g in watched if not isinstance(g, str))
        if len(groups) != len(tuple(watched)):
            raise TypeError
    except TypeError:
        raise ModelError(
            f"watched: expected joint-name groups such as [['J4', 'J6']], got {watched!r}"
        ) from None
    return groups


def _check_table(table) -> np.ndarray:
    try:
        rows = np.array(table, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ModelError(
            f"DH table: expected rows of 4 numbers (theta, d, a, alpha), got {exc}"
        ) from None
    if rows.ndim != 2 or rows.shape[1] != 4 or rows.shape[0] == 0:
        raise ModelError(
            f"DH table: expected shape (n, 4) rows of theta, d, a, alpha, got shape {rows.shape}"
        )
    if not np.isfinite(rows).all():
        r, c = np.argwhere(~np.isfinite(rows))[0]
        raise ModelError(
            f"DH table row {r + 1}, {('theta', 'd', 'a', 'alpha')[c]}: expected a finite number, got {rows[r, c]}"
        )
    return rows


def _check_sizes(rows, qlim, types, base, tool) -> None:
    # Lengths no arm has (a 1e308 m link) overflow every figure to inf or NaN.
    def refuse(where, value):
        raise ModelError(
            f"{where}: {value:g} m is no robot's size: expected at most {MAX_LENGTH:g} m in magnitude"
        )

    for r, c in np.argwhere(np.abs(rows[:, 1:3]) > MAX_LENGTH):
        refuse(f"DH table row {r + 1}, {('d', 'a')[c]}", rows[r, c + 1])
    for name, T in (("base", base), ("tool", tool)):
        if np.abs(T[:3, 3]).max() > MAX_LENGTH:
            refuse(f"{name} translation", float(np.abs(T[:3, 3]).max()))
    for i, t in enumerate(types):
        if t == PRISMATIC and np.abs(qlim[i]).max() > MAX_LENGTH:
            refuse(f"qlim row {i + 1} (prismatic)", float(np.abs(qlim[i]).max()))


def _check_model_array(value, shape, name) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ModelError(f"{name}: expected numbers of shape {shape}, got {exc}") from None
    if a.shape != shape:
        raise ModelError(f"{name}: expected shape {shape}, got shape {a.shape}")
    return a


def _check_model_pose(T, name) -> np.ndarray:
    if T is None:
        return np.eye(4)
    try:
        return check_pose(T, name=name)
    except InputError as exc:
        raise ModelError(str(exc)) from None


def _names(names, n) -> tuple[str, ...]:
    if names is None:
        return tuple(f"J{i + 1}" for i in range(n))
    if isinstance(names, str) or not hasattr(names, "__iter__"):
        raise ModelError(f"names: expected a list of {n} joint names, got {names!r}")
    return tuple(str(s) for s in names)
