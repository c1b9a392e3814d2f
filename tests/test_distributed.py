"""dharm on a real Dask LocalCluster of worker processes: the same results as one machine."""

from __future__ import annotations

import functools
import os
import signal
import sys
import threading
import time

import cloudpickle
import numpy as np
import pytest

import dharm
from dharm.distributed import ChunkError, ClusterError, chunk_size, connect, map_batches, session
from dharm.distributed import fk as dist_fk
from dharm.distributed import ik as dist_ik
from dharm.errors import InputError
from dharm.singularity import scan

# Functions defined here travel to the workers by value (they cannot import this file).
cloudpickle.register_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def client():
    with session("local:2") as c:
        yield c


def test_the_cluster_has_two_worker_processes(client):
    workers = client.scheduler_info()["workers"]
    assert len(workers) == 2
    pids = client.run(os.getpid)
    assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()


def test_scan_on_the_cluster_is_bit_identical(client):
    robot = dharm.load("lwr4")
    ranges = {"J2": (-2.0, 2.0, 40), "J4": (-2.0, 2.0, 30), "J6": (-1.0, 1.0, 20)}
    q = np.full(7, 0.3)
    local = scan(robot, ranges, q, chunk=5000)
    remote = scan(robot, ranges, q, chunk=5000, client=client)
    for name in ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index"):
        assert np.array_equal(getattr(local, name), getattr(remote, name)), name
    assert (remote.critical_region() == local.critical_region()).all()


def test_fk_on_the_cluster_is_bit_identical(client):
    robot = dharm.load("panda")
    Q = robot.random_q(20_000, seed=3)
    Q[5] = 1e4  # a large-angle block takes the single-configuration kernel, also remotely
    assert np.array_equal(dist_fk(robot, Q, client=client, chunk=4096), robot.fk(Q))


def test_batch_ik_on_the_cluster_finds_the_same_solutions(client):
    robot = dharm.load("ur5")
    T = robot.fk(robot.random_q(600, seed=4))
    local = robot.ik(T)
    remote = dist_ik(robot, T, client=client, chunk=128)
    assert remote.success.all() and np.array_equal(remote.success, local.success)
    assert np.array_equal(remote.q, local.q)
    assert np.allclose(robot.fk(remote.q), T, atol=1e-9)


def test_a_failing_chunk_names_its_rows_and_returns_nothing(client):
    robot = dharm.load("planar3")
    Q = robot.random_q(10_000, seed=5)
    Q[9000, 1] = np.nan
    with pytest.raises(ChunkError, match=r"rows 8192–9999") as err:
        map_batches(robot.fk, Q, client=client, chunk=4096)
    assert "q" in str(err.value) and len(str(err.value)) < 1000


def _slow_fk(robot, Q):
    time.sleep(0.2)
    return robot.fk(Q)


def test_a_worker_killed_mid_run_is_survived(client):
    robot = dharm.load("planar3")
    Q = robot.random_q(40 * 256, seed=6)
    expected = robot.fk(Q)
    before = client.run(os.getpid)
    victim = min(before.values())

    def kill_one():
        time.sleep(1.0)
        os.kill(victim, signal.SIGKILL)

    killer = threading.Thread(target=kill_one)
    killer.start()
    got = map_batches(functools.partial(_slow_fk, robot), Q, client=client, chunk=256)
    killer.join()
    assert np.array_equal(got, expected)
    client.wait_for_workers(2, timeout=300)  # the nanny restarts it (slowly under load)
    assert victim not in client.run(os.getpid).values()  # the kill really happened


def test_chunk_rule_aligns_to_blocks_and_spreads_over_workers(client):
    assert chunk_size(10, client) == 4096
    size = chunk_size(10_000_000, client)
    assert size % 4096 == 0 and 10_000_000 / size >= 4 * 2 - 1
    assert chunk_size(100, client, chunk=7) == 7
    with pytest.raises(InputError, match="chunk"):
        chunk_size(100, client, chunk=0)


def test_connect_explains_bad_specs_and_silent_schedulers():
    with pytest.raises(InputError, match="local:N"):
        connect(42)
    with pytest.raises(InputError, match="N ≥ 1"):
        connect("local:0")
    with pytest.raises(ClusterError, match="dask scheduler"):
        connect("127.0.0.1:1", timeout=1.0)


