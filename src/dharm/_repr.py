"""Short `repr`s for result objects: a stack of 2000 poses prints as its shape, not its values."""

from __future__ import annotations

import dataclasses

#: Arrays with more elements than this print as their shape and dtype.
SMALL_ARRAY = 8
#: Text longer than this is cut.
LONG_TEXT = 80


def _brief(value) -> str:
    import numpy as np

    if isinstance(value, np.ndarray):
        if value.size <= SMALL_ARRAY:
            return np.array2string(value, precision=4, separator=", ", threshold=SMALL_ARRAY)
        return f"<array {value.shape} {value.dtype}>"
    if isinstance(value, str):
        return repr(value if len(value) <= LONG_TEXT else value[: LONG_TEXT - 1] + "…")
    if isinstance(value, (list, tuple)) and len(value) > 4:
        return f"<{type(value).__name__} of {len(value)}>"
    if isinstance(value, (list, tuple)):
        inner = ", ".join(_brief(v) for v in value)
        return (
            f"[{inner}]"
            if isinstance(value, list)
            else f"({inner}{',' if len(value) == 1 else ''})"
        )
    if isinstance(value, dict) and len(value) > 4:
        return f"<dict of {len(value)}>"
    if isinstance(value, float):
        return f"{value:.6g}"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return f"<{type(value).__name__}>"
    if type(value).__module__.startswith("dharm") and hasattr(value, "name"):
        return f"<{type(value).__name__} {getattr(value, 'name', '')!s}>"
    text = repr(value)
    return text if len(text) <= LONG_TEXT else f"<{type(value).__name__}>"


def short_repr(self) -> str:
    """Return ``Name(field=value, …)`` with arrays as shapes and nested results as names.

    Used as ``__repr__ = short_repr`` by dharm's result dataclasses.
    """
    parts = [
        f"{f.name}={_brief(getattr(self, f.name))}" for f in dataclasses.fields(self) if f.repr
    ]
    return f"{type(self).__name__}({', '.join(parts)})"
