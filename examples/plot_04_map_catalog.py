"""
A singularity map and the catalogue of an arm
=============================================

Where is the KUKA LWR4 singular? `scan` computes the measures over a grid of two joints
(the others fixed); the critical region is where P or σ_min crosses its critical
threshold. `catalog` searches the whole joint space for the arm's singular families.
"""

import numpy as np

import dharm
from dharm.viz.maps import plot_slices

robot = dharm.load("lwr4")
fixed = np.radians([10, 40, 20, 50, 30, 40, 0])
smap = dharm.singularity.scan(robot, {"J4": (-2.0, 2.0, 121), "J6": (-2.0, 2.0, 121)}, fixed)
print(f"critical: {smap.critical_region().mean():.1%} of the slice")
plot_slices(smap, measure="parallel_index")

# %%
# The catalogue: each family with an example configuration where σ_min vanishes.
for family in dharm.singularity.catalog(robot, seeds=64):
    print(f"{family.count:3d}× {family.name}  (σ_min {family.sigma_min:.1e})")
