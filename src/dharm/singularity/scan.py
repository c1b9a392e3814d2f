"""Singularity maps: the four measures over a grid of a few joints, the others held fixed.

`scan` computes the grid in compiled chunks (here or on a Dask cluster); the result and
its file format are `dharm.singularity.grid_map.SingularityMap`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from dharm.errors import DharmError, InputError
from dharm.parallel import run_chunks
from dharm.se3 import check_finite
from dharm.singularity.grid_map import FIGURES, SingularityMap
from dharm.singularity.measures import watched_groups, watched_pairs
from dharm.singularity.thresholds import Thresholds

__all__ = ["DEFAULT_CHUNK", "MAX_POINTS", "SingularityMap", "scan"]

#: Grid points per compiled call: about 0.2 s of work on two cores for a 7-axis arm.
DEFAULT_CHUNK = 1 << 18

#: Largest grid `scan` computes unless told otherwise: the map keeps five float64
#: figures per point (40 bytes), so 2e8 points take 8 GB.
MAX_POINTS = 200_000_000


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
    pairs = watched_pairs(robot, joints)

    idx = np.array([robot.joint_names.index(j) for j in names], dtype=np.int64)
    grid = np.zeros((len(axes), int(sizes.max())))
    for a, values in enumerate(axes):
        grid[a, : len(values)] = values
    out = np.empty((5, total))
    args = (robot.F, robot.joint_codes, pairs, q0, idx, grid, sizes)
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
    figures = {name: out[r].reshape(shape) for r, name in enumerate(FIGURES)}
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
    from dharm.kernels import measures as kernels  # numba loads on the first scan

    part = np.empty((5, count))
    kernels.measures_grid(F, types, pairs, q0, idx, grid, sizes, start, count, part)
    return part


def _scan_on(client, args, spans, out, label, progress) -> None:
    # The same chunks as a local scan, run by the cluster's workers.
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
