"""Data exchange: scan maps and trajectories as MATLAB .mat; Path.resample."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import loadmat

import dharm
from dharm.io.trajectory import write_mat
from dharm.motion.path import line


def test_scan_map_mat_round_trip(tmp_path):
    r = dharm.load("ur5")
    smap = dharm.singularity.scan(r, {"J3": (-3, 3, 7), "J5": (-3, 3, 5)}, fixed=np.zeros(6))
    p = smap.save(tmp_path / "map.mat")
    raw = loadmat(p)
    assert raw["parallel_index"].shape == (7, 5) and raw["axis_0"].shape == (1, 7)
    back = dharm.singularity.SingularityMap.load(p)
    assert back.joints == ("J3", "J5") and back.joint_names == r.joint_names
    assert np.array_equal(back.sigma_min, smap.sigma_min) and np.array_equal(
        back.axes[1], smap.axes[1]
    )
    assert not list(tmp_path.glob(".*part"))
    (tmp_path / "junk.mat").write_bytes(b"not a mat file")
    with pytest.raises(dharm.InputError, match="junk.mat"):
        dharm.singularity.SingularityMap.load(tmp_path / "junk.mat")


def test_one_axis_map_mat(tmp_path):
    smap = dharm.singularity.scan(dharm.load("ur5"), {"J5": (-1, 1, 9)}, fixed=np.zeros(6))
    back = dharm.singularity.SingularityMap.load(smap.save(tmp_path / "m.mat"))
    assert back.condition.shape == (9,) and np.allclose(back.condition, smap.condition)


def test_trajectory_mat(tmp_path):
    t = np.linspace(0, 1, 11)
    q = np.outer(t, np.arange(6.0))
    raw = loadmat(
        write_mat(
            tmp_path / "traj.mat", t, q, np.gradient(q, axis=0), [f"J{i}" for i in range(1, 7)]
        )
    )
    assert raw["t"].shape == (11, 1) and np.allclose(raw["q"], q)
    assert [str(c[0]) for c in raw["joint_names"].ravel()] == ["J1", "J2", "J3", "J4", "J5", "J6"]


def test_resample_100_to_500_keeps_the_path():
    T0 = dharm.se3.pose([0.4, 0.0, 0.3], rpy=[np.pi, 0, 0])
    T1 = dharm.se3.pose([0.4, 0.2, 0.1], rpy=[np.pi, 0.3, 0.5])
    path = line(T0, T1, 0.99, dt=0.01)
    assert len(path) == 100
    fine = path.resample(500)
    assert len(fine) == 500 and fine.duration == pytest.approx(path.duration)
    assert fine.dt == pytest.approx(path.duration / 499)
    assert np.allclose(fine.poses[[0, -1]], path.poses[[0, -1]], atol=1e-12)
    # Every resampled pose lies on the straight segment, with a proper rotation.
    p = fine.poses[:, :3, 3] - T0[:3, 3]
    d = (T1[:3, 3] - T0[:3, 3]) / np.linalg.norm(T1[:3, 3] - T0[:3, 3])
    assert np.abs(p - np.outer(p @ d, d)).max() < 1e-12
    R = fine.poses[:, :3, :3]
    assert np.allclose(np.swapaxes(R, 1, 2) @ R, np.eye(3), atol=1e-12)
    back = fine.resample(100)
    assert np.abs(back.poses - path.poses).max() < 1e-4
    for bad in (1, 2.5, "10", True):
        with pytest.raises(dharm.InputError, match="n:"):
            path.resample(bad)
