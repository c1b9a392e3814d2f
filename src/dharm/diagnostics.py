"""Model findings (units, signs, scale jumps, odd limits) and kinematic self-checks.

`model_findings` (what `robot.check()` returns) looks at a model's numbers;
`self_checks` runs the checks an engineer does by hand on a new table (Jacobian against
finite differences, link transforms against FK, single-joint sweeps are circles).

The older names `check_robot`, `verify` and `VerifyResult` still work; `verify` warns,
since "verified" elsewhere means an IK solution whose FK meets the tolerances.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Finding:
    """One thing worth a look in a model: where it is and what looks wrong.

    blocking: whether the finding casts doubt on the model's kinematics (a unit slip, a
    sign, a scale jump: a path check is not certified safe over it unless the task
    accepts it) or only notes something legal and common (a joint range wider than a
    full turn).
    """

    where: str
    message: str
    blocking: bool = True

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


#: A length above this [m] in an arm model almost surely was typed in millimetres.
MAX_PLAUSIBLE_LENGTH = 5.0
#: A link length this many times the arm's next-largest one is a scale jump (a unit slip?).
SCALE_JUMP = 5.0


__all__ = [
    "MAX_PLAUSIBLE_LENGTH",
    "SCALE_JUMP",
    "Finding",
    "SelfCheck",
    "model_findings",
    "self_checks",
]


def model_findings(robot) -> list[Finding]:
    """Return findings for `robot` (empty when nothing looks suspicious)."""
    findings: list[Finding] = []
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    if robot.dh is not None:
        findings += _check_dh(robot.dh.rows, robot.joint_names, revolute)
    span = robot.qlim[:, 1] - robot.qlim[:, 0]
    for i, name in enumerate(robot.joint_names):
        if revolute[i] and span[i] > 2 * math.pi + 1e-9:
            findings.append(
                Finding(
                    f"joint {name} limits",
                    f"span {math.degrees(span[i]):.0f}° is wider than a full turn",
                    blocking=False,
                )
            )
        if span[i] == 0:
            findings.append(
                Finding(f"joint {name} limits", "lower equals upper: the joint cannot move")
            )
        if revolute[i] and np.abs(robot.qlim[i]).max() > 4 * math.pi:
            findings.append(
                Finding(f"joint {name} limits", f"{robot.qlim[i].tolist()} rad look like degrees")
            )
    p_tool_reach = _reach(robot)
    if p_tool_reach < 1e-9 and not (~revolute).any():
        findings.append(
            Finding("chain", "all link lengths are zero: the tool never leaves the base origin")
        )
    return findings


def _check_dh(rows, names, revolute) -> list[Finding]:
    out = []
    lengths = np.abs(rows[:, 1:3])
    nonzero = lengths[lengths > 1e-12]
    median = float(np.median(nonzero)) if nonzero.size else 0.0
    for i, name in enumerate(names):
        for c, field in ((1, "d"), (2, "a")):
            value = abs(rows[i, c])
            if value > MAX_PLAUSIBLE_LENGTH or (median > 0 and value > 50 * median and value > 1.0):
                out.append(
                    Finding(
                        f"row {i + 1} ({name}) {field}",
                        f"{rows[i, c]:g} m beside a median link length of {median:g} m: typed in millimetres?"
                        if value > 50 * median
                        else f"{rows[i, c]:g} m is longer than any arm's link "
                        f"({MAX_PLAUSIBLE_LENGTH:g} m at most): typed in millimetres?",
                    )
                )
        jump = _scale_jump(lengths, i)
        if jump is not None:
            field, value, neighbour = jump
            out.append(
                Finding(
                    f"row {i + 1} ({name}) {field}",
                    f"{rows[i, (1 if field == 'd' else 2)]:g} m is {value / neighbour:.0f}× the "
                    f"arm's next-largest link ({neighbour:g} m): a unit slip (mm, cm, inch)?",
                )
            )
        for c, field in ((0, "theta"), (3, "alpha")):
            if abs(rows[i, c]) > 2 * math.pi + 1e-9:
                out.append(
                    Finding(
                        f"row {i + 1} ({name}) {field}",
                        f"{rows[i, c]:g} rad is more than a turn: typed in degrees?",
                    )
                )
    return out


def _scale_jump(lengths, i):
    # The row's longest length against the longest of every other row. Not against the
    # rows beside it: an industrial wrist offset (KUKA KR 6: d4 = 420 mm after a3 = 35 mm)
    # is a design, while a slip makes one link dwarf the whole arm.
    value = float(lengths[i].max())
    field = "d" if lengths[i, 0] >= lengths[i, 1] else "a"
    others = np.delete(lengths, i, axis=0)
    largest = float(others.max()) if others.size else 0.0
    if largest > 1e-9 and value > SCALE_JUMP * largest and value > 0.05:
        # A 3 cm link beside 3 mm ones is a design; flag what reaches real size.
        return field, value, largest
    return None


def _reach(robot) -> float:
    # Largest distance of the tool from the base origin over a few configurations.
    q = np.concatenate([np.zeros((1, robot.n)), robot.random_q(16, seed=0)])
    return float(np.linalg.norm(robot.fk(q)[:, :3, 3] - robot.base[:3, 3], axis=1).max())


@dataclass(frozen=True)
class SelfCheck:
    """One self-check: its name, whether it passed, the worst value met and the bound."""

    name: str
    passed: bool
    worst: float
    bound: float
    detail: str


def _fd_jacobian(robot, Q, eps=1e-6):
    # Central differences of FK for a batch Q (N, n): linear rows from positions,
    # angular rows from the skew part of dR Rᵀ.
    N, n = Q.shape
    steps = np.eye(n) * eps
    Tp = robot.fk(Q[:, None, :] + steps)
    Tm = robot.fk(Q[:, None, :] - steps)
    R = robot.fk(Q)[:, None, :3, :3]
    lin = (Tp[..., :3, 3] - Tm[..., :3, 3]) / (2 * eps)
    W = (Tp[..., :3, :3] - Tm[..., :3, :3]) / (2 * eps) @ np.swapaxes(R, -1, -2)
    ang = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
    return np.swapaxes(np.concatenate([lin, ang], axis=-1), 1, 2)


def self_checks(robot, *, samples: int = 50, seed: int = 0) -> list[SelfCheck]:
    """Return self-checks on random configurations inside the limits.

    - the Jacobian agrees with central finite differences of FK;
    - the product of `link_transforms` equals FK;
    - each revolute joint swept alone moves the tool on a circle about its axis
      (a wrong alpha sign or a swapped column breaks this for the wrong joint).
    """
    Q = robot.random_q(samples, seed=seed)
    out = []
    err = float(np.abs(robot.jacobian(Q) - _fd_jacobian(robot, Q)).max())
    out.append(SelfCheck("jacobian vs finite differences", err < 1e-6, err, 1e-6, "max |J - J_fd|"))

    A = robot.link_transforms(Q)
    T = np.broadcast_to(robot.base, (samples, 4, 4))
    for i in range(robot.n):
        T = T @ A[:, i]
    err = float(np.abs(T @ robot.tool - robot.fk(Q)).max())
    out.append(
        SelfCheck("link transforms multiply to fk", err < 1e-12, err, 1e-12, "max |∏A - fk|")
    )

    q0 = Q[0]
    worst = 0.0
    for j, kind in enumerate(robot.joint_types):
        if kind != "revolute":
            continue
        sweep = np.tile(q0, (64, 1))
        sweep[:, j] = np.linspace(robot.qlim[j, 0], robot.qlim[j, 1], 64)
        p = robot.fk(sweep)[:, :3, 3]
        frame = robot.joint_frames(q0)[j]
        rel = p - frame[:3, 3]
        along = rel @ frame[:3, 2]
        radius = np.linalg.norm(rel - np.outer(along, frame[:3, 2]), axis=1)
        worst = max(worst, float(np.ptp(along)), float(np.ptp(radius)))
    out.append(SelfCheck("single-joint sweeps are circles", worst < 1e-9, worst, 1e-9, "[m]"))
    return out


#: The former names: the findings were `check_robot` (still what `robot.check()` calls),
#: a self-check's result `VerifyResult`.
check_robot = model_findings
VerifyResult = SelfCheck


def verify(robot, *, samples: int = 50, seed: int = 0) -> list[SelfCheck]:
    """Deprecated name of `self_checks` (same arguments, same result)."""
    warnings.warn(
        "dharm.diagnostics.verify is now dharm.diagnostics.self_checks",
        DeprecationWarning,
        stacklevel=2,
    )
    return self_checks(robot, samples=samples, seed=seed)
