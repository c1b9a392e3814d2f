"""LearnedIK: a trained network that proposes a configuration for a target pose, without torch.

The weights live in plain numpy arrays and the forward pass is compiled (numba,
`dharm.kernels.mlp`); torch is needed only to train. A model remembers the chain it was
trained on and refuses another robot.
"""

from __future__ import annotations

import json
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dharm.errors import InputError
from dharm.se3 import check_broadcast, check_pose

#: The file format written by `LearnedIK.save` (a key of the .npz).
FORMAT = "dharm-learned-ik/1"

_kernels = None


def _k():
    # numba loads on the first proposal, not at import.
    global _kernels
    if _kernels is None:
        from dharm.kernels import mlp

        _kernels = mlp
    return _kernels


def input_scaling(robot) -> np.ndarray:
    """Return the network's input scaling for `robot` (see `dharm.kernels.mlp`)."""
    mid = robot.qlim.mean(axis=1)
    half = np.maximum(0.5 * (robot.qlim[:, 1] - robot.qlim[:, 0]), 1e-6)
    return np.concatenate([robot.F[0][:3, 3], [1.0 / robot.reach], mid, half])


@dataclass(frozen=True, eq=False)
class LearnedIK:
    """A trained proposal network for one robot: `propose(T, q_current)` -> q [rad, m].

    robot_name, F (n + 1, 4, 4), joint_types, qlim (n, 2): the chain it was trained on.
    params, dims, norm: the network (see `dharm.kernels.mlp`). info: how it was trained
    (samples, epochs, seconds, p_weight, validation loss, …).
    """

    robot_name: str
    F: np.ndarray
    joint_types: tuple[str, ...]
    qlim: np.ndarray
    params: np.ndarray
    dims: np.ndarray
    norm: np.ndarray
    info: dict = field(default_factory=dict)
    _fitted: weakref.WeakSet = field(default_factory=weakref.WeakSet, repr=False)
    _packed: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        n = len(self.joint_types)
        dims = np.asarray(self.dims, dtype=np.int64)
        params = np.ascontiguousarray(self.params, dtype=np.float64)
        size = int(sum(dims[i] * dims[i + 1] + dims[i + 1] for i in range(len(dims) - 1)))
        if dims.ndim != 1 or len(dims) < 2 or dims[0] != 9 + n or dims[-1] != n:
            raise InputError(
                f"learned IK model: expected layer widths [{9 + n}, …, {n}] for {n} joints, got {dims.tolist()}"
            )
        if params.shape != (size,) or not np.isfinite(params).all():
            raise InputError(
                f"learned IK model: expected {size} finite weights for widths {dims.tolist()}, got shape {params.shape}"
            )
        object.__setattr__(self, "dims", dims)
        object.__setattr__(self, "params", params)
        from dharm.kernels.mlp import pack  # plain numpy; numba compiles on first use only

        object.__setattr__(self, "_packed", pack(params, dims))
        norm = np.ascontiguousarray(self.norm, dtype=np.float64)
        if norm.shape != (4 + 2 * n,) or not np.isfinite(norm).all() or (norm[4 + n :] <= 0).any():
            raise InputError(
                f"learned IK model: expected an input scaling of {4 + 2 * n} finite numbers, got shape {norm.shape}"
            )
        object.__setattr__(self, "norm", norm)
        object.__setattr__(self, "F", np.asarray(self.F, dtype=np.float64))
        object.__setattr__(self, "qlim", np.asarray(self.qlim, dtype=np.float64))
        object.__setattr__(self, "joint_types", tuple(self.joint_types))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_types)

    @property
    def hidden(self) -> tuple[int, ...]:
        """Widths of the hidden layers."""
        return tuple(int(d) for d in self.dims[1:-1])

    def fits(self, robot) -> bool:
        """Return True when `robot` has the chain and limits this model was trained on."""
        return (
            robot.n == self.n
            and tuple(robot.joint_types) == self.joint_types
            and np.allclose(robot.F, self.F, atol=1e-12)
            and np.allclose(robot.qlim, self.qlim, atol=1e-12)
        )

    def check_robot(self, robot, *, name: str = "model") -> None:
        """Raise InputError unless `robot` is the arm this model was trained on."""
        if robot in self._fitted:  # robots are immutable: one comparison each
            return
        if self.fits(robot):
            self._fitted.add(robot)
        else:
            raise InputError(
                f"{name}: expected a model trained on {robot.name} ({robot.n} joints), "
                f"got one trained on {self.robot_name} ({self.n} joints, another chain or limits)"
            )

    def propose(self, T, q_current=None) -> np.ndarray:
        """Return the network's configuration for T_base_tool (4, 4) or (..., 4, 4).

        `q_current` (n,) or (..., n) [rad, m]: where the arm is now (default the middle of
        the limits). One forward pass, compiled; no check that the proposal meets T —
        refine it with ``robot.ik(T, q_current, warm_start=model)``.
        Returns: (n,) or (..., n).
        """
        k = _k()
        if not (isinstance(T, np.ndarray) and T.shape == (4, 4) and T.dtype == np.float64):
            T = check_pose(T, name="T")
        if q_current is None:
            q_current = self.norm[4 : 4 + self.n]
        qc = np.asarray(q_current, dtype=np.float64)
        if qc.ndim == 0 or qc.shape[-1] != self.n or not np.isfinite(qc).all():
            raise InputError(
                f"q_current: expected finite values of shape ({self.n},) or (..., {self.n}), got shape {qc.shape}"
            )
        if T.ndim == 2 and qc.ndim == 1:
            return k.propose(self._packed, self.dims, self.norm, T, qc)[0]
        lead = check_broadcast(
            T.shape[:-2],
            qc.shape[:-1],
            message=f"q_current: shape {qc.shape} does not match targets of shape {T.shape}",
        )
        Tf = np.ascontiguousarray(np.broadcast_to(T, lead + (4, 4)).reshape(-1, 4, 4))
        Qf = np.ascontiguousarray(np.broadcast_to(qc, lead + (self.n,)).reshape(-1, self.n))
        kernel = k.propose_batch if len(Tf) >= 4096 else k.propose_batch_serial
        return kernel(self._packed, self.dims, self.norm, Tf, Qf).reshape(lead + (self.n,))

    def propose_one(self, T: np.ndarray, q_current: np.ndarray):
        """Return the proposal (n,) for a checked pose T (4, 4) and q (n,) float64, or None.

        The fast path of `robot.ik(…, warm_start=model)`, whose front end has checked T:
        no shape checks here; None when q_current holds a NaN or inf.
        """
        q, ok = _k().propose(self._packed, self.dims, self.norm, T, q_current)
        return q if ok else None

    def save(self, path) -> Path:
        """Write the model to a .npz file (atomically); return its path."""
        p = Path(path)
        arrays = {
            "format": np.array(FORMAT),
            "robot_name": np.array(self.robot_name),
            "F": self.F,
            "joint_types": np.array(self.joint_types),
            "qlim": self.qlim,
            "params": self.params,
            "dims": self.dims,
            "norm": self.norm,
            "info": np.array(json.dumps(self.info)),
        }
        atomic_savez(p, arrays)
        return p


