"""The prebuilt tier: shipped compiled kernels, fresh, used on a cold cache, safely ignored.

Every run here is a subprocess with an empty NUMBA_CACHE_DIR, counting numba's compile
events. Nothing here writes into the shipped folder: the damaged-file test works on a
copy, pointed at by DHARM_PREBUILT_DIR.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from functools import reduce
from pathlib import Path

import numpy as np
import pytest

import dharm
from dharm.kernels import _prebuilt

SRC = Path(dharm.__file__).resolve().parent.parent
SHIPPED = Path(_prebuilt.FOLDER)
NOTICE = "dharm: compiling numerical kernels"
IK = ["ik", "ur5", "0.4", "0.1", "0.3", "180", "0", "0", "--deg"]  # the README's command
FIRST_CALL = (
    "import dharm, numpy as np; r = dharm.load('panda'); q = np.linspace(-1, 1, 7); "
    "T = r.fk(q); J = r.jacobian(q); res = r.ik(T); "
    "print(json.dumps({'T': T.tolist(), 'J': J.tolist(), 'q': res.q.tolist(), "
    "'ok': bool(res.success)}))"
)
SMALL = "import dharm; print(json.dumps(dharm.load('ur5').fk([0.1] * 6).tolist()))"
# Counts numba's compile events (a hit in either cache compiles nothing), then runs the
# code; the count is the last line of stderr.
COUNTING = """
import atexit, json, sys
from numba.core import event
compiled = []
class Count(event.Listener):
    def on_start(self, ev):
        compiled.append(getattr(ev.data["dispatcher"], "py_func", None))
    def on_end(self, ev):
        pass
