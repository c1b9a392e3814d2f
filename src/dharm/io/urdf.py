"""URDF import: the serial chain of a URDF file as a Robot (export: `dharm.io.urdf_write`).

Import compiles the chain from `base_link` to `tip_link` into the canonical form
``F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n``: each moving joint's ``<origin>`` is
followed by a fixed rotation that turns its axis onto z, and the inverse of that rotation
starts the next fixed transform, so every physical link frame is unchanged. Fixed joints
fold into the neighbouring fixed transforms. Only the chain's joints are read in detail
(axis, limits, mimic); the rest of the tree only has to be a well-formed tree.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from dharm.checks import check_pair
from dharm.errors import InputError, URDFError
from dharm.io.fields import MAX_LENGTH, MAX_MAGNITUDE, shown, strict_float
from dharm.io.urdf_tip import default_tip
from dharm.io.urdf_tree import Tree, element, read_xml
from dharm.io.urdf_write import write_urdf  # noqa: F401  (dharm.io.urdf.write_urdf stays importable)
from dharm.robot import DEFAULT_SPEED, PRISMATIC, REVOLUTE, Robot
from dharm.se3 import pose

_MOVING = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}
_RX_PI = np.diag([1.0, -1.0, -1.0])
#: Limits of a continuous joint that gives none [rad].
_CONTINUOUS = (-math.pi, math.pi)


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
    root = read_xml(p)
    tree = Tree(p, root)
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
        if element(joint, "mimic") is not None:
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


def _numbers(p: Path, joint: ET.Element, tag: str, attr: str, default: str) -> np.ndarray:
    el = element(joint, tag)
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
    lo, hi = check_pair(default_limits, name="default_limits", expected="(lower, upper) [rad or m]")
    if lo > hi:
        raise InputError(f"default_limits: expected lower ≤ upper [rad or m], got ({lo}, {hi})")
    return lo, hi


def _limits(p: Path, joint: ET.Element, kind: str, joint_type: str, fallback):
    jname = joint.get("name")
    el = element(joint, "limit")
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
