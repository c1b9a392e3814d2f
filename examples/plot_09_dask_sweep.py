"""
A singularity sweep on a Dask cluster
=====================================

Work that outgrows one machine runs on a Dask cluster with the same results: here a
local cluster of two worker processes scans three LWR4 joints, and the map equals the
one computed in this process bit for bit. Point `session` at a scheduler address to use
a real cluster.
"""

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.distributed import session
from dharm.singularity import scan

robot = dharm.load("lwr4")
ranges = {"J2": (-2.0, 2.0, 40), "J4": (-2.0, 2.0, 40), "J6": (-2.0, 2.0, 40)}
fixed = np.full(7, 0.3)

if __name__ == "__main__":  # worker processes start by importing this script
    with session("local:2") as client:
        remote = scan(robot, ranges, fixed, client=client)
    local = scan(robot, ranges, fixed)
    print(
        "identical to the local scan:", np.array_equal(remote.parallel_index, local.parallel_index)
    )
    critical = remote.critical_region()
    print(f"{critical.mean():.1%} of the {critical.size} configurations are critical")

    fig, ax = plt.subplots(figsize=(5, 4))
    ax.imshow(critical.mean(axis=2).T, origin="lower", extent=(-2, 2, -2, 2), cmap="Reds")
    ax.set_xlabel("J2 [rad]")
    ax.set_ylabel("J4 [rad]")
    ax.set_title("share of J6 values that are critical")
    plt.tight_layout()
