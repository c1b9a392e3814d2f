"""Pose helpers at the API edge: checks and xyz/rpy/quaternion/rotation-vector conversions.

A pose is a plain float64 (4, 4) array (or a stack (..., 4, 4)). Rotations use
scipy.spatial.transform.Rotation, imported lazily so that ``import dharm`` stays fast.
rpy is roll-pitch-yaw about the fixed X, Y, Z axes (R = Rz(yaw) Ry(pitch) Rx(roll)), as in URDF.
Quaternions are scalar-last (x, y, z, w), as in scipy and ROS.
"""

from __future__ import annotations

import numbers

import numpy as np

from dharm.checks import shown
from dharm.errors import InputError, PoseError, ShapeError

#: Tolerance on orthonormality and the last row when checking a pose.
POSE_TOLERANCE = 1e-6
#: cos(pitch) at most this: `as_xyz_rpy` takes the pose for gimbal lock (roll 0) [-].
GIMBAL_LOCK = 1e-12


def _rotation():
    from scipy.spatial.transform import Rotation

    return Rotation


def check_array(x, *, name: str, shape_tail: tuple = (), finite: bool = True) -> np.ndarray:
    """Return `x` as a float64 array whose trailing dimensions are `shape_tail`.

    Raises ShapeError naming `name` when the shape is wrong and InputError when an
    entry is NaN or infinite (with its index).
    """
    a = as_real_array(x, name=name)
    k = len(shape_tail)
    if a.ndim < k or (k and a.shape[-k:] != tuple(shape_tail)):
        want = "(..., " + ", ".join(map(str, shape_tail)) + ")" if k else "any shape"
        raise ShapeError(f"{name}: expected shape {want}, got shape {a.shape}")
    if finite:
        check_finite(a, name=name)
    return a


def check_broadcast(*shapes: tuple, message: str) -> tuple:
    """Return `shapes` broadcast to one (numpy's rule), or raise ShapeError(message)."""
    try:
        return np.broadcast_shapes(*shapes)
    except ValueError:
        raise ShapeError(message) from None


def as_real_array(x, *, name: str) -> np.ndarray:
    """Return `x` as a float64 array, or raise InputError for what is not plain real numbers.

    Refused: text, dates, ragged nests, complex values, integers beyond the
    float range (``10**400``) and masked arrays (a mask has no meaning in kinematics:
    fill it first). numpy subclasses such as ``np.matrix`` become plain arrays. An entry
    that is not a real number (None, text, a nested list, a complex value) is refused by
    its index, ``q[5]: expected a number, got 'a'`` (numpy would make None a NaN nobody
    typed, and name no entry for the rest).
    """
    if type(x) is np.ndarray and x.dtype == np.float64:
        return x
    if isinstance(x, np.ma.MaskedArray):
        masked = int(np.ma.count_masked(x))
        raise InputError(
            f"{name}: expected a plain array, got a masked array ({masked} of {x.size} entries "
            f"masked); pass {name}.filled(value) or np.asarray({name}) to say what the masked "
            "entries are"
        )
    try:
        raw = np.asarray(x)
    except ValueError:  # a ragged nest: numpy's message names no entry
        _refuse_entries(_as_objects(x, name), name)
        raise InputError(f"{name}: expected numbers, got {type(x).__name__}") from None
    except (TypeError, OverflowError) as exc:
        raise InputError(f"{name}: expected numbers, got {type(x).__name__} ({exc})") from None
    if np.iscomplexobj(raw):
        nonreal = np.argwhere(np.imag(raw) != 0)
        idx = tuple(int(i) for i in nonreal[0]) if len(nonreal) else (0,) * raw.ndim
        if raw.size == 0:
            raise InputError(f"{name}: expected real numbers, got complex values")
        raise InputError(
            f"{_entry(name, idx)}: expected a real number, got a complex value {raw[idx]!s}"
        )
    if raw.dtype.kind in "mM":
        raise InputError(f"{name}: expected numbers, got dates or durations ({raw.dtype})")
    if raw.dtype.kind in "USV":  # text: name the first entry as the user wrote it
        _refuse_entries(raw if isinstance(x, np.ndarray) else _as_objects(x, name), name)
    if raw.dtype == object and raw.ndim:  # a lone None is a shape error, said by the caller
        _refuse_entries(raw, name)
    try:
        return np.array(raw, dtype=np.float64, subok=False)
    except OverflowError:
        raise InputError(
            f"{name}: expected numbers within the float range (about 1.8e308), got an integer "
            "beyond it"
        ) from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected numbers, got {type(x).__name__} ({exc})") from None


