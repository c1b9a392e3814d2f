"""Arms the models and the other tests do not use: vendor DH tables typed in, URDF chains.

Each table is typed from the maker's published dimensions (the numbers on the
dimension drawing of the product specification, as tabulated in the sources cited),
with the maker's joint ranges; nothing here is read from dharm's own model files.
"""

from __future__ import annotations

import math
import sysconfig
from pathlib import Path

import numpy as np

import dharm

DEG = math.pi / 180


def _mdh(rows_mm_deg, limits_deg, name, *, tool_mm=0.0):
    # Modified DH rows (alpha_{i-1} [deg], a_{i-1} [mm], d_i [mm], theta offset [deg]).
    r = np.array(rows_mm_deg, float)
    table = np.c_[r[:, 3] * DEG, r[:, 2] / 1e3, r[:, 1] / 1e3, r[:, 0] * DEG]
    tool = dharm.se3.pose([0, 0, tool_mm / 1e3])
    return dharm.Robot.from_dh(
        table,
        convention="modified",
        qlim=np.array(limits_deg, float) * DEG,
        tool=tool,
        name=name,
    )


def irb120():
    # ABB IRB 120 product specification (3HAC035960-001), dimension drawing: J2 290 mm
    # above the base, upper arm 270, elbow offset 70, forearm 302, wrist to flange 72;
    # the same numbers as the modified DH table of robotkinematicscatalogue 1.1.2
    # (ABB_IRB_120.py). Axis ranges ±165, ±110, -90/+70, ±160, ±120, ±400 deg.
    return _mdh(
        [[0, 0, 290, 0], [-90, 0, 0, -90], [0, 270, 0, 0], [-90, 70, 302, 0], [90, 0, 0, 0],
         [-90, 0, 72, 180]],
        [[-165, 165], [-110, 110], [-90, 70], [-160, 160], [-120, 120], [-400, 400]],
        "irb120",
    )  # fmt: skip


def kr6_r900():
    # KUKA KR 6 R900 sixx (KR AGILUS), specification p. 5 dimensions 400, 25, 455, 35,
    # 420, 80 mm (as used by msstachnik/KCT3p0 KukaGuiInit_V4.m, quoting the KUKA
    # documentation); standard DH with KUKA's joint directions folded into the signs.
    # Axis ranges ±170, -190/+45, -120/+156, ±185, ±120, ±350 deg.
    table = np.array(
        [
            [0, 0.400, 0.025, -90],
            [0, 0, 0.455, 0],
            [-90, 0, 0.035, -90],
            [0, 0.420, 0, 90],
            [0, 0, 0, -90],
            [0, 0.080, 0, 0],
        ]
    )
    table[:, [0, 3]] *= DEG
    lim = [[-170, 170], [-190, 45], [-120, 156], [-185, 185], [-120, 120], [-350, 350]]
    return dharm.Robot.from_dh(table, qlim=np.array(lim) * DEG, name="kr6_r900")


def lr_mate_200id():
    # FANUC LR Mate 200iD, specification dimension drawing: J2 330 mm above the base,
    # J1-J2 offset 50, upper arm 330, J3-J4 offset 35, forearm 335, wrist to flange 80.
    # Axis ranges ±170, -100/+145, -70/+205 (as J3 reads, not FANUC's J2/J3 coupling),
    # ±190, ±125, ±360 deg.
    return _mdh(
        [[0, 0, 330, 0], [-90, 50, 0, -90], [0, 330, 0, 0], [-90, 35, 335, 0], [90, 0, 0, 0],
         [-90, 0, 80, 0]],
        [[-170, 170], [-100, 145], [-70, 205], [-190, 190], [-125, 125], [-360, 360]],
        "lr_mate_200id",
    )  # fmt: skip


