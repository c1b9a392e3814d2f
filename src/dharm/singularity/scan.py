"""Singularity maps: the four measures over a grid of a few joints, the others held fixed."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dharm._repr import short_repr
from dharm._version import __version__
from dharm.errors import DharmError, InputError
from dharm.se3 import check_finite
from dharm.singularity.figures import (
    CRITICAL,
    WARNING,
    Thresholds,
    _k,
    _pairs,
    state,
    watched_groups,
)

__all__ = ["DEFAULT_CHUNK", "MAX_POINTS", "SingularityMap", "scan"]

#: Grid points per compiled call: about 0.2 s of work on two cores for a 7-axis arm.
DEFAULT_CHUNK = 1 << 18

#: Largest grid `scan` computes unless told otherwise: the map keeps five float64
#: figures per point (40 bytes), so 2e8 points take 8 GB.
MAX_POINTS = 200_000_000

_FIGURES = ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index")
_FORMAT = "dharm.SingularityMap"
_FORMAT_VERSION = 1


@dataclass(frozen=True, eq=False)
class SingularityMap:
    """The singularity measures of a robot over a grid of joint values.

    robot: the robot's name. joint_names: all its joints. joints: the scanned joints, in
    axis order; units: "rad" or "m" for each. axes: one 1-D grid per scanned joint [rad
    or m]. fixed (n,): the values of the other joints [rad, m] (the entries of scanned
    joints are ignored). sigma_min, sigma_max, condition, manipulability,
    parallel_index: arrays of shape ``tuple(len(a) for a in axes)``, indexed in the
    order of `joints` (see `dharm.singularity.Measures` for their meaning and units).
    watched: the joint groups P compared. thresholds: what `states` uses.
    """

    __repr__ = short_repr

    robot: str
    joint_names: tuple[str, ...]
    joints: tuple[str, ...]
    units: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    fixed: np.ndarray
    sigma_min: np.ndarray
    sigma_max: np.ndarray
    condition: np.ndarray
    manipulability: np.ndarray
    parallel_index: np.ndarray
    watched: tuple[tuple[str, ...], ...]
    thresholds: Thresholds

    def __post_init__(self):
        shape = tuple(len(a) for a in self.axes)
        for name in _FIGURES:
            if np.shape(getattr(self, name)) != shape:
                raise InputError(
                    f"SingularityMap.{name}: expected shape {shape}, "
                    f"got {np.shape(getattr(self, name))}"
                )
        for name in ("fixed", *_FIGURES):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "axes", tuple(_frozen(a) for a in self.axes))

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (n1, n2, …), one entry per scanned joint."""
        return tuple(len(a) for a in self.axes)

    def states(self) -> np.ndarray:
        """Return the state of every grid point (int8, `shape`): 0 normal, 1 warning, 2 critical."""
        return state(self, self.thresholds)

    def critical_region(self) -> np.ndarray:
        """Return a boolean mask (`shape`) of the grid points past a critical threshold."""
        return self.states() == CRITICAL

    def warning_region(self) -> np.ndarray:
        """Return a boolean mask (`shape`) of the points in the warning band only.

        Critical points are not included: ``warning_region() | critical_region()`` is
        every point that is not normal.
        """
        return self.states() == WARNING

    def q_at(self, index) -> np.ndarray:
        """Return the configuration (n,) [rad, m] of the grid point at `index` (one int per axis)."""
        index = tuple(np.atleast_1d(index))
        if len(index) != len(self.axes):
            raise InputError(f"index: expected {len(self.axes)} integers, got {index}")
        q = np.array(self.fixed)
        for name, axis, i in zip(self.joints, self.axes, index, strict=True):
            q[self.joint_names.index(name)] = axis[i]
        return q

    def save(self, path) -> Path:
        """Write the map to `path` (used as given; ``.npz`` is the natural suffix); return it.

        The file is a numpy ``.npz`` archive: one array per figure, ``axis_0``… for the
        grids, ``fixed``, and ``metadata``, a JSON string with the robot, the joints,
        their units, the watched groups, the thresholds and the format version. A path
        ending in ``.mat`` writes a MATLAB file with the same variables (and the joint
        names as cell arrays), for MATLAB users; `load` reads both.
        """
        path = Path(path)
        meta = {
            "format": _FORMAT,
            "version": _FORMAT_VERSION,
            "dharm": __version__,
            "robot": self.robot,
            "joint_names": list(self.joint_names),
            "joints": list(self.joints),
            "units": list(self.units),
            "watched": [list(g) for g in self.watched],
            "thresholds": self.thresholds.to_dict(),
        }
        arrays = {name: getattr(self, name) for name in _FIGURES}
        arrays.update({f"axis_{i}": a for i, a in enumerate(self.axes)})
        if path.suffix.lower() == ".mat":
            from dharm.io.matlab import write_mat

            named = {"joint_names": list(self.joint_names), "joints": list(self.joints)}
            return write_mat(
                path,
                {"metadata": json.dumps(meta), "fixed": self.fixed, **arrays, **named},
                error=InputError,
            )
        from dharm.io.atomic import atomic_path

        with atomic_path(path, error=InputError) as tmp, open(tmp, "wb") as f:
            np.savez(f, metadata=np.array(json.dumps(meta)), fixed=self.fixed, **arrays)
        return path

    @classmethod
    def _load_mat(cls, path) -> SingularityMap:
        from dharm.io.matlab import read_mat

        data = read_mat(path)
        try:
            meta = json.loads(data["metadata"])
            if meta.get("format") != _FORMAT:
                raise KeyError("format")
            axes = tuple(
                np.ravel(data[f"axis_{i}"]).astype(float) for i in range(len(meta["joints"]))
            )
            shape = tuple(len(a) for a in axes)
            arrays = {name: np.asarray(data[name], dtype=float).reshape(shape) for name in _FIGURES}
            return cls(
                robot=meta["robot"],
                joint_names=tuple(meta["joint_names"]),
                joints=tuple(meta["joints"]),
                units=tuple(meta["units"]),
                axes=axes,
                fixed=np.ravel(data["fixed"]).astype(float),
                watched=tuple(tuple(g) for g in meta["watched"]),
                thresholds=Thresholds.from_dict(meta["thresholds"]),
                **arrays,
            )
        except (KeyError, TypeError, ValueError, json.JSONDecodeError) as exc:
            raise InputError(
                f"{path}: expected a singularity map written by SingularityMap.save ({exc})"
            ) from None

    @classmethod
    def load(cls, path) -> SingularityMap:
        """Read a map written by `save`. Raises InputError if the file is not one."""
        path = Path(path)
        if path.suffix.lower() == ".mat":
            return cls._load_mat(path)
        try:
            data = np.load(path, allow_pickle=False)
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise ValueError("a single array, not an .npz archive")
            with data:
                meta = json.loads(str(data["metadata"]))
                if meta.get("format") != _FORMAT:
                    raise KeyError("format")
                if meta.get("version", 0) > _FORMAT_VERSION:
                    raise InputError(
                        f"{path}: singularity map format {meta['version']} is newer than "
                        f"this dharm reads ({_FORMAT_VERSION}); upgrade dharm"
                    )
                axes = tuple(np.array(data[f"axis_{i}"]) for i in range(len(meta["joints"])))
                arrays = {name: np.array(data[name]) for name in _FIGURES}
                fixed = np.array(data["fixed"])
        except (KeyError, ValueError, OSError, json.JSONDecodeError) as exc:
            if isinstance(exc, (InputError, FileNotFoundError)):
                raise
            raise InputError(
                f"{path}: expected a singularity map written by SingularityMap.save ({exc})"
            ) from None
        try:
            return cls(
                robot=meta["robot"],
                joint_names=tuple(meta["joint_names"]),
                joints=tuple(meta["joints"]),
                units=tuple(meta["units"]),
                axes=axes,
                fixed=fixed,
                watched=tuple(tuple(g) for g in meta["watched"]),
                thresholds=Thresholds.from_dict(meta["thresholds"]),
                **arrays,
            )
        except (KeyError, TypeError) as exc:
            raise InputError(f"{path}: singularity map metadata lacks or garbles {exc}") from None


