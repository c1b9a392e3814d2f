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
from dharm.singularity.figures import (
    Measures,
    Thresholds,
    measures,
    parallel_index,
    state,
    watched_groups,
)
from dharm.singularity.grid_map import SingularityMap
from dharm.singularity.scan import scan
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