def gp7():
    # Yaskawa Motoman GP7, specification: L-axis 330 mm above the base, S-L offset 40,
    # L-U 445, U offset 40, U-B 440, B to flange 80 (the modified DH table of
    # robotKinematics' YaskawaGP7). Axis ranges S ±170, L -65/+145, U -70/+190, R ±190,
    # B ±135, T ±360 deg.
    return _mdh(
        [[0, 0, 330, 0], [-90, 40, 0, -90], [0, 445, 0, 0], [-90, 40, 440, 0], [90, 0, 0, 0],
         [-90, 0, 80, 0]],
        [[-170, 170], [-65, 145], [-70, 190], [-190, 190], [-135, 135], [-360, 360]],
        "gp7",
    )  # fmt: skip


def tx2_60l():
    # Stäubli TX2-60L, dimension drawing (the axis points of compas_fab's
    # Staubli_TX2_60L kinematics): J2 375 mm above the base, shoulder offset 20 along
    # J2, upper arm 400, forearm 450, wrist to flange 70. Axis ranges ±180, ±127.5,
    # ±142.5, ±270, -121/+133.5, ±270 deg.
    table = np.array(
        [
            [0, 0.375, 0, -90],
            [-90, 0, 0.400, 0],
            [90, 0.020, 0, 90],
            [0, 0.450, 0, -90],
            [0, 0, 0, 90],
            [0, 0.070, 0, 0],
        ]
    )
    table[:, [0, 3]] *= DEG
    lim = [[-180, 180], [-127.5, 127.5], [-142.5, 142.5], [-270, 270], [-121, 133.5], [-270, 270]]
    return dharm.Robot.from_dh(table, qlim=np.array(lim) * DEG, name="tx2_60l")


def gen3():
    # Kinova Gen3 7-DoF, User Guide, "Classic DH parameters" table: alpha = π/2 on every
    # joint (π on the base and the last frame), a = 0, d = -(0.1564 + 0.1284),
    # -(0.0054 + 0.0064), -(0.2104 + 0.2104), -(0.0064 + 0.0064), -(0.2084 + 0.1059), 0,
    # -(0.1059 + 0.0615) m, theta offsets 0, π, π, π, π, π, π; base frame Rx(π).
    # Ranges: J2 ±128.9, J4 ±147.8, J6 ±120.3 deg, the others continuous (taken ±180).
    d = [-(0.1564 + 0.1284), -(0.0054 + 0.0064), -(0.2104 + 0.2104), -(0.0064 + 0.0064),
         -(0.2084 + 0.1059), 0.0, -(0.1059 + 0.0615)]  # fmt: skip
    theta = [0, math.pi, math.pi, math.pi, math.pi, math.pi, math.pi]
    alpha = [math.pi / 2] * 6 + [math.pi]
    table = np.c_[theta, d, np.zeros(7), alpha]
    lim = np.array([180, 128.9, 180, 147.8, 180, 120.3, 180]) * DEG
    base = dharm.se3.pose([0, 0, 0], rpy=[math.pi, 0, 0])
    return dharm.Robot.from_dh(table, qlim=np.c_[-lim, lim], base=base, name="gen3")


VENDOR = {
    "irb120": irb120,
    "kr6_r900": kr6_r900,
    "lr_mate_200id": lr_mate_200id,
    "gp7": gp7,
    "tx2_60l": tx2_60l,
    "gen3": gen3,
}

ROBOTS_DIR = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"

#: URDF chains no other test loads: file, base link, tip link.
URDF = {
    "tiago_arm": ("tiago_description/robots/tiago_no_hand.urdf", "torso_lift_link", "arm_7_link"),
    "baxter_left": ("baxter_description/urdf/baxter.urdf", "left_arm_mount", "left_hand_link"),
    "talos_left": ("talos_data/robots/talos_left_arm.urdf", None, "arm_left_7_link"),
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "base_link", "tool0"),
    "so101": ("so_arm_description/urdf/so101.urdf", None, "gripper_frame_link"),
}


def urdf_arm(key):
    path, base, tip = URDF[key]
    return dharm.Robot.from_urdf(ROBOTS_DIR / path, base_link=base, tip_link=tip)
