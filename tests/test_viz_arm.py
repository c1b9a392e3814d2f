"""The arm as a picture: plot_robot, plot_sweep, animate, the trajectory CSV reader, CLI."""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

import dharm  # noqa: E402
from dharm import cli  # noqa: E402
from dharm.errors import DharmError, InputError  # noqa: E402
from dharm.io.trajectory import read_csv, write_csv  # noqa: E402
from dharm.viz import animate, plot_robot, plot_sweep  # noqa: E402
from dharm.viz.geometry import RISK_COLORS, arm_geometry, joint_risk  # noqa: E402

URDF_UR5 = (
    Path(sysconfig.get_paths()["purelib"])
    / "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
)


def png_content(path) -> tuple[tuple[int, int], float, int]:
    """(size, fraction of non-white pixels, distinct colours) of a PNG."""
    a = np.asarray(Image.open(path).convert("RGB")).astype(int)
    ink = (a < 245).any(axis=2).mean()
    return a.shape[1::-1], float(ink), len(np.unique(a.reshape(-1, 3), axis=0))


def _limits_equal(ax) -> bool:
    spans = [np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())]
    return np.allclose(spans, spans[0])


@pytest.mark.parametrize("name", dharm.list_models())
def test_plot_robot_every_model(name, tmp_path):
    robot = dharm.load(name)
    q = robot.random_q(seed=3)
    ax = plot_robot(robot, q)
    g = arm_geometry(robot, q)
    links = ax.lines[0].get_data_3d()
    # The links run through the base, every joint origin and the flange.
    assert np.allclose(np.array(links).T, g.points[:-1])
    assert _limits_equal(ax)
    box = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()])
    assert ((g.points >= box[:, 0]) & (g.points <= box[:, 1])).all()
    out = tmp_path / f"{name}.png"
    ax.figure.savefig(out, dpi=60)
    plt.close(ax.figure)
    size, ink, colours = png_content(out)
    assert size[0] > 200 and size[1] > 200
    assert 0.02 < ink < 0.6 and colours > 20


def test_plot_robot_urdf_arm(tmp_path):
    robot = dharm.Robot.from_urdf(URDF_UR5, tip_link="tool0")
    q = np.array([0.2, -1.0, 1.2, -1.5, 0.7, 0.1])
    ax = plot_robot(robot, q, frame_size=0.05)
    assert np.allclose(
        np.array(ax.lines[0].get_data_3d()).T[-1], (robot.fk(q) @ np.linalg.inv(robot.tool))[:3, 3]
    )
    ax.figure.savefig(tmp_path / "urdf.png", dpi=60)
    plt.close(ax.figure)
    assert png_content(tmp_path / "urdf.png")[1] > 0.02


def test_watched_joints_coloured_by_risk():
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.7, 0.0, 0.4])  # J5 = 0: J4 ∥ J6, critical
    risk, state = joint_risk(robot, q)
    j4, j5, j6 = (robot.joint_index(j) for j in ("J4", "J5", "J6"))
    assert state[j4] == state[j6] == 2 and risk[j4] == pytest.approx(1.0)
    assert state[j5] == -1 and np.isnan(risk[j5])
    ax = plot_robot(robot, q)
    dots = ax.lines[2 : 2 + robot.n]
    assert matplotlib.colors.to_hex(dots[j4].get_color()) == RISK_COLORS[3]
    assert matplotlib.colors.to_hex(dots[j5].get_color()) == RISK_COLORS[0]
    plt.close(ax.figure)
    q[j5] = 1.2
    assert (joint_risk(robot, q)[1][[j4, j6]] == 0).all()


def test_plot_robot_bad_input():
    robot = dharm.load("ur5")
    with pytest.raises(dharm.ShapeError):
        plot_robot(robot, [0, 0, 0])
    with pytest.raises(InputError, match="one configuration"):
        plot_robot(robot, np.zeros((2, 6)))
    with pytest.raises(InputError, match="frame_size"):
        plot_robot(robot, np.zeros(6), frame_size=-1)
    fig, ax2d = plt.subplots()
    with pytest.raises(InputError, match="3-D Axes"):
        plot_robot(robot, np.zeros(6), ax=ax2d)
    plt.close(fig)


def _trace(ax) -> np.ndarray:
    (line,) = [ln for ln in ax.lines if ln.get_label() == "tool trace"]
    return np.array(line.get_data_3d()).T


def test_sweep_of_a_revolute_joint_is_a_circle():
    robot = dharm.load("puma560")
    q = np.array([0.1, -0.5, 0.4, 0.2, 0.8, 0.3])
    ax = plot_sweep(robot, "J2", q)
    p = _trace(ax)
    plt.close(ax.figure)
    F = robot.joint_frames(q)[1]
    o, z = F[:3, 3], F[:3, 2]
    along = (p - o) @ z
    radial = np.linalg.norm((p - o) - np.outer(along, z), axis=1)
    assert np.ptp(along) < 1e-9  # in one plane across the axis
    assert np.ptp(radial) < 1e-9 and radial[0] > 0.1  # at one distance from it


