"""The dharm command: outputs, exit codes, one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import dharm
from dharm import cli


def run(monkeypatch, capsys, *args):
    monkeypatch.setattr(sys, "argv", ["dharm", *args])
    code = 0
    try:
        cli.main()
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


def test_robots_lists_every_model(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "robots")
    assert code == 0
    for name in dharm.list_models():
        assert name in out


def test_info_passes_self_checks(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "info", "humanoid7", "--json")
    data = json.loads(out)
    assert code == 0 and data["n"] == 7
    assert len(data["self_checks"]) >= 3 and all(c["passed"] for c in data["self_checks"])
    assert ["J3", "J5"] in data["watched"]


def test_info_shows_a_wide_joint_range_as_a_note_not_a_finding(monkeypatch, capsys):
    # UR5's ±360° are the vendor's: `dharm check` calls them model notes; info marked them
    # with the warning sign of a finding against the model.
    code, out, _ = run(monkeypatch, capsys, "info", "ur5")
    assert code == 0 and "check findings: none" in out and "  ! " not in out
    assert "note (not blocking): joint J1 limits: span 720° is wider than a full turn" in out
    code, out, _ = run(monkeypatch, capsys, "info", "ur5", "--json")
    assert any("720°" in f for f in json.loads(out)["findings"])  # the JSON keeps them all


def test_fk_matches_the_api(monkeypatch, capsys):
    code, out, _ = run(
        monkeypatch, capsys, "fk", "ur5", "0", "-90", "0", "-90", "0", "0", "--deg", "--json"
    )
    assert code == 0
    T = np.array(json.loads(out)["T_base_tool"])
    q = np.radians([0, -90, 0, -90, 0, 0])
    assert np.abs(T - dharm.load("ur5").fk(q)).max() < 1e-12


def test_ik_solves_and_verifies(monkeypatch, capsys):
    robot = dharm.load("panda")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.5])
    xyz, rpy = dharm.se3.as_xyz_rpy(robot.fk(q))
    args = [f"{v:.12f}" for v in (*xyz, *rpy)]
    code, out, _ = run(monkeypatch, capsys, "ik", "panda", *args, "--json")
    data = json.loads(out)
    assert code == 0 and data["success"]
    err = dharm.se3.pose_error(robot.fk(data["q"]), robot.fk(q))
    assert err[0] < 1e-6 and err[1] < 1e-6


def test_ik_unreachable_exits_1(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "ik", "ur5", "3", "0", "0", "0", "0", "0")
    assert code == 1 and "unreachable" in out


@pytest.mark.parametrize(
    "args",
    [
        ["fk", "ur5", "0", "1"],
        ["fk", "no_such_robot", "0"],
        ["info", "/no/such/file.yaml"],
        ["ik", "ur5", "1", "2", "3"],
        ["ik", "ur5", "0.3", "0", "0.3", "0", "0", "0", "--from", "a,b"],
    ],
)
def test_bad_input_is_one_line_and_code_2(monkeypatch, capsys, args):
    code, out, err = run(monkeypatch, capsys, *args)
    assert code == 2
    assert err.startswith("dharm: error: ") and err.count("\n") == 1
    assert "Traceback" not in err + out


def test_console_script_runs():
    proc = subprocess.run(
        [sys.executable, "-m", "dharm.cli", "fk", "planar3", "0", "0", "0", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["xyz"] == pytest.approx([3.0, 0.0, 0.0], abs=1e-12)


def test_measures_command(monkeypatch, capsys):
    code, out, _ = run(
        monkeypatch, capsys, "measures", "ur5", "0", "-90", "0", "-90", "0", "0", "--deg", "--json"
    )
    data = json.loads(out)
    assert code == 0 and data["state"] == "critical" and data["condition"] == "inf"


def test_map_command_writes_npz(monkeypatch, capsys, tmp_path):
    out = tmp_path / "m.npz"
    code, text, _ = run(
        monkeypatch, capsys, "map", "ur5", "--joints", "J5", "--res", "21", "--out", str(out)
    )
    assert code == 0 and out.exists() and "critical" in text


def test_escape_command(monkeypatch, capsys):
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 1e-3, 0.3])
    xyz, rpy = dharm.se3.as_xyz_rpy(robot.fk(q))
    args = [f"{v:.12f}" for v in (*xyz, *rpy)]
    code, out, _ = run(
        monkeypatch, capsys, "escape", "ur5", *args, "--from", ",".join(map(str, q)), "--json"
    )
    data = json.loads(out)
    assert (
        code == 0
        and data["improvement"] >= 0
        and abs(np.linalg.norm(data["direction"]) - 1) < 1e-12
    )


def test_check_command_writes_outputs(monkeypatch, capsys, tmp_path):
    code, out, _ = run(monkeypatch, capsys, "check", "--out", str(tmp_path))
    # The default task is made safe by replanning (see test_verdict): exit code 0.
    report = json.loads((tmp_path / "report.json").read_text())
    assert code == 0 and report["safe"] and report["verdict"] == "safe"
    assert "verdict: SAFE" in out
    assert "the screen judges the plan" not in out  # the replanned plan passes its screen
    for name in ("measures.png", "joint_speeds.png"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(b"\x89PNG") and data[-8:-4] == b"IEND", name  # whole files
    rows = (tmp_path / "trajectory.csv").read_text().splitlines()
    ros = json.loads((tmp_path / "trajectory_ros.json").read_text())
    assert len(rows) - 1 == len(ros["points"]) > 100
    last = ros["points"][-1]["time_from_start"]
    assert abs(last["sec"] + 1e-9 * last["nanosec"] - report["tracking"]["duration"]) < 1e-6
    assert report["screen"]["first_warning"] < report["screen"]["first_critical"]


def test_check_rejects_bad_task_and_writes_nothing(monkeypatch, capsys, tmp_path):
    task = tmp_path / "bad.yaml"
    task.write_text("robot: no_such_arm\nunits: {length: m, angle: deg}\nstart: [0]\npath: []\n")
    out = tmp_path / "out"
    code, _, err = run(monkeypatch, capsys, "check", str(task), "--out", str(out))
    assert code == 2 and err.startswith("dharm: error:") and not out.exists()


def test_check_path_out_of_the_workspace_is_bad_input(monkeypatch, capsys, tmp_path):
    task = tmp_path / "far.yaml"
    task.write_text(
        "robot: ur5\nunits: {length: m, angle: deg}\nstart: [0, -70, 80, -100, -90, 0]\n"
        "path:\n  - {type: line, by: {xyz: [1.5, 0, 0]}, duration: 3.0}\n"
    )
    out = tmp_path / "out"
    code, _, err = run(monkeypatch, capsys, "check", str(task), "--out", str(out))
    assert code == 2 and "leaves the workspace" in err and not out.exists()


def test_check_out_under_a_file_is_one_line_exit_2_before_the_work(monkeypatch, capsys, tmp_path):
    plain = tmp_path / "plain"
    plain.write_text("")
    for out in (plain, plain / "sub"):
        code, _, err = run(monkeypatch, capsys, "check", "--out", str(out))
        assert code == 2 and err.startswith("dharm: error: ") and err.count("\n") == 1
        assert "existing file" in err
    assert plain.read_text() == ""


def _strict_json(text):
    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_fk_prints_no_negative_zero(monkeypatch, capsys):
    """A coordinate of about -1e-17 (Panda's y here) once printed as -0.000000."""
    code, out, _ = run(monkeypatch, capsys, "fk", "panda", "0", "0", "0", "-1.5", "0", "1.5", "0.7")
    assert code == 0 and "0.547702  0.000000" in out
    assert "-0.000000" not in out


def test_angles_outside_the_limits_ask_about_deg(monkeypatch, capsys):
    code, out, err = run(monkeypatch, capsys, "fk", "ur5", "0", "-90", "0", "-90", "0", "0")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "-90 rad is outside" in err and "J2" in err and "did you mean --deg?" in err
    # With --deg the same numbers are fine; a value no unit can explain gets no hint.
    code, _, err = run(monkeypatch, capsys, "fk", "ur5", "0", "-400", "0", "0", "0", "0", "--deg")
    assert code == 2 and "-400° is outside [-360, 360]° for J2" in err and "--deg?" not in err
    for option in ("--from", "--at"):
        args = (
            ["ik", "ur5", "0.4", "0.1", "0.3", "3", "0", "0", "--from", "0,-90,0,-90,0,0"]
            if option == "--from"
            else ["map", "ur5", "--joints", "J5", "--at", "0,-90,0,-90,0,0"]
        )
        code, _, err = run(monkeypatch, capsys, *args)
        assert code == 2 and err.startswith(f"dharm: error: {option}: -90 rad") and "--deg?" in err


@pytest.mark.parametrize(
    "args, words",
    [
        (["fk"], "missing argument 'robot'"),
        (["fk", "ur5"], "missing argument 'q'"),
        (["map", "ur5"], "missing option '--joints'"),
        (["map", "ur5", "--joints", "J5", "--res", "many"], "'--res'"),
        (["no-such-command"], "No such command"),
        (["ik", "ur5", "0.4", "0.1", "0.3", "3", "0", "0", "--copies"], "add --all"),
    ],
)
def test_usage_errors_are_one_line_without_a_box(monkeypatch, capsys, args, words):
    code, out, err = run(monkeypatch, capsys, *args)
    assert code == 2 and out == ""
    assert err.startswith("dharm: error: ") and err.count("\n") == 1 and words in err
    assert "╭" not in err and "Usage:" not in err


def test_a_top_level_usage_error_names_dharm_once(monkeypatch, capsys):
    # Was "dharm: error: dharm: No such command 'list'"; a sub-command keeps its name.
    code, _, err = run(monkeypatch, capsys, "list")
    assert code == 2 and err == "dharm: error: No such command 'list' (see `dharm --help`)\n"
    code, _, err = run(monkeypatch, capsys, "fk")
    assert code == 2 and err.startswith("dharm: error: dharm fk: missing argument 'robot'")


def test_help_keeps_the_units(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "escape", "--help")
    assert code == 0 and "[m]" in out and "[rad or m]" in out
    code, out, _ = run(monkeypatch, capsys, "fk", "--help")
    assert code == 0 and "[rad, or deg with --deg; m]" in out


def test_ik_all_folds_whole_turn_copies_nearest_zero_first(monkeypatch, capsys):
    robot = dharm.load("ur5")
    target = ["0.4", "0.1", "0.3", "180", "0", "0", "--deg"]
    code, out, _ = run(monkeypatch, capsys, "ik", "ur5", *target, "--all", "--json")
    data = _strict_json(out)
    Q = np.radians(data["solutions"])
    assert code == 0 and Q.shape == (8, 6)  # a UR arm has 8 solutions, not 512 copies
    T = dharm.se3.pose([0.4, 0.1, 0.3], rpy=[180, 0, 0], degrees=True)
    for q in Q:
        pos, rot = dharm.se3.pose_error(robot.fk(q), T)
        assert pos < 1e-9 and rot < 1e-9
    # Distinct: no two differ only by whole turns; nearest the zero configuration first.
    wrapped = (Q + np.pi) % (2 * np.pi) - np.pi
    gaps = np.abs(wrapped[:, None] - wrapped[None]).max(axis=2) + np.eye(8)
    assert gaps.min() > 1e-3
    norms = np.linalg.norm(Q, axis=1)
    assert np.all(np.diff(norms) >= -1e-12)
    assert sum(data["copies"]) + 8 == len(robot.ik_all(T))
    code, out, _ = run(monkeypatch, capsys, "ik", "ur5", *target, "--all", "--copies")
    assert code == 0 and out.count("copy") == sum(data["copies"])
    # With --from the reference moves to that configuration.
    q_from = ",".join(f"{v:.6f}" for v in np.degrees(Q[5]))
    code, out, _ = run(
        monkeypatch, capsys, "ik", "ur5", *target, "--all", "--json", "--from", q_from
    )
    assert np.abs(np.radians(_strict_json(out)["solutions"][0]) - Q[5]).max() < 1e-5


def test_ik_all_says_a_redundant_arm_s_solutions_are_a_sample(monkeypatch, capsys):
    # Was "202 distinct solution(s)" for a 7-axis arm, whose solutions are a continuum;
    # and "(+1 copies)".
    target = ["0.3", "0.1", "0.4", "180", "0", "0", "--deg", "--all"]
    code, out, _ = run(monkeypatch, capsys, "ik", "humanoid7", *target)
    assert code == 0 and "solutions sampled (of infinitely many) inside the limits" in out
    code, out, _ = run(monkeypatch, capsys, "ik", "ur5", *target[:-1], "--all")
    counts = [int(c) for c in re.findall(r"\(\+(\d+) cop", out)]
    assert code == 0 and "8 distinct solution(s)" in out and counts
    assert out.count("copy)") == counts.count(1) and out.count("copies)") == len(
        counts
    ) - counts.count(1)


def test_map_writes_what_is_asked_for(monkeypatch, capsys, tmp_path):
    png = tmp_path / "m.png"
    code, out, err = run(
        monkeypatch, capsys, "map", "lwr4", "--joints", "J4,J6", "--res", "15",
        "--png", str(png), "--at", "0,30,0,0,0,0,0", "--deg",
    )  # fmt: skip
    assert code == 0 and png.stat().st_size > 5000 and _names_in(tmp_path) == ["m.png"]
    assert err == ""  # J2 = 30°: the map shows J4's and J6's own singularities, no warning
    code, out, err = run(monkeypatch, capsys, "map", "lwr4", "--joints", "J4,J6", "--res", "5")
    assert code == 0 and "100.0% critical" in out and "nothing written" in out
    # All joints at 0 hold an S-R-S arm singular: the map says so, in one warning line.
    assert err.startswith("dharm: warning: ") and err.count("\n") == 1 and "--at" in err


def _names_in(folder):
    return sorted(p.name for p in folder.iterdir())


def test_escape_error_says_what_to_change(monkeypatch, capsys):
    q = "0,-1.2,1.4,-1.6,0.001,0.3"
    code, _, err = run(
        monkeypatch, capsys, "escape", "ur5", "2", "0", "0", "0", "0", "0", "--from", q
    )
    assert code == 2 and "the tool at --from is" in err and "dharm fk" in err
    assert "from the target X Y Z ROLL PITCH YAW" in err and "q_now" not in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("dharm: error:")


@pytest.mark.parametrize("pitch", [90.0, -90.0])
def test_fk_at_gimbal_lock_prints_roll_zero_and_says_so(monkeypatch, capsys, pitch):
    robot = dharm.load("ur5")
    T = dharm.se3.pose([0.4, 0.1, 0.3], rpy=[20.0, pitch, 30.0], degrees=True)
    q = robot.ik(T, restarts=10, seed=0).q
    args = [f"{np.degrees(v):.12f}" for v in q]
    code, out, _ = run(monkeypatch, capsys, "fk", "ur5", *args, "--deg")
    assert code == 0
    rpy = [float(v) for v in out.splitlines()[1].split()[2:]]
    assert rpy[0] == 0.0 and abs(rpy[1] - pitch) < 1e-6
    assert abs(rpy[2] - (30.0 - np.sign(pitch) * 20.0)) < 1e-6
    assert "gimbal lock" in out and ("yaw − roll" if pitch > 0 else "yaw + roll") in out
    code, out, _ = run(monkeypatch, capsys, "fk", "ur5", *args, "--deg", "--json")
    assert json.loads(out)["gimbal_lock"] is True


def test_escape_refuses_a_start_away_from_the_target(monkeypatch, capsys):
    # The tool at --from is 60 mm from the target: no escape of 5 mm from there.
    robot = dharm.load("ur5")
    q = np.array([0.0, -1.2, 1.4, -1.6, 1e-3, 0.3])
    T = robot.fk(q)
    T[:3, 3] += [0.06, 0, 0]
    xyz, rpy = dharm.se3.as_xyz_rpy(T)
    args = [f"{v:.12f}" for v in (*xyz, *rpy)]
    code, out, err = run(
        monkeypatch, capsys, "escape", "ur5", *args, "--from", ",".join(map(str, q))
    )
    assert code == 2 and out == "" and "60 mm" in err and "the target X Y Z" in err
    # Within the margin it runs.
    T[:3, 3] -= [0.058, 0, 0]
    xyz, rpy = dharm.se3.as_xyz_rpy(T)
    args = [f"{v:.12f}" for v in (*xyz, *rpy)]
    code, _, _ = run(monkeypatch, capsys, "escape", "ur5", *args, "--from", ",".join(map(str, q)))
    assert code == 0


def test_json_outputs_are_strict(monkeypatch, capsys):
    for args in (
        ["measures", "ur5", "0", "-90", "0", "-90", "0", "0", "--deg", "--json"],
        ["info", "planar3", "--json"],
        ["fk", "planar3", "0", "0", "0", "--json"],
    ):
        _, out, _ = run(monkeypatch, capsys, *args)
        _strict_json(out)


def test_info_table_cuts_nothing_at_80_columns(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "80")
    code, out, _ = run(monkeypatch, capsys, "info", "ur5")
    assert code == 0 and "…" not in out and "d [m]" in out and "0.089159" in out
    assert max(len(line) for line in out.splitlines()) <= 80


@pytest.mark.parametrize("command", ["ik", "escape"])
def test_pose_angles_beyond_a_turn_without_deg_are_refused_with_a_hint(
    monkeypatch, capsys, command
):
    extra = ["--from", "0,-1.5,1.5,-1.5,-1.5,0"] if command == "escape" else []
    code, out, err = run(
        monkeypatch, capsys, command, "ur5", "0.4", "0.1", "0.3", "180", "0", "0", *extra
    )
    assert code == 2 and out == ""
    assert (
        err.strip()
        == "dharm: error: pose: ROLL = 180 rad is more than a full turn: did you mean --deg?"
    )