def check_npz_path(path, *, name: str = "path") -> Path:
    """Return `path` as a Path after checking it names a .npz file in an existing folder."""
    p = Path(path)
    if p.suffix.lower() != ".npz":
        # np.load reads these files by content, but a .txt or .csv name misleads people.
        raise InputError(f"{name}: expected a file name ending in .npz, got {str(p)!r}")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{name}: {p}: expected an existing folder, got {folder}")
    return p


def atomic_savez(path: Path, arrays: dict) -> None:
    """Write `arrays` to `path` (.npz) through a temporary file in the same folder."""
    check_npz_path(path)
    from dharm.io.atomic import atomic_path

    with atomic_path(path, error=InputError) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)


def load(path) -> LearnedIK:
    """Return the LearnedIK saved at `path` by `LearnedIK.save` (or `dharm learn`)."""
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise InputError(
            f"{p}: expected a learned IK model file (.npz), got no such file"
        ) from None
    except (OSError, ValueError) as exc:
        raise InputError(f"{p}: expected a learned IK model file (.npz), got {exc}") from None
    if str(data.get("format", "")) != FORMAT:
        raise InputError(
            f"{p}: expected a learned IK model (format {FORMAT!r}), got keys {sorted(data)}"
        )
    try:
        return LearnedIK(
            robot_name=str(data["robot_name"]),
            F=data["F"],
            joint_types=tuple(str(t) for t in data["joint_types"]),
            qlim=data["qlim"],
            params=data["params"],
            dims=data["dims"],
            norm=data["norm"],
            info=json.loads(str(data["info"])),
        )
    except KeyError as exc:
        raise InputError(f"{p}: expected a learned IK model, the key {exc} is missing") from None
    except InputError as exc:
        raise InputError(f"{p}: {exc}") from None
