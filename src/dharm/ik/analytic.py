"""Closed-form inverse kinematics: the family found from the arm's geometry, every solution.

Families (detected from the joint axes, never from the robot's name):

- ``"spherical_6r"``: six revolute joints, axes 4, 5, 6 meet in one point, axes 2 ∥ 3,
  axis 1 not ∥ axis 2 (Pieper; Puma560-like). Up to 8 solutions.
- ``"ur_6r"``: six revolute joints, axes 2 ∥ 3 ∥ 4, axes 5 and 6 meet, axis 1 not ∥ 2
  (Universal Robots-like). Up to 8 solutions.
- ``"srs_7r"``: seven revolute joints, axes 1, 2, 3 meet (shoulder), axes 5, 6, 7 meet
  (wrist). One free parameter — joint 3's angle or the arm angle ψ — and up to 8
  solutions per value.

The solvers work on the canonical chain, so joint offsets, joint directions, base and
tool transforms and URDF frames need no special case. Every returned solution lies inside
the joint limits (a candidate's 2π-shifted copies are added where a joint's range allows,
so a UR arm with ±360° limits returns more than 8) and is verified by FK.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.ik.families import _plan, _plans, detect_family  # noqa: F401  (re-exported)
from dharm.kernels import PARALLEL_IK_FROM
from dharm.se3 import check_pose

FAMILIES = ("spherical_6r", "ur_6r", "srs_7r")
#: A solution must reproduce the target to these [m], [rad].
TOL_POS = 1e-9
TOL_ROT = 1e-9
#: Two solutions closer than this in every joint [rad] are one.
DEDUP = 1e-9
#: Default number of free-parameter values for a 7R arm.
N_FREE = 72
_PARAMETERS = ("q3", "psi")

_kernel_module = None


def _kernels():
    # numba loads on the first solve, not at import.
    global _kernel_module
    if _kernel_module is None:
        from dharm.kernels import analytic

        _kernel_module = analytic
    return _kernel_module


@dataclass(frozen=True)
class AnalyticSolutions:
    """Every closed-form solution of one target.

    `q` (k, n) [rad]: the solutions, each inside the limits and verified by FK.
    `flags` (k,): 0 for a regular solution; otherwise a bit field (1: wrist singular,
    2: shoulder/first joint undetermined, 4: elbow undetermined) marking a solution that
    is one representative of a continuum (the coupled angles were split arbitrarily).
    """

    __repr__ = short_repr

    q: np.ndarray
    flags: np.ndarray
    family: str

    @property
    def singular(self) -> np.ndarray:
        """(k,) True where the solution is a representative of a singular continuum."""
        return self.flags != 0

    def __len__(self) -> int:
        return self.q.shape[0]


@dataclass(frozen=True)
class BatchSolutions:
    """Every closed-form solution of a stack of targets, packed.

    Target t (in the flattened order of the stack's leading `shape`) owns rows
    ``q[offsets[t]:offsets[t + 1]]``; `solutions(t)` returns them. `flags` as in
    `AnalyticSolutions`.
    """

    __repr__ = short_repr

    q: np.ndarray
    offsets: np.ndarray
    flags: np.ndarray
    shape: tuple
    family: str

    @property
    def counts(self) -> np.ndarray:
        """Number of solutions per target, shape `shape`."""
        return np.diff(self.offsets).reshape(self.shape)

    def solutions(self, t: int) -> np.ndarray:
        """Return target t's solutions (k, n) [rad] (t indexes the flattened stack)."""
        return self.q[self.offsets[t] : self.offsets[t + 1]]


# --------------------------------------------------------------------------- solving
def _check_family(robot, plan, family):
    if family is None:
        return
    if family not in FAMILIES:
        raise InputError(f"family: expected one of {list(FAMILIES)}, got {family!r}")
    if family != plan.family:
        found = "no closed-form family" if plan.family is None else f"the {plan.family!r} family"
        raise InputError(f"family: {robot.name} has {found}, not {family!r}")


def _free(robot, plan, free_values, parameter) -> tuple[int, np.ndarray]:
    k = _kernels()
    if plan.family != "srs_7r":
        if free_values is not None:
            raise InputError(
                f"free_values: {robot.name} ({plan.family}) has no free parameter, got {free_values!r}"
            )
        return (k.SPHERICAL_6R if plan.family == "spherical_6r" else k.UR_6R), _ONE
    if parameter not in _PARAMETERS:
        raise InputError(
            f"parameter: expected 'q3' (joint 3) or 'psi' (arm angle), got {parameter!r}"
        )
    code = k.SRS_7R_Q3 if parameter == "q3" else k.SRS_7R_PSI
    if free_values is None:
        if parameter == "q3":
            lo, hi = robot.qlim[2]
            return code, np.linspace(lo, hi, N_FREE)
        return code, np.linspace(-math.pi, math.pi, N_FREE, endpoint=False)
    try:
        free = np.atleast_1d(np.asarray(free_values, dtype=np.float64))
    except (TypeError, ValueError):
        free = None
    if free is None or free.ndim != 1 or free.size == 0 or not np.isfinite(free).all():
        raise InputError(
            f"free_values: expected finite angles [rad] (a number or a 1-D array), got {free_values!r}"
        )
    return code, _distinct(free)


def _distinct(free) -> np.ndarray:
    # Values equal modulo 2π give the same solutions: keep one of each, in input order.
    if free.size == 1:
        return np.ascontiguousarray(free)
    w = np.mod(free + math.pi, 2 * math.pi)
    order = np.argsort(w, kind="stable")
    gap = np.diff(w[order], append=w[order[0]] + 2 * math.pi)
    same_as_next = np.zeros(free.size, dtype=bool)
    same_as_next[order] = gap <= DEDUP
    return np.ascontiguousarray(free[~same_as_next])


_ONE = np.zeros(1)


def _q_ref(robot, plan, q_ref):
    if q_ref is None:
        return plan.q_ref
    q = robot.check_q(q_ref, name="q_ref")
    if q.ndim != 1 or not np.isfinite(q).all():
        raise InputError(f"q_ref: expected {robot.n} finite joint values, got {q_ref!r}")
    return np.ascontiguousarray(q)


def _target(T):
    if type(T) is np.ndarray and T.dtype == np.float64 and T.shape == (4, 4):
        return T if T.flags.c_contiguous else np.ascontiguousarray(T)
    return np.ascontiguousarray(check_pose(T, name="T"))


def _run(robot, T, family, free_values, q_ref, parameter):
    plan = _plan(robot)
    _check_family(robot, plan, family)
    if plan.family is None:
        return None, None
    code, free = _free(robot, plan, free_values, parameter)
    T = _target(T)
    if T.ndim != 2:
        raise InputError(
            f"T: expected one pose (4, 4), got shape {T.shape}; use solve_batch for a stack"
        )
    Q, flags, status = _kernels().solve(
        code, robot.F, robot.joint_codes, plan.geo, robot.qlim, T, free,
        _q_ref(robot, plan, q_ref), TOL_POS, TOL_ROT, DEDUP,
    )  # fmt: skip
    if status != 0:
        check_pose(T, name="T")
        raise InputError("T: expected a finite homogeneous transform")
    return plan, (Q, flags)


def solve_all(robot, T, *, family=None, free_values=None, q_ref=None, parameter="q3"):
    """Return every closed-form IK solution of T_base_tool (4, 4), or None without a family.

    Each row is inside the joint limits and reproduces T to 1e-9 m and 1e-9 rad; duplicates
    are removed. `family` (optional) asserts the expected family (InputError otherwise).
    For a 7R S-R-S arm `free_values` are the values of the free `parameter`: "q3" (joint 3
    [rad], default 72 values across its limits) or "psi" (the arm angle [rad], default 72
    values over a turn). `q_ref` (n,) [rad] sets the representative at a singularity
    (default 0).
    Returns: (k, n) array (k may be 0), or None when the arm has no closed-form family.
    """
    plan, out = _run(robot, T, family, free_values, q_ref, parameter)
    return None if plan is None else out[0]


def solve(robot, T, *, family=None, free_values=None, q_ref=None, parameter="q3"):
    """Return `AnalyticSolutions` (solutions and singularity flags) for T, or None.

    Same options as `solve_all`.
    """
    plan, out = _run(robot, T, family, free_values, q_ref, parameter)
    return None if plan is None else AnalyticSolutions(out[0], out[1], plan.family)


def solve_srs(robot, T, free_values=None, *, parameter="q3", q_ref=None) -> np.ndarray:
    """Return every solution of a 7R S-R-S arm for T over the free parameter's values.

    `free_values`: one value or a 1-D array [rad] of joint 3 (parameter "q3", default 72
    values across its limits) or of the arm angle ψ (parameter "psi", default 72 values
    over a turn). ψ is the angle of the elbow about the shoulder–wrist line from the plane
    that line spans with joint 1's axis. Raises InputError when the arm is not S-R-S.
    Returns: (k, 7) [rad].
    """
    return solve_all(
        robot, T, family="srs_7r", free_values=free_values, q_ref=q_ref, parameter=parameter
    )


def arm_angle(robot, q) -> float | np.ndarray:
    """Return the arm angle ψ [rad] of an S-R-S arm at q (7,) or (..., 7), in (−π, π].

    ψ is the angle of the elbow point (the point of joint 4's axis closest to the shoulder
    centre) about the shoulder → wrist line, from the plane that line spans with joint 1's
    axis; `solve_srs(..., parameter="psi")` takes the same ψ. Raises InputError when the
    arm is not S-R-S. When the wrist centre lies on joint 1's axis the plane is spanned
    with the base x axis instead.
    """
    plan = _plan(robot)
    _check_family(robot, plan, "srs_7r")
    q = robot.check_q(q)
    geo = plan.geo
    w_tool, S = geo[1:4], geo[4:7]
    frames = robot.joint_frames(q)
    T = robot.fk(q)
    W = T[..., :3, :3] @ w_tool + T[..., :3, 3]
    k = W - S
    k = k / np.linalg.norm(k, axis=-1, keepdims=True)
    z1 = robot.F[0][:3, 2]
    ref = z1 - (k @ z1)[..., None] * k
    # S → W along joint 1's axis: the plane is undefined; base x stands in (as the solver does).
    x1 = robot.F[0][:3, 0]
    along = np.linalg.norm(ref, axis=-1, keepdims=True) <= 1e-9
    ref = np.where(along, x1 - (k @ x1)[..., None] * k, ref)
    ref = ref / np.linalg.norm(ref, axis=-1, keepdims=True)
    o4, z4 = frames[..., 3, :3, 3], frames[..., 3, :3, 2]
    E = o4 + np.sum((S - o4) * z4, axis=-1, keepdims=True) * z4
    e = E - S
    psi = np.arctan2(np.sum(e * np.cross(k, ref), axis=-1), np.sum(e * ref, axis=-1))
    return float(psi) if psi.ndim == 0 else psi


def solve_batch(robot, T, *, family=None, free_values=None, q_ref=None, parameter="q3"):
    """Return `BatchSolutions` for a stack of poses T (..., 4, 4) (all cores), or None.

    Same options as `solve_all`.
    """
    plan = _plan(robot)
    _check_family(robot, plan, family)
    if plan.family is None:
        return None
    code, free = _free(robot, plan, free_values, parameter)
    T = check_pose(T, name="T")
    lead = T.shape[:-2]
    Tf = np.ascontiguousarray(T.reshape(-1, 4, 4))
    Q, offsets, flags, _status = _kernels().solve_batch(
        code, robot.F, robot.joint_codes, plan.geo, robot.qlim, Tf, free,
        _q_ref(robot, plan, q_ref), TOL_POS, TOL_ROT, DEDUP, parallel=len(Tf) >= PARALLEL_IK_FROM,
    )  # fmt: skip
    return BatchSolutions(Q, offsets, flags, lead, plan.family)
