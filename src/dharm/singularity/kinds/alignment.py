"""Two joint axes lined up by the joints between them: a wrist, shoulder or elbow alignment."""

from __future__ import annotations

from dharm.singularity.kinds.base import Reading, Scene
from dharm.singularity.kinds.elbow import stretch


class Alignment:
    """Axes i and j lined up, set by joints between them that are in the condition.

    Named by where the pair sits: both in the wrist (the last three joints, two on an
    arm of fewer than six), "wrist"; both among the first three, or the first axis with
    any other (the wrist over the base axis), "shoulder"; across the middle, "elbow"
    (stretched or folded).
    """

    name = "alignment"

    def read(self, scene: Scene, left: tuple[int, ...]) -> Reading | None:
        pairs = sorted(scene.aligned, key=lambda p: (len(scene.between(*p)), p))
        for i, j in pairs:
            by = scene.between(i, j)
            if not by or not set(by) <= set(left):
                continue
            values = ", ".join(scene.value(k) for k in by)
            if i >= scene.wrist_from:
                kind, note = "wrist", scene.pair(i, j)
            elif j <= 2 or i == 0:
                kind, note = "shoulder", scene.pair(i, j)
            else:
                kind = "elbow"
                how = stretch(scene, by[0]) if len(by) == 1 else ""
                note = f"{how}; {scene.pair(i, j)}" if how else scene.pair(i, j)
            return Reading(kind, f"{values} ({note})", by)
        return None
