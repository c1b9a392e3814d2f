"""URDF export: any Robot as a URDF file whose chain reproduces `robot.fk` exactly."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from dharm.errors import URDFError
from dharm.robot import Robot
from dharm.se3 import as_xyz_rpy, pose

__all__ = ["write_urdf"]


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
