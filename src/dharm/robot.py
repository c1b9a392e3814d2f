"""Robot: the immutable model (canonical chain + joint metadata) and its kinematics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from dharm.dh import Convention, compile_dh, dh_transform
from dharm.errors import InputError, ModelError, ShapeError
from dharm.se3 import as_real_array, check_finite, check_pose

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
_TYPE_CODES = {REVOLUTE: 0, PRISMATIC: 1}
_TYPE_ALIASES = {"r": REVOLUTE, "revolute": REVOLUTE, "p": PRISMATIC, "prismatic": PRISMATIC}

#: Default joint speed limits when a model gives none [rad/s, m/s].
DEFAULT_SPEED = {REVOLUTE: math.pi, PRISMATIC: 0.5}

_kernels: ModuleType | None = None


def _k() -> ModuleType:
    # numba is imported on the first kinematics call, not at ``import dharm``.
    global _kernels
    if _kernels is None:
        from dharm.kernels import chain

        _kernels = chain
    return _kernels


def _pick(batch, count: int):
    # The multi-threaded batch kernel for large stacks, its serial twin (same bits) below
    # `dharm.kernels.PARALLEL_FROM`.
    from dharm.kernels import PARALLEL_FROM

    return batch if count >= PARALLEL_FROM else getattr(_k(), batch.__name__ + "_serial")


@dataclass(frozen=True)
class DHTable:
    """The DH description a robot was built from, kept for display and saving.

    `rows` (n, 4) holds theta, d, a, alpha [rad, m, m, rad]; theta (revolute) or d
    (prismatic) is the joint's offset at q = 0.
    """

    convention: Convention
    rows: np.ndarray


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Robot:
    """An immutable serial arm on the canonical chain ``F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n``.

    Build one with `Robot.from_dh`, `Robot.from_urdf` or `dharm.load`. `q` is always the
    user's joint reading [rad for revolute, m for prismatic joints]; offsets and joint
    directions are part of the model.
    """

    name: str
    joint_names: tuple[str, ...]
    joint_types: tuple[str, ...]
    qlim: np.ndarray  # (n, 2) [rad or m]
    qd_max: np.ndarray  # (n,) [rad/s or m/s]
    F: np.ndarray  # (n + 1, 4, 4) fixed transforms of the canonical chain
    base: np.ndarray  # (4, 4) T_world_base folded into F_0
    tool: np.ndarray  # (4, 4) T_flange_tool folded into F_n
    directions: np.ndarray  # (n,) ±1: +1 when the joint turns as its encoder reads
    dh: DHTable | None = None
    watched_declared: tuple[tuple[str, ...], ...] | None = None
    description: str = ""
    source: str = ""
    _types: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        n = len(self.joint_names)
        if n == 0:
            raise ModelError("robot: expected at least one joint, got none")
        for attr, shape in (("qlim", (n, 2)), ("qd_max", (n,)), ("F", (n + 1, 4, 4))):
            value = getattr(self, attr)
            if np.shape(value) != shape:
                raise ModelError(f"{attr}: expected shape {shape}, got {np.shape(value)}")
        for attr in ("qlim", "qd_max", "F", "base", "tool", "directions"):
            object.__setattr__(self, attr, _frozen(getattr(self, attr)))
        # -0.0 as a limit makes numpy's uniform() refuse a zero-width range: store +0.0.
        object.__setattr__(self, "qlim", _frozen(self.qlim + 0.0))
        if len(set(self.joint_names)) != n:
            raise ModelError(f"joint names: expected distinct names, got {list(self.joint_names)}")
        bad = [t for t in self.joint_types if t not in _TYPE_CODES]
        if bad or len(self.joint_types) != n:
            raise ModelError(
                f"joint types: expected {n} of 'revolute'/'prismatic', got {list(self.joint_types)}"
            )
        if not np.isfinite(self.qlim).all() or (self.qlim[:, 0] > self.qlim[:, 1]).any():
            i = int(np.argmax(~np.isfinite(self.qlim).all(1) | (self.qlim[:, 0] > self.qlim[:, 1])))
            raise ModelError(
                f"joint {self.joint_names[i]} limits: expected finite [lower, upper] with lower ≤ upper, "
                f"got {self.qlim[i].tolist()}"
            )
        if not (np.isfinite(self.qd_max).all() and (self.qd_max > 0).all()):
            i = int(np.argmax(~(np.isfinite(self.qd_max) & (self.qd_max > 0))))
            raise ModelError(
                f"joint {self.joint_names[i]} speed: expected a positive number, got {self.qd_max[i]}"
            )
        for group in self.watched_declared or ():
            unknown = [j for j in group if j not in self.joint_names]
            if unknown or len(group) < 2:
                raise ModelError(
                    f"singularity pairs: expected groups of ≥ 2 joint names from {list(self.joint_names)}, got {list(group)}"
                )
        check_pose(self.F, name="robot chain transforms")
        types = np.array([_TYPE_CODES[t] for t in self.joint_types], dtype=np.int64)
        types.flags.writeable = False
        object.__setattr__(self, "_types", types)

    @property
    def watched(self) -> tuple[tuple[str, ...], ...]:
        """The joint-name groups the parallel index watches by default.

        The declared ones (a robot file's `singularity.pairs`, or `watched=` at
        construction) when there are any, otherwise the pairs found from the arm's
        geometry (`dharm.singularity.watched`): axes not parallel by construction whose
        alignment loses rank or spends the redundancy. Empty when no pair can cost
        anything: the state then rests on σ_min alone (see `watched_axes`).
        """
        if self.watched_declared is not None:
            return self.watched_declared
        cached = self.__dict__.get("_watched")
        if cached is None:
            # The one lazy import besides the facade methods: the analysis needs the
            # kernels, which a model that is only loaded or saved never compiles.
            from dharm.singularity.watched import find_watched

            cached = tuple(p.joints for p in find_watched(self))
            object.__setattr__(self, "_watched", cached)
        return cached

    @property
    def reach(self) -> float:
        """An upper bound [m] on the tool's distance from the first joint's origin."""
        cached = self.__dict__.get("_reach")
        if cached is None:
            lengths = float(np.linalg.norm(self.F[1:, :3, 3], axis=1).sum())
            prismatic = np.array([t == PRISMATIC for t in self.joint_types])
            cached = lengths + float(np.abs(self.qlim[prismatic]).max(axis=1, initial=0.0).sum())
            object.__setattr__(self, "_reach", cached)
        return cached

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_dh(
        cls,
        table,
        *,
        convention="standard",
        joint_types=None,
        qlim=None,
        qd_max=None,
        directions=None,
        names=None,
        base=None,
        tool=None,
        name=None,
        watched=None,
        description: str = "",
        source: str = "",
    ) -> Robot:
        """Return a robot from a DH table of rows ``theta d a alpha`` [rad, m, m, rad].

        `convention` is "standard" or "modified" (row i then holds θ_i, d_i, a_{i-1},
        α_{i-1}). `joint_types`: a list of "revolute"/"prismatic" or a string such as
        "RRPRRR" (default all revolute). `qlim` (n, 2) [rad or m] (default ±π, prismatic
        [0, 1] m), `qd_max` (n,) [rad/s or m/s], `directions` (n,) ±1, `names` (default
        J1…Jn), `base` and `tool` (4, 4), `watched`: joint-name pairs for the parallel index (default None: found
        from the geometry, see `Robot.watched`; ``()`` watches nothing).
        """
        conv = Convention.parse(convention)
        rows = _check_table(table)
        n = rows.shape[0]
        types = _parse_types(joint_types, n)
        if qlim is None:
            qlim = [[-math.pi, math.pi] if t == REVOLUTE else [0.0, 1.0] for t in types]
        qlim = _check_model_array(qlim, (n, 2), "qlim")
        qd_max = (
            np.array([DEFAULT_SPEED[t] for t in types])
            if qd_max is None
            else _check_model_array(qd_max, (n,), "qd_max")
        )
        dirs = (
            np.ones(n) if directions is None else _check_model_array(directions, (n,), "directions")
        )
        if not np.isin(dirs, (-1.0, 1.0)).all():
            raise ModelError(f"directions: expected +1 or -1 per joint, got {dirs.tolist()}")
        base = _check_model_pose(base, "base")
        tool = _check_model_pose(tool, "tool")
        names = _names(names, n)
        watched = None if watched is None else _groups(watched)
        if len(names) != n:
            raise ModelError(f"names: expected {n} joint names, got {len(names)}")
        _check_sizes(rows, qlim, types, base, tool)
        F = compile_dh(rows, conv, [_TYPE_CODES[t] for t in types], dirs, base, tool)
        return cls(
            name=name or f"dh{n}",
            joint_names=names,
            joint_types=types,
            qlim=qlim,
            qd_max=qd_max,
            F=F,
            base=base,
            tool=tool,
            directions=dirs,
            dh=DHTable(conv, _frozen(rows)),
            watched_declared=watched,
            description=description,
            source=source,
        )

    @classmethod
    def from_urdf(cls, path, *, base_link=None, tip_link=None, default_limits=None) -> Robot:
        """Return the serial chain of a URDF file from `base_link` to `tip_link`.

        A revolute or prismatic joint without lower/upper limits is an error unless
        `default_limits` (lo, hi) [rad or m] is given (see `dharm.io.urdf.load_urdf`).
        """
        from dharm.io.urdf import load_urdf

        return load_urdf(
            path, base_link=base_link, tip_link=tip_link, default_limits=default_limits
        )

    # ----------------------------------------------------------------- properties
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    def joint_index(self, joint) -> int:
        """Return the 0-based index of a joint given by name ("J4")."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise InputError(
                f"joint: expected one of {list(self.joint_names)}, got {joint!r}"
            ) from None

    def replace(self, **changes) -> Robot:
        """Return a copy with metadata changed (name, qlim, qd_max, watched, description)."""
        allowed = {"name", "qlim", "qd_max", "watched", "description", "source", "joint_names"}
        if set(changes) - allowed:
            raise InputError(
                f"replace: can change {sorted(allowed)}, got {sorted(set(changes) - allowed)}"
            )
        fields = {f: getattr(self, f) for f in self.__dataclass_fields__ if not f.startswith("_")}
        if "watched" in changes:
            w = changes.pop("watched")
            changes["watched_declared"] = None if w is None else _groups(w)
        fields.update(changes)
        return Robot(**fields)

    def __repr__(self) -> str:
        kinds = "".join("R" if t == REVOLUTE else "P" for t in self.joint_types)
        origin = f"{self.dh.convention.value} DH" if self.dh is not None else "URDF chain"
        return f"Robot({self.name!r}, n={self.n}, {kinds}, {origin})"

    def _repr_png_(self) -> bytes:
        """A notebook shows the arm with its frames (`dharm.viz.notebook.robot_png`)."""
        from dharm.viz.notebook import robot_png

        return robot_png(self)

    # ----------------------------------------------------------------- kinematics
    def check_q(self, q, *, name: str = "q") -> np.ndarray:
        """Return q as float64 (..., n) [rad or m] or raise ShapeError/InputError."""
        a = q if type(q) is np.ndarray and q.dtype == np.float64 else as_real_array(q, name=name)
        if a.ndim == 0 or a.shape[-1] != self.n:
            raise ShapeError(
                f"{name}: expected shape ({self.n},) or (..., {self.n}) for {self.name}'s {self.n} joints, got shape {a.shape}"
            )
        return a

    def check_start(self, q, *, name: str = "q0") -> np.ndarray:
        """Return one configuration q (n,) as a float64 copy: right shape, finite, inside the limits.

        Raises ShapeError or InputError naming the joint that is outside its limits.
        """
        a = self.check_q(q, name=name)
        if a.shape != (self.n,):
            raise ShapeError(
                f"{name}: expected one configuration ({self.n},) for {self.name}, got shape {a.shape}"
            )
        check_finite(a, name=name)
        outside = np.flatnonzero((a < self.qlim[:, 0]) | (a > self.qlim[:, 1]))
        if outside.size:
            i = int(outside[0])
            raise InputError(
                f"{name}: joint {self.joint_names[i]} = {a[i]:.6g} is outside its limits "
                f"[{self.qlim[i, 0]:.6g}, {self.qlim[i, 1]:.6g}]"
            )
        return a.copy()

    def _batch(self, q, single, batch, extra=(), out=None, tail=()):
        # Shared dispatch: one configuration through the single kernel (which also
        # reports non-finite input), a stack through the parallel block kernel. Without
        # `out`, `batch` allocates its result; with `out` (to be checked against the
        # result's shape, q's leading dimensions + `tail`), `batch` is the kernel that
        # writes into it.
        a = self.check_q(q)
        if out is None:
            if a.ndim == 1:
                res, ok = single(self.F, self._types, a, *extra)
                if not ok:
                    check_finite(a, name="q")
                return res
            check_finite(a, name="q")
            flat = np.ascontiguousarray(a.reshape(-1, self.n))
            res = _pick(batch, len(flat))(self.F, self._types, flat, *extra)
            return res.reshape(a.shape[:-1] + res.shape[1:])
        shape = a.shape[:-1] + tail
        if not isinstance(out, np.ndarray):
            raise InputError(
                f"out: expected a numpy array of shape {shape}, got {type(out).__name__}"
            )
        if out.shape != shape:
            raise ShapeError(
                f"out: expected shape {shape} for q of shape {a.shape}, got shape {out.shape}"
            )
        if out.dtype != np.float64:
            raise InputError(f"out: expected dtype float64, got {out.dtype}")
        if not out.flags.c_contiguous:
            raise InputError(
                "out: expected a C-contiguous array (e.g. from np.empty), got a strided view"
            )
        if not out.flags.writeable:
            raise InputError("out: expected a writeable array, got a read-only one")
        if np.may_share_memory(out, a):
            raise InputError("out: expected an array that does not share memory with q")
        check_finite(a, name="q")
        if a.ndim == 1:
            out[...] = single(self.F, self._types, a, *extra)[0]
        else:
            flat = np.ascontiguousarray(a.reshape(-1, self.n))
            _pick(batch, len(flat))(self.F, self._types, flat, *extra, out.reshape((-1,) + tail))
        return out

    def fk(self, q, out=None) -> np.ndarray:
        """Return T_base_tool for q (n,) or (..., n) [rad, m].

        `out`, optional: a float64 C-contiguous array of the result's shape, written in
        place and returned; it saves allocating the result of a large batch.
        Returns: (4, 4) or (..., 4, 4).
        """
        k = _k()
        if out is None:
            return self._batch(q, k.fk, k.fk_batch)
        return self._batch(q, k.fk, k.fk_batch_into, (), out, (4, 4))

    def joint_frames(self, q, out=None) -> np.ndarray:
        """Return each joint's frame in the base frame, z along its axis, after its motion.

        `out`, optional: a float64 C-contiguous array of the result's shape, written in
        place and returned. Returns: (n, 4, 4) or (..., n, 4, 4).
        """
        k = _k()
        if out is None:
            return self._batch(q, k.joint_frames, k.joint_frames_batch)
        return self._batch(q, k.joint_frames, k.joint_frames_batch_into, (), out, (self.n, 4, 4))

    def jacobian(self, q, frame: str = "world", out=None) -> np.ndarray:
        """Return the geometric Jacobian, rows [vx, vy, vz, wx, wy, wz], columns joints.

        `frame` is "world" (base axes) or "tool" (tool axes); the linear rows are the
        velocity of the tool origin [m/s per rad/s or m/s]. `out`, optional: a float64
        C-contiguous array of the result's shape, written in place and returned; it saves
        allocating the result of a large batch. Returns: (6, n) or (..., 6, n).
        """
        if not isinstance(frame, str) or frame not in ("world", "tool"):
            raise InputError(f"frame: expected 'world' or 'tool', got {frame!r}")
        k = _k()
        if out is None:
            return self._batch(q, k.jacobian, k.jacobian_batch, (frame == "tool",))
        return self._batch(
            q, k.jacobian, k.jacobian_batch_into, (frame == "tool",), out, (6, self.n)
        )

    def link_transforms(self, q) -> np.ndarray:
        """Return each link's transform A_i (..., n, 4, 4), for checking a table by hand.

        ``base @ A_1 @ … @ A_n @ tool == fk(q)``. For a DH robot A_i is
        `dh_transform` of row i with the joint value added; for a URDF chain it is the
        joint's motion followed by the fixed transform to the next joint.
        """
        a = self.check_q(q)
        check_finite(a, name="q")
        if self.dh is not None:
            rows = self.dh.rows
            value = a * self.directions
            theta = rows[:, 0] + np.where(self._types == 0, value, 0.0)
            d = rows[:, 1] + np.where(self._types == 1, value, 0.0)
            return dh_transform(theta, d, rows[:, 2], rows[:, 3], convention=self.dh.convention)
        from dharm.dh import _rz, _translation
        from dharm.se3 import inverse

        zero = np.zeros_like(a)
        motion = np.where((self._types == 0)[:, None, None], _rz(a), _translation(zero, zero, a))
        links = motion @ self.F[1:]
        # Fold the chain's ends so that base · ∏A · tool is fk exactly.
        links[..., 0, :, :] = inverse(self.base) @ self.F[0] @ links[..., 0, :, :]
        links[..., -1, :, :] = links[..., -1, :, :] @ inverse(self.tool)
        return links

    def ik(self, T, q0=None, *, warm_start=None, **options):
        """Solve inverse kinematics for T_base_tool (4, 4) or a stack (..., 4, 4).

        Levenberg–Marquardt with damping that grows with the error, random restarts
        inside the limits. Options: tol_pos [m] = 1e-6, tol_rot [rad] = 1e-6, mask (6
        booleans [x y z rx ry rz], base axes), weights (6,), joint_limits=True,
        restarts=50, seed=0, max_iterations=30 (per descent), time_budget [s], method
        "auto" (the closed form, nearest q0, for 6-axis arms that have one and a full-pose
        target; numerical otherwise) | "numerical" | "analytic".
        `q0` (n,) or (..., n); default the middle of the limits. `warm_start`: a
        `dharm.learn.LearnedIK` trained on this arm; its proposal for (T, q0) is the first
        seed, refined by the same verified solver.
        Returns: IKResult (arrays for a stack), success verified by FK and the limits.
        """
        from dharm.ik.numerical import IK_OPTIONS, solve_ik

        unknown = set(options) - IK_OPTIONS
        if unknown:
            raise InputError(
                f"ik: unknown options {sorted(unknown)}; expected some of {sorted(IK_OPTIONS)}"
            )
        return solve_ik(self, T, q0, warm_start=warm_start, **options)

    def ik_all(self, T, q_ref=None, **options) -> np.ndarray:
        """Return every distinct verified solution inside the limits, (k, n), nearest q_ref first.

        Closed form for 6R arms with a spherical wrist, UR-type arms and 7R S-R-S arms
        (a sweep of the free joint J3, or `free_values`); multi-start search otherwise.
        Options: joint_weights (n,), method "auto" | "analytic" | "numerical", seeds, seed.
        """
        from dharm.ik.multi import ik_all

        return ik_all(self, T, q_ref, **options)

    def ik_path(self, T_seq, q0, **options):
        """Solve a pose sequence (N, 4, 4) from q0, each sample warm-started from the last.

        Returns a PathIKResult with per-sample success, errors and branch jumps.
        """
        from dharm.ik.path import ik_path

        return ik_path(self, T_seq, q0, **options)

    def parallel_index(self, q, joints=None):
        """Return P [-], the largest |cos| between two watched joint axes, (...) for q (..., n).

        `joints`: None (the model's watched pairs), ["J4", "J6"], or [["J1", "J3"], …].
        """
        from dharm.singularity.figures import parallel_index

        return parallel_index(self, q, joints)

    def within_limits(self, q, *, tol: float = 0.0) -> np.ndarray:
        """Return True where q (..., n) lies inside the joint limits (widened by tol)."""
        a = self.check_q(q)
        return ((a >= self.qlim[:, 0] - tol) & (a <= self.qlim[:, 1] + tol)).all(axis=-1)

    def random_q(self, size=None, *, seed=None) -> np.ndarray:
        """Return configurations drawn uniformly inside the joint limits, (n,) or (size, n)."""
        from dharm.checks import check_seed

        rng = np.random.default_rng(check_seed(seed))
        if size is not None:
            dims = np.atleast_1d(size)
            if dims.dtype.kind not in "iu" or (dims < 0).any():
                raise InputError(f"size: expected a non-negative integer or shape, got {size!r}")
        shape = (self.n,) if size is None else (*np.atleast_1d(size), self.n)
        return rng.uniform(self.qlim[:, 0], self.qlim[:, 1], size=shape)

    def to_dh(self, convention: str = "standard") -> Robot:
        """Return the same arm described by a DH table (`robot.dh`); see `dharm.todh`.

        Raises ModelError naming the joint pair whose axes prevent it.
        """
        from dharm.todh import to_dh

        return to_dh(self, convention)

    def check(self):
        """Return findings about suspicious but legal parts of the model (see dharm.diagnostics)."""
        from dharm.diagnostics import check_robot

        return check_robot(self)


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
    from dharm.checks import MAX_LENGTH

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


def _groups(watched) -> tuple[tuple[str, ...], ...]:
    try:
        groups = tuple(tuple(str(j) for j in g) for g in watched if not isinstance(g, str))
        if len(groups) != len(tuple(watched)):
            raise TypeError
    except TypeError:
        raise ModelError(
            f"watched: expected joint-name groups such as [['J4', 'J6']], got {watched!r}"
        ) from None
    return groups


def _parse_types(joint_types, n) -> tuple[str, ...]:
    if joint_types is None:
        return (REVOLUTE,) * n
    if not isinstance(joint_types, str) and not hasattr(joint_types, "__iter__"):
        raise ModelError(
            f"joint types: expected a string such as 'RRPRRR' or a list, got {joint_types!r}"
        )
    items = (
        list(joint_types)
        if not isinstance(joint_types, str) or len(joint_types) == n
        else [joint_types]
    )
    out = []
    for i, t in enumerate(items):
        kind = _TYPE_ALIASES.get(str(t).lower())
        if kind is None:
            raise ModelError(f"joint {i + 1} type: expected 'revolute' or 'prismatic', got {t!r}")
        out.append(kind)
    if len(out) != n:
        raise ModelError(f"joint types: expected {n} entries, got {len(out)}")
    return tuple(out)