def _fleet_files(folder, count=20):
    # Task files as a user would write them: short UR5 moves from one start, each its own
    # direction and speed; a few pass the wrist singularity.
    files = []
    for k in range(count):
        angle = 2 * np.pi * k / count
        dx, dy = 0.05 * np.cos(angle), 0.05 * np.sin(angle)
        body = f"""name: cell_move_{k:02d}
robot: ur5
units: {{length: m, angle: deg}}
start: [10, -100, 90, -80, {-90 + 9 * k}, 0]
servo_period: 0.002
path:
  - {{type: line, by: {{xyz: [{dx:.4f}, {dy:.4f}, -0.02]}}, speed: {0.1 + 0.01 * k:.3f}}}
strategy: none
controller: guarded
"""
        p = folder / f"cell_move_{k:02d}.yaml"
        p.write_text(body, encoding="utf-8")
        files.append(p)
    return files


def test_a_fleet_check_on_the_cluster_matches_local_runs(client, tmp_path):
    files = _fleet_files(tmp_path)
    local = dharm.check_many(files)
    remote = dharm.check_many(files, client=client)
    assert len(remote.results) == len(files) == 20
    assert remote.rows() == local.rows()
    for a, b in zip(local.results, remote.results, strict=True):
        assert a.task.name == b.task.name
        assert np.array_equal(a.trajectory.q, b.trajectory.q)
    assert {row["task"] for row in remote.rows()} == {f.stem for f in files}


def test_a_fleet_stops_on_a_bad_file_before_any_work(client, tmp_path):
    files = _fleet_files(tmp_path, count=2)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrobot: ur5\nstart: [0, 0]\npath: []\n", encoding="utf-8")
    with pytest.raises(dharm.TaskFileError, match="bad.yaml"):
        dharm.check_many([*files, bad], client=client)


def test_dharm_map_runs_on_a_local_cluster(tmp_path):
    import subprocess

    out = tmp_path / "map.npz"
    args = ["map", "lwr4", "--joints", "J4,J6", "--res", "30", "--out", str(out)]
    fixed = ["--at", "0.2,0.3,0.1,0.4,0.5,0.6,0.7"]
    run = subprocess.run(
        [sys.executable, "-m", "dharm", *args, *fixed, "--dask", "local:2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    remote = dharm.singularity.SingularityMap.load(out)
    local = scan(
        dharm.load("lwr4"),
        {"J4": (*remote.axes[0][[0, -1]], 30), "J6": (*remote.axes[1][[0, -1]], 30)},
        remote.fixed,
    )
    assert np.array_equal(remote.parallel_index, local.parallel_index)


def test_dharm_check_runs_several_tasks_on_a_cluster(tmp_path):
    import json
    import subprocess

    run = subprocess.run(
        [sys.executable, "-m", "dharm", "check", "iiwa14_transfer", "humanoid7_insertion"]
        + ["--json", "--dask", "local:2", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert run.returncode == 1, run.stderr  # one of the two is not safe
    data = json.loads(run.stdout)
    verdicts = {row["task"]: row["verdict"] for row in data["tasks"]}
    assert verdicts["iiwa14_transfer"] == "safe" and verdicts["humanoid7_insertion"] != "safe"
    assert data["all_safe"] is False
    for row in data["tasks"]:
        assert (tmp_path / row["task"] / "report.json").is_file()


def test_a_learned_ik_data_set_made_on_the_cluster_is_identical(client):
    from dharm.learn import make_dataset

    robot = dharm.load("panda")
    local = make_dataset(robot, 3000, seed=7, augment=1, chunk=1000)
    remote = make_dataset(robot, 3000, seed=7, augment=1, chunk=1000, client=client)
    for name in ("T", "q_current", "q"):
        assert np.array_equal(getattr(local, name), getattr(remote, name)), name
    assert local.info == remote.info


def test_the_catalogue_on_the_cluster_finds_the_same_families(client):
    from dharm.singularity import catalog

    robot = dharm.load("ur5")
    local = catalog(robot, seeds=300, seed=3)
    remote = catalog(robot, seeds=300, seed=3, client=client)
    assert [(f.name, f.kind, f.count) for f in remote] == [(f.name, f.kind, f.count) for f in local]
    for a, b in zip(local, remote, strict=True):
        assert np.allclose(a.q, b.q, atol=1e-12)
