"""
Screen, replan and track a path
===============================

A straight line for a UR5 that passes close to its wrist singularity (J5 = 0). The
screen flags it ahead of time; the guarded tracker keeps every joint inside its speed
limit where a plain pseudo-inverse would whip the wrist.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.motion import line, screen, track

robot = dharm.load("ur5")
q0 = np.radians([0, -90, 90, -90, 3, 0])  # the wrist nearly stretched: J5 = 3°
T0 = robot.fk(q0)
T1 = T0.copy()
T1[:3, 3] += [0.0, 0.12, 0.0]
path = line(T0, T1, duration=1.0, dt=0.001)

report = screen(robot, path, q0)
print(report.verdict, "| first warning at sample", report.first_warning)

plain = track(robot, path, q0, controller="pinv")
guarded = track(robot, path, q0, controller="guarded")
for tr in (plain, guarded):
    print(
        f"{tr.controller:8s} peak |q̇|/q̇max {tr.peak_speed_ratio:8.2f}   "
        f"position error ≤ {tr.peak_pos_error * 1e3:.3f} mm"
    )

# %%
# Joint speeds of both controllers against the limit (dashed).
fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), sharey=False)
for ax, tr in zip(axes, (plain, guarded), strict=True):
    ax.plot(tr.t[: len(tr.qd)], np.abs(tr.qd) / robot.qd_max)
    ax.axhline(1.0, ls="--", color="k")
    ax.set_yscale("log")
    ax.set_title(tr.controller)
    ax.set_xlabel("t [s]")
axes[0].set_ylabel("|q̇| / q̇max")
plt.tight_layout()
