"""CLI errors name the option the user typed, not the Python parameter behind it.

Each command passes options on to library functions whose messages name their own
parameters (`escape`'s q_now, `plot_robot`'s frame_size, `make_dataset`'s n); the
command's error must say ``--from``, ``--frame-size``, ``--samples``: exit 2, one
``dharm: error:`` line, the option first, no parameter name left.
"""

from __future__ import annotations

import sys

import pytest

from dharm import cli
from dharm.cli._common import option_names
from dharm.errors import InputError

UR5 = ["ur5", "0", "-1.2", "1.4", "0", "0.5", "0"]
POSE = ["0.4", "0.1", "0.3", "3.1", "0", "0"]

CASES = {
    "escape --from": (
        ["escape", "ur5", *POSE, "--from", "0,-1.2,1.4,0,0.5,0"],
        "escape: the tool at --from is",
        ["q_now", "T_target", " margin"],
    ),
    "escape --margin": (
        ["escape", "ur5", *POSE, "--from", "0,-1.2,1.4,0,0.5,0", "--margin", "-1"],
        "--margin: expected a positive distance",
        [],
    ),
    "escape --measure": (
        ["escape", "ur5", *POSE, "--from", "0,-1.2,1.4,0,0.5,0", "--measure", "P"],
        "--measure: expected one of",
        [],
    ),
    "show --frame-size": (
        ["show", *UR5, "--frame-size", "-1", "--png", "never.png"],
        "--frame-size: expected a positive length",
        ["frame_size"],
    ),
    "singularities --seeds": (["singularities", "ur5", "--seeds", "0"], "--seeds:", []),
    "selftest --samples": (["selftest", "ur5", "--samples", "0"], "--samples:", []),
    "compare --samples": (["compare", "ur5", "ur10", "--samples", "-2"], "--samples:", []),
    "map --joints": (["map", "ur5", "--joints", "J4,J9"], "--joints: expected one of", []),
    "map --res": (
        ["map", "ur5", "--joints", "J4,J5,J6", "--res", "1000"],
        "scan: the grid",
        ["pass a larger max_points"],
    ),
    "map --dask": (["map", "ur5", "--joints", "J4", "--dask", "nowhere"], "--dask:", []),
    "learn --samples": (["learn", "ur5", "--samples", "0", "--out", "m.npz"], "--samples:", []),
    "learn --seed": (["learn", "ur5", "--seed", "-1", "--out", "m.npz"], "--seed: expected", []),
    "learn --epochs": (["learn", "ur5", "--epochs", "0", "--out", "m.npz"], "--epochs:", []),
    "learn --p-weight": (["learn", "ur5", "--p-weight", "-1", "--out", "m.npz"], "--p-weight:", []),
    "info --tip on a built-in": (["info", "ur5", "--tip", "tool0"], "--tip picks links of a", []),
    "learn --time-limit": (
        ["learn", "ur5", "--time-limit", "0", "--out", "m.npz"],
        "--time-limit:",
        [],
    ),
}


def _pr2():
    from _vendor_arms import ROBOTS_DIR

    return str(ROBOTS_DIR / "pr2_description" / "urdf" / "pr2.urdf")


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_error_names_the_option(case, monkeypatch, capsys, tmp_path):
    args, starts, absent = CASES[case]
    if "--dask" in args:
        pytest.importorskip("distributed")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["dharm", *args])
    with pytest.raises(SystemExit) as info:
        cli.main()
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("dharm: error:")]
    assert info.value.code == 2 and len(lines) == 1, err
    message = lines[0].removeprefix("dharm: error: ")
    assert message.startswith(starts), message
    for word in absent:
        assert word not in message, message
    # Options are checked before any work: learn draws no data set, nothing is written.
    assert "data set" not in err
    assert list(tmp_path.iterdir()) == []


def test_only_whole_parameter_names_are_rewritten():
    @option_names(seed="--seed", n="--samples", joint="--joints", q_now="--from")
    def command(text):
        raise InputError(text)

    for text, expected in (
        ("seed: expected an integer, got -1", "--seed: expected an integer, got -1"),
        ("n: expected 1, got seed = 3.", "--samples: expected 1, got --seed = 3."),
        ("joint[2] at q_now is off", "--joints[2] at --from is off"),
        # A plain word stays a word of the sentence where it does not name the parameter.
        (
            "expected finite joint values, unknown joint 'J9'",
            "expected finite joint values, unknown joint 'J9'",
        ),
        ("/tmp/seed/n.npz: cannot write seed.npz", "/tmp/seed/n.npz: cannot write seed.npz"),
        ("seeds, n_val, max-n and dharm.seed stay", "seeds, n_val, max-n and dharm.seed stay"),
        ("a link 'seed' or \"n\" keeps its name", "a link 'seed' or \"n\" keeps its name"),
    ):
        with pytest.raises(InputError) as info:
            command(text)
        assert str(info.value) == expected


def test_a_branching_urdf_asks_for_the_tip_option(monkeypatch, capsys):
    # PR2 (example-robot-data) branches at its base: the message lists the tips and asks
    # for --tip, the option, not tip_link, the Python keyword.
    monkeypatch.setattr(sys, "argv", ["dharm", "info", _pr2()])
    with pytest.raises(SystemExit) as info:
        cli.main()
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("dharm: error:") == 1
    assert "pass --tip, one of the candidate tip links" in err and "l_gripper_palm_link" in err
    assert "tip_link" not in err
