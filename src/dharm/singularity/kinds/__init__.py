"""Kinds of singular family: what causes a singular configuration, in the arm's words.

A family's cause is a joint condition (found by `dharm.singularity.families`: the
fewest joints whose values alone make the arm singular, whatever the others) and the
geometry at an example. Each kind is one file with one class implementing `Kind` (in `base`, with the `Scene` it reads); they
are asked in the order of `KINDS`, and each explains the joints of the condition it
accounts for, so that a family explained by several is named by all of them
(``shoulder + wrist: J2 = 0°, J6 = 0° (J1 ∥ J3, J5 ∥ J7)``). Adding a kind is adding a
file and a line to `KINDS`.
"""

from __future__ import annotations

from dharm.singularity.kinds.alignment import Alignment
from dharm.singularity.kinds.base import Kind, Reading, Scene
from dharm.singularity.kinds.boundary import Boundary
from dharm.singularity.kinds.elbow import Elbow
from dharm.singularity.kinds.shoulder import Shoulder

#: Alignments first (they explain the joints that set them), then a stretched or folded
#: elbow, the wrist centre over the shoulder, and what is left: a boundary.
KINDS: tuple[Kind, ...] = (Alignment(), Elbow(), Shoulder(), Boundary())


def classify(scene: Scene) -> tuple[str, str]:
    """Return (kind, name) of the family at `scene`, e.g. ("wrist", "wrist: J5 = 0° (J4 ∥ J6)")."""
    left = tuple(scene.cause)
    readings: list[Reading] = []
    for kind in KINDS:
        while left or not readings:
            r = kind.read(scene, left)
            if r is None:
                break
            readings.append(r)
            left = tuple(i for i in left if i not in r.explains)
            if not r.explains:
                break
    kinds = []
    for r in readings:
        if r.kind not in kinds:
            kinds.append(r.kind)
    label = " + ".join(kinds)
    if len(kinds) == 1:
        return label, f"{label}: " + " and ".join(r.text for r in readings)
    return label, f"{label}: " + "; ".join(f"{r.kind} {r.text}" for r in readings)


__all__ = ["KINDS", "Kind", "Reading", "Scene", "classify"]
