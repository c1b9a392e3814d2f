"""Views drawn by a higher layer: the hook a result calls, the table `dharm.viz` fills.

A result type below `dharm.viz` (a `Robot`, a `ScreenReport`, a `Trajectory`, a
selftest report) must not import it: the layers import only downwards. It asks this
table instead (``view(self, "image/png")``); `dharm.viz.views` registers what draws
each (type, kind) when it is imported; the package root names that module
(`provided_by`), so it loads on the first view, and ``import dharm`` stays light.

Kinds in use: ``"image/png"`` and ``"text/html"`` (a notebook's ``_repr_png_`` /
``_repr_html_``), ``"sweep pngs"`` (`SelftestReport.write_pngs`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

__all__ = ["find", "provided_by", "register", "view"]

_TABLE: dict[tuple[type, str], Callable] = {}
_PROVIDERS: list[str] = []


def register(cls: type, kind: str, draw: Callable) -> None:
    """Make ``draw(obj, *args)`` the view `kind` of every `cls` (and subclass) instance."""
    _TABLE[(cls, kind)] = draw


def provided_by(module: str) -> None:
    """Name a module whose import registers views; it is imported on the first lookup."""
    if module not in _PROVIDERS:
        _PROVIDERS.append(module)


def find(obj, kind: str) -> Callable | None:
    """Return the function drawing view `kind` of `obj` (its type's or a base's), or None."""
    while _PROVIDERS:
        importlib.import_module(_PROVIDERS[0])  # a failed import stays listed and is retried
        _PROVIDERS.pop(0)
    for cls in type(obj).__mro__:
        draw = _TABLE.get((cls, kind))
        if draw is not None:
            return draw
    return None


def view(obj, kind: str, *args, **kwargs):
    """Return view `kind` of `obj` drawn by its registered function, or None if it has none.

    None is what a notebook expects from a ``_repr_*_`` method with nothing to show.
    """
    draw = find(obj, kind)
    return None if draw is None else draw(obj, *args, **kwargs)