def _as_objects(x, name: str) -> np.ndarray:
    # The entries as the user wrote them: numpy turns [0, "a"] into text throughout.
    try:
        return np.asarray(x, dtype=object)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected numbers, got {type(x).__name__} ({exc})") from None


def _is_real(v) -> bool:
    # True and False pass as 1 and 0, as numpy reads them in a list or a bool array.
    return isinstance(v, (numbers.Real, np.bool_))


def _refuse_entries(raw: np.ndarray, name: str) -> None:
    """Raise InputError naming the first entry of `raw` that is not a real number."""
    if raw.dtype.kind not in "OUSV":
        return
    bad = ~np.asarray(np.frompyfunc(_is_real, 1, 1)(raw), dtype=bool)
    if not bad.any():
        return
    if raw.ndim and all(isinstance(v, (list, tuple, np.ndarray)) for v in raw.flat):
        lengths = sorted({len(v) for v in raw.flat})
        raise InputError(
            f"{name}: expected rows of one length, got rows of {', '.join(map(str, lengths))} "
            "entries"
        )
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    value = raw[idx]
    value = value.item() if isinstance(value, np.generic) else value
    raise InputError(f"{_entry(name, idx)}: expected a number, got {shown(value)}")


def _entry(name: str, idx: tuple) -> str:
    return f"{name}[{', '.join(map(str, idx))}]" if idx else name


def check_finite(a: np.ndarray, *, name: str) -> None:
    """Raise InputError naming the first NaN or infinite entry of `a`."""
    if not np.isfinite(a).all():
        idx = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise InputError(f"{_entry(name, idx)} is {a[idx]}: expected a finite number")


def check_pose(T, *, name: str = "T", tol: float = POSE_TOLERANCE) -> np.ndarray:
    """Return `T` as a float64 (..., 4, 4) array after checking it is homogeneous.

    Checks the last row is [0, 0, 0, 1], the rotation block is orthonormal to `tol`
    and has determinant +1. Raises PoseError naming the first bad pose.
    """
    a = check_array(T, name=name, shape_tail=(4, 4))
    flat = a.reshape(-1, 4, 4)
    bottom = np.abs(flat[:, 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=1)
    R = flat[:, :3, :3]
    ortho = np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R)
    for test, what in (
        (bottom > tol, "last row must be [0, 0, 0, 1]"),
        (ortho > tol, f"rotation block must be orthonormal (R Rᵀ = I to {tol:g})"),
        (det < 0, "rotation block must have determinant +1, not -1 (a reflection)"),
    ):
        if test.any():
            i = int(np.argmax(test))
            where = (
                name
                if a.ndim == 2
                else f"{name}[{', '.join(map(str, np.unravel_index(i, a.shape[:-2])))}]"
            )
            raise PoseError(f"{where} is not a homogeneous transform: {what}")
    return a


def pose(
    xyz=(0.0, 0.0, 0.0),
    *,
    rpy=None,
    quat=None,
    rotvec=None,
    R=None,
    degrees: bool = False,
) -> np.ndarray:
    """Return the (4, 4) pose with translation `xyz` [m] and one rotation description.

    Give at most one of `rpy` (roll, pitch, yaw about fixed X, Y, Z [rad, or deg with
    degrees=True]), `quat` (x, y, z, w), `rotvec` (axis·angle [rad or deg]) or `R` (3x3).
    Stacks work: xyz (..., 3) with rpy (..., 3) gives (..., 4, 4).
    """
    given = [
        k for k, v in (("rpy", rpy), ("quat", quat), ("rotvec", rotvec), ("R", R)) if v is not None
    ]
    if len(given) > 1:
        raise InputError(f"pose: give one rotation description, got {', '.join(given)}")
    p = check_array(xyz, name="xyz", shape_tail=(3,))
    Rot = _rotation()
    if rpy is not None:
        r = check_array(rpy, name="rpy", shape_tail=(3,))
        Rm = (
            Rot.from_euler("xyz", r.reshape(-1, 3), degrees=degrees)
            .as_matrix()
            .reshape(r.shape[:-1] + (3, 3))
        )
    elif quat is not None:
        qv = check_array(quat, name="quat", shape_tail=(4,))
        norm = np.linalg.norm(qv, axis=-1)
        if np.any(norm < 1e-12):
            raise InputError("quat: expected a non-zero quaternion (x, y, z, w), got norm 0")
        Rm = Rot.from_quat(qv.reshape(-1, 4)).as_matrix().reshape(qv.shape[:-1] + (3, 3))
    elif rotvec is not None:
        v = check_array(rotvec, name="rotvec", shape_tail=(3,))
        Rm = (
            Rot.from_rotvec(v.reshape(-1, 3), degrees=degrees)
            .as_matrix()
            .reshape(v.shape[:-1] + (3, 3))
        )
    elif R is not None:
        Rm = check_pose(_embed_rotation(check_array(R, name="R", shape_tail=(3, 3))), name="R")[
            ..., :3, :3
        ]
    else:
        Rm = np.eye(3)
    lead = check_broadcast(
        p.shape[:-1],
        Rm.shape[:-2],
        message=f"pose: xyz {p.shape} and the rotation {Rm.shape[:-2] + (3,)} stacks do not broadcast",
    )
    T = np.zeros(lead + (4, 4))
    T[..., :3, :3] = Rm
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def _embed_rotation(R: np.ndarray) -> np.ndarray:
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., 3, 3] = 1.0
    return T


