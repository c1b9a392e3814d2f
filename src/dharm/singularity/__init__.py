"""Singularity measures, the parallel index, states, maps (grid scans) and escapes.

``import dharm.singularity`` does not load numba; the kernels compile on first use.
"""

from dharm.singularity.escapes import (
    Escape,
    NullspaceEscape,
    escape,
    joint_gradient,
    nullspace_escape,
)
from dharm.singularity.families import SingularFamily, catalog
from dharm.singularity.grid_map import SingularityMap
from dharm.singularity.measures import Measures, measures, parallel_index, watched_groups
from dharm.singularity.scan import scan
from dharm.singularity.thresholds import State, Thresholds, state
from dharm.singularity.watched import (
    WatchedAxes,
    WatchedPair,
    alignment,
    find_watched,
    watched_axes,
)

__all__ = [
    "Escape",
    "Measures",
    "NullspaceEscape",
    "SingularFamily",
    "SingularityMap",
    "State",
    "Thresholds",
    "WatchedAxes",
    "WatchedPair",
    "alignment",
    "catalog",
    "escape",
    "find_watched",
    "joint_gradient",
    "measures",
    "nullspace_escape",
    "parallel_index",
    "scan",
    "state",
    "watched_axes",
    "watched_groups",
]
