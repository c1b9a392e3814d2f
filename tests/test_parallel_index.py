"""The parallel index means something: a watched pair at P = 1 is a real rank loss."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

import dharm
from dharm.singularity.measures import measures
from dharm.singularity.thresholds import Thresholds, state

MODELS = [m for m in dharm.list_models() if dharm.load(m).watched]


def align(robot, i, j, seed):
    """A configuration inside the limits where joint axes i and j are parallel (|cos| = 1)."""
    rng = np.random.default_rng(seed)

    def gap(q):
        z = robot.joint_frames(q)[:, :3, 2]
        return 1.0 - float(z[i] @ z[j]) ** 2

    bounds = list(map(tuple, robot.qlim))
    for _ in range(20):
        q0 = robot.random_q(seed=int(rng.integers(1 << 30)))
        res = minimize(
            gap, q0, method="L-BFGS-B", bounds=bounds, options={"ftol": 1e-16, "gtol": 1e-12}
        )
        if res.fun < 1e-13:
            return res.x
    pytest.fail(f"{robot.name}: could not align J{i + 1} with J{j + 1}")


@pytest.mark.parametrize("name", MODELS)
def test_aligned_watched_pair_loses_rank(name):
    robot = dharm.load(name)
    for group in robot.watched:
        i, j = (robot.joint_index(g) for g in group[:2])
        q = align(robot, i, j, seed=i * 10 + j)
        m = measures(robot, q)
        assert m.parallel_index > 1 - 1e-6
        assert state(m, Thresholds()) == 2  # critical by P
        J = robot.jacobian(q)
        if robot.n <= 6:
            assert m.sigma_min < 1e-5, (group, m.sigma_min)
        else:
            # Redundant arm: the aligned joints' columns coincide (their split is lost).
            a, b = J[:, i], J[:, j]
            assert min(np.abs(a - b).max(), np.abs(a + b).max()) < 1e-5, group


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "humanoid7"])
def test_one_alignment_leaves_a_redundant_arm_full_rank(name):
    robot = dharm.load(name)
    q = np.array([0.3, 0.0, 0.4, -1.0, 0.3, 0.8, 0.2])  # J2 = 0: J1 ∥ J3
    m = measures(robot, q)
    assert m.parallel_index == pytest.approx(1.0) and m.sigma_min > 1e-3


def test_catalogue_families_are_critical_with_default_thresholds():
    from dharm.singularity.families import catalog

    for name in ("ur5", "puma560", "lwr4"):
        robot = dharm.load(name)
        for f in catalog(robot, seeds=48):
            assert state(measures(robot, f.q), Thresholds()) == 2, (name, f.name)
