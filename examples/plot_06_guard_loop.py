"""
The guard in a 1 kHz loop
=========================

`Guard.step` is what a controller integrator calls every servo cycle: it takes the
joints read now and the wanted tool twist, and returns joint velocities that stay
within the speed limits near a singularity, with a state and the figures behind it.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm

robot = dharm.load("puma560")
guard = dharm.Guard(robot, latency=0.002)
q = np.radians([0, 30, -60, 20, 25, 0])  # wrist bent 25°: J5 = 0 is the singularity
dt = 0.001
twist = robot.jacobian(q)[:, 4] * -0.2  # the tool motion of J5 turning towards 0 at 0.2 rad/s

log = []
for cycle in range(2500):
    step = guard.step(q, twist, dt)
    q = q + step.qd * dt
    log.append(
        (
            cycle * dt,
            step.parallel_index,
            step.sigma_min,
            np.abs(step.qd / robot.qd_max).max(),
            step.state,
        )
    )

t, P, sigma, ratio, states = map(np.array, zip(*log, strict=True))
met = [dharm.singularity.State(s).label for s in sorted(set(states))]  # states: int codes
print("states met:", met, "| peak |q̇|/q̇max:", ratio.max().round(3))

fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
axes[0].plot(t, P)
axes[0].axhline(0.99, ls="--", color="r")
axes[0].set_ylabel("P")
axes[1].semilogy(t, sigma)
axes[1].set_ylabel("σ_min")
axes[2].plot(t, ratio)
axes[2].axhline(1.0, ls="--", color="k")
axes[2].set_ylabel("peak |q̇|/q̇max")
axes[2].set_xlabel("t [s]")
plt.tight_layout()
