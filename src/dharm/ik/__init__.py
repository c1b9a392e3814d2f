"""Inverse kinematics: typed options, one family of methods, a reusable solver, ik_all.

`IKOptions` (the options, checked once), `IKSolver` (a robot bound to options, for
repeated calls; ``robot.ik_solver(**options)``), `IKResult`, `IKSolutions` (what
`robot.ik_all` returns); the methods (`IKMethod`
kinds: "analytic" closed form, "numerical" Levenberg–Marquardt) are registered in
`dharm.ik.methods.METHODS`.
"""

from dharm.ik.base import IKMethod
from dharm.ik.front import IKSolver
from dharm.ik.options import IKOptions
from dharm.ik.result import IKResult, IKSolutions

__all__ = ["IKMethod", "IKOptions", "IKResult", "IKSolutions", "IKSolver"]
