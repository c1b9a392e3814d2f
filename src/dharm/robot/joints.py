"""Joint kinds: their names, the integer codes the kernels read, and default speeds."""

from __future__ import annotations

import math

from dharm.errors import ModelError

__all__ = ["DEFAULT_SPEED", "PRISMATIC", "REVOLUTE", "TYPE_CODES", "parse_types"]

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
#: The kernels' code of each kind (`dharm.kernels.REVOLUTE`, `PRISMATIC`; not imported
#: from there, which would import numba with the model).
TYPE_CODES = {REVOLUTE: 0, PRISMATIC: 1}
_ALIASES = {"r": REVOLUTE, "revolute": REVOLUTE, "p": PRISMATIC, "prismatic": PRISMATIC}

#: Default joint speed limits when a model gives none [rad/s, m/s].
DEFAULT_SPEED = {REVOLUTE: math.pi, PRISMATIC: 0.5}


def parse_types(joint_types, n: int) -> tuple[str, ...]:
    """Return n joint kinds from None (all revolute), "RRPRRR" or a list of names.

    Raises ModelError naming the joint whose kind is not "revolute"/"prismatic" ("R"/"P").
    """
    if joint_types is None:
        return (REVOLUTE,) * n
    if not isinstance(joint_types, str) and not hasattr(joint_types, "__iter__"):
        raise ModelError(
            f"joint types: expected a string such as 'RRPRRR' or a list, got {joint_types!r}"
        )
    if isinstance(joint_types, str) and len(joint_types) != n and set(joint_types) <= set("RrPp"):
        raise ModelError(
            f"joint types: expected {n} letters R/P, one per joint, got {joint_types!r} "
            f"({len(joint_types)} letters)"
        )
    items = (
        list(joint_types)
        if not isinstance(joint_types, str) or len(joint_types) == n
        else [joint_types]
    )
    out = []
    for i, t in enumerate(items):
        kind = _ALIASES.get(str(t).lower())
        if kind is None:
            raise ModelError(f"joint {i + 1} type: expected 'revolute' or 'prismatic', got {t!r}")
        out.append(kind)
    if len(out) != n:
        raise ModelError(f"joint types: expected {n} entries, got {len(out)}")
    return tuple(out)
