"""Examples that cannot rot: the README's Python blocks run, and the API reference is whole."""

from __future__ import annotations

import importlib
import pathlib
import re
import shutil
import sysconfig

import matplotlib
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
API = ROOT / "docs" / "api"
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(path: pathlib.Path) -> list[str]:
    return FENCE.findall(path.read_text(encoding="utf-8"))


@pytest.fixture()
def user_folder(tmp_path, monkeypatch):
    # The README's examples name files a user would have: a URDF beside them.
    share = pathlib.Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share"
    urdf = share / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    shutil.copy(urdf, tmp_path / "panda.urdf")
    ur5 = share / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    shutil.copy(ur5, tmp_path / "ur5_robot.urdf")
    # and a joint recording (rad) of the humanoid7, for the learned-IK example.
    t = np.linspace(0, 2, 200)[:, None]
    log = 0.3 * np.sin(t * np.arange(1, 8)) + 0.1
    np.savetxt(
        tmp_path / "recording.csv", log, delimiter=",", header="J1,J2,J3,J4,J5,J6,J7", comments=""
    )
    monkeypatch.chdir(tmp_path)
    matplotlib.use("Agg")
    return tmp_path


def run_blocks(blocks: list[str], source: str) -> None:
    """Run code blocks in order in one namespace, as a reader pasting them would."""
    namespace: dict = {}
    for k, code in enumerate(blocks):
        try:
            exec(compile(code, f"{source} python block {k + 1}", "exec"), namespace)
        except Exception as exc:  # say which block broke, with its first line
            first = code.strip().splitlines()[0]
            raise AssertionError(
                f"{source} python block {k + 1} ({first!r}) failed: {exc!r}"
            ) from exc


def test_the_readme_python_examples_run_in_order(user_folder):
    blocks = python_blocks(ROOT / "README.md")
    assert len(blocks) >= 5
    run_blocks(blocks, "README.md")


def test_the_getting_started_page_runs(user_folder):
    text = (ROOT / "docs" / "getting_started.rst").read_text(encoding="utf-8")
    blocks = re.findall(r"^\.\. code-block:: python\n\n((?:    .*\n|\n)+)", text, re.M)
    assert blocks
    run_blocks([re.sub(r"^    ", "", b, flags=re.M) for b in blocks], "getting_started.rst")


def test_a_broken_example_fails_and_names_its_block():
    blocks = ["import dharm\nrobot = dharm.load('ur5')", "robot.fk(q_undefined)"]
    with pytest.raises(AssertionError, match=r"block 2 .*q_undefined"):
        run_blocks(blocks, "README.md")


@pytest.mark.parametrize(
    "package",
    ["dharm", "dharm.singularity", "dharm.motion", "dharm.app", "dharm.viz", "dharm.distributed"],
)
def test_every_public_name_is_in_the_api_reference(package):
    mod = importlib.import_module(package)
    page = API / f"{package}.rst"
    assert page.is_file(), f"docs/api/{package}.rst is missing: run python docs/api/write_pages.py"
    text = page.read_text(encoding="utf-8")
    listed = set(re.findall(r"^\.\. auto\w+:: (\w+)", text, re.M)) | set(
        re.findall(r"^\* `(\w+)`:", text, re.M)
    )
    missing = sorted(set(mod.__all__) - {"__version__"} - listed)
    assert not missing, (
        f"{package}: not in docs/api/{package}.rst: {missing} (run docs/api/write_pages.py)"
    )
