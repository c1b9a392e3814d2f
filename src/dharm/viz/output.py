"""Figures to files: pyplot on a backend that needs no display, and PNGs written whole."""

from __future__ import annotations

from pathlib import Path

__all__ = ["pyplot", "write_png"]


def pyplot():
    """Return ``matplotlib.pyplot`` on the Agg backend, which draws without a display."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def write_png(fig, path, *, dpi: int = 110) -> Path:
    """Write the matplotlib figure `fig` at `path` (a PNG for ``.png``), close it; return the path.

    The file is whole or absent (written under a temporary name, then renamed); the
    figure is closed either way. Raises OutputError when `path` cannot be written.
    """
    import matplotlib.pyplot as plt

    from dharm.io.atomic import atomic_path

    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi)  # the format follows the suffix
    finally:
        plt.close(fig)
    return Path(path)
