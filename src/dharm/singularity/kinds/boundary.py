"""What no other kind explains: a boundary of the workspace set by some joints together."""

from __future__ import annotations

from dharm.singularity.kinds.base import Reading, Scene


class Boundary:
    """The joints left, set together (the tool at an edge of what they can reach)."""

    name = "workspace boundary"

    def read(self, scene: Scene, left: tuple[int, ...]) -> Reading | None:
        if not left:
            if scene.cause:
                return None
            return Reading("workspace boundary", "no joint-value condition (see the example)", ())
        values = ", ".join(scene.value(k) for k in left)
        return Reading("workspace boundary", values + (" together" if len(left) > 1 else ""), left)
