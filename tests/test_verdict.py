"""The verdict of `dharm check`: criteria, exit codes, baseline, advice, tolerances, accept."""

from __future__ import annotations

import json
import math
import re
import sys
import sysconfig
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

import dharm
from dharm import cli
from dharm.app import (
    Accept,
    Tolerances,
    list_tasks,
    resolve_task,
    run_check,
    task_from_dict,
)
from dharm.app.advice import shifted
from dharm.app.judge import judge
from dharm.errors import TaskFileError
from dharm.motion.screening import screen
from dharm.singularity.measures import measures
from dharm.singularity.thresholds import CRITICAL, Thresholds, state

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
UR10_URDF = ROBOTS / "ur_description/urdf/ur10_robot.urdf"
DEG = math.pi / 180


def run(monkeypatch, capsys, *args):
    monkeypatch.setattr(sys, "argv", ["dharm", *args])
    code = 0
    try:
        cli.main()
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def results():
    return {name: run_check(resolve_task(name)) for name in list_tasks()}


def _critical_seconds_from_csv(robot, csv_path, thresholds) -> float:
    # The trajectory as written, measured again: its own critical time.
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    t, q = data[:, 0], data[:, 1 : 1 + robot.n]
    states = np.asarray(state(measures(robot, q), thresholds))
    return float((states >= CRITICAL).sum() * (t[1] - t[0]))


# ----------------------------------------------------------------- every built-in task
def test_tasks_command_lists_every_builtin_task(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "tasks", "--json")
    rows = json.loads(out)
    assert code == 0 and [r["name"] for r in rows] == list_tasks()
    assert [r["name"] for r in rows if r["default"]] == [dharm.app.DEFAULT_TASK]
    assert {"iiwa14_transfer", "humanoid7_insertion"} <= set(list_tasks())


@pytest.mark.parametrize("name", ["iiwa14_transfer", "humanoid7_insertion"])
def test_exit_code_verdict_criteria_and_critical_seconds_agree(name, monkeypatch, capsys, tmp_path):
    code, out, _ = run(monkeypatch, capsys, "check", name, "--json", "--out", str(tmp_path))
    report = json.loads(out)
    on_disk = json.loads((tmp_path / "report.json").read_text())
    assert on_disk["verdict"] == report["verdict"]
    assert report["verdict"] in ("safe", "needs_guard", "unsafe")
    assert (code == 0) == (report["verdict"] == "safe") and code in (0, 1)
    crit = {c["name"]: c for c in report["criteria"]}
    assert set(crit) == {
        "peak_speed_ratio",
        "joint_limits",
        "completed",
        "position_error",
        "rotation_error",
        "path_deviation",
        "critical_seconds",
        "model_findings",
    }
    assert (report["verdict"] == "safe") == all(c["ok"] for c in report["criteria"])
    for c in report["criteria"]:
        if isinstance(c["value"], (int, float)) and not isinstance(c["value"], bool):
            assert c["ok"] == (c["value"] <= c["limit"]), c
    cs = report["tracking"]["critical_seconds"]
    assert crit["critical_seconds"]["value"] == cs
    assert report["tracking"]["warning_seconds"] >= cs
    task = resolve_task(name)
    again = _critical_seconds_from_csv(
        task.robot, tmp_path / "trajectory.csv", Thresholds(**task.thresholds)
    )
    assert again == pytest.approx(cs, abs=2 * task.path.dt)
    assert crit["peak_speed_ratio"]["value"] == report["tracking"]["peak_speed_ratio"]
    assert set(report["baseline"]) >= {"peak_speed_ratio", "peak_pos_error", "critical_seconds"}
    assert report["accepted"]["critical_seconds"] == crit["critical_seconds"]["limit"]
    assert (report["verdict"] != "safe") == bool(report["advice"])


def test_default_task_is_made_safe_by_replanning(results):
    r = results[dharm.app.DEFAULT_TASK]
    assert r.verdict == "safe" and r.safe
    assert r.screen.verdict == "unsafe" and r.screen.first_critical > r.screen.first_warning
    assert r.baseline.controller == "pinv" and r.baseline_summary()["peak_speed_ratio"] > 1.0
    assert r.baseline_summary()["critical_seconds"] > 0
    assert r.replan is not None and r.replan.strategy == "nullspace"
    # What the verdict claims, measured on the executed trajectory itself.
    traj, robot = r.trajectory, r.task.robot
    qd = np.diff(traj.q, axis=0) / np.diff(traj.t)[:, None]
    assert (np.abs(qd) <= robot.qd_max * (1 + 1e-9)).all()
    assert measures(robot, traj.q).parallel_index.max() < 0.99
    p = robot.fk(traj.q)[:, :3, 3]
    assert np.linalg.norm(p - r.task.path.poses[:, :3, 3], axis=1).max() < 1e-4
    assert r.critical_seconds == 0 and not r.advice


