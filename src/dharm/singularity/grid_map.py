"""A singularity map: the four measures over a grid of a few joints, and its file.

`dharm.singularity.scan` computes one; `SingularityMap.save` writes it as ``.npz`` (or
``.mat`` for MATLAB) and `SingularityMap.load` reads either back.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dharm._repr import short_repr
from dharm._version import __version__
from dharm.errors import InputError
from dharm.singularity.thresholds import CRITICAL, WARNING, Thresholds, state

__all__ = ["FIGURES", "SingularityMap"]

#: The figures a map holds, one array each, in the order of the scan kernel's rows.
FIGURES = ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index")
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
        for name in FIGURES:
            if np.shape(getattr(self, name)) != shape:
                raise InputError(
                    f"SingularityMap.{name}: expected shape {shape}, "
                    f"got {np.shape(getattr(self, name))}"
                )
        for name in ("fixed", *FIGURES):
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
        arrays = {name: getattr(self, name) for name in FIGURES}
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
    def load(cls, path) -> SingularityMap:
        """Read a map written by `save` (.npz, or .mat). Raises InputError if the file is not one."""
        path = Path(path)
        read = _read_mat if path.suffix.lower() == ".mat" else _read_npz
        meta, axes, fixed, arrays = read(path)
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


def _metadata(path: Path, text: str) -> dict:
    # The JSON metadata of a stored map, of a format version this dharm reads.
    meta = json.loads(text)
    if not isinstance(meta, dict) or meta.get("format") != _FORMAT:
        raise KeyError("format")
    if meta.get("version", 0) > _FORMAT_VERSION:
        raise InputError(
            f"{path}: singularity map format {meta['version']} is newer than "
            f"this dharm reads ({_FORMAT_VERSION}); upgrade dharm"
        )
    return meta


def _not_a_map(path: Path, exc: Exception) -> InputError:
    return InputError(f"{path}: expected a singularity map written by SingularityMap.save ({exc})")


def _read_npz(path: Path):
    # (metadata, axes, fixed, figures) of an .npz map.
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise ValueError("a single array, not an .npz archive")
        with data:
            meta = _metadata(path, str(data["metadata"]))
            axes = tuple(np.array(data[f"axis_{i}"]) for i in range(len(meta["joints"])))
            return meta, axes, np.array(data["fixed"]), {k: np.array(data[k]) for k in FIGURES}
    except (KeyError, ValueError, OSError, json.JSONDecodeError) as exc:
        if isinstance(exc, (InputError, FileNotFoundError)):
            raise
        raise _not_a_map(path, exc) from None


def _read_mat(path: Path):
    # The same of a MATLAB map: its arrays come back 2-D, the figures to be reshaped.
    from dharm.io.matlab import read_mat

    data = read_mat(path)
    try:
        meta = _metadata(path, data["metadata"])
        axes = tuple(np.ravel(data[f"axis_{i}"]).astype(float) for i in range(len(meta["joints"])))
        shape = tuple(len(a) for a in axes)
        arrays = {k: np.asarray(data[k], dtype=float).reshape(shape) for k in FIGURES}
        return meta, axes, np.ravel(data["fixed"]).astype(float), arrays
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as exc:
        if isinstance(exc, InputError):
            raise
        raise _not_a_map(path, exc) from None