def test_sweep_of_a_prismatic_joint_is_a_line():
    robot = dharm.load("stanford")
    j = robot.joint_types.index("prismatic")
    ax = plot_sweep(robot, robot.joint_names[j])
    p = _trace(ax)
    plt.close(ax.figure)
    s = np.linalg.svd(p - p.mean(0), compute_uv=False)
    assert s[0] > 0.1 and s[1] < 1e-9
    assert np.ptp(np.linalg.norm(p[1:] - p[:-1], axis=1)) < 1e-9  # even steps


def test_sweep_bad_joint():
    with pytest.raises(InputError, match="J9"):
        plot_sweep(dharm.load("ur5"), "J9")


def test_animate_moves_the_arm(tmp_path):
    robot = dharm.load("ur5")
    Q = np.linspace(robot.random_q(seed=1), robot.random_q(seed=2), 40)
    out = animate(robot, Q, tmp_path / "m.gif", fps=10, frames=5)
    im = Image.open(out)
    assert im.n_frames == 5
    frames = []
    for k in (0, 4):
        im.seek(k)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    assert (np.abs(frames[0] - frames[1]).sum(axis=2) > 60).mean() > 0.003
    assert not list(tmp_path.glob(".*"))  # no temporary file left
    with pytest.raises(InputError, match="gif or .mp4"):
        animate(robot, Q, tmp_path / "m.avi", frames=2)
    with pytest.raises(InputError, match="frames"):
        animate(robot, Q, tmp_path / "m.gif", frames=0)


def test_animate_mp4_needs_ffmpeg(tmp_path, monkeypatch):
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    robot = dharm.load("ur5")
    with pytest.raises(DharmError, match="ffmpeg"):
        animate(robot, np.zeros((3, 6)), tmp_path / "m.mp4")
    assert not list(tmp_path.iterdir())


def test_trajectory_csv_round_trip(tmp_path):
    t = np.linspace(0, 1, 11)
    q = np.c_[np.sin(t), np.cos(t)]
    qd = np.c_[np.cos(t), -np.sin(t)]
    write_csv(tmp_path / "a.csv", t, q, qd, ["A", "B"])
    got = read_csv(tmp_path / "a.csv")
    assert got.joint_names == ("A", "B")
    assert np.allclose(got.t, t) and np.allclose(got.q, q) and np.allclose(got.qd, qd)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "header"),
        ("x,q_J1\n0,1\n1,2\n", "header"),
        ("t,q_J1\n0,1\n", "two rows"),
        ("t,q_J1\n0,1\n1,one\n", "line 3"),
        ("t,q_J1\n0,1\n0,2\n", "increasing"),
        ("t,q_J1\n0,1\n1,nan\n", "finite"),
        ("t,q_J1\n0,1\n1\n", "line 3: expected 2 values"),
    ],
)
def test_trajectory_csv_bad_input(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=match):
        read_csv(p)
    with pytest.raises(InputError, match="no such file"):
        read_csv(tmp_path / "missing.csv")


def run(monkeypatch, capsys, *args):
    monkeypatch.setattr(sys, "argv", ["dharm", *args])
    try:
        cli.main()
        code = 0
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_show_and_animate(monkeypatch, capsys, tmp_path):
    png = tmp_path / "ur5.png"
    code, out, _ = run(monkeypatch, capsys, "show", "ur5", "0", "-90", "90", "-90", "30", "0",
                       "--deg", "--png", str(png))  # fmt: skip
    assert code == 0 and str(png) in out
    size, ink, _ = png_content(png)
    assert size[0] > 400 and ink > 0.02
    robot = dharm.load("ur5")
    t = np.linspace(0, 1, 21)
    Q = np.linspace(robot.random_q(seed=1), robot.random_q(seed=2), 21)
    write_csv(tmp_path / "traj.csv", t, Q, np.gradient(Q, t, axis=0), robot.joint_names)
    gif = tmp_path / "m.gif"
    code, out, _ = run(monkeypatch, capsys, "animate", str(tmp_path / "traj.csv"), "--robot",
                       "ur5", "--out", str(gif), "--frames", "3")  # fmt: skip
    assert code == 0 and Image.open(gif).n_frames == 3
    code, _, err = run(monkeypatch, capsys, "animate", str(tmp_path / "traj.csv"), "--robot",
                       "humanoid7", "--out", str(gif))  # fmt: skip
    assert code == 2 and "expected the joints of humanoid7" in err
    code, _, err = run(monkeypatch, capsys, "show", "ur5", "0", "0")
    assert code == 2 and err.startswith("dharm: error:")
