"""Cartesian paths, look-ahead screening, replanning, tracking and the real-time guard."""

from dharm.motion.blend import waypoints
from dharm.motion.controllers import Controller, TrackOptions
from dharm.motion.guard import Guard, GuardOptions, GuardStep
from dharm.motion.path import Path, arc, concatenate, line
from dharm.motion.replanning import ReplanResult, replan
from dharm.motion.screening import ScreenReport, screen
from dharm.motion.tracking import Trajectory, track

__all__ = [
    "Controller",
    "Guard",
    "GuardOptions",
    "GuardStep",
    "Path",
    "ReplanResult",
    "ScreenReport",
    "TrackOptions",
    "Trajectory",
    "arc",
    "concatenate",
    "line",
    "replan",
    "screen",
    "track",
    "waypoints",
]
