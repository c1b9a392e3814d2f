"""Replanning a path that failed its screen: a family of strategies behind one `replan`.

Each strategy is one file with one `Strategy` subclass (`base`): `nullspace`
(self-motion on redundant arms), `offset` (the path shifted along the tool z axis) and
`detour` (a bump along the escape direction). `table.STRATEGIES` registers them by the
name `replan(strategy=...)` takes; `plan.replan` screens every candidate again and keeps
the best (`ReplanResult`).
"""

from dharm.motion.replanning.base import Candidate, Problem, Strategy, path_from_poses
from dharm.motion.replanning.plan import ON_PATH, ReplanResult, rank, replan
from dharm.motion.replanning.table import STRATEGIES

__all__ = [
    "ON_PATH",
    "STRATEGIES",
    "Candidate",
    "Problem",
    "ReplanResult",
    "Strategy",
    "path_from_poses",
    "rank",
    "replan",
]
