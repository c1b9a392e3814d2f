"""The default tip link of a URDF tree: the end of the arm, gripper and fingers left out.

A URDF of an arm often carries its gripper: finger joints branching off the hand (Panda,
Kinova), or one gripper joint after the wrist (Unitree Z1, SO-100). Those joints are not
the arm's, so the default chain stops before them: a moving joint whose name says it
belongs to a gripper (finger, gripper, jaw, claw, knuckle, thumb), or a mimic joint, is
left out with everything below it, and so is a fixed one that branches off beside
another link (Kinova's fixed fingers beside its end effector). Of the remaining leaves, a side frame whose moving joints are a part
of another leaf's (a UR's ``base`` frame beside ``tool0``) is no candidate. One leaf left
is the tip; several are an error naming them.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from dharm.errors import URDFError

_GRIPPER = re.compile(r"finger|gripper|jaw|claw|knuckle|thumb", re.IGNORECASE)
_MOVING = ("revolute", "continuous", "prismatic")
#: Candidate tip links (and left-out joints) named in an error, at most.
SHOWN = 10


def is_gripper_joint(joint: ET.Element) -> bool:
    """Return whether a URDF joint belongs to a gripper: named so, or a mimic joint."""
    if _GRIPPER.search(joint.get("name") or ""):
        return True
    return any(el.tag.rsplit("}", 1)[-1] == "mimic" for el in joint)


def default_tip(p, child_links: dict, parent_joint: dict, base: str) -> tuple[str, list[str]]:
    """Return the default tip link below `base` and the gripper joints it leaves out.

    Args:
        p: the file, for messages.
        child_links: link name -> names of its child links.
        parent_joint: link name -> the ``<joint>`` element whose child it is.
        base: the chain's base link.

    Raises:
        URDFError: the arm's end is ambiguous (two arms, or two tool frames), naming the
            candidate tip links.
    """
    leaves, left_out = _leaves(child_links, parent_joint, base, prune=True)
    if not any(moving for _, moving in leaves):  # nothing but a gripper: keep it all
        leaves, left_out = _leaves(child_links, parent_joint, base, prune=False)
    sets = [set(moving) for _, moving in leaves]
    tips = [
        leaf
        for (leaf, _), s in zip(leaves, sets, strict=True)
        if not any(s < other for other in sets)
    ]
    if len(tips) == 1:
        return tips[0], left_out
    fingers = f" (gripper joints left out: {_few(left_out)})" if left_out else ""
    raise URDFError(
        f"{p}: the tree branches below link {base!r}: pass tip_link, one of the candidate "
        f"tip links {_few(tips)}{fingers}"
    )


def _few(names: list[str], most: int = SHOWN) -> str:
    # A humanoid has dozens of candidates: the first few keep the message short.
    if len(names) <= most:
        return str(names)
    return str(names[:most])[:-1] + f", … ({len(names)} in all)]"


def _leaves(child_links, parent_joint, base, *, prune):
    """Return [(leaf, moving joint names on its path)] below `base`, and the pruned joints."""
    leaves, left_out, stack = [], [], [(base, ())]
    while stack:
        link, moving = stack.pop()
        kids = []
        for kid in child_links[link]:
            joint = parent_joint[kid]
            if prune and is_gripper_joint(joint):
                if joint.get("type") in _MOVING:
                    left_out.append(joint.get("name"))
                    continue
                if len(child_links[link]) > 1:  # a fixed finger beside the arm's own end
                    continue
            more = (joint.get("name"),) if joint.get("type") in _MOVING else ()
            kids.append((kid, moving + more))
        if not kids:
            leaves.append((link, moving))
        stack.extend(reversed(kids))
    return leaves, left_out
