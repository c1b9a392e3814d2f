"""The `dharm` command: look at a model, run its kinematics, check it.

Errors print one line (``dharm: error: …``) and exit with code 2; no traceback.
Each topic is one module that adds its commands to `app`; a new topic is a new module
imported below.
"""

from __future__ import annotations

import os
import sys

from dharm.cli import check, kinematics, models, singularity, viz  # noqa: F401  (register commands)
from dharm.cli._common import app
from dharm.errors import DharmError

__all__ = ["app", "main"]


def main() -> None:
    """Entry point of the `dharm` console script."""
    try:
        app()
    except DharmError as exc:
        print(f"dharm: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except Exception as exc:  # a bug in dharm: still one line, and how to see more
        print(
            f"dharm: internal error: {type(exc).__name__}: {exc} (set DHARM_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        if os.environ.get("DHARM_DEBUG"):
            raise
        sys.exit(3)


if __name__ == "__main__":
    main()