def _frozen(a) -> np.ndarray:
    # Copy what is writeable rather than freeze an array the caller still holds.
    a = np.asarray(a, dtype=np.float64)
    if a.flags.writeable:
        a = a.copy()
        a.flags.writeable = False
    return a


def scan(
    robot,
    ranges,
    fixed=None,
    *,
    joints=None,
    chunk: int | None = DEFAULT_CHUNK,
    progress: bool = False,
    thresholds: Thresholds | None = None,
    max_points: int = MAX_POINTS,
    client=None,
) -> SingularityMap:
    """Return the singularity measures over a grid of some joints, the others fixed.

    ranges: ``{"J4": (lo, hi, n), …}``, each scanned joint from lo to hi [rad, or m for a
        prismatic joint] in n evenly spaced values (both ends included; lo < hi, or
        lo = hi with n = 1; n = 1 gives the single value lo). Any subset of the joints, in the order of the map's axes.
        Joint limits are not applied: the grid is what you ask for.
    fixed: (n,) values of the other joints [rad, m] (default zeros); entries of scanned
        joints are ignored.
    joints: the axes the parallel index watches (see `watched_groups`; default the
        model's).
    chunk: grid points per compiled call (None: the whole grid in one call). The kernel
        needs one chunk of scratch beyond the map itself; chunks let the progress bar move and
        Ctrl-C stop the scan between calls.
    progress: show a rich progress bar (on stderr).
    thresholds: stored with the map for `states`, `critical_region`, `warning_region`.
    max_points: refuse larger grids (DharmError): the map holds 40 bytes per point.
    client: a ``dask.distributed.Client`` (see `dharm.distributed`): the chunks run on
        its workers, with results identical to a local scan; None runs here.

    Raises InputError naming the joint for an unknown joint, a range that is empty,
    inverted or not finite, or a count that is not a positive integer.
    """
    names, axes = _check_ranges(robot, ranges)
    sizes = np.array([len(a) for a in axes], dtype=np.int64)
    total = math.prod(int(s) for s in sizes)
    if total > max_points:
        raise DharmError(
            f"scan: the grid {' × '.join(map(str, sizes))} has {total:,} points, more than "
            f"max_points={max_points:,} (the map would take {40 * total / 1e9:.1f} GB); "
            "coarsen the grid or pass a larger max_points"
        )
    if chunk is None:
        chunk = max(total, 1)
    elif not _is_int(chunk) or chunk < 1:
        raise InputError(
            f"chunk: expected a positive integer number of points or None, got {chunk!r}"
        )
    th = Thresholds() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise InputError(f"thresholds: expected a Thresholds, got {type(th).__name__}")
    q0 = np.zeros(robot.n) if fixed is None else robot.check_q(fixed, name="fixed")
    if q0.ndim != 1:
        raise InputError(f"fixed: expected one configuration ({robot.n},), got shape {q0.shape}")
    check_finite(q0, name="fixed")
    q0 = np.array(q0)
    groups = watched_groups(robot, joints)
    pairs = _pairs(robot, groups)

    idx = np.array([robot.joint_names.index(j) for j in names], dtype=np.int64)
    grid = np.zeros((len(axes), int(sizes.max())))
    for a, values in enumerate(axes):
        grid[a, : len(values)] = values
    out = np.empty((5, total))
    args = (robot.F, robot._types, pairs, q0, idx, grid, sizes)
    spans = [(s, min(int(chunk), total - s)) for s in range(0, total, int(chunk))]
    if client is not None:
        _scan_on(
            client, args, spans, out, f"scan {robot.name} {' × '.join(map(str, sizes))}", progress
        )
    elif progress:
        from rich.console import Console
        from rich.progress import Progress

        with Progress(console=Console(stderr=True), transient=False) as bar:
            task = bar.add_task(f"scan {robot.name} {' × '.join(map(str, sizes))}", total=total)
            for start, count in spans:
                out[:, start : start + count] = _scan_chunk(*args, start, count)
                bar.advance(task, count)
    else:
        for start, count in spans:
            out[:, start : start + count] = _scan_chunk(*args, start, count)
    out.flags.writeable = False
    shape = tuple(int(s) for s in sizes)
    figures = {name: out[r].reshape(shape) for r, name in enumerate(_FIGURES)}
    units = tuple("rad" if robot.joint_types[i] == "revolute" else "m" for i in idx)
    return SingularityMap(
        robot=robot.name,
        joint_names=tuple(robot.joint_names),
        joints=tuple(names),
        units=units,
        axes=tuple(axes),
        fixed=q0,
        watched=groups,
        thresholds=th,
        **figures,
    )


