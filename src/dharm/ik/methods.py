"""The one table of IK methods: the `method=` value → the kind that solves.

``method="auto"`` is not a kind: the front end (`dharm.ik.front`) picks "analytic"
where it serves the robot and options, "numerical" otherwise, and hands the targets
the closed form misses to "numerical".
"""

from __future__ import annotations

from dharm.ik.base import IKMethod
from dharm.ik.closed import ClosedForm
from dharm.ik.numerical import Numerical

METHODS: dict[str, type[IKMethod]] = {
    ClosedForm.name: ClosedForm,
    Numerical.name: Numerical,
}
