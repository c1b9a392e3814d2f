"""The one table of replanning strategies, by the name users pass (``strategy="offset"``).

Order matters: "auto" tries them in this order (and keeps the best). A new strategy is a
`dharm.motion.replanning.base.Strategy` subclass in its own file and one row here.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from dharm.motion.replanning.base import Strategy
from dharm.motion.replanning.detour import Detour
from dharm.motion.replanning.nullspace import Nullspace
from dharm.motion.replanning.offset import Offset

__all__ = ["STRATEGIES"]

#: name -> strategy; iterating gives the names ("nullspace", "offset", "detour").
STRATEGIES: Mapping[str, Strategy] = MappingProxyType(
    {s.name: s for s in (Nullspace(), Offset(), Detour())}
)