event.register("numba:compile", Count())
atexit.register(lambda: sys.stderr.write(f"\\nnumba compiles: {len(compiled)}\\n"))
"""


def _manifest(folder: Path = SHIPPED) -> dict:
    return json.loads((folder / _prebuilt.MANIFEST).read_text(encoding="utf-8"))


def _run(code: str, tmp_path: Path, **env_extra):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("DHARM_", "NUMBA_"))}
    cache = tmp_path / f"numba-cache-{len(list(tmp_path.iterdir()))}"
    env.update(NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(SRC), **env_extra)
    proc = subprocess.run(
        [sys.executable, "-c", COUNTING + code],
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
        cwd=tmp_path,
    )
    lines = proc.stderr.strip().splitlines()
    assert lines and lines[-1].startswith("numba compiles: "), proc.stderr
    return proc, int(lines[-1].split(": ")[1]), "\n".join(lines[:-1]).strip()


def _cli(argv) -> str:
    return f"from dharm.cli import main\nmain({argv!r})"


def _usable_here() -> str:
    """Return why the shipped kernels cannot serve this checkout and machine ('' if they can)."""
    if not (SHIPPED / _prebuilt.MANIFEST).exists():
        return "no prebuilt kernels shipped"
    from numba.core.registry import cpu_target

    return _prebuilt.mismatch(_manifest(), cpu_target.target_context.codegen().magic_tuple())


needs_tier = pytest.mark.skipif(bool(_usable_here()), reason=_usable_here() or "usable")


def _panda_fk(q) -> np.ndarray:
    # An independent FK: the DH links' transforms (numpy), multiplied out.
    r = dharm.load("panda")
    return r.base @ reduce(np.matmul, r.link_transforms(np.asarray(q))) @ r.tool


def test_the_shipped_kernels_match_the_sources():
    # Fails when a kernel file changed and the prebuilt folder was not rebuilt
    # (`tools/build-prebuilt`): then the tier is ignored and first runs compile again.
    m = _manifest()
    assert m["digest"] == _prebuilt.digest(), "stale prebuilt kernels: run tools/build-prebuilt"
    assert m["entries"] > 0 and m["command"] == "tools/build-prebuilt"
    on_disk = sorted(
        p.relative_to(SHIPPED).as_posix()
        for p in SHIPPED.rglob("*")
        if p.is_file() and p.name != _prebuilt.MANIFEST
    )
    assert on_disk == sorted(m["files"])  # every file listed, nothing else shipped
    assert m["bytes"] == sum((SHIPPED / f).stat().st_size for f in m["files"])


def test_the_digest_covers_every_kernel_source_and_their_paths(tmp_path, monkeypatch):
    before = _prebuilt.digest()
    copy = tmp_path / "kernels"
    shutil.copytree(Path(_prebuilt.KERNELS), copy, ignore=shutil.ignore_patterns("prebuilt"))
    monkeypatch.setattr(_prebuilt, "KERNELS", str(copy))
    monkeypatch.setattr(_prebuilt, "_digest", [])
    assert _prebuilt.digest() == before  # bytes and relative paths only, not times
    (copy / "closed_form" / "ur.py").write_text(
        (copy / "closed_form" / "ur.py").read_text() + "\n", encoding="utf-8"
    )
    monkeypatch.setattr(_prebuilt, "_digest", [])
    assert _prebuilt.digest() != before


@needs_tier
def test_the_readme_ik_command_on_a_cold_cache_compiles_nothing(tmp_path):
    proc, compiled, err = _run(_cli(IK), tmp_path)
    assert proc.returncode == 0, err
    assert compiled == 0 and NOTICE not in err and err == "", err
    assert proc.stdout.startswith("solved") and "90.000000" in proc.stdout  # J5 = 90°

    proc, compiled, err = _run(f"import json\n{_cli([*IK, '--json'])}", tmp_path)
    out = json.loads(proc.stdout)
    assert compiled == 0 and out["success"]
    T = dharm.se3.pose([0.4, 0.1, 0.3], rpy=[180, 0, 0], degrees=True)
    ur5 = dharm.load("ur5")
    A = ur5.link_transforms(np.radians(out["q"]))
    np.testing.assert_allclose(ur5.base @ reduce(np.matmul, A) @ ur5.tool, T, atol=1e-9)


@needs_tier
def test_the_python_first_call_on_a_cold_cache_compiles_nothing(tmp_path):
    proc, compiled, err = _run(f"import json\n{FIRST_CALL}", tmp_path)
    assert proc.returncode == 0, err
    assert compiled == 0 and err == "", err
    out = json.loads(proc.stdout)
    q = np.linspace(-1, 1, 7)
    T = _panda_fk(q)
    np.testing.assert_allclose(out["T"], T, atol=1e-12)
    eps = 1e-6  # the position rows of J against central differences of the FK
    fd = [
        (_panda_fk(q + eps * e)[:3, 3] - _panda_fk(q - eps * e)[:3, 3]) / (2 * eps)
        for e in np.eye(7)
    ]
    np.testing.assert_allclose(np.asarray(out["J"])[:3], np.array(fd).T, atol=1e-7)
    assert out["ok"]
    np.testing.assert_allclose(_panda_fk(out["q"]), T, atol=1e-5)


def _small_expected() -> np.ndarray:
    r = dharm.load("ur5")
    return r.base @ reduce(np.matmul, r.link_transforms(np.full(6, 0.1))) @ r.tool


def test_a_wrong_digest_ignores_the_tier_and_results_stay_right(tmp_path):
    code = (
        "import json\nimport dharm.kernels._prebuilt as P\n"
        "P._digest.append('0' * 64)  # as if the sources had changed since the build\n" + SMALL
    )
    proc, compiled, err = _run(code, tmp_path)
    assert proc.returncode == 0, err
    assert compiled > 0  # compiled as without the tier
    assert "could not be read" not in err and "Traceback" not in err
    np.testing.assert_allclose(json.loads(proc.stdout), _small_expected(), atol=1e-12)


def test_prebuilt_off_compiles(tmp_path):
    proc, compiled, err = _run(f"import json\n{SMALL}", tmp_path, DHARM_PREBUILT="0")
    assert proc.returncode == 0, err
    assert compiled > 0 and NOTICE in err
    np.testing.assert_allclose(json.loads(proc.stdout), _small_expected(), atol=1e-12)


def test_a_damaged_prebuilt_file_is_ignored_and_never_touched(tmp_path):
    copy = tmp_path / "prebuilt"
    shutil.copytree(SHIPPED, copy)
    damaged = sorted(copy.rglob("chain.fk-*.nbi"))
    assert damaged
    for p in damaged:  # a truncated index, as a broken download would leave it
        p.write_bytes(p.read_bytes()[: p.stat().st_size // 3])

    def files() -> dict:
        return {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()}

    before = files()
    # The copy must be usable apart from the damage: same digest as these sources.
    m = _manifest(copy)
    m["digest"], m["versions"] = _prebuilt.digest(), _prebuilt.versions()
    from numba.core.registry import cpu_target

    m["magic"] = list(cpu_target.target_context.codegen().magic_tuple())
    (copy / _prebuilt.MANIFEST).write_text(json.dumps(m), encoding="utf-8")
    before[copy / _prebuilt.MANIFEST] = (copy / _prebuilt.MANIFEST).read_bytes()

    proc, compiled, err = _run(f"import json\n{SMALL}", tmp_path, DHARM_PREBUILT_DIR=str(copy))
    assert proc.returncode == 0, err
    assert compiled >= 1 and "Traceback" not in err
    tier_lines = [line for line in err.splitlines() if "prebuilt" in line]
    assert len(tier_lines) == 1 and "could not be read" in tier_lines[0], err
    np.testing.assert_allclose(json.loads(proc.stdout), _small_expected(), atol=1e-12)
    assert files() == before  # nothing written or removed
