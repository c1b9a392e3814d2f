"""The kinematic tree of a URDF file: its XML read safely, links, joints and parent links."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from dharm.errors import URDFError
from dharm.io.fields import shown

__all__ = ["Tree", "element", "elements", "local_name", "read_xml"]


def local_name(tag) -> str:
    """Return an element's tag without its namespace ("" for a comment)."""
    # Tolerate a default XML namespace on URDF elements.
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def elements(el: ET.Element, name: str) -> list[ET.Element]:
    """Return the children of `el` named `name` (any namespace)."""
    return [c for c in el if local_name(c.tag) == name]


def element(el: ET.Element, name: str) -> ET.Element | None:
    """Return the first child of `el` named `name`, or None."""
    found = elements(el, name)
    return found[0] if found else None


def read_xml(p: Path) -> ET.Element:
    """Return the <robot> root element of the file `p`; URDFError names what is wrong."""
    try:
        root = ET.parse(p).getroot()
    except OSError as exc:
        raise URDFError(f"{p}: cannot read the URDF file ({exc.strerror or exc})") from None
    except ET.ParseError as exc:
        line, col = exc.position
        raise URDFError(
            f"{p}: not valid XML at line {line}, column {col + 1}: {shown(str(exc))}"
        ) from None
    except (LookupError, ValueError, UnicodeError) as exc:  # encoding="bogus" and the like
        raise URDFError(f"{p}: cannot decode the URDF file ({shown(str(exc))})") from None
    except RecursionError:
        raise URDFError(f"{p}: elements nested too deeply to be a URDF file") from None
    if local_name(root.tag) != "robot":
        raise URDFError(f"{p}: expected a <robot> root element, got <{local_name(root.tag)}>")
    return root


class Tree:
    """The kinematic tree of a URDF file: links, joints, and parent links."""

    def __init__(self, p: Path, root: ET.Element):
        self.p = p
        self.links: list[str] = []
        for link in elements(root, "link"):
            lname = link.get("name")
            if not lname:
                raise URDFError(f"{p}: a <link> has no name: expected <link name='...'>")
            if lname in self.links:
                raise URDFError(f"{p}: link {lname!r} is defined twice: expected unique link names")
            self.links.append(lname)
        known = set(self.links)
        self.parent_joint: dict[str, ET.Element] = {}  # child link -> joint
        self.child_links: dict[str, list[str]] = {k: [] for k in self.links}
        joint_names = set()
        for joint in elements(root, "joint"):
            jname = joint.get("name")
            if not jname:
                raise URDFError(f"{p}: a <joint> has no name: expected <joint name='...'>")
            if jname in joint_names:
                raise URDFError(f"{p}: joint {jname!r} is defined twice: expected unique names")
            joint_names.add(jname)
            ends = []
            for end in ("parent", "child"):
                el = element(joint, end)
                lname = el.get("link") if el is not None else None
                if lname is None:
                    raise URDFError(f"{p}: joint {jname!r}: expected a <{end} link='...'> element")
                if lname not in known:
                    raise URDFError(
                        f"{p}: joint {jname!r}: {end} link {lname!r} does not exist: "
                        f"expected one of the file's <link> names"
                    )
                ends.append(lname)
            parent, child = ends
            if child in self.parent_joint:
                other = self.parent_joint[child].get("name")
                raise URDFError(
                    f"{p}: link {child!r} has two parents (joints {other!r} and {jname!r}): "
                    "expected a tree, each link the child of at most one joint"
                )
            self.parent_joint[child] = joint
            self.child_links[parent].append(child)
        self.roots = [k for k in self.links if k not in self.parent_joint]
        reached, stack = set(), list(self.roots)
        while stack:
            k = stack.pop()
            reached.add(k)
            stack.extend(self.child_links[k])
        cyclic = [k for k in self.links if k not in reached]
        if cyclic:
            raise URDFError(f"{p}: links {cyclic} form a cycle: expected a tree of links")

    def root_link(self) -> str:
        if len(self.roots) != 1:
            raise URDFError(
                f"{self.p}: expected one root link, got {self.roots or 'none'}: "
                "pass base_link to choose the chain's base"
            )
        return self.roots[0]

    def require_link(self, name: str, what: str) -> None:
        if name not in self.child_links:
            known = self.links
            raise URDFError(f"{self.p}: {what} {name!r} does not exist: expected one of {known}")

    def path(self, base: str, tip: str) -> list[ET.Element]:
        chain, k = [], tip
        while k != base:
            joint = self.parent_joint.get(k)
            if joint is None:
                below = self._below(base)
                raise URDFError(
                    f"{self.p}: tip link {tip!r} is not below base link {base!r}: "
                    f"expected one of {below}"
                )
            chain.append(joint)
            k = element(joint, "parent").get("link")
        return chain[::-1]

    def _below(self, base: str) -> list[str]:
        out, stack = [], list(self.child_links[base])
        while stack:
            k = stack.pop()
            out.append(k)
            stack.extend(self.child_links[k])
        return out
