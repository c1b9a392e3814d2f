"""JSON that every parser reads: no NaN or Infinity literals, numpy values as plain numbers."""

from __future__ import annotations

import enum
import json
import math

__all__ = ["dumps", "json_safe"]


def json_safe(x):
    """Return `x` with numpy values made plain and non-finite floats spelled out.

    NaN becomes ``None`` (JSON ``null``), ±inf the strings ``"inf"`` / ``"-inf"``;
    dicts, lists and tuples are converted throughout, numpy arrays become lists. An enum
    member (a key too) becomes its label: a `dharm.singularity.State` is an int, which
    `json.dumps` alone would write as its code (2), not as "critical".
    """
    import numpy as np

    if isinstance(x, enum.Enum):
        return _label(x)
    if isinstance(x, dict):
        return {(_label(k) if isinstance(k, enum.Enum) else k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return json_safe(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return x


def _label(member: enum.Enum) -> str:
    # A State's label ("critical"), else the member's name.
    label = getattr(member, "label", None)
    return label if isinstance(label, str) else member.name


def dumps(x, **options) -> str:
    """Return `x` as strict JSON (see `json_safe`); `options` go to `json.dumps`."""
    return json.dumps(json_safe(x), allow_nan=False, **options)
