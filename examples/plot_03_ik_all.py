"""
Every IK solution, and the nearest one
======================================

A UR5 reaches most poses in eight ways (shoulder left/right, elbow up/down, wrist
flipped or not). `ik_all` returns every verified solution inside the limits, nearest to
a reference first; `ik` picks the one nearest the current configuration.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.viz import plot_robot

robot = dharm.load("ur5")
q_now = np.radians([10, -100, 90, -80, -90, 0])
T = robot.fk(np.radians([20, -110, 100, -70, -80, 10]))  # a pose near q_now

solutions = robot.ik_all(T, q_now)
print(f"{len(solutions)} distinct solutions, nearest to q_now first")
best = robot.ik(T, q_now)
print("robot.ik from q_now:", np.degrees(best.q).round(1), best.success)

# %%
# The first eight distinct solutions, each reaching the same tool pose.
distinct = solutions[:8]
fig = plt.figure(figsize=(10, 5))
for k, q in enumerate(distinct):
    ax = fig.add_subplot(2, 4, k + 1, projection="3d")
    plot_robot(robot, q, ax=ax, frames=False)
    err = np.abs(robot.fk(q) - T).max()
    ax.set_title(f"#{k + 1}: |ΔT| {err:.0e}", fontsize=8)
    ax.set_axis_off()
plt.tight_layout()