def _scan_chunk(F, types, pairs, q0, idx, grid, sizes, start, count) -> np.ndarray:
    # One compiled call over grid points start..start+count-1; (5, count) figures.
    part = np.empty((5, count))
    _k().measures_grid(F, types, pairs, q0, idx, grid, sizes, start, count, part)
    return part


def _scan_on(client, args, spans, out, label, progress) -> None:
    # The same chunks as a local scan, run by the cluster's workers.
    from dharm.distributed.chunks import run_chunks

    # The small inputs travel with every task (not scattered): a chunk whose worker dies
    # can then be rerun on any other.
    parts = run_chunks(
        client,
        _scan_chunk,
        [(*args, start, count) for start, count in spans],
        label=label,
        describe=lambda i: f"grid points {spans[i][0]}–{spans[i][0] + spans[i][1] - 1}",
        progress=progress,
    )
    for (start, count), part in zip(spans, parts, strict=True):
        out[:, start : start + count] = part


def _is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def _is_real(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)


def _check_ranges(robot, ranges) -> tuple[list[str], list[np.ndarray]]:
    if not isinstance(ranges, Mapping) or not ranges:
        raise InputError(
            f"ranges: expected a non-empty dict such as {{'J4': (lo, hi, n)}}, got {ranges!r}"
        )
    names, axes = [], []
    for name, spec in ranges.items():
        if name not in robot.joint_names:
            raise InputError(
                f"ranges: unknown joint {name!r}; expected names from {list(robot.joint_names)} "
                f"of {robot.name}"
            )
        unit = "rad" if robot.joint_types[robot.joint_names.index(name)] == "revolute" else "m"
        where = f"ranges[{name!r}]"
        if isinstance(spec, (str, bytes)) or not isinstance(spec, (Sequence, np.ndarray)):
            raise InputError(
                f"{where}: expected (lo, hi, n) [{unit}, {unit}, points], got {spec!r}"
            )
        if len(spec) != 3:
            raise InputError(
                f"{where}: expected (lo, hi, n) [{unit}, {unit}, points], got {len(spec)} values"
            )
        lo, hi, n = spec
        for label, v in (("lo", lo), ("hi", hi)):
            if not _is_real(v) or not math.isfinite(v):
                raise InputError(
                    f"{where}: expected a finite number for {label} [{unit}], got {v!r}"
                )
        if not _is_int(n) or n < 1:
            raise InputError(f"{where}: expected a positive integer number of points n, got {n!r}")
        if hi < lo or (hi == lo and n > 1):
            raise InputError(
                f"{where}: expected lo < hi [{unit}] (lo = hi only with n = 1), "
                f"got lo={lo}, hi={hi}, n={n}"
            )
        names.append(name)
        axes.append(np.linspace(float(lo), float(hi), int(n)))
    return names, axes
