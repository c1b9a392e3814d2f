"""URDF import and export: the serial chain of a URDF file as a Robot, and any Robot as URDF.

Import compiles the chain from `base_link` to `tip_link` into the canonical form
``F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n``: each moving joint's ``<origin>`` is
followed by a fixed rotation that turns its axis onto z, and the inverse of that rotation
starts the next fixed transform, so every physical link frame is unchanged. Fixed joints
fold into the neighbouring fixed transforms. Only the chain's joints are read in detail
(axis, limits, mimic); the rest of the tree only has to be a well-formed tree.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from dharm.errors import InputError, URDFError
from dharm.io.fields import MAX_LENGTH, MAX_MAGNITUDE, shown, strict_float
from dharm.io.urdf_tip import default_tip
from dharm.robot import DEFAULT_SPEED, PRISMATIC, REVOLUTE, Robot
from dharm.se3 import as_xyz_rpy, pose

_MOVING = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}
_RX_PI = np.diag([1.0, -1.0, -1.0])
#: Limits of a continuous joint that gives none [rad].
_CONTINUOUS = (-math.pi, math.pi)


# ----------------------------------------------------------------------------- import
def load_urdf(
    path,
    *,
    base_link: str | None = None,
    tip_link: str | None = None,
    default_limits: tuple[float, float] | None = None,
) -> Robot:
    """Return the serial chain of the URDF file `path` from `base_link` to `tip_link`.

    `base_link` defaults to the tree's root link, `tip_link` to the end of the arm
    below it: the single leaf once gripper joints (named finger, gripper, jaw, ...; or
    mimic joints) and what hangs below them are left out, as the description says
    (`dharm.io.urdf_tip`); an arm with two ends (two arms, two tool frames) needs
    `tip_link`, and the error names the candidates. Revolute, continuous and prismatic joints
    with any axis become the robot's joints (named as in the file); fixed joints fold
    into the fixed transforms. Limits are read from ``<limit lower upper velocity>``
    [rad, m, rad/s, m/s]. A revolute or prismatic joint needs lower and upper (as
    urdfdom requires its ``<limit>``): one without them is an error naming the joint,
    unless `default_limits` (lo, hi) [rad or m] is given, e.g. ``(-math.pi, math.pi)``,
    to use for such joints. A continuous joint without lower/upper gets [-π, π] rad; a
    missing velocity gets dharm's default speed (`dharm.robot.DEFAULT_SPEED`). Numbers
    are read strictly (``1_0``, ``inf`` and ``nan`` are errors), and lengths beyond
    `dharm.io.fields.MAX_LENGTH` are refused. Every problem raises `URDFError` naming
    the file and the element.
    """
    fallback = _check_default_limits(default_limits)
    p = Path(path)
    root = _read_xml(p)
    tree = _Tree(p, root)
    base = base_link if base_link is not None else tree.root_link()
    tree.require_link(base, "base link")
    left_out: list[str] = []
    if tip_link is None:
        tip_link, left_out = default_tip(p, tree.child_links, tree.parent_joint, base)
    tip = tip_link
    tree.require_link(tip, "tip link")
    chain = tree.path(base, tip)

    names, types, qlim, qd_max, F = [], [], [], [], []
    T = np.eye(4)  # fixed transform accumulated since the last moving joint
    for joint in chain:
        kind = joint.get("type")
        origin = _origin(p, joint)
        if kind == "fixed":
            T = T @ origin
            continue
        jname = joint.get("name")
        if kind not in _MOVING:
            raise URDFError(
                f"{p}: joint {jname!r} on the chain {base!r} → {tip!r} has type {kind!r}: "
                "expected revolute, continuous, prismatic or fixed"
            )
        if _child(joint, "mimic") is not None:
            raise URDFError(
                f"{p}: joint {jname!r} on the chain {base!r} → {tip!r} is a mimic joint: "
                "mimic joints are not supported on the chain"
            )
        A = np.eye(4)
        A[:3, :3] = _align_z(_axis(p, joint))
        F.append(T @ origin @ A)
        T = A.T.copy()
        joint_type = _MOVING[kind]
        names.append(jname)
        types.append(joint_type)
        lo_hi, speed = _limits(p, joint, kind, joint_type, fallback)
        qlim.append(lo_hi)
        qd_max.append(speed)
    F.append(T)
    if not names:
        raise URDFError(
            f"{p}: the chain {base!r} → {tip!r} has no moving joint: expected at least one "
            "revolute, continuous or prismatic joint between base and tip link"
        )
    name = root.get("name") or p.stem
    n = len(names)
    return Robot(
        name=name,
        joint_names=tuple(names),
        joint_types=tuple(types),
        qlim=np.array(qlim),
        qd_max=np.array(qd_max),
        F=np.array(F),
        base=np.eye(4),
        tool=np.eye(4),
        directions=np.ones(n),
        dh=None,
        description=f"{name}: {n}-joint chain {base} → {tip} of a URDF file"
        + (f" (gripper joints {', '.join(left_out)} left out)" if left_out else ""),
        source=f"URDF {p} ({base} → {tip})",
    )


def _local(tag) -> str:
    # Tolerate a default XML namespace on URDF elements.
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _children(el: ET.Element, name: str) -> list[ET.Element]:
    return [c for c in el if _local(c.tag) == name]


def _child(el: ET.Element, name: str) -> ET.Element | None:
    found = _children(el, name)
    return found[0] if found else None


def _read_xml(p: Path) -> ET.Element:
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
    if _local(root.tag) != "robot":
        raise URDFError(f"{p}: expected a <robot> root element, got <{_local(root.tag)}>")
    return root


class _Tree:
    """The kinematic tree of a URDF file: links, joints, and parent links."""

    def __init__(self, p: Path, root: ET.Element):
        self.p = p
        self.links: list[str] = []
        for link in _children(root, "link"):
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
        for joint in _children(root, "joint"):
            jname = joint.get("name")
            if not jname:
                raise URDFError(f"{p}: a <joint> has no name: expected <joint name='...'>")
            if jname in joint_names:
                raise URDFError(f"{p}: joint {jname!r} is defined twice: expected unique names")
            joint_names.add(jname)
            ends = []
            for end in ("parent", "child"):
                el = _child(joint, end)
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
            k = _child(joint, "parent").get("link")
        return chain[::-1]

    def _below(self, base: str) -> list[str]:
        out, stack = [], list(self.child_links[base])
        while stack:
            k = stack.pop()
            out.append(k)
            stack.extend(self.child_links[k])
        return out


def _numbers(p: Path, joint: ET.Element, tag: str, attr: str, default: str) -> np.ndarray:
    el = _child(joint, tag)
    text = default if el is None else el.get(attr, default)
    values = [strict_float(s) for s in text.split()]
    if len(values) != 3 or None in values:
        raise URDFError(
            f"{p}: joint {joint.get('name')!r} <{tag} {attr}>: "
            f"expected 3 finite decimal numbers, got {shown(text)}"
        )
    return np.array(values, dtype=np.float64)


def _origin(p: Path, joint: ET.Element) -> np.ndarray:
    xyz = _numbers(p, joint, "origin", "xyz", "0 0 0")
    if np.abs(xyz).max() > MAX_LENGTH:
        raise URDFError(
            f"{p}: joint {joint.get('name')!r} <origin xyz>: {xyz.tolist()} m is no robot's "
            f"size: expected at most {MAX_LENGTH:g} m in magnitude"
        )
    rpy = _numbers(p, joint, "origin", "rpy", "0 0 0")
    return pose(xyz, rpy=rpy)


def _axis(p: Path, joint: ET.Element) -> np.ndarray:
    a = _numbers(p, joint, "axis", "xyz", "1 0 0")  # URDF's default axis is x
    # Scale before the norm: |(1e200, 1e200, 0)| overflows, and 1e-200 components underflow.
    big = np.abs(a).max()
    if big == 0.0:
        raise URDFError(
            f"{p}: joint {joint.get('name')!r} <axis xyz>: "
            f"expected a non-zero direction, got {a.tolist()}"
        )
    a = a / big
    return a / np.linalg.norm(a)


def _align_z(a: np.ndarray) -> np.ndarray:
    """Return R (3, 3) with R·z = a (unit): identity for +z, Rx(π) for -z."""
    # Rotate in the hemisphere a_z ≥ 0 (Rodrigues' minimal rotation is stable there),
    # and reach the lower hemisphere through Rx(π).
    flip = _RX_PI if a[2] < 0 else np.eye(3)
    x, y, c = flip @ a
    K = np.array([[0.0, 0.0, x], [0.0, 0.0, y], [-x, -y, 0.0]])
    return flip @ (np.eye(3) + K + K @ K / (1.0 + c))


def _check_default_limits(default_limits):
    if default_limits is None:
        return None
    try:
        lo, hi = (float(v) for v in default_limits)
    except (TypeError, ValueError):
        raise InputError(
            f"default_limits: expected (lower, upper) [rad or m], got {shown(default_limits)}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise InputError(
            f"default_limits: expected finite lower ≤ upper [rad or m], got ({lo}, {hi})"
        )
    return lo, hi


def _limits(p: Path, joint: ET.Element, kind: str, joint_type: str, fallback):
    jname = joint.get("name")
    el = _child(joint, "limit")
    attrs = {} if el is None else el.attrib
    bound = MAX_LENGTH if joint_type == PRISMATIC else MAX_MAGNITUDE
    values = {}
    for key in ("lower", "upper", "velocity"):
        if key in attrs:
            x = strict_float(attrs[key])
            if x is None:
                raise URDFError(
                    f"{p}: joint {jname!r} <limit {key}>: "
                    f"expected a finite decimal number, got {shown(attrs[key])}"
                )
            if abs(x) > bound:
                raise URDFError(
                    f"{p}: joint {jname!r} <limit {key}>: expected a magnitude of at most "
                    f"{bound:g}, got {x:g}"
                )
            values[key] = x
    if "lower" in values and "upper" in values:
        lo, hi = values["lower"], values["upper"]
    elif kind == "continuous":
        lo, hi = _CONTINUOUS
    elif fallback is not None:
        lo, hi = values.get("lower", fallback[0]), values.get("upper", fallback[1])
    else:
        missing = "no <limit> element" if el is None else "<limit> without lower and upper"
        raise URDFError(
            f"{p}: joint {jname!r} is {kind} with {missing}: expected "
            f'<limit lower="…" upper="…" velocity="…"/> [rad or m] (urdfdom refuses it too); '
            "pass default_limits=(lo, hi) to load such joints with those limits"
        )
    if lo > hi:
        raise URDFError(
            f"{p}: joint {jname!r} <limit>: expected lower ≤ upper, got lower={lo}, upper={hi}"
        )
    speed = values.get("velocity", DEFAULT_SPEED[joint_type])
    if speed <= 0:
        raise URDFError(
            f"{p}: joint {jname!r} <limit velocity>: expected a positive joint speed "
            f"[rad/s or m/s], got {attrs['velocity']!r}"
        )
    return (lo, hi), speed


# ----------------------------------------------------------------------------- export
def write_urdf(robot: Robot, path) -> Path:
    """Write `robot` as a URDF file: links base_link, link1…linkN, tool0; joints about z.

    Joint i (named as in the robot) goes from link i-1 to link i with ``<origin>`` F_{i-1}
    and axis 0 0 1; a fixed joint carries F_n to ``tool0``. Base, tool and joint
    directions are already inside F, so the file reproduces `robot.fk` exactly.
    Limits [rad or m] and speeds [rad/s or m/s] are written; effort is unknown and
    written as 0. Returns the path.
    """
    p = Path(path)
    root = ET.Element("robot", name=robot.name)
    note = f" written by dharm: {robot!r}; SI units (m, rad, m/s, rad/s) "
    root.append(ET.Comment(note.replace("--", "- -")))  # "--" is not allowed in a comment
    links = ["base_link", *(f"link{i + 1}" for i in range(robot.n)), "tool0"]
    for lname in links:
        ET.SubElement(root, "link", name=lname)
    for i, (jname, kind) in enumerate(zip(robot.joint_names, robot.joint_types, strict=True)):
        joint = _joint_element(root, jname, kind, links[i], links[i + 1], robot.F[i])
        ET.SubElement(joint, "axis", xyz="0 0 1")
        lo, hi = robot.qlim[i]
        speed = _fmt(robot.qd_max[i])
        ET.SubElement(joint, "limit", lower=_fmt(lo), upper=_fmt(hi), velocity=speed, effort="0")
    tool_joint = "tool0_joint"
    while tool_joint in robot.joint_names:
        tool_joint += "_"
    _joint_element(root, tool_joint, "fixed", links[-2], links[-1], robot.F[-1])
    ET.indent(root)
    from dharm.io.atomic import atomic_path

    with atomic_path(p, error=URDFError) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    return p


def _joint_element(root, name, kind, parent, child, T) -> ET.Element:
    joint = ET.SubElement(root, "joint", name=name, type=kind)
    xyz, rpy = _xyz_rpy(T)
    ET.SubElement(joint, "origin", xyz=" ".join(map(_fmt, xyz)), rpy=" ".join(map(_fmt, rpy)))
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    return joint


def _fmt(v) -> str:
    # repr of a Python float round-trips exactly; "+ 0.0" writes -0.0 as 0.0.
    return repr(float(v) + 0.0)


def _xyz_rpy(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (xyz [m], rpy [rad]) of T whose pose() reproduces T to rounding."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Gimbal lock detected")
        xyz, rpy = as_xyz_rpy(T)
    if np.abs(pose(xyz, rpy=rpy)[:3, :3] - T[:3, :3]).max() <= 1e-15:
        return xyz, rpy
    # Within ~1e-7 rad of pitch = ±π/2 scipy treats the rotation as gimbal-locked and
    # sets yaw to zero, which moves the pose by up to that much. Take pitch and yaw from
    # the first column, then roll from what they leave: exact to rounding.
    R = T[:3, :3]
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    yaw = math.atan2(R[1, 0], R[0, 0])
    M = pose(rpy=(0.0, pitch, yaw))[:3, :3].T @ R
    return xyz, np.array([math.atan2(M[2, 1], M[2, 2]), pitch, yaw])
