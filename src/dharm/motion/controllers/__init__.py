"""Tracking controllers: one `Controller` interface, one file per controller, one table.

``CONTROLLERS`` maps the name users pass (``track(..., controller="guarded")``) to the
controller; adding a controller is one new file and one line here.
"""

from __future__ import annotations

from dharm.errors import InputError
from dharm.motion.controllers.base import Controller
from dharm.motion.controllers.dls import DampedLeastSquares
from dharm.motion.controllers.guarded import Guarded
from dharm.motion.controllers.options import TrackOptions
from dharm.motion.controllers.pinv import PseudoInverse

__all__ = ["CONTROLLERS", "Controller", "TrackOptions", "get", "names"]

#: name -> controller, in the order users see them.
CONTROLLERS: dict[str, Controller] = {
    c.name: c for c in (PseudoInverse(), DampedLeastSquares(), Guarded())
}


def names() -> tuple[str, ...]:
    """Return the controller names accepted by `track`."""
    return tuple(CONTROLLERS)


def get(controller) -> Controller:
    """Return the controller named `controller` (or `controller` itself if it is one).

    Raises InputError naming the choices for anything else.
    """
    if isinstance(controller, Controller):
        return controller
    if isinstance(controller, str) and controller in CONTROLLERS:
        return CONTROLLERS[controller]
    raise InputError(f"controller: expected one of {list(CONTROLLERS)}, got {controller!r}")
