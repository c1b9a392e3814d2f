"""Learned IK: data sets, torch FK, real training, export, compiled inference, warm start."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import torch

import dharm
from dharm import learn
from dharm.learn.torch_kinematics import TorchChain
from dharm.learn.training import torch_forward
from dharm.singularity.measures import watched_pairs


@pytest.fixture(scope="module")
def arm():
    return dharm.load("humanoid7")


@pytest.fixture(scope="module")
def data(arm):
    return learn.make_dataset(arm, 3000, seed=1, augment=1)


@pytest.fixture(scope="module")
def model(arm, data):
    return learn.train(arm, data, epochs=20, batch_size=256, seed=0)


def test_import_dharm_and_learn_do_not_load_torch():
    code = "import sys, dharm, dharm.learn; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("name", ["humanoid7", "panda", "ur5", "stanford", "mixed"])
def test_torch_fk_and_p_match_the_kernels(name, mixed):
    robot = mixed if name == "mixed" else dharm.load(name)
    Q = robot.random_q(300, seed=4)
    pairs = watched_pairs(robot) if robot.watched else np.array([[0, robot.n - 1]])
    chain = TorchChain(robot, pairs)
    T, Z = chain.fk(torch.as_tensor(Q))
    assert np.abs(T.numpy() - robot.fk(Q)).max() < 1e-10
    Z_ref = robot.joint_frames(Q)[..., :3, 2]
    assert np.abs(Z.numpy() - Z_ref).max() < 1e-10
    assert np.abs(chain.axes(torch.as_tensor(Q)).numpy() - Z_ref).max() < 1e-10
    joints = [[robot.joint_names[i], robot.joint_names[j]] for i, j in pairs]
    P_ref = robot.parallel_index(Q, joints=joints)
    assert np.abs(chain.parallel_index(torch.as_tensor(Q)).numpy() - P_ref).max() < 1e-10


def test_torch_p_has_a_gradient(arm):
    chain = TorchChain(arm, watched_pairs(arm))
    q = torch.as_tensor(arm.random_q(8, seed=2), dtype=torch.float64).requires_grad_()
    chain.parallel_index(q).sum().backward()
    assert torch.isfinite(q.grad).all() and q.grad.abs().sum() > 0


def test_dataset_answers_meet_their_poses_inside_the_limits(arm, data):
    assert len(data) > 3000  # one jittered copy per sample, minus the dropped ones
    assert data.info["dropped_p"] > 0
    assert (arm.parallel_index(data.q) <= learn.P_MAX).all()
    assert arm.within_limits(data.q).all() and arm.within_limits(data.q_current).all()
    assert np.abs(arm.fk(data.q) - data.T).max() < 1e-9


def test_pose_noise_stays_within_its_bounds(arm):
    clean = learn.make_dataset(arm, 500, seed=3)
    noisy = learn.make_dataset(arm, 500, seed=3, pose_noise=learn.SEED_POSE_NOISE)
    dp = np.abs(noisy.T[:, :3, 3] - arm.fk(noisy.q)[:, :3, 3])
    R = np.einsum("nji,njk->nik", arm.fk(noisy.q)[:, :3, :3], noisy.T[:, :3, :3])
    angle = np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert 0 < dp.max() <= 0.005 + 1e-12 and 0 < angle.max() <= np.radians(2) + 1e-9
    assert np.array_equal(clean.q, noisy.q)


def test_dataset_round_trips_through_npz(arm, data, tmp_path):
    back = learn.load_dataset(data.save(tmp_path / "d.npz"))
    assert np.array_equal(back.T, data.T) and np.array_equal(back.q, data.q)
    assert back.info == data.info and back.robot_name == arm.name


def test_from_log_smooths_and_filters(arm, tmp_path):
    t = np.linspace(0, 4, 400)[:, None]
    q_true = 0.6 * np.sin(t * np.arange(1, 8) * 0.7) + 0.3
    noisy = q_true + np.random.default_rng(0).normal(scale=0.01, size=q_true.shape)
    path = tmp_path / "log.csv"
    header = ",".join(["t"] + [f"q_{j}" for j in arm.joint_names])
    np.savetxt(path, np.column_stack([t, noisy]), delimiter=",", header=header, comments="")
    d = learn.from_log(path, arm, lag=5)
    assert 0 < len(d) <= 395 and (arm.parallel_index(d.q) <= learn.P_MAX).all()
    assert np.abs(arm.fk(d.q) - d.T).max() < 1e-9
    # The filter takes out most of the recording noise (10 mrad); p_max=1 keeps every row.
    every = learn.from_log(path, arm, lag=5, p_max=1.0)
    assert np.sqrt(np.mean((every.q - q_true[5:]) ** 2)) < 0.006
    assert np.array_equal(every.q_current[5:], every.q[:-5])  # where the arm was 5 rows before
    bare = tmp_path / "bare.csv"
    np.savetxt(bare, noisy, delimiter=",")
    assert len(learn.from_log(bare, arm, lag=5)) == len(d)


def test_from_log_names_a_missing_column(arm, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("t,J1,J2\n0,0,0\n")
    with pytest.raises(dharm.InputError, match="q_J3"):
        learn.from_log(path, arm)


def test_training_learns_and_reports(model, data):
    baseline = np.mean((data.q - data.q.mean(axis=0)) ** 2)
    assert model.info["val_mse"] < 0.9 * baseline  # better than the mean answer
    assert model.info["epochs"] <= 20 and model.hidden == learn.HIDDEN
    assert model.info["samples"] == len(data)


def test_training_is_reproducible(arm):
    d = learn.make_dataset(arm, 800, seed=5)
    a = learn.train(arm, d, epochs=2, seed=3)
    b = learn.train(arm, d, epochs=2, seed=3)
    assert np.array_equal(a.params, b.params)


def test_compiled_inference_equals_torch(arm, model):
    T = arm.fk(arm.random_q(500, seed=8))
    qc = arm.random_q(500, seed=9)
    ref = torch_forward(model, T, qc)
    assert np.abs(model.propose(T, qc) - ref).max() < 1e-10
    loop = np.array([model.propose(T[i], qc[i]) for i in range(len(T))])
    assert np.abs(loop - ref).max() < 1e-10
    assert model.propose(T[:3].reshape(3, 1, 4, 4), qc[0]).shape == (3, 1, arm.n)


def test_export_round_trip(model, tmp_path, arm):
    back = learn.load(model.save(tmp_path / "m.npz"))
    T = arm.fk(arm.random_q(50, seed=1))
    assert np.array_equal(back.propose(T), model.propose(T))
    assert back.info == model.info and back.fits(arm)


def test_warm_started_ik_is_verified(arm, model):
    qs = arm.random_q(200, seed=21)
    T = arm.fk(qs)
    qc = arm.random_q(200, seed=22)
    res = arm.ik(T, qc, warm_start=model)
    assert res.success.all()
    err = np.abs(arm.fk(res.q) - T)
    assert err[:, :3, 3].max() <= 1e-6 and arm.within_limits(res.q).all()
    one = arm.ik(T[0], qc[0], warm_start=model)
    assert one.success and np.abs(arm.fk(one.q) - T[0]).max() < 1e-5


def test_warm_start_refuses_another_robot_or_object(model):
    panda = dharm.load("panda")
    with pytest.raises(dharm.InputError, match="trained on humanoid7"):
        panda.ik(panda.fk(np.zeros(7)), warm_start=model)
    with pytest.raises(dharm.InputError, match="LearnedIK"):
        panda.ik(panda.fk(np.zeros(7)), warm_start="model.npz")


def test_bad_options_and_files(arm, data, tmp_path):
    with pytest.raises(dharm.InputError, match="hidden"):
        learn.train(arm, data, hidden=(0,))
    with pytest.raises(dharm.InputError, match="pose_noise"):
        learn.make_dataset(arm, 10, pose_noise=(1, 2, 3))
    with pytest.raises(dharm.InputError, match="data set"):
        learn.Dataset(np.zeros((2, 4, 4)), np.zeros((3, 7)), np.zeros((3, 7)), "humanoid7", {})
    with pytest.raises(dharm.InputError, match="no such file"):
        learn.load(tmp_path / "none.npz")
    junk = tmp_path / "junk.npz"
    np.savez(junk, a=np.zeros(3))
    with pytest.raises(dharm.InputError, match="learned IK model"):
        learn.load(junk)


def test_p_penalty_lowers_p_of_the_proposals(arm, data):
    T = arm.fk(arm.random_q(1000, seed=30))
    P = {
        w: arm.parallel_index(
            learn.train(arm, data, epochs=10, batch_size=256, p_weight=w).propose(T)
        )
        for w in (0.0, learn.P_WEIGHT)
    }
    excess = {w: np.mean(np.maximum(p - 0.95, 0) ** 2) for w, p in P.items()}
    assert excess[learn.P_WEIGHT] < excess[0.0]


def test_cli_learn_writes_a_model(tmp_path, monkeypatch, capsys):
    from dharm import cli

    out = tmp_path / "m.npz"
    args = ["dharm", "learn", "humanoid7", "--samples", "600", "--epochs", "1", "--out", str(out)]
    monkeypatch.setattr(sys, "argv", args)
    with pytest.raises(SystemExit) as exc:
        cli.main()
    assert exc.value.code in (0, None)
    assert learn.load(out).fits(dharm.load("humanoid7"))
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "option, value", [("--out", "m.txt"), ("--data-out", "d.csv"), ("--out", "no/such/m.npz")]
)
def test_cli_learn_refuses_a_file_name_before_drawing_data(
    tmp_path, monkeypatch, capsys, option, value
):
    # `--out m.txt` once trained for minutes, then wrote an .npz archive under a .txt name.
    from dharm import cli

    args = ["dharm", "learn", "humanoid7", "--samples", "600", "--epochs", "1"]
    args += ["--out", str(tmp_path / "m.npz")] if option != "--out" else []
    monkeypatch.setattr(sys, "argv", args + [option, str(tmp_path / value)])
    with pytest.raises(SystemExit) as exc:
        cli.main()
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1 and err.startswith("dharm: error:")
    assert option in err  # the option is named, whatever is wrong with its file
    assert ("ending in .npz" if value.endswith(("txt", "csv")) else "existing folder") in err
    assert list(tmp_path.iterdir()) == []  # nothing drawn, nothing written
    with pytest.raises(dharm.InputError, match="ending in .npz"):
        from dharm.learn.model import atomic_savez

        atomic_savez(tmp_path / "m.txt", {"a": np.zeros(1)})


def test_a_library_data_set_file_name_and_jitter_are_checked_before_sampling(tmp_path):
    arm = dharm.load("ur5")
    with pytest.raises(dharm.InputError, match=r"out: .*ending in \.npz"):
        learn.make_dataset(arm, 10**9, out=tmp_path / "d.txt")  # refused before 10⁹ draws
    with pytest.raises(dharm.InputError, match="jitter: expected a finite number"):
        learn.make_dataset(arm, 10, augment=1, jitter=float("inf"))
    assert list(tmp_path.iterdir()) == []


def test_cli_ik_takes_a_warm_start(tmp_path, model, arm, monkeypatch, capsys):
    from dharm import cli
    from dharm.se3 import as_xyz_rpy

    path = model.save(tmp_path / "m.npz")
    xyz, rpy = as_xyz_rpy(arm.fk(arm.random_q(seed=40)))
    values = [str(v) for v in (*xyz, *rpy)]
    monkeypatch.setattr(
        sys, "argv", ["dharm", "ik", "humanoid7", *values, "--warm-start", str(path)]
    )
    with pytest.raises(SystemExit) as exc:
        cli.main()
    assert exc.value.code in (0, None) and "solved" in capsys.readouterr().out
