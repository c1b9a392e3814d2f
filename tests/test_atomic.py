"""Files dharm writes are whole or absent: a failure mid-write leaves no partial file."""

from __future__ import annotations

import errno
import json
import os

import numpy as np
import pytest

import dharm
from dharm.io import atomic


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


def test_write_text_replaces_the_file_whole(tmp_path):
    p = tmp_path / "a.txt"
    atomic.write_text(p, "first")
    atomic.write_text(p, "second")
    assert p.read_text() == "second" and _names(tmp_path) == ["a.txt"]


@pytest.mark.parametrize("fault", [KeyboardInterrupt, OSError(errno.ENOSPC, "No space left")])
def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, fault):
    p = tmp_path / "report.json"
    p.write_text("old")
    with pytest.raises((KeyboardInterrupt, dharm.OutputError)), atomic.atomic_path(p) as tmp:
        tmp.write_text("half of the new cont")
        raise fault
    assert p.read_text() == "old" and _names(tmp_path) == ["report.json"]


def test_a_full_disk_is_an_output_error_naming_the_file(tmp_path):
    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(dharm.OutputError, match=r"x\.png.*No space left"):
        with atomic.atomic_path(tmp_path / "x.png") as tmp:
            tmp.write_bytes(b"\x89PNG")
            full()
    assert _names(tmp_path) == []


def test_the_temporary_name_keeps_the_suffix(tmp_path):
    # matplotlib picks the format from the suffix of the name it is given.
    with atomic.atomic_path(tmp_path / "plot.png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path and tmp.name.startswith(".")
        tmp.write_bytes(b"x")
    assert _names(tmp_path) == ["plot.png"]


def test_folders_that_cannot_be_written(tmp_path):
    plain = tmp_path / "file"
    plain.write_text("")
    for bad in (plain, plain / "sub", plain / "sub" / "deeper"):
        with pytest.raises(dharm.OutputError, match="existing file"):
            atomic.check_folder(bad)
        with pytest.raises(dharm.OutputError):
            atomic.ensure_folder(bad)
    assert atomic.check_folder(tmp_path / "new" / "one") == tmp_path / "new" / "one"
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_a_read_only_folder_is_refused(tmp_path, monkeypatch):
    # The tests may run as root, for whom chmod does not make a folder read-only;
    # report what a read-only mount reports.
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if "ro" in str(p) else real(p, mode))
    with pytest.raises(dharm.OutputError, match="read-only"):
        atomic.check_folder(tmp_path / "ro")
    (tmp_path / "ro").mkdir()
    with pytest.raises(dharm.OutputError, match="read-only"):
        atomic.ensure_folder(tmp_path / "ro")


def test_robot_and_map_saves_are_atomic(tmp_path, monkeypatch):
    robot = dharm.load("planar3")
    good = dharm.save(robot, tmp_path / "arm.yaml").read_text()

    def broken_dump(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez", broken_dump)
    smap = dharm.singularity.scan(robot, {"J2": (-1, 1, 5)})
    with pytest.raises(dharm.InputError, match="map.npz"):
        smap.save(tmp_path / "map.npz")
    monkeypatch.setattr(atomic, "_fsync", broken_dump)
    with pytest.raises(dharm.RobotFileError, match="arm.yaml"):
        dharm.save(robot, tmp_path / "arm.yaml")
    with pytest.raises(dharm.URDFError, match="arm.urdf"):
        dharm.save(robot, tmp_path / "arm.urdf")
    assert _names(tmp_path) == ["arm.yaml"] and (tmp_path / "arm.yaml").read_text() == good


def _small_check():
    from dharm.app.pipeline import run_check
    from dharm.app.task import task_from_dict

    data = {
        "robot": "ur5",
        "units": {"length": "m", "angle": "deg"},
        "start": [0, -70, 80, -100, -90, 0],
        "servo_period": 0.01,
        "path": [{"type": "line", "by": {"xyz": [0.02, 0, 0]}, "duration": 0.3}],
        "strategy": "none",
    }
    return run_check(task_from_dict(data, where="small"))


def test_check_outputs_are_whole_or_absent(tmp_path, monkeypatch):
    from dharm.app.report import write_outputs

    result = _small_check()
    files = write_outputs(result, tmp_path / "ok")
    assert files[0].name == "report.json"
    assert json.loads(files[0].read_text())["safe"] == result.safe

    # The disk fills while the plots are written: the files already written are whole,
    # the one being written is absent, and no report.json claims a complete set.
    import matplotlib.figure

    real = matplotlib.figure.Figure.savefig
    count = {"n": 0}

    def filling(self, fname, **kwargs):
        count["n"] += 1
        if count["n"] == 2:
            with open(fname, "wb") as f:
                f.write(b"\x89PNG\r\n" + b"\0" * 118)  # the 124-byte stub once seen
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, fname, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", filling)
    out = tmp_path / "full"
    with pytest.raises(dharm.OutputError, match="joint_speeds.png"):
        write_outputs(result, out)
    assert _names(out) == [
        "measures.png",
        "trajectory.csv",
        "trajectory.mat",
        "trajectory_ros.json",
    ]
    for name in ("trajectory.csv", "trajectory_ros.json"):
        assert (out / name).read_bytes() == (tmp_path / "ok" / name).read_bytes()
    assert (out / "measures.png").stat().st_size > 10_000
