"""Figures of the watched axes and the catalogue on arms the models do not include.

    PYTHONPATH=src:tests python tools/held_out_figures.py [--seeds 256]

For each held-out arm (tests/_vendor_arms.py: vendor DH tables typed in, URDF chains
from example-robot-data): what P watches and how it was found; at every configuration
where two axes not parallel by construction were driven into line and the arm is
singular (σ_min ≤ 1e-6) or the two columns coincide, the lowest P and the share
critical; on 6-axis arms the share of random configurations with σ_min > 0.1 where
P ≥ 0.99; and the catalogue's families by name.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import least_squares

from _vendor_arms import URDF, VENDOR, urdf_arm
from dharm.singularity.families import catalog
from dharm.singularity.figures import Thresholds, measures, state
from dharm.singularity.watched import watched_axes


def aligned_singular(robot, starts=6):
    Z = robot.joint_frames(robot.random_q(5, seed=1))[..., :3, 2]
    structural = (np.abs(np.einsum("kia,kja->kij", Z, Z)) > 1 - 1e-9).all(axis=0)
    P, crit = [], []
    for i in range(robot.n):
        for j in range(i + 1, robot.n):
            if structural[i, j]:
                continue
            for s in range(starts):

                def gap(q, i=i, j=j):
                    z = robot.joint_frames(q)[:, :3, 2]
                    return np.cross(z[i], z[j])

                q0 = robot.random_q(seed=1000 * i + 100 * j + s)
                bounds = (robot.qlim[:, 0], robot.qlim[:, 1])
                q = least_squares(gap, q0, bounds=bounds, xtol=1e-15, method="dogbox").x
                if np.linalg.norm(gap(q)) > 1e-9:
                    continue
                m = measures(robot, q)
                J = robot.jacobian(q)
                a, b = J[:, i], J[:, j]
                if m.sigma_min <= 1e-6 or min(abs(a - b).max(), abs(a + b).max()) < 1e-6:
                    P.append(m.parallel_index)
                    crit.append(state(m, Thresholds()) == 2)
    return np.array(P), np.array(crit)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=256)
    args = ap.parse_args()
    for key in sorted(VENDOR) + sorted(URDF):
        robot = VENDOR[key]() if key in VENDOR else urdf_arm(key)
        print(f"== {key} ({robot.n} axes): {watched_axes(robot).note}")
        for p in watched_axes(robot).found:
            print(f"     {p}")
        P, crit = aligned_singular(robot)
        if P.size:
            print(
                f"   aligned singular configurations: {P.size}, lowest P {P.min():.6f}, "
                f"critical {crit.mean():.0%}"
            )
        else:
            print("   aligned singular configurations: none found")
        if robot.n == 6:
            m = measures(robot, robot.random_q(20000, seed=5))
            far = m.sigma_min > 0.1
            share = (m.parallel_index[far] >= 0.99).mean() if far.any() else float("nan")
            print(
                f"   σ_min > 0.1 in {far.sum()} of 20000 random q; P ≥ 0.99 in {share:.2%} of them"
            )
        for f in catalog(robot, seeds=args.seeds):
            print(f"   {f.count:4d}× {f.name}")


if __name__ == "__main__":
    main()
