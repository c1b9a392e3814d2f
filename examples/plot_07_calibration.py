"""
Calibrate an arm from measurements
==================================

The real arm is not the nominal table: its encoder zeros are off by a few tenths of a
degree and a link is a millimetre long. Forty tool positions measured by a tracker
(0.05 mm noise) let `identify` recover the corrections; a fifth of the poses is held
out to check the fit on data it never saw.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.calibrate import identify

nominal = dharm.load("puma560")
rows = nominal.dh.rows.copy()
rows[:, 0] += np.radians([0.2, -0.3, 0.15, 0.0, 0.25, 0.0])  # encoder zero offsets
rows[2, 2] += 0.0012  # a3 is 1.2 mm longer than the table says
real = dharm.Robot.from_dh(rows, convention="standard", qlim=nominal.qlim, tool=nominal.tool)

rng = np.random.default_rng(0)
Q = nominal.random_q(40, seed=1)
measured = real.fk(Q)[:, :3, 3] + rng.normal(0, 5e-5, (40, 3))

fit = identify(nominal, Q, measured)
print(fit)

# %%
# Position error of every pose before and after the fit (held-out poses in orange).
before = np.linalg.norm(nominal.fk(Q)[:, :3, 3] - measured, axis=1)
after = np.linalg.norm(fit.robot.fk(Q)[:, :3, 3] - measured, axis=1)
held = np.zeros(len(Q), bool)
held[fit.holdout] = True
fig, ax = plt.subplots(figsize=(7, 3.5))
x = np.arange(len(Q))
ax.bar(x - 0.2, before * 1e3, 0.4, label="nominal table")
ax.bar(
    x + 0.2,
    after * 1e3,
    0.4,
    color=np.where(held, "tab:orange", "tab:green"),
    label="identified (orange: held out)",
)
ax.set_yscale("log")
ax.set_xlabel("pose")
ax.set_ylabel("position error [mm]")
ax.legend()
plt.tight_layout()
