"""Deprecated module path: the figures live in `dharm.singularity.measures` and the
thresholds and states in `dharm.singularity.thresholds`; this module only re-exports them.
"""

from dharm.singularity.measures import (
    Measures,
    measures,
    parallel_index,
    watched_groups,
    watched_pairs,
)
from dharm.singularity.thresholds import CRITICAL, NORMAL, WARNING, State, Thresholds, state

__all__ = [
    "CRITICAL",
    "NORMAL",
    "WARNING",
    "Measures",
    "State",
    "Thresholds",
    "measures",
    "parallel_index",
    "state",
    "watched_groups",
    "watched_pairs",
]
