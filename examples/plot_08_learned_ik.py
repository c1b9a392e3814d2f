"""
A learned warm start for IK
===========================

A small network, trained on Monte-Carlo samples of the arm with a penalty on the
parallel index, proposes a configuration for a target pose in one pass; the verified
solver then refines it to 1e-6, so success is still only what FK confirms. (A real model
is trained on far more samples with ``dharm learn``; this one trains in seconds.)
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.learn import make_dataset, train

robot = dharm.load("panda")
data = make_dataset(robot, 4000, seed=0)
model = train(robot, data, epochs=5, seed=0)

targets = robot.fk(robot.random_q(300, seed=5))
q_now = robot.qlim.mean(axis=1)
proposal = model.propose(targets, np.broadcast_to(q_now, (300, robot.n)))
guess_error = np.linalg.norm(robot.fk(proposal)[:, :3, 3] - targets[:, :3, 3], axis=1)
res = robot.ik(targets, q_now, warm_start=model)
print(f"refined: {res.solve_rate:.1%} solved, mean {np.mean(res.iterations):.1f} iterations")

fig, ax = plt.subplots(figsize=(6, 3))
ax.hist(guess_error * 1e3, bins=30)
ax.set_xlabel("the network's position error before refinement [mm]")
ax.set_ylabel("targets")
plt.tight_layout()