def test_humanoid7_insertion_is_not_safe_and_gives_confirmed_advice(results):
    r = results["humanoid7_insertion"]
    assert r.verdict != "safe" and not r.safe
    assert r.critical_seconds > 0.5
    assert r.trajectory.parallel_index.max() > 0.99
    shift = [a for a in r.advice if a.kind == "shift"]
    assert shift and shift[0].confirmed and "towards the shoulder" in shift[0].text
    # Follow the advice: the shifted path stays out of the critical zone.
    task = r.task
    p = shifted(task.path, shift[0].shift)
    start = task.robot.ik(p.poses[0], task.q_start, restarts=0)
    rep = screen(task.robot, p, start.q, thresholds=Thresholds(**task.thresholds))
    assert not (rep.states >= CRITICAL).any()
    assert np.linalg.norm(shift[0].shift) < 0.01


def test_tolerances_and_accept_change_the_verdict_as_documented(results):
    r = results["humanoid7_insertion"]
    th = Thresholds(**r.task.thresholds)

    def again(**kw):
        return judge(r.task.robot, r.trajectory, r.task.path.poses, thresholds=th, **kw)

    assert again().verdict == "unsafe"  # 0.107 mm > 0.1 mm and 0.9 s critical
    loose = Tolerances(max_pos_error=2e-4)
    j = again(tolerances=loose)
    # Speeds and errors hold, the exposure does not, and the guard acted there.
    assert j.verdict == "needs_guard" and j.guard_acted
    assert [c.name for c in j.failing] == ["critical_seconds"]
    j = again(tolerances=loose, accept=Accept(critical_seconds=1.0))
    assert j.verdict == "safe" and any("critical zone" in a for a in j.accepted)
    j = again(tolerances=loose, accept=Accept(critical_seconds=0.5))
    assert j.verdict == "needs_guard"
    j = again(tolerances=Tolerances(max_pos_error=2e-4, max_rot_error=1e-5))
    assert j.verdict == "unsafe" and "rotation_error" in [c.name for c in j.failing]


def test_the_nullspace_plan_is_not_needs_guard_when_exposed(results):
    # An executed plan without the guard cannot be "needs_guard": it is unsafe.
    r = results[dharm.app.DEFAULT_TASK]
    tight = Thresholds(p_warning=0.5, p_critical=0.6)
    j = judge(r.task.robot, r.trajectory, r.task.path.poses, thresholds=tight)
    assert j.critical_seconds > 0 and not j.guard_acted and j.verdict == "unsafe"


def test_task_file_tolerances_are_read_in_its_units():
    data = {
        "robot": "ur5",
        "units": {"length": "mm", "angle": "deg"},
        "start": [0, -70, 80, -100, -90, 0],
        "path": [{"type": "line", "by": {"xyz": [20, 0, 0]}, "duration": 0.3}],
        "max_pos_error": 0.05,
        "max_rot_error": 0.1,
        "max_deviation": 2,
        "accept": {"critical_seconds": 0.25, "findings": True},
    }
    t = task_from_dict(data)
    assert t.tolerances.max_pos_error == pytest.approx(5e-5)
    assert t.tolerances.max_rot_error == pytest.approx(0.1 * DEG)
    assert t.tolerances.max_deviation == pytest.approx(2e-3)
    assert t.accept == Accept(critical_seconds=0.25, findings=True)
    defaults = task_from_dict({k: v for k, v in data.items() if k not in ("accept",)})
    assert defaults.accept == Accept() and Tolerances().max_pos_error == 1e-4
    for key, value, match in (
        ("accept", {"critical_second": 1}, "accept"),
        ("accept", {"findings": "yes"}, "accept.findings"),
        ("accept", {"critical_seconds": -1}, "accept.critical_seconds"),
        ("max_pos_error", 0, "max_pos_error"),
        ("max_deviation", "1mm", "max_deviation"),
        ("tip_link", "tool0", "tip_link"),
    ):
        with pytest.raises(TaskFileError, match=match):
            task_from_dict({**data, key: value}, where="t.yaml")


