"""
Load a URDF and compare it with pinocchio
=========================================

The UR5 URDF of `example-robot-data` loaded by dharm and by pinocchio, an independent
implementation: their tool poses agree to machine precision over random configurations.
"""

import sysconfig
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin

import dharm

share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
urdf = share / "robots/ur_description/urdf/ur5_robot.urdf"
robot = dharm.Robot.from_urdf(urdf, base_link="base_link", tip_link="tool0")
print(robot, robot.joint_names)

model = pin.buildModelFromUrdf(str(urdf))
data = model.createData()
tool = model.getFrameId("tool0")

Q = robot.random_q(500, seed=1)
errors = []
for q in Q:  # pinocchio takes one configuration per call
    pin.framesForwardKinematics(model, data, q)
    errors.append(np.abs(data.oMf[tool].homogeneous - robot.fk(q)).max())
errors = np.array(errors)
print(f"largest pose difference over {len(Q)} configurations: {errors.max():.1e}")

fig, ax = plt.subplots(figsize=(6, 3))
ax.hist(np.log10(np.maximum(errors, 1e-17)), bins=30)
ax.set_xlabel("log10 of the largest pose-matrix difference [m or -]")
ax.set_ylabel("configurations")
ax.set_title("dharm vs pinocchio, UR5 URDF")
plt.tight_layout()
