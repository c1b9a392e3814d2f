"""The exception hierarchy: every error dharm raises on bad input is a DharmError."""

from __future__ import annotations


class DharmError(Exception):
    """Base of every error dharm raises on bad input or an impossible request."""


class InputError(DharmError, ValueError):
    """An array or option passed to a function is not what it expects."""


class ShapeError(InputError):
    """An array has the wrong shape (e.g. q of the wrong length)."""


class PoseError(InputError):
    """A 4x4 matrix is not a homogeneous transform."""


class NoClosedFormError(InputError):
    """``method="analytic"`` asked of an arm (or options) its closed form cannot serve."""


class ModelError(DharmError, ValueError):
    """A robot description (DH table, limits, names) is inconsistent."""


class RobotFileError(ModelError):
    """A robot file (YAML/JSON) cannot be read; the message names file, field and row."""


class TaskFileError(DharmError, ValueError):
    """A task file cannot be read; the message names the file, the field and the path row."""


class DataFileError(DharmError, ValueError):
    """A data file (a CSV of measurements) cannot be read; the message names file, line and column."""


class URDFError(ModelError):
    """A URDF file cannot be read or does not describe a serial chain."""


class UnknownRobotError(DharmError, LookupError):
    """A robot name is neither built in nor a readable file."""


class OutputError(DharmError):
    """A file or folder dharm was asked to write cannot be written (read-only, full, a file)."""


class SingularityWarning(UserWarning):
    """A result is valid but near a singular configuration."""


class CalibrationWarning(UserWarning):
    """A calibration ran, but its data barely determine the result (poses too alike, few of them)."""
