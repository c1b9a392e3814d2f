"""Closed-form families found from an arm's geometry (its joint axes, never its name).

A `_Plan` holds an arm's family and the constants its kernel needs (`geo`: points fixed
in the tool frame and in joint frames, after a length scale), found once per robot from
the joint axes at two random configurations (parallel and meeting to 1e-9).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

#: Axes count as parallel when |z_i × z_j| is below this; lines meet within this × length scale.
_ANGLE_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class _Plan:
    family: str | None
    geo: np.ndarray | None = None
    q_ref: np.ndarray | None = None


_plans: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _Axes:
    """The joint axes of one configuration as lines (origin, unit direction) in the base."""

    def __init__(self, robot, q):
        self.frames = robot.joint_frames(q)
        self.o = self.frames[:, :3, 3]
        self.z = self.frames[:, :3, 2]
        self.q = q
        self.T = robot.fk(q)
        self.tol = 1e-9 * max(1.0, _scale(robot))

    def parallel(self, i, j) -> bool:
        return float(np.linalg.norm(np.cross(self.z[i], self.z[j]))) <= _ANGLE_TOL

    def distance(self, i, j) -> float:
        """Distance between axes i and j [m]."""
        c = np.cross(self.z[i], self.z[j])
        s = float(np.linalg.norm(c))
        d = self.o[j] - self.o[i]
        if s <= _ANGLE_TOL:
            return float(np.linalg.norm(np.cross(d, self.z[i])))
        return abs(float(d @ c)) / s

    def meet(self, i, j) -> bool:
        return not self.parallel(i, j) and self.distance(i, j) <= self.tol

    def closest(self, i, j) -> np.ndarray:
        """The point of axis i closest to axis j (their intersection when they meet)."""
        zi, zj = self.z[i], self.z[j]
        d = self.o[j] - self.o[i]
        b = float(zi @ zj)
        den = 1.0 - b * b
        t = (float(d @ zi) - b * float(d @ zj)) / den
        return self.o[i] + t * zi

    def off(self, p, i) -> float:
        """Distance of point p from axis i [m]."""
        return float(np.linalg.norm(np.cross(p - self.o[i], self.z[i])))

    def concurrent(self, i, j, k) -> np.ndarray | None:
        """The common point of axes i, j, k (i ∦ j, j ∦ k), or None."""
        if not (self.meet(i, j) and self.meet(j, k)):
            return None
        p = self.closest(i, j)
        return p if self.off(p, k) <= self.tol else None

    def local(self, i, p) -> np.ndarray:
        """Point p (base frame) in joint i's frame (any point of the axis is motion-free)."""
        F = self.frames[i]
        return F[:3, :3].T @ (p - F[:3, 3])

    def tool(self, p) -> np.ndarray:
        return self.T[:3, :3].T @ (p - self.T[:3, 3])


def _scale(robot) -> float:
    # A length scale [m]: the sum of the chain's fixed offsets.
    return float(np.linalg.norm(robot.F[:, :3, 3], axis=1).sum())


def _on_axis(p):
    # A point known to lie on its frame's z axis: drop the rounding off the axis.
    return np.array([0.0, 0.0, p[2]])


def _spherical(a: _Axes):
    c = a.concurrent(3, 4, 5)
    if c is None or not a.parallel(1, 2) or a.parallel(0, 1):
        return None
    if a.distance(1, 2) <= a.tol or a.off(c, 2) <= a.tol:
        return None
    return np.r_[a.tool(c), _on_axis(a.local(3, c))]


def _ur(a: _Axes):
    if not (a.parallel(1, 2) and a.parallel(2, 3)) or a.parallel(0, 1) or a.parallel(3, 4):
        return None
    if not a.meet(4, 5) or a.distance(1, 2) <= a.tol or a.distance(2, 3) <= a.tol:
        return None
    Y = a.closest(4, 5)
    X = a.closest(3, 4)
    # Joint 5's frame before its motion: its frame after the motion turned back by q5.
    c, s = math.cos(a.q[4]), math.sin(a.q[4])
    R5 = a.frames[4][:3, :3] @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.r_[a.tool(Y), _on_axis(a.local(3, X)), R5.T @ (Y - X)]


def _srs(a: _Axes):
    S = a.concurrent(0, 1, 2)
    W = a.concurrent(4, 5, 6)
    if S is None or W is None or a.off(S, 3) <= a.tol or a.off(W, 3) <= a.tol:
        return None
    return np.r_[a.tool(W), S, _on_axis(a.local(2, S)), a.local(3, W)]


_DETECTORS = {6: (("spherical_6r", _spherical), ("ur_6r", _ur)), 7: (("srs_7r", _srs),)}


def _make_plan(robot) -> _Plan:
    if robot.n not in _DETECTORS or any(t != "revolute" for t in robot.joint_types):
        return _Plan(None)
    # Two random configurations (fixed seed) inside the limits: the family must hold at both.
    samples = [_Axes(robot, q) for q in robot.random_q(2, seed=20240607)]
    for family, detector in _DETECTORS[robot.n]:
        geos = [detector(a) for a in samples]
        if all(g is not None for g in geos):
            geo = np.r_[max(_scale(robot), 1e-3), geos[0]]
            geo.flags.writeable = False
            q_ref = np.zeros(robot.n)
            q_ref.flags.writeable = False
            return _Plan(family, geo, q_ref)
    return _Plan(None)


def _plan(robot) -> _Plan:
    plan = _plans.get(robot)
    if plan is None:
        plan = _make_plan(robot)
        _plans[robot] = plan
    return plan


def detect_family(robot) -> str | None:
    """Return the closed-form family of the arm's geometry, or None.

    One of "spherical_6r", "ur_6r", "srs_7r" (see the module docstring), found from the
    joint axes at random configurations (parallel and meeting to 1e-9); cached per robot.
    """
    return _plan(robot).family
