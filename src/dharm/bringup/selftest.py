"""`selftest(robot)`: the checks an engineer runs by hand on a freshly typed model.

The zero pose (each joint frame and the tool), per joint a unit-circle test and a
single-joint sweep whose tool path is fitted with a circle (revolute) or a line
(prismatic), FK → IK → FK round trips, the model's findings (`robot.check()`, incl. unit
slips and link-scale jumps) and the kinematic self-checks (`dharm.diagnostics.self_checks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dharm._views import view
from dharm.errors import InputError

#: FK → IK → FK must come back to within these [m, rad].
ROUND_TRIP_POS = 1e-8
ROUND_TRIP_ROT = 1e-8


@dataclass(frozen=True)
class JointTest:
    """One joint's unit-circle test and single-joint sweep.

    `unit_circle` [-]: largest deviation of the joint's motion from the unit circle
    (revolute: the frame's x axis against (cos Δq, sin Δq, 0) in the start frame, and
    RᵀR − I of every frame; prismatic: the displacement against Δq along z). `fit`:
    "circle", "line" or "point" (the tool does not move: it lies on the axis). `radius` [m]
    of the fitted circle; `residual` [m]: largest distance of a traced point from the fit;
    `axis_error` [rad]: angle between the fitted circle's normal (the line's direction)
    and the model's joint axis; `center_offset` [m]: distance of the circle's centre from
    the axis; `points` (k, 3) [m]: the traced tool path; `q_range` (2,) the swept range.
    """

    joint: str
    kind: str
    unit_circle: float
    fit: str
    radius: float
    residual: float
    axis_error: float
    center_offset: float
    points: np.ndarray
    q_range: tuple[float, float]

    @property
    def fit_text(self) -> str:
        """The fit in words: the circle's radius and its errors, or the line's."""
        if self.fit == "circle":
            return (
                f"circle r = {self.radius:.4f} m, residual {self.residual:.1e} m, "
                f"axis {self.axis_error:.1e} rad, centre {self.center_offset:.1e} m off the axis"
            )
        if self.fit == "line":
            return (
                f"line, residual {self.residual:.1e} m, "
                f"direction {self.axis_error:.1e} rad off the axis"
            )
        return "the tool lies on the axis (no motion to fit)"

    @property
    def passed(self) -> bool:
        scale = max(1.0, float(np.abs(self.points).max(initial=0.0)))
        return (
            self.unit_circle < 1e-9
            and self.residual < 1e-9 * scale
            and self.axis_error < 1e-7
            and self.center_offset < 1e-9 * scale
        )


@dataclass(frozen=True)
class RoundTrip:
    """FK → IK → FK on random configurations: worst errors [m, rad] and solved count."""

    samples: int
    solved: int
    pos_error: float
    rot_error: float

    @property
    def passed(self) -> bool:
        return (
            self.solved == self.samples
            and self.pos_error <= ROUND_TRIP_POS
            and self.rot_error <= ROUND_TRIP_ROT
        )


@dataclass(frozen=True)
class SelftestReport:
    """What `selftest` found; `passed` when every kinematic test holds (findings are advice).

    `zero_frames` (n, 4, 4): each joint's frame at q = 0 (z = its axis); `zero_tool` (4, 4);
    `joints`: one JointTest per joint; `round_trip`; `findings`: `robot.check()`;
    `checks`: `dharm.diagnostics.self_checks(robot)`.
    """

    robot: object
    zero_frames: np.ndarray
    zero_tool: np.ndarray
    joints: tuple[JointTest, ...]
    round_trip: RoundTrip
    findings: tuple
    checks: tuple

    @property
    def passed(self) -> bool:
        return (
            all(j.passed for j in self.joints)
            and self.round_trip.passed
            and all(c.passed for c in self.checks)
        )

    def write_pngs(self, folder) -> list[Path]:
        """Write one PNG per joint sweep (``sweep_J1.png`` …) into `folder`; return the paths.

        Each file is written atomically. Raises OutputError when the folder cannot be
        written. Drawn by `dharm.viz.views.write_sweeps` (matplotlib), which this
        layer, below `dharm.viz`, reaches through the view table `dharm._views`.
        """
        return view(self, "sweep pngs", folder)

    def __str__(self) -> str:
        r = self.robot
        lines = [f"selftest {r.name}: {'passed' if self.passed else 'FAILED'}", "zero pose:"]
        for name, F in zip(r.joint_names, self.zero_frames, strict=True):
            lines.append(f"  {name:>8}  origin {_vec(F[:3, 3])} m  axis {_vec(F[:3, 2], 3)}")
        lines.append(f"  {'tool':>8}  origin {_vec(self.zero_tool[:3, 3])} m")
        lines.append("joints (unit circle, sweep fit):")
        for jt in self.joints:
            mark = "ok  " if jt.passed else "FAIL"
            lines.append(
                f"  {mark} {jt.joint:>8} {jt.kind:9} unit circle {jt.unit_circle:.1e}  {jt.fit_text}"
            )
        rt = self.round_trip
        lines.append(
            f"FK→IK→FK: {'ok' if rt.passed else 'FAIL'} {rt.solved}/{rt.samples} solved, "
            f"worst {rt.pos_error:.1e} m / {rt.rot_error:.1e} rad (bound {ROUND_TRIP_POS:.0e})"
        )
        for c in self.checks:
            lines.append(
                f"self-check {'ok' if c.passed else 'FAIL'} {c.name}: {c.worst:.1e} (bound {c.bound:.0e})"
            )
        lines.append("findings:" + ("" if self.findings else " none"))
        lines += [f"  ! {f}" for f in self.findings]
        return "\n".join(lines)


def _vec(v, digits=4) -> str:
    return "[" + " ".join(f"{x:+.{digits}f}" for x in v) + "]"


def fit_circle(P: np.ndarray):
    """Return (center (3,), normal (3,), radius, residual) of the circle best fitting P (k, 3).

    The plane by SVD of the centred points, then the algebraic (Kåsa) circle in it;
    residual [m] is the largest distance of a point from the fitted circle.
    """
    c0 = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - c0)
    normal = Vt[2]
    u, v = (P - c0) @ Vt[0], (P - c0) @ Vt[1]
    A = np.c_[2 * u, 2 * v, np.ones_like(u)]
    (cu, cv, k), *_ = np.linalg.lstsq(A, u**2 + v**2, rcond=None)
    radius = math.sqrt(max(k + cu**2 + cv**2, 0.0))
    center = c0 + cu * Vt[0] + cv * Vt[1]
    rel = P - center
    along = rel @ normal
    inplane = np.linalg.norm(rel - np.outer(along, normal), axis=1)
    residual = float(np.max(np.hypot(inplane - radius, along)))
    return center, normal, radius, residual


def _joint_test(robot, j, q_home, points) -> JointTest:
    lo, hi = robot.qlim[j]
    if robot.joint_types[j] == "revolute":
        mid = 0.5 * (lo + hi)
        lo, hi = max(lo, mid - math.pi), min(hi, mid + math.pi)
    Q = np.repeat(q_home[None], points, axis=0)
    Q[:, j] = np.linspace(lo, hi, points)
    F = robot.joint_frames(Q)[:, j]  # (k, 4, 4)
    rel = np.linalg.solve(F[0], F)  # each frame in the sweep's start frame
    dq = Q[:, j] - Q[0, j]
    R = F[:, :3, :3]
    ortho = float(np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max())
    P = robot.fk(Q)[:, :3, 3]
    axis, origin = F[0, :3, 2], F[0, :3, 3]
    scale = max(1.0, float(np.abs(P).max()))
    if robot.joint_types[j] == "revolute":
        circle = np.c_[np.cos(dq), np.sin(dq), np.zeros_like(dq)]
        unit = max(ortho, float(np.abs(rel[:, :3, 0] - circle).max()))
        if np.ptp(P, axis=0).max() < 1e-9 * scale:
            return JointTest(
                robot.joint_names[j], "revolute", unit, "point", 0.0, 0.0, 0.0, 0.0, P, (lo, hi)
            )
        center, normal, radius, residual = fit_circle(P)
        axis_error = float(np.arccos(min(1.0, abs(normal @ axis))))
        off = center - origin
        center_offset = float(np.linalg.norm(off - (off @ axis) * axis))
        return JointTest(
            robot.joint_names[j],
            "revolute",
            unit,
            "circle",
            radius,
            residual,
            axis_error,
            center_offset,
            P,
            (lo, hi),
        )
    unit = max(ortho, float(np.abs(rel[:, :3, 3] - np.outer(dq, [0.0, 0.0, 1.0])).max()))
    c0 = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - c0)
    d = Vt[0]
    rel_p = P - c0
    residual = float(np.linalg.norm(rel_p - np.outer(rel_p @ d, d), axis=1).max())
    axis_error = float(np.arccos(min(1.0, abs(d @ axis))))
    return JointTest(
        robot.joint_names[j], "prismatic", unit, "line", 0.0, residual, axis_error, 0.0, P, (lo, hi)
    )


def selftest(robot, *, samples: int = 20, points: int = 64, seed: int = 0) -> SelftestReport:
    """Return the self-test report of `robot` (see the module docstring).

    Args:
        samples: random configurations for the FK → IK → FK round trips.
        points: configurations along each single-joint sweep (≥ 8).
        seed: the random configurations.

    Raises InputError for a non-integer or too small `samples` / `points`.
    """
    from dharm.diagnostics import self_checks

    for name, value, least in (("samples", samples, 1), ("points", points, 8)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < least:
            raise InputError(f"{name}: expected an integer ≥ {least}, got {value!r}")
    q_home = np.clip(np.zeros(robot.n), robot.qlim[:, 0], robot.qlim[:, 1])
    joints = tuple(_joint_test(robot, j, q_home, points) for j in range(robot.n))
    Q = robot.random_q(samples, seed=seed)
    T = robot.fk(Q)
    # Tolerances a hundred times tighter than the bound, so the bound tests the solver.
    res = robot.ik(T, tol_pos=ROUND_TRIP_POS / 100, tol_rot=ROUND_TRIP_ROT / 100, seed=seed)
    from dharm.se3 import pose_error

    dp, dr = pose_error(robot.fk(res.q), T)
    rt = RoundTrip(samples, int(np.sum(res.success)), float(dp.max()), float(dr.max()))
    zero = np.zeros(robot.n)
    return SelftestReport(
        robot=robot,
        zero_frames=robot.joint_frames(zero),
        zero_tool=robot.fk(zero),
        joints=joints,
        round_trip=rt,
        findings=tuple(robot.check()),
        checks=tuple(self_checks(robot)),
    )