def as_xyz_rpy(
    T, *, degrees: bool = False, gimbal_lock: float = GIMBAL_LOCK
) -> tuple[np.ndarray, np.ndarray]:
    """Return (xyz [m], rpy [rad or deg]) of a pose or stack of poses (..., 4, 4).

    Yaw and pitch come from the first column of R and roll from what is left of R after
    removing them, so ``pose(xyz, rpy=rpy)`` rebuilds R to rounding everywhere. At pitch
    ±90° (gimbal lock) roll and yaw turn about one axis and only their difference (or
    sum) is defined: where cos(pitch) ≤ `gimbal_lock` [-], roll is 0 and yaw takes the
    whole turn (without this the split follows rounding noise: roll 144.9°, yaw 154.9°
    for one turn of 10°). The rebuilt R is then off by at most about `gimbal_lock`.
    """
    a = check_pose(T)
    R = a[..., :3, :3]
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    cos_pitch = np.hypot(R[..., 0, 0], R[..., 1, 0])
    pitch = np.arctan2(-R[..., 2, 0], cos_pitch)
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    # Rx(roll) = Ry(pitch)ᵀ Rz(yaw)ᵀ R: read roll from its second column.
    r11 = -sy * R[..., 0, 1] + cy * R[..., 1, 1]
    r21 = sp * (cy * R[..., 0, 1] + sy * R[..., 1, 1]) + cp * R[..., 2, 1]
    roll = np.arctan2(r21, r11)
    # At the lock R's second column is Rz(yaw - roll·sin(pitch)) [0, 1, 0]: with roll 0,
    # yaw is read from it.
    locked = cos_pitch <= gimbal_lock
    roll = np.where(locked, 0.0, roll)
    yaw = np.where(locked, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), yaw)
    rpy = np.stack([roll, pitch, yaw], axis=-1)
    return a[..., :3, 3].copy(), np.degrees(rpy) if degrees else rpy


def as_quat(T) -> np.ndarray:
    """Return the rotation of a pose (..., 4, 4) as a unit quaternion (..., 4), (x, y, z, w)."""
    a = check_pose(T)
    return (
        _rotation()
        .from_matrix(a.reshape(-1, 4, 4)[:, :3, :3])
        .as_quat()
        .reshape(a.shape[:-2] + (4,))
    )


def inverse(T) -> np.ndarray:
    """Return the inverse of a homogeneous transform (or stack), using Rᵀ, not a general inverse."""
    a = check_pose(T)
    out = np.zeros_like(a)
    Rt = np.swapaxes(a[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ a[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def pose_error(T_a, T_b) -> tuple[np.ndarray, np.ndarray]:
    """Return (position error [m], rotation error [rad]) between two poses or stacks.

    The rotation error is the angle of R_aᵀ R_b, computed stably from the skew part and trace.
    """
    a = check_pose(T_a, name="T_a")
    b = check_pose(T_b, name="T_b")
    check_broadcast(
        a.shape, b.shape, message=f"pose_error: T_a {a.shape} and T_b {b.shape} do not broadcast"
    )
    dp = np.linalg.norm(a[..., :3, 3] - b[..., :3, 3], axis=-1)
    Rd = np.swapaxes(a[..., :3, :3], -1, -2) @ b[..., :3, :3]
    skew = np.stack(
        [
            Rd[..., 2, 1] - Rd[..., 1, 2],
            Rd[..., 0, 2] - Rd[..., 2, 0],
            Rd[..., 1, 0] - Rd[..., 0, 1],
        ],
        -1,
    )
    trace = Rd[..., 0, 0] + Rd[..., 1, 1] + Rd[..., 2, 2]
    angle = np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (trace - 1.0))
    return dp, angle
