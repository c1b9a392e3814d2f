"""Moved to `dharm.diagnostics` (model findings and self-checks in one module)."""

from dharm.diagnostics import VerifyResult, verify

__all__ = ["VerifyResult", "verify"]
