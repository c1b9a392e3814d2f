"""dharm selftest / compare / calibrate: exit codes, files written, one-line errors."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import dharm
from _robots import ur5_table
from dharm import cli

DEG = math.pi / 180


def run(monkeypatch, capsys, *args):
    monkeypatch.setattr(sys, "argv", ["dharm", *map(str, args)])
    code = 0
    try:
        cli.main()
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


def test_selftest_json_and_pngs(monkeypatch, capsys, tmp_path):
    code, out, _ = run(
        monkeypatch, capsys, "selftest", "ur5", "--samples", 3, "--png", tmp_path / "s", "--json"
    )
    data = json.loads(out)
    assert code == 0 and data["passed"] and len(data["joints"]) == 6
    assert len(list((tmp_path / "s").glob("sweep_J*.png"))) == 6


def test_compare_exit_codes_and_named_row(monkeypatch, capsys, tmp_path):
    t = ur5_table()
    t[4, 3] *= -1
    dharm.save(dharm.Robot.from_dh(t, name="typed"), tmp_path / "typed.yaml")
    code, out, _ = run(
        monkeypatch, capsys, "compare", tmp_path / "typed.yaml", "ur5", "--samples", 2
    )
    assert code == 1 and "row 5 (J5): alpha sign" in out
    code, out, _ = run(
        monkeypatch, capsys, "compare", "ur5", "ur5", "--at", "0,-90,90,0,90,0", "--deg", "--json"
    )
    assert code == 0 and json.loads(out)["same"]
    code, _, err = run(monkeypatch, capsys, "compare", "ur5", "panda")
    assert code == 2 and err.startswith("dharm: error:") and "one arm" in err


def _write(path, header, rows):
    path.write_text(
        header + "\n" + "\n".join(",".join(f"{v:.10g}" for v in r) for r in rows) + "\n"
    )
    return path


def test_calibrate_identify_writes_corrected_robot(monkeypatch, capsys, tmp_path):
    nominal = dharm.Robot.from_dh(ur5_table(), tool=dharm.se3.pose([0.08, 0.05, 0.12]), name="cell")
    dharm.save(nominal, tmp_path / "nominal.yaml")
    rows = ur5_table()
    rows[1, 0] += 0.3 * DEG
    rows[2, 2] += 0.001
    true = dharm.Robot.from_dh(rows, tool=nominal.tool)
    Q = nominal.random_q(40, seed=2)
    p = true.fk(Q)[:, :3, 3] * 1e3
    csv = _write(tmp_path / "m.csv", "# deg, mm\nq1,q2,q3,q4,q5,q6,x,y,z", np.c_[np.degrees(Q), p])
    out_file = tmp_path / "corrected.yaml"
    code, out, _ = run(
        monkeypatch,
        capsys,
        "calibrate",
        "identify",
        csv,
        "--robot",
        tmp_path / "nominal.yaml",
        "--deg",
        "--mm",
        "--out",
        out_file,
    )
    assert code == 0 and "held-out RMS" in out
    corrected = dharm.load(out_file)
    assert np.abs(corrected.fk(Q)[:, :3, 3] * 1e3 - p).max() < 1e-3  # [mm]
    assert corrected.dh.rows[1, 0] == pytest.approx(0.3 * DEG, abs=1e-6)


def test_calibrate_tcp_from_joint_readings(monkeypatch, capsys, tmp_path):
    # Joint readings of a UR5 touching one point with a tool 150 mm out: IK gives them.
    tip = np.array([0.0, 0.03, 0.15])
    tooled = dharm.Robot.from_dh(ur5_table(), tool=dharm.se3.pose(tip))
    rng = np.random.default_rng(0)
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(rng.normal(0, 0.3, (20, 3))).as_matrix() @ np.diag([1.0, -1.0, -1.0])
    T = np.tile(np.eye(4), (20, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = [0.4, 0.1, 0.2]
    res = tooled.ik(T, q0=np.array([0, -1.2, 1.5, -1.9, -1.57, 0]))
    assert res.success.all()
    csv = _write(tmp_path / "t.csv", "J1,J2,J3,J4,J5,J6", res.q)
    code, out, _ = run(
        monkeypatch,
        capsys,
        "calibrate",
        "tcp",
        csv,
        "--robot",
        "ur5",
        "--out",
        tmp_path / "tcp.yaml",
    )
    assert code == 0 and "tool offset" in out
    assert np.allclose(dharm.load(tmp_path / "tcp.yaml").tool[:3, 3], tip, atol=1e-6)


@pytest.mark.parametrize(
    "text,message",
    [
        ("J1,J2,x\n1,2,3\n", "joint columns for ur5 missing"),
        ("J1,J2,J3,J4,J5,J6,x,y,z\n1,2,3,4,5,6,a,1,1\n", "line 2, column x: expected a number"),
        ("J1,J2,J3,J4,J5,J6,x,y\n", "expected all of x y z"),
        ("J1,J2,J3,J4,J5,J6,x,y,z,w\n", "unknown columns ['w']"),
        ("J1,J2,J3,J4,J5,J6,x,y,z\n1,2,3\n", "line 2: expected 9 values"),
        ("J1,J2,J3,J4,J5,J6\n1,2,3,4,5,6\n", "expected joint columns"),
        ("", "empty file"),
    ],
)
def test_calibrate_bad_data_is_one_line(monkeypatch, capsys, tmp_path, text, message):
    (tmp_path / "bad.csv").write_text(text)
    code, _, err = run(
        monkeypatch, capsys, "calibrate", "identify", tmp_path / "bad.csv", "--robot", "ur5"
    )
    assert code == 2 and err.startswith("dharm: error:") and message in err, err


def test_info_shows_the_derived_table_of_a_urdf(monkeypatch, capsys):
    import sysconfig
    from pathlib import Path

    urdf = (
        Path(sysconfig.get_paths()["purelib"])
        / "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    )
    code, out, _ = run(monkeypatch, capsys, "info", urdf, "--tip", "ee_link", "--json")
    rows = np.array(json.loads(out)["dh_derived"])
    assert code == 0 and rows.shape == (6, 4)
    assert np.allclose(np.abs(rows[1:3, 2]), [0.425, 0.39225], atol=1e-9)
    code, out, _ = run(monkeypatch, capsys, "info", urdf, "--tip", "ee_link")
    assert "derived by robot.to_dh()" in out


def test_info_of_long_urdf_joint_names_at_80_columns_keeps_each_row_on_one_line(
    monkeypatch, capsys
):
    # shoulder_lift_joint once folded every column of its row across three lines.
    import sysconfig
    from pathlib import Path

    urdf = (
        Path(sysconfig.get_paths()["purelib"])
        / "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur10_robot.urdf"
    )
    monkeypatch.setenv("COLUMNS", "80")
    code, out, _ = run(monkeypatch, capsys, "info", urdf, "--tip", "tool0")
    rows = [line.split() for line in out.splitlines() if line.strip().startswith("J")]
    assert code == 0 and [r[0] for r in rows[:6]] == [f"J{i}" for i in range(1, 7)]
    assert all(len(r) == 9 for r in rows[:6]) and rows[1][4] == "0.612"  # J2's a, whole
    assert "J2 shoulder_lift_joint" in out.replace("\n", " ")  # the legend
    monkeypatch.setenv("COLUMNS", "160")  # room for the names: no legend
    code, out, _ = run(monkeypatch, capsys, "info", urdf, "--tip", "tool0")
    assert " shoulder_lift_joint " in out and "joints: J1" not in out


def test_compare_a_robot_file_with_a_urdf_that_needs_a_tip(monkeypatch, capsys, tmp_path):
    # --tip belongs to the URDF; the typed table beside it has no links to pick.
    import sysconfig
    from pathlib import Path

    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data"
    urdf = share / "robots/ur_description/urdf/ur5_robot.urdf"
    typed = dharm.Robot.from_urdf(urdf, tip_link="tool0").to_dh()
    dharm.save(typed, tmp_path / "ur5_dh.yaml")
    for a, b in ((tmp_path / "ur5_dh.yaml", urdf), (urdf, tmp_path / "ur5_dh.yaml")):
        code, out, err = run(monkeypatch, capsys, "compare", a, b, "--tip", "tool0")
        assert code == 0 and "error" not in err, err
