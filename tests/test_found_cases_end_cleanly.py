"""Issue 9's "What was found", case by case: each ends cleanly, as the issue requires.

Every case found by the first-run trial, the review and the fuzzing ends in a DharmError
subclass (API), in exit code 2 with exactly one ``dharm: error:`` line (CLI), or in a
correct result; every message is under 1,000 characters and names where the problem
is, what was expected and what came. Faults (a file where the folder should be, a
read-only or full disk, Ctrl-C at fixed moments of ``dharm check --out``, a corrupted
kernel cache) leave whole files or none and recover.

The issue's "in under 2 s" is not asserted (no timed tests): the work is bounded
instead, by counts that do not depend on the machine: alias expansion is counted
before anything is built, nesting is scanned before parsing, digits are counted before
converting. The durations are measured with ``pytest --durations=0``.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import dharm
from _robots import PROBE_JSON, PROBE_YAML, alias_bomb
from dharm import cli
from dharm.app.task import load_task

#: The issue's bound on any message [characters].
MESSAGE_LIMIT = 1000
#: The compile notice may precede an error on a cold cache: it is not an error line.
NOTICE = "dharm: compiling numerical kernels"

UR5_DEG = ["0", "-90", "0", "-90", "0", "0"]  # the README's UR5 pose, in degrees

#: A short UR5 task (0.3 s of path): the check runs in a few seconds once compiled.
TASK = """\
robot: ur5
units: {length: m, angle: deg}
start: [0, -70, 80, -100, -90, 0]
servo_period: 0.01
path: [{type: line, by: {xyz: [0.02, 0, 0]}, duration: 0.3}]
strategy: none
"""
#: Ten levels of nine aliases each: 9**10 (3.5e9) values from 0.5 KB of YAML.
BOMB = alias_bomb(10, "xxxxx")


def _urdf(axis="0 0 1", limit='<limit lower="-1" upper="1" velocity="2" effort="1"/>',
          kind="revolute", head='<?xml version="1.0"?>'):  # fmt: skip
    return (
        f'{head}\n<robot name="one">\n  <link name="a"/>\n  <link name="b"/>\n'
        f'  <joint name="shoulder_pan_joint" type="{kind}">\n'
        '    <origin xyz="0 0 0.1" rpy="0 0 0"/>\n    <parent link="a"/>\n'
        f'    <child link="b"/>\n    <axis xyz="{axis}"/>\n    {limit}\n  </joint>\n</robot>\n'
    )


# ----------------------------------------------------------------------------- loaders
@dataclass(frozen=True)
class FileCase:
    """A hostile file: its name, its text, the error it must raise and words of the message.

    `words` name where (the file, and the field or line), what was expected and what came.
    """

    name: str
    text: str
    error: type
    words: tuple[str, ...]


FILES = {
    "deep nesting (YAML)": FileCase(
        "deep.yaml", "name: " + "[" * 100_000 + "]" * 100_000 + "\n", dharm.RobotFileError,
        ("line 1", "expected at most 32", "nested more than 32 levels"),
    ),
    "deep nesting (JSON)": FileCase(
        "deep.json", '{"name": ' + "[" * 100_000 + "]" * 100_000 + "}", dharm.RobotFileError,
        ("line 1", "expected at most 32", "nested more than 32 levels"),
    ),
    "a 5000-digit number (YAML)": FileCase(
        "digits.yaml", PROBE_YAML.replace("d: 0.3", "d: " + "9" * 5000), dharm.RobotFileError,
        ("line 5", "expected a number of at most 4,300 digits", "5,000 digits"),
    ),
    "a 5000-digit number (JSON)": FileCase(
        "digits.json", PROBE_JSON.replace('"d": 0.3', '"d": ' + "9" * 5000),
        dharm.RobotFileError,
        ("line 1", "expected a number of at most 4,300 digits", "5,000 digits"),
    ),
    "a !!set tag": FileCase(
        "set.yaml", PROBE_YAML.replace("name: probe", "name: !!set {a, b}"), dharm.RobotFileError,
        ("name:", "expected a mapping, list, text, number", "a set"),
    ),
    "a 0.5 KB alias bomb": FileCase(
        "bomb.yaml", BOMB, dharm.RobotFileError,
        ("line", "expected at most 20,000", "aliases expand to more than 20,000 values"),
    ),
    "a 0.5 KB alias bomb in a task file": FileCase(
        "bomb_task.yaml", "robot: ur5\n" + BOMB, dharm.TaskFileError,
        ("line", "expected at most 20,000", "aliases expand to more than 20,000 values"),
    ),
    "a flat list of 400,000 numbers (YAML)": FileCase(
        "flat.yaml", "name: [" + ",".join(["1"] * 400_000) + "]\n", dharm.RobotFileError,
        ("line 1", "expected at most 20,000", "more than 20,000 values"),
    ),
    "a flat list of 400,000 numbers (JSON)": FileCase(
        "flat.json", '{"name": [' + ",".join(["1"] * 400_000) + "]}", dharm.RobotFileError,
        ("flat.json", "name: more than 20,000 values", "expected at most 20,000"),
    ),
    "JSON duplicate keys": FileCase(
        "dup.json", PROBE_JSON[:-1] + ', "name": "again"}', dharm.RobotFileError,
        ("'name'", "appears twice in one mapping"),
    ),
    "tool: {xyz: [1e308, 0, 0]}": FileCase(
        "tool.yaml", PROBE_YAML + "tool: {xyz: [1e308, 0, 0]}\n", dharm.RobotFileError,
        ("tool.xyz[0]", "expected a number of magnitude at most", "1e+308"),
    ),
    "1_0 (YAML)": FileCase(
        "ten.yaml", PROBE_YAML.replace("d: 0.3", "d: 1_0"), dharm.RobotFileError,
        ("joints row 1, d", "expected a number", "'1_0'"),
    ),
    "!!float 1_0 (an explicit tag)": FileCase(
        "tagged.yaml", PROBE_YAML.replace("d: 0.3", "d: !!float 1_0"), dharm.RobotFileError,
        ("line 5", "expected a number as JSON writes it", "'1_0'"),
    ),
    "1_0 (JSON)": FileCase(
        "ten.json", PROBE_JSON.replace('"d": 0.3', '"d": 1_0'), dharm.RobotFileError,
        ("line 1", "not valid JSON", "delimiter"),
    ),
    "a huge integer in a task file": FileCase(
        "huge.yaml", TASK.replace("servo_period: 0.01", f"servo_period: {10**400}"),
        dharm.TaskFileError,
        ("servo_period", "expected a finite number", "an integer beyond the float range"),
    ),
    "a huge integer in a task file's start": FileCase(
        "huge_start.yaml", TASK.replace("start: [0,", f"start: [{10**400},"), dharm.TaskFileError,
        ("start[0] (J1)", "expected a finite number", "an integer beyond the float range"),
    ),
    'URDF encoding="bogus"': FileCase(
        "bogus.urdf", _urdf(head='<?xml version="1.0" encoding="bogus"?>'), dharm.URDFError,
        ("bogus.urdf", "cannot decode the URDF file", "unknown encoding: bogus"),
    ),
    "URDF 1_0": FileCase(
        "ten.urdf", _urdf(axis="1_0 0 0"), dharm.URDFError,
        ("'shoulder_pan_joint' <axis xyz>", "expected 3 finite decimal numbers", "'1_0 0 0'"),
    ),
    "a URDF revolute joint without <limit>": FileCase(
        "no_limit.urdf", _urdf(limit=""), dharm.URDFError,
        ("'shoulder_pan_joint'", "expected <limit lower=", "no <limit> element", "default_limits"),
    ),
    "URDF prismatic limits of ±1e308": FileCase(
        "prismatic.urdf",
        _urdf(kind="prismatic", limit='<limit lower="-1e308" upper="1e308" velocity="1" effort="1"/>'),
        dharm.URDFError,
        ("'shoulder_pan_joint' <limit lower>", "expected a magnitude of at most", "-1e+308"),
    ),
}  # fmt: skip


def _load(path: Path, error: type):
    if error is dharm.TaskFileError:
        return load_task(path)
    return dharm.load(path)


def _check_message(text: str, words) -> None:
    assert len(text) < MESSAGE_LIMIT, len(text)
    assert "\n" not in text.rstrip("\n"), text  # one line
    for w in words:
        assert w in text, (w, text)


@pytest.mark.parametrize("case", FILES.values(), ids=FILES.keys())
def test_a_hostile_file_is_one_short_error_of_its_class(case, tmp_path):
    path = tmp_path / case.name
    path.write_text(case.text)
    assert case.name != "bomb.yaml" or len(case.text.encode()) <= 512  # the 0.5 KB
    with pytest.raises(case.error) as info:
        _load(path, case.error)
    _check_message(str(info.value), (case.name, *case.words))


@pytest.mark.parametrize("case", FILES.values(), ids=FILES.keys())
def test_a_hostile_file_is_one_error_line_and_exit_2_on_the_command_line(case, tmp_path):
    path = tmp_path / case.name
    path.write_text(case.text)
    command = "check" if case.error is dharm.TaskFileError else "info"
    line = _refused(command, str(path))
    _check_message(line, (case.name, *case.words))


def test_a_urdf_axis_of_1e200_is_normalised_not_replaced_by_z(tmp_path):
    path = tmp_path / "axis.urdf"
    path.write_text(_urdf(axis="1e200 1e200 0"))
    robot = dharm.Robot.from_urdf(path)
    axis = robot.joint_frames(np.zeros(1))[0, :3, 2]
    assert np.allclose(axis, [math.sqrt(0.5), math.sqrt(0.5), 0.0], atol=1e-15)


def test_a_urdf_joint_without_limit_loads_with_the_explicit_opt_in(tmp_path):
    path = tmp_path / "no_limit.urdf"
    path.write_text(_urdf(limit=""))
    robot = dharm.Robot.from_urdf(path, default_limits=(-math.pi, math.pi))
    assert robot.qlim.tolist() == [[-math.pi, math.pi]]


@pytest.mark.parametrize("text", [BOMB, "name: [" + ",".join(["1"] * 400_000) + "]\n"])
def test_an_alias_bomb_or_a_huge_list_is_refused_by_a_count_before_anything_is_built(
    tmp_path, monkeypatch, text
):
    # Bounded work: the document is refused before PyYAML constructs a single value.
    import yaml

    built = []
    real = yaml.constructor.BaseConstructor.construct_object
    monkeypatch.setattr(
        yaml.constructor.BaseConstructor,
        "construct_object",
        lambda self, node, deep=False: built.append(node) or real(self, node, deep),
    )
    path = tmp_path / "big.yaml"
    path.write_text(text)
    with pytest.raises(dharm.RobotFileError, match="more than 20,000 values"):
        dharm.load(path)
    assert built == []


# ----------------------------------------------------------------------------- API edges
def _ur5():
    return dharm.load("ur5")


def _masked(q, mask):
    return np.ma.masked_array(np.asarray(q, float), mask=mask)


ONE_MASKED = [0, 1, 0, 0, 0, 0]
API = {
    "fk of a masked array": (
        lambda r: r.fk(_masked(np.full(6, 0.3), ONE_MASKED)),
        ("q:", "expected a plain array", "masked array (1 of 6 entries masked)"),
    ),
    "jacobian of a masked array": (
        lambda r: r.jacobian(_masked(np.full(6, 0.3), ONE_MASKED)),
        ("q:", "expected a plain array", "masked array (1 of 6 entries masked)"),
    ),
    "a masked empty stack": (
        lambda r: r.fk(np.ma.masked_array(np.zeros((0, 6)))),
        ("q:", "expected a plain array", "masked array (0 of 0 entries masked)"),
    ),
    "fk([10**400, ...])": (
        lambda r: r.fk([10**400, 0, 0, 0, 0, 0]),
        ("q:", "expected numbers within the float range", "an integer beyond it"),
    ),
    "ik(seed=2**64)": (
        lambda r: r.ik(r.fk(np.full(6, 0.3)), seed=2**64),
        ("seed:", "expected an integer ≥ 0 and below 2**63", "18446744073709551616"),
    ),
    "ik(seed=np.array([0, 1]))": (
        lambda r: r.ik(r.fk(np.full(6, 0.3)), seed=np.array([0, 1])),
        ("seed:", "expected an integer", "array([0, 1])"),
    ),
    "ik(seed=a masked array)": (
        lambda r: r.ik(r.fk(np.full(6, 0.3)), seed=_masked([0, 1], [0, 1])),
        ("seed:", "expected an integer", "got masked_array(data=[0.0, --]"),
    ),
    "parallel_index(q, joints=[])": (
        lambda r: r.parallel_index(np.full(6, 0.3), joints=[]),
        ("joints:", "expected at least one group", "got an empty list"),
    ),
    "fk of an object array with None": (
        lambda r: r.fk(np.array([0, 0, 0, 0, 0, None], dtype=object)),
        ("q[5]", "expected a number", "got None"),
    ),
    "jacobian of a list with None": (
        lambda r: r.jacobian([[0.1] * 6, [0.1, None, 0.1, 0.1, 0.1, 0.1]]),
        ("q[1, 1]", "expected a number", "got None"),
    ),
}


@pytest.mark.parametrize("call, words", API.values(), ids=API.keys())
def test_an_api_edge_is_an_input_error_naming_what_came(call, words):
    with pytest.raises(dharm.InputError) as info:
        call(_ur5())
    _check_message(str(info.value), words)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_ik_toward_a_target_at_1e308_returns_a_finite_q_and_says_why(name):
    robot = dharm.load(name)
    T = np.eye(4)
    T[:3, 3] = 1e308
    res = robot.ik(T)
    assert not res.success and np.isfinite(res.q).all()
    _check_message(res.reason, ("unreachable", "from the first joint"))


def test_result_objects_print_in_a_few_lines():
    from dharm.motion import line
    from dharm.motion.replanning import replan

    robot = _ur5()
    qa = np.array([0.0, -1.2, 1.4, -1.6, 0.3, 0.3])
    qb = qa.copy()
    qb[4] = -0.3
    result = replan(robot, line(robot.fk(qa), robot.fk(qb), 2.0), qa, strategy="offset")
    q = np.array([0.0, -1.2, 1.4, -1.6, 1e-3, 0.3])
    escape = dharm.singularity.escape(robot, robot.fk(q), q)
    for obj in (result, escape):
        for text in (repr(obj), str(obj)):
            assert len(text) < MESSAGE_LIMIT and text.count("\n") <= 10, text[:2000]


# ----------------------------------------------------------------------------- CLI traps
def _run(*args):
    """Run `dharm ARGS` in this process; return (exit code, stdout, stderr without the notice)."""
    import io

    out, err = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            cli.main(list(args))
        except SystemExit as exc:
            code = exc.code or 0
    lines = [x for x in err.getvalue().splitlines(keepends=True) if not x.startswith(NOTICE)]
    return code, out.getvalue(), "".join(lines)


def _refused(*args) -> str:
    """Run `dharm ARGS`; assert exit 2 and exactly one `dharm: error:` line; return it."""
    code, out, err = _run(*args)
    assert code == 2, (code, out, err)
    assert err.startswith("dharm: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in out + err and "╭" not in err
    return err


CLI = {
    "fk without --deg": (
        ["fk", "ur5", *UR5_DEG],
        ("J2", "-90 rad is outside [-6.283, 6.283] rad", "did you mean --deg?"),
    ),
    "map --at 30 rad": (
        ["map", "ur5", "--joints", "J5", "--at", "30,0,0,0,0,0"],
        ("--at", "30 rad is outside", "J1"),
    ),
    "a missing argument": (["fk"], ("dharm fk", "missing argument 'robot'", "--help")),
    "a bad option value": (
        ["map", "ur5", "--joints", "J5", "--res", "many"],
        ("'--res'", "valid integer", "got 'many'"),
    ),
    "an unknown command": (["no-such-command"], ("No such command", "no-such-command")),
    "the escape error": (
        ["escape", "ur5", "2", "0", "0", "0", "0", "0", "--from", "0,-1.2,1.4,-1.6,0.001,0.3"],
        ("--from", "at most --margin = 5 mm", "is 2.67e+03 mm", "dharm fk"),
    ),
}


@pytest.mark.parametrize("args, words", CLI.values(), ids=CLI.keys())
def test_a_cli_trap_is_one_error_line_and_exit_2(args, words):
    _check_message(_refused(*args), words)


def test_fk_with_deg_reads_degrees():
    code, out, _ = _run("fk", "ur5", *UR5_DEG, "--deg", "--json")
    T = np.array(json.loads(out)["T_base_tool"])
    assert code == 0 and np.abs(T - _ur5().fk(np.radians([0, -90, 0, -90, 0, 0]))).max() < 1e-12


def test_map_at_reads_degrees_with_deg_and_writes_a_png_alone(tmp_path):
    png = tmp_path / "map.png"
    code, out, _ = _run(
        "map", "ur5", "--joints", "J5", "--res", "9", "--at", "0,-90,30,0,0,0", "--deg",
        "--png", str(png),
    )  # fmt: skip
    assert code == 0 and sorted(p.name for p in tmp_path.iterdir()) == ["map.png"]
    data = png.read_bytes()
    assert data.startswith(b"\x89PNG") and data[-8:-4] == b"IEND"


def test_the_readme_map_example_is_a_useful_picture(tmp_path):
    # The README's example (lwr4, J2 at 30°): the map holds both states, not 100% critical.
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    example = "dharm map lwr4 --joints J4,J6 --res 100 --at 0,30,0,0,0,0,0 --deg --png map.png"
    assert example in readme
    args = example.split()[1:]
    args[args.index("--res") + 1] = "15"  # a coarser grid of the same picture
    args[-1] = str(tmp_path / "map.png")
    code, out, err = _run(*args)
    assert code == 0 and err == "" and (tmp_path / "map.png").stat().st_size > 5000
    critical = float(out.split("% critical")[0].split()[-1])
    assert 0 < critical < 50, out


def test_help_keeps_the_units_in_square_brackets():
    code, out, _ = _run("escape", "--help")
    assert code == 0 and "[m]" in out and "[rad or m]" in out


def test_ik_all_shows_8_distinct_ur5_solutions_nearest_zero_first():
    code, out, _ = _run(
        "ik", "ur5", "0.4", "0.1", "0.3", "180", "0", "0", "--deg", "--all", "--json"
    )
    Q = np.radians(_strict_json(out)["solutions"])
    assert code == 0 and Q.shape == (8, 6)
    assert np.all(np.diff(np.linalg.norm(Q, axis=1)) >= -1e-12)


def _strict_json(text):
    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_measures_json_is_valid_json_at_a_singularity():
    code, out, _ = _run("measures", "ur5", *UR5_DEG, "--deg", "--json")
    assert code == 0 and _strict_json(out)["condition"] == "inf"


def test_info_cuts_no_value_at_80_columns(monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    code, out, _ = _run("info", "ur5")
    assert code == 0 and "…" not in out and "0.089159" in out
    assert max(len(line) for line in out.splitlines()) <= 80


# ----------------------------------------------------------------------------- faults
CHECK_FILES = (
    "joint_speeds.png",
    "measures.png",
    "report.html",
    "report.json",
    "trajectory.csv",
    "trajectory.mat",
    "trajectory_ros.json",
)


def _whole_or_absent(out: Path, reference: Path | None = None) -> list[str]:
    """Assert every file in `out` is whole (and no temporary is left); return the names."""
    names = sorted(p.name for p in out.iterdir()) if out.exists() else []
    assert set(names) <= set(CHECK_FILES), names  # no .NAME.*.part temporaries
    for name in names:
        data = (out / name).read_bytes()
        if name.endswith(".png"):
            assert data.startswith(b"\x89PNG\r\n\x1a\n") and data[-8:-4] == b"IEND", name
        elif name.endswith(".json"):
            json.loads(data)
        elif name.endswith(".html"):
            assert data.rstrip().endswith(b"</html>"), name
        elif name.endswith(".mat"):
            from scipy.io import loadmat

            mat = loadmat(out / name)
            assert mat["t"].shape[0] == mat["q"].shape[0] > 1
        if reference is not None and name in ("trajectory.csv", "trajectory_ros.json"):
            assert data == (reference / name).read_bytes(), name  # every row is there
    if "report.json" in names:  # written last: it promises the whole set
        assert names == sorted(CHECK_FILES), names
    return names


def test_out_under_a_regular_file_is_one_line_before_any_work(tmp_path):
    plain = tmp_path / "plain"
    plain.write_text("")
    for out in (plain, plain / "sub"):
        _check_message(
            _refused("check", "--out", str(out)),
            (str(out), "expected a folder", "an existing file"),
        )
    assert plain.read_text() == ""


@contextlib.contextmanager
def _tmpfs(folder: Path, options: str):
    """Mount a tmpfs at `folder` with `options`; yield True, or False when mounting is refused."""
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)],
        capture_output=True,
        check=False,
    )
    try:
        yield done.returncode == 0
    finally:
        if done.returncode == 0:
            subprocess.run(["umount", "-l", str(folder)], check=False)


def _root_can_write(folder: Path) -> bool:
    try:
        (folder / ".probe").write_text("")
    except OSError:
        return False
    (folder / ".probe").unlink()
    return True


def test_a_read_only_folder_is_one_line_and_exit_2(tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    with _tmpfs(ro, "ro,size=64k") as mounted:
        if not mounted:  # not root: chmod makes it read-only, unless root ignores it
            ro.chmod(0o555)
            if _root_can_write(ro):
                monkeypatch.setattr(os, "access", lambda p, mode: False)
        for out in (ro, ro / "sub"):
            _check_message(
                _refused("check", "--out", str(out)), (str(out), "cannot write", "read-only")
            )
        assert not (ro / "sub").exists()


@pytest.fixture(scope="module")
def task_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("task") / "small.yaml"
    path.write_text(TASK)
    return path


@pytest.fixture(scope="module")
def reference(task_file, tmp_path_factory):
    """The outputs of an uninterrupted `dharm check --out` of the small task."""
    out = tmp_path_factory.mktemp("reference")
    code, _, err = _run("check", str(task_file), "--out", str(out))
    assert code in (0, 1), err
    assert _whole_or_absent(out) == sorted(CHECK_FILES)
    return out


# The sizes fill the disk at different files: at trajectory_ros.json, at a plot, at the
# HTML report.
@pytest.mark.parametrize("size", ["16k", "80k", "1m"])
def test_a_full_disk_is_one_line_and_leaves_whole_files(
    task_file, reference, tmp_path, size, monkeypatch
):
    disk = tmp_path / "disk"
    with _tmpfs(disk, f"size={size}") as mounted:
        if not mounted:  # no tmpfs: the disk fills at the report, as os.replace says
            from dharm.io import atomic

            real = atomic.os.replace

            def replace(src, dst):
                if Path(dst).name == "report.html":
                    raise OSError(errno.ENOSPC, "No space left on device")
                return real(src, dst)

            monkeypatch.setattr(atomic.os, "replace", replace)
        out = disk / "out"
        line = _refused("check", str(task_file), "--out", str(out))
        _check_message(line, ("cannot write the file", "No space left on device"))
        names = _whole_or_absent(out, reference)
        assert "report.json" not in names and Path(line.split(": ")[2]).name not in names


def _dharm_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("DHARM_")}
    env["PYTHONPATH"] = str(Path(dharm.__file__).resolve().parents[1])
    env["DHARM_COMPILE_NOTICE"] = "0"
    return {**env, **extra}


#: Moments of Ctrl-C: seconds after the start, then seconds after the first output appears.
FROM_START = (0.3, 1.5)
FROM_FIRST_OUTPUT = (0.0, 0.05, 0.3, 1.2)


def test_ctrl_c_at_fixed_moments_of_check_out_leaves_only_whole_files(
    task_file, reference, tmp_path
):
    moments = [("start", d) for d in FROM_START] + [("output", d) for d in FROM_FIRST_OUTPUT]
    interrupted_mid_write = 0
    for k, (after, delay) in enumerate(moments):
        out = tmp_path / f"out{k}"
        proc = subprocess.Popen(
            [sys.executable, "-m", "dharm", "check", str(task_file), "--out", str(out)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=_dharm_env(),
        )
        if after == "output":
            while proc.poll() is None and not (out.exists() and any(out.iterdir())):
                time.sleep(0.001)
        time.sleep(delay)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=600)
        names = _whole_or_absent(out, reference)
        if proc.returncode == 130:
            assert err.strip().splitlines() == ["dharm: interrupted"], err
            interrupted_mid_write += out.exists() and len(names) < len(CHECK_FILES)
        elif proc.returncode in (0, 1):  # finished before the signal: the whole set is there
            assert names == sorted(CHECK_FILES) and "Traceback" not in err, err
        elif err.strip().splitlines() == ["dharm: interrupted"]:
            # dharm caught it and said so, yet Python ended on the signal (seen once in a
            # fresh-clone CI run, exit -2); the files were checked whole above.
            interrupted_mid_write += out.exists() and len(names) < len(CHECK_FILES)
        else:
            # Python itself stopped on the signal before any dharm code could catch it
            # (while `site` or numpy was importing, on a slow machine): nothing written.
            assert not out.exists() and "KeyboardInterrupt" in err, (proc.returncode, err)
    assert interrupted_mid_write >= 2  # the moments really fell inside the writing


def test_a_corrupted_kernel_cache_recovers(tmp_path):
    program = "import dharm; print(dharm.load('ur5').fk([0.1] * 6)[0, 3].round(12))"
    expected = f"{dharm.load('ur5').fk([0.1] * 6)[0, 3].round(12)}\n"

    def run():
        # The user's own cache, not the shipped read-only tier that may serve fk first.
        env = _dharm_env(NUMBA_CACHE_DIR=str(tmp_path), DHARM_PREBUILT="0")
        return subprocess.run(
            [sys.executable, "-c", program], capture_output=True, text=True, env=env, timeout=600
        )

    first = run()
    assert first.returncode == 0 and first.stdout == expected, first.stderr
    files = [p for p in tmp_path.rglob("*") if p.suffix in (".nbi", ".nbc")]
    assert files
    # Garbage, as another program or a bad disk would leave (once a raw UnpicklingError).
    rng = np.random.default_rng(9)
    for p in files:
        p.write_bytes(rng.bytes(300))
    broken = run()
    assert broken.returncode == 0 and broken.stdout == expected, broken.stderr
    assert "could not be read" in broken.stderr and "Traceback" not in broken.stderr
    assert all(len(line) < MESSAGE_LIMIT for line in broken.stderr.splitlines())
    again = run()
    assert again.returncode == 0 and again.stdout == expected and again.stderr == ""
