"""Moved to `dharm.diagnostics` (model findings and self-checks in one module)."""

from dharm.diagnostics import MAX_PLAUSIBLE_LENGTH, Finding, check_robot

__all__ = ["MAX_PLAUSIBLE_LENGTH", "Finding", "check_robot"]
