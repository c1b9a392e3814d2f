"""What one guard cycle returns (`GuardStep`), and a hook that prints it."""

from __future__ import annotations

import sys
from dataclasses import dataclass, fields

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError
from dharm.singularity.thresholds import State

__all__ = ["ACTIONS", "STATES", "GuardStep", "PrintLogger", "print_logger"]

#: The guard's states, indexed by the state code (0, 1, 2); each equals its label.
STATES = (State.NORMAL, State.WARNING, State.CRITICAL)
#: What a step may recommend (`GuardStep.action`).
ACTIONS = ("none", "damp", "freeze", "step_back")


@dataclass(frozen=True, slots=True)
class GuardStep:
    """What the guard says for one cycle.

    qd (n,) joint velocities to command [rad/s, m/s], finite and within the speed limits
    (read-only); state: a `State`, NORMAL, WARNING or CRITICAL (equal to its label
    "normal" | "warning" | "critical", as before); sigma_min, condition,
    manipulability, parallel_index: the figures at the predicted configuration;
    gain_scale (n,) factor for each joint's torque-loop gains (1.0, or the guard's
    `gain_scale` for frozen joints); frozen: names of the joints held still; action:
    "none" (normal), "damp" (warning, or critical with nothing to freeze), "freeze"
    (critical) or "step_back" (critical for more than `step_back_after` cycles:
    consider `Guard.step_back`; with ``recovery="step_back"``: stepping back now);
    damping: the λ used [m]; speed_scale: the uniform factor applied to keep the speed
    limits (1: none); target: the step-back joint target (n,) being moved to, or None.
    """

    __repr__ = short_repr

    qd: np.ndarray
    state: State
    sigma_min: float
    condition: float
    manipulability: float
    parallel_index: float
    gain_scale: np.ndarray
    frozen: tuple[str, ...]
    action: str
    damping: float
    speed_scale: float
    target: np.ndarray | None = None

    def to_dict(self) -> dict:
        """Return the step as plain JSON-ready values; the state as its label ("critical").

        (`json.dumps(step.state)` alone writes the code, 2: a `State` is an int.)
        """
        from dharm.io.jsontext import json_safe

        return json_safe({f.name: getattr(self, f.name) for f in fields(self)})


class PrintLogger:
    """An `on_cycle` hook that writes the state, P and the condition number to a stream."""

    __slots__ = ("cycle", "every", "stream")

    def __init__(self, stream=None, every: int = 1):
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise InputError(f"every: expected a whole number of cycles ≥ 1, got {every!r}")
        self.stream = sys.stdout if stream is None else stream
        self.every = int(every)
        self.cycle = 0

    def __call__(self, step: GuardStep) -> None:
        if self.cycle % self.every == 0:
            frozen = f" frozen={','.join(step.frozen)}" if step.frozen else ""
            self.stream.write(
                f"cycle {self.cycle:7d} {step.state:8s} P={step.parallel_index:.4f} "
                f"cond={step.condition:.4g} sigma_min={step.sigma_min:.4g}{frozen}\n"
            )
        self.cycle += 1


def print_logger(stream=None, every: int = 1) -> PrintLogger:
    """Return an `on_cycle` hook printing P and the condition number every `every` cycles.

    `stream` defaults to sys.stdout (looked up when the logger is made).
    """
    return PrintLogger(stream, every)
