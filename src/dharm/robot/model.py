"""Robot: the immutable model (canonical chain + joint metadata) and its kinematics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm._views import view
from dharm.errors import InputError, ModelError, ShapeError
from dharm.kernels.packed import pack_chain
from dharm.robot import calls
from dharm.robot.build import DHTable, check_fields, dh_fields, frozen, reach, replaced_fields
from dharm.robot.joints import REVOLUTE, TYPE_CODES
from dharm.robot.links import link_transforms as _link_transforms
from dharm.se3 import as_real_array

__all__ = ["Robot"]

_ndarray = np.ndarray
_empty = np.empty
_F64 = np.dtype(np.float64)
_IK = [None]  # `dharm.ik.front.robot_ik`, bound by the first `Robot.ik`
_POSE = (4, 4)
_WORLD = "world"
_TOOL = "tool"


# The single-configuration kernels of `dharm.kernels.chain`, bound on first use (numba is
# imported then, not with dharm) to their compiled entries (`chain.direct`: no per-call
# typing, so the callers pass only float64 C-contiguous aligned arrays). Until then each
# name is a loader that binds its own kernel (so a first `fk` does not compile the two
# Jacobians too) and calls it, so that a call costs one global lookup, not an import check.
def _bound(name: str):
    from dharm.kernels import chain as k

    return k.direct(getattr(k, name))


def _fk1(chain, q, out):
    global _fk1
    _fk1 = _bound("fk")
    return _fk1(chain, q, out)


def _jacobian1(chain, q, out):
    global _jacobian1
    _jacobian1 = _bound("jacobian")
    return _jacobian1(chain, q, out)


def _jacobian_tool1(chain, q, out):
    global _jacobian_tool1
    _jacobian_tool1 = _bound("jacobian_tool")
    return _jacobian_tool1(chain, q, out)


@dataclass(frozen=True, eq=False)
class Robot:
    """An immutable serial arm on the canonical chain ``F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n``.

    Build one with `Robot.from_dh`, `Robot.from_urdf` or `dharm.load`. `q` is always the
    user's joint reading [rad for revolute, m for prismatic joints]; offsets and joint
    directions are part of the model.

    Besides its fields, a robot has `joint_codes` (n,) int64, read-only: each joint's kind
    as the kernels read it (0 revolute, 1 prismatic; `dharm.kernels.REVOLUTE`,
    `PRISMATIC`), and `chain` (n + 1, 4, 4), read-only: F and the kinds packed into one
    array (`dharm.kernels.packed`). A kernel takes ``(robot.F, robot.joint_codes, …)``
    or ``(robot.chain, …)``.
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

    def __post_init__(self):
        n = len(self.joint_names)
        if n == 0:
            raise ModelError("robot: expected at least one joint, got none")
        for attr, shape in (("qlim", (n, 2)), ("qd_max", (n,)), ("F", (n + 1, 4, 4))):
            value = getattr(self, attr)
            if np.shape(value) != shape:
                raise ModelError(f"{attr}: expected shape {shape}, got {np.shape(value)}")
        for attr in ("qlim", "qd_max", "F", "base", "tool", "directions"):
            object.__setattr__(self, attr, frozen(getattr(self, attr)))
        # -0.0 as a limit makes numpy's uniform() refuse a zero-width range: store +0.0.
        object.__setattr__(self, "qlim", frozen(self.qlim + 0.0))
        check_fields(self)
        codes = np.array([TYPE_CODES[t] for t in self.joint_types], dtype=np.int64)
        codes.flags.writeable = False
        # An attribute, not a field: derived from joint_types, so `replace` and copies
        # made from the fields rebuild it.
        object.__setattr__(self, "joint_codes", codes)
        chain = pack_chain(self.F, codes)
        object.__setattr__(self, "chain", chain)
        # The kernels' own copy, writeable: numba types a read-only array on a slow path
        # (about a third of a single call's cost); nothing writes it.
        object.__setattr__(self, "_chain", np.array(chain))
        object.__setattr__(self, "_q_shape", (n,))
        object.__setattr__(self, "_j_shape", (6, n))

    @property
    def _types(self) -> np.ndarray:
        # The former private name of `joint_codes`, for code not yet moved to it.
        return self.joint_codes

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
            cached = reach(self)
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
        return cls(
            **dh_fields(
                table,
                convention=convention,
                joint_types=joint_types,
                qlim=qlim,
                qd_max=qd_max,
                directions=directions,
                names=names,
                base=base,
                tool=tool,
                name=name,
                watched=watched,
                description=description,
                source=source,
            )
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
        return Robot(**replaced_fields(self, changes))

    def __repr__(self) -> str:
        kinds = "".join("R" if t == REVOLUTE else "P" for t in self.joint_types)
        origin = f"{self.dh.convention.value} DH" if self.dh is not None else "URDF chain"
        return f"Robot({self.name!r}, n={self.n}, {kinds}, {origin})"

    def _repr_png_(self) -> bytes | None:
        """A notebook shows the arm with its frames (drawn by `dharm.viz.views`)."""
        return view(self, "image/png")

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
        return calls.check_start(self, q, name)

    # The common call, one float64 C-contiguous aligned writeable ndarray q (n,) and no
    # `out`, goes straight to the compiled kernel (a few identity tests, one allocation,
    # one call with three arguments: control loops call it every cycle); the kernel
    # refuses a non-finite q. Everything else, and a q the kernel refused, takes
    # `calls.run`, which checks and names what is wrong.
    def fk(self, q, out=None) -> np.ndarray:
        """Return T_base_tool for q (n,) or (..., n) [rad, m].

        `out`, optional: a float64 C-contiguous array of the result's shape, written in
        place and returned; it saves allocating the result of a large batch.
        Returns: (4, 4) or (..., 4, 4).
        """
        if (
            out is None
            and type(q) is _ndarray
            and q.dtype is _F64
            and q.shape == self._q_shape
            and q.flags.carray
        ):
            T = _empty(_POSE)
            if _fk1(self._chain, q, T):
                return T
        return calls.run(self, q, calls.FK, out, _POSE)

    def joint_frames(self, q, out=None) -> np.ndarray:
        """Return each joint's frame in the base frame, z along its axis, after its motion.

        `out`, optional: a float64 C-contiguous array of the result's shape, written in
        place and returned. Returns: (n, 4, 4) or (..., n, 4, 4).
        """
        return calls.run(self, q, calls.FRAMES, out, (self.n, 4, 4))

    def jacobian(self, q, frame: str = _WORLD, out=None) -> np.ndarray:
        """Return the geometric Jacobian, rows [vx, vy, vz, wx, wy, wz], columns joints.

        `frame` is "world" (base axes) or "tool" (tool axes); the linear rows are the
        velocity of the tool origin [m/s per rad/s or m/s]. `out`, optional: a float64
        C-contiguous array of the result's shape, written in place and returned; it saves
        allocating the result of a large batch. Returns: (6, n) or (..., 6, n).
        """
        if (
            out is None
            and type(q) is _ndarray
            and q.dtype is _F64
            and q.shape == self._q_shape
            and q.flags.carray
        ):
            if frame is _WORLD:
                J = _empty(self._j_shape)
                if _jacobian1(self._chain, q, J):
                    return J
            elif frame is _TOOL:
                J = _empty(self._j_shape)
                if _jacobian_tool1(self._chain, q, J):
                    return J
        if not isinstance(frame, str) or frame not in ("world", "tool"):
            raise InputError(f"frame: expected 'world' or 'tool', got {frame!r}")
        what = calls.JACOBIAN_TOOL if frame == "tool" else calls.JACOBIAN
        return calls.run(self, q, what, out, self._j_shape)

    def link_transforms(self, q) -> np.ndarray:
        """Return each link's transform A_i (..., n, 4, 4), for checking a table by hand.

        ``base @ A_1 @ … @ A_n @ tool == fk(q)``. For a DH robot A_i is
        `dh_transform` of row i with the joint value added; for a URDF chain it is the
        joint's motion followed by the fixed transform to the next joint.
        """
        return _link_transforms(self, q)

    # fmt: off
    def ik(self, T, q0=None, *, tol_pos: float = 1e-6, tol_rot: float = 1e-6, mask=None,
           weights=None, joint_limits: bool = True, restarts: int = 50, seed: int = 0,
           max_iterations: int = 30, time_budget: float | None = None, method: str = "auto",
           warm_start=None):
        """Solve inverse kinematics for T_base_tool (4, 4) or a stack (..., 4, 4).

        Options: `dharm.ik.IKOptions`'s (tol_pos [m], tol_rot [rad], mask, weights, …, method
        "auto" | "analytic" | "numerical"); `robot.ik_solver(**options)` checks them once.
        `q0` (n,) or (..., n): default mid-limits. `warm_start`: a `dharm.learn.LearnedIK`.
        Returns: IKResult (arrays for a stack), success verified by FK and the limits.
        """
        if _IK[0] is None:  # the facade's lazy import, once (one per call cost ~1 µs)
            from dharm.ik.front import robot_ik
            _IK[0] = robot_ik
        return _IK[0](self, T, q0, warm_start, tol_pos, tol_rot, mask, weights, joint_limits,
                      restarts, seed, max_iterations, time_budget, method)

    def ik_solver(self, **options):
        """Return a reusable `dharm.ik.IKSolver`: ``.solve(T, q0)`` is ``robot.ik(T, q0, **options)``."""
        from dharm.ik.front import IKOptions, IKSolver
        return IKSolver(self, IKOptions(**options))

    def ik_all(self, T, q_ref=None, *, joint_weights=None, method: str = "auto",
               seeds: int = 96, seed: int = 0, free_values=None, parameter: str = "q3"):
        """Return every distinct verified solution inside the limits, nearest q_ref first.

        Closed form where the arm has one (a 7R S-R-S arm sweeps `parameter` "q3" | "psi"
        over `free_values`), else a search from `seeds` starts; see `dharm.ik.multi.ik_all`.
        Returns: `dharm.ik.IKSolutions` (``.q`` (k, n), ``.solver``, ``.distinct``, …).
        """
        from dharm.ik.multi import ik_all
        return ik_all(self, T, q_ref, joint_weights=joint_weights, method=method, seeds=seeds,
                      seed=seed, free_values=free_values, parameter=parameter)
    # fmt: on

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
        from dharm.singularity.measures import parallel_index

        return parallel_index(self, q, joints)

    def within_limits(self, q, *, tol: float = 0.0) -> np.ndarray:
        """Return True where q (..., n) lies inside the joint limits (widened by tol)."""
        a = self.check_q(q)
        return ((a >= self.qlim[:, 0] - tol) & (a <= self.qlim[:, 1] + tol)).all(axis=-1)

    def random_q(self, size=None, *, seed=None) -> np.ndarray:
        """Return configurations drawn uniformly inside the joint limits, (n,) or (size, n)."""
        return calls.random_q(self, size, seed)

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