# ----------------------------------------------------------------- a model with findings
def _mm_table_declared_in_m(folder: Path) -> Path:
    # example6's table typed in millimetres into a file that says metres.
    robot = {
        "name": "typed_in_mm",
        "convention": "standard",
        "units": {"length": "m", "angle": "deg"},
        "joints": [
            {"type": "revolute", "theta": 0, "d": 340, "a": 0, "alpha": 90, "limits": [-170, 170]},
            {"type": "revolute", "theta": 0, "d": 0, "a": 270, "alpha": 0, "limits": [-110, 110]},
            {"type": "revolute", "theta": 0, "d": 0, "a": 70, "alpha": 90, "limits": [-110, 110]},
            {"type": "revolute", "theta": 0, "d": 302, "a": 0, "alpha": -90, "limits": [-170, 170]},
            {"type": "revolute", "theta": 0, "d": 0, "a": 0, "alpha": 90, "limits": [-120, 120]},
            {"type": "revolute", "theta": 0, "d": 98, "a": 0, "alpha": 0, "limits": [-350, 350]},
        ],
    }
    p = folder / "arm.yaml"
    p.write_text(yaml.safe_dump(robot), encoding="utf-8")
    return p


def test_a_model_with_findings_is_not_certified_safe(tmp_path, monkeypatch, capsys):
    _mm_table_declared_in_m(tmp_path)
    task = {
        "name": "mm_slip",
        "robot": "arm.yaml",
        "units": {"length": "m", "angle": "deg"},
        "start": [0, 60, -30, 0, 60, 0],
        "servo_period": 0.005,
        "path": [{"type": "line", "by": {"xyz": [0, 0, 0.01]}, "duration": 0.5}],
        "strategy": "none",
        "controller": "guarded",
    }
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task), encoding="utf-8")
    code, out, _ = run(monkeypatch, capsys, "check", str(tmp_path / "task.yaml"), "--json")
    report = json.loads(out)
    crit = {c["name"]: c for c in report["criteria"]}
    assert code == 1 and report["verdict"] == "unsafe"
    assert not crit["model_findings"]["ok"] and crit["model_findings"]["value"] >= 3
    assert all(c["ok"] for n, c in crit.items() if n != "model_findings")  # only the model
    assert any("millimetres" in f["text"] and f["blocking"] for f in report["model_findings"])
    assert any(a["kind"] == "model" for a in report["advice"])
    # Accepting the findings is said in the report, and only then does it pass.
    task["accept"] = {"findings": True}
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task), encoding="utf-8")
    code, out, _ = run(monkeypatch, capsys, "check", str(tmp_path / "task.yaml"))
    assert code == 0 and "verdict: SAFE" in out
    assert "accepted by the task: the model's findings" in out


# ----------------------------------------------------------------- a user's own task files
def _ur10_task(folder: Path, name: str, start, path) -> Path:
    if not UR10_URDF.is_file():
        pytest.skip("example-robot-data has no ur10_robot.urdf")
    body = {
        "name": name,
        "robot": str(UR10_URDF),
        "tip_link": "tool0",
        "units": {"length": "mm", "angle": "deg"},
        "start": start,
        "path": path,
    }
    p = folder / f"{name}.yaml"
    p.write_text(yaml.safe_dump(body, sort_keys=False), encoding="utf-8")
    return p


def _pinocchio_ur10():
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(UR10_URDF))
    return pin, model, model.createData(), model.getFrameId("tool0")


def test_a_users_urdf_task_that_is_safe_is_truthfully_safe(tmp_path):
    p = _ur10_task(
        tmp_path,
        "ur10_pick",
        [0, -100, 100, -90, -90, 0],
        [
            {"type": "line", "by": {"xyz": [100, 50, -80]}, "speed": 200},
            {"type": "line", "by": {"xyz": [0, 0, 80]}, "speed": 100},
        ],
    )
    r = run_check(dharm.app.load_task(p))
    assert r.verdict == "safe", r.problems
    # Checked with pinocchio's FK (another library) on the executed trajectory.
    pin, model, data, frame = _pinocchio_ur10()
    traj, path = r.trajectory, r.task.path
    idx = np.arange(0, len(traj.t), 7)
    errors = []
    for k in idx:
        pin.framesForwardKinematics(model, data, traj.q[k])
        p_k = data.oMf[frame].translation
        errors.append(np.linalg.norm(p_k - path.poses[min(k, len(path) - 1), :3, 3]))
    assert max(errors) <= r.task.tolerances.max_pos_error
    qd = np.diff(traj.q, axis=0) / np.diff(traj.t)[:, None]
    assert (np.abs(qd) <= model.velocityLimit[: r.task.robot.n] * (1 + 1e-9)).all()
    # The URDF's ±2π joint ranges are noted, not held against the model.
    assert r.findings and not any(f.blocking for f in r.findings)


