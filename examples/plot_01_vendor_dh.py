"""
Type a vendor's DH table and check it
=====================================

The ABB IRB 120 in the standard convention, typed from ABB's product specification
(link lengths in metres). dharm checks the table for unit and sign slips, finds the
axis pairs the parallel index must watch from the geometry, and draws the arm with each
joint's frame: the quickest way to spot a flipped α or a reversed joint.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.viz import plot_robot

irb120 = dharm.Robot.from_dh(
    [
        [0, 0.290, 0, -np.pi / 2],
        [-np.pi / 2, 0, 0.270, 0],
        [0, 0, 0.070, -np.pi / 2],
        [0, 0.302, 0, np.pi / 2],
        [0, 0, 0, -np.pi / 2],
        [np.pi, 0.072, 0, 0],
    ],
    convention="standard",
    qlim=np.radians([[-165, 165], [-110, 110], [-110, 70], [-160, 160], [-120, 120], [-400, 400]]),
    name="irb120",
)
print(irb120)
print("findings:", [str(f) for f in irb120.check()] or "none")
print("watched axes:", irb120.watched)

# %%
# The zero pose and a working pose, each joint's z axis drawn as its rotation axis.
fig = plt.figure(figsize=(9, 4.5))
for k, q in enumerate([np.zeros(6), np.radians([30, 20, -30, 40, 60, 0])]):
    ax = fig.add_subplot(1, 2, k + 1, projection="3d")
    plot_robot(irb120, q, ax=ax, frame_size=0.06)
    ax.set_title(f"q = {np.degrees(q).round().astype(int).tolist()} deg")
plt.tight_layout()

# %%
# The same arm in the modified (Craig) convention must give the same tool poses:
# `to_dh` re-describes the chain, and FK of both agrees on random configurations.
modified = irb120.to_dh(convention="modified")
Q = irb120.random_q(1000, seed=0)
gap = np.abs(irb120.fk(Q) - modified.fk(Q)).max()
print("modified DH table [rad, m]:")
print(np.round(modified.dh.rows, 4))
print(f"largest FK difference over 1000 configurations: {gap:.1e}")
