"""Bring-up of a new arm model: self-tests of one model, comparison of two models of one arm."""

from dharm.bringup.compare import Cause, CompareReport, compare
from dharm.bringup.selftest import JointTest, RoundTrip, SelftestReport, selftest

__all__ = [
    "Cause",
    "CompareReport",
    "JointTest",
    "RoundTrip",
    "SelftestReport",
    "compare",
    "selftest",
]