def test_a_users_urdf_task_through_the_wrist_is_truthfully_not_safe(tmp_path):
    p = _ur10_task(
        tmp_path,
        "ur10_turn",
        [0, -100, 100, -90, -20, 0],
        [{"type": "line", "by": {"rpy": [40, 10, 0]}, "duration": 2}],
    )
    r = run_check(dharm.app.load_task(p))
    assert r.verdict != "safe" and r.critical_seconds > 0
    assert r.baseline_summary()["peak_speed_ratio"] > 1  # pinv whips the wrist
    # pinocchio's Jacobian on the executed trajectory confirms the critical exposure.
    pin, model, data, frame = _pinocchio_ur10()
    traj = r.trajectory
    sig = []
    for q in traj.q[::5]:
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        sig.append(np.linalg.svd(J, compute_uv=False)[-1])
    th = Thresholds(**r.task.thresholds)
    assert min(sig) <= th.sigma_critical * 1.05
    assert r.judgement.criterion("critical_seconds").ok is False
    assert r.advice


def test_check_result_is_reachable_from_the_package_root():
    assert dharm.run_check is run_check and dharm.CheckResult is dharm.app.CheckResult
    t = replace(resolve_task("iiwa14_transfer"), name="renamed")
    assert t.name == "renamed" and dharm.list_tasks() == list_tasks()
    with pytest.raises(TaskFileError, match="built-in task name"):
        resolve_task("no_such_task")


def test_advice_names_the_controller_when_plain_tracking_holds_every_limit(tmp_path):
    # A user's task on a typed KUKA KR 6 table: a line near the wrist singularity that the
    # plain pseudo-inverse tracks within every speed and error limit, while the guarded
    # controller's damping costs the accuracy that fails the check.
    from _vendor_arms import kr6_r900

    dharm.save(kr6_r900(), tmp_path / "kr6.yaml")
    (tmp_path / "task.yaml").write_text(
        "name: kr6_wrist_line\nrobot: kr6.yaml\nunits: {length: mm, angle: deg}\n"
        "start: [10, -60, 100, 20, -20, 0]\n"
        "path:\n  - {type: line, by: {xyz: [100, 0, 100]}, speed: 200}\n"
        "controller: guarded\n",
        encoding="utf-8",
    )
    result = run_check(resolve_task(tmp_path / "task.yaml"))
    b = result.baseline
    assert b.completed and b.peak_speed_ratio <= 1.0 and b.peak_pos_error <= 1e-4
    failing = {c.name for c in result.judgement.failing}
    assert "position_error" in failing
    controller = [a for a in result.advice if a.kind == "controller"]
    assert controller and "controller: pinv" in controller[0].text


IRB140 = """\
# ABB IRB 140, standard DH typed from the product manual's dimensions
name: irb140
convention: standard
units: {length: mm, angle: deg}
joints:
  - {type: revolute, theta: 0,   d: 352, a: 70,  alpha: -90, limits: [-180, 180], speed: 200}
  - {type: revolute, theta: -90, d: 0,   a: 360, alpha: 0,   limits: [-90, 110],  speed: 200}
  - {type: revolute, theta: 0,   d: 0,   a: 0,   alpha: -90, limits: [-230, 50],  speed: 260}
  - {type: revolute, theta: 0,   d: 380, a: 0,   alpha: 90,  limits: [-200, 200], speed: 360}
  - {type: revolute, theta: 0,   d: 0,   a: 0,   alpha: -90, limits: [-115, 115], speed: 360}
  - {type: revolute, theta: 0,   d: 65,  a: 0,   alpha: 0,   limits: [-400, 400], speed: 450}
tool: {xyz: [0, 0, 100], rpy: [0, 0, 0]}
"""


def test_a_safe_verdict_after_a_failed_screen_says_why(monkeypatch, capsys, tmp_path):
    """A new user's IRB 140 with J5 at 15°: the plan's screen fails on time at warning
    alone (P > 0.95 all along, never critical), the executed trajectory meets every
    criterion. "screen: unsafe" then "verdict: SAFE" must not stand unexplained."""
    (tmp_path / "irb140.yaml").write_text(IRB140, encoding="utf-8")
    task = {
        "name": "irb140_line",
        "robot": "irb140.yaml",
        "units": {"length": "mm", "angle": "deg"},
        "start": [10, 20, -10, 40, 15, -30],
        "servo_period": 0.004,
        "path": [{"type": "line", "by": {"xyz": [0, 150, 0]}, "speed": 150}],
    }
    (tmp_path / "task.yaml").write_text(yaml.safe_dump(task), encoding="utf-8")
    code, out, _ = run(monkeypatch, capsys, "check", str(tmp_path / "task.yaml"))
    assert code == 0 and "screen: unsafe — 100.0% of samples at warning" in out
    assert "verdict: SAFE" in out and re.search(r"critical zone +0\.000 s", out)
    assert "the screen judges the plan before it runs" in out
