"""First use of the kernels: the compile notice, a corrupted cache, one compiled copy each."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import dharm
from dharm.kernels import chain_blocks as B
from dharm.kernels import ik

NOTICE = "dharm: compiling numerical kernels"
# The smallest real first use: one forward kinematics call (two small kernels).
FIRST_FK = "import dharm; print(dharm.load('ur5').fk([0.1] * 6)[0, 3].round(12))"


def _run(cache: Path, program: str = FIRST_FK):
    # The compiling path: the user's own cache in `cache`, without the shipped kernels.
    env = {k: v for k, v in os.environ.items() if k != "DHARM_COMPILE_NOTICE"}
    env["NUMBA_CACHE_DIR"] = str(cache)
    env["DHARM_PREBUILT"] = "0"
    env["PYTHONPATH"] = str(Path(dharm.__file__).resolve().parent.parent)
    return subprocess.run(
        [sys.executable, "-c", program], capture_output=True, text=True, timeout=600, env=env
    )


def test_notice_on_a_cold_cache_only_and_a_corrupted_cache_recovers(tmp_path):
    expected = f"{dharm.load('ur5').fk([0.1] * 6)[0, 3].round(12)}"
    cold = _run(tmp_path)
    assert cold.returncode == 0, cold.stderr
    assert cold.stdout.strip() == expected
    assert cold.stderr.count(NOTICE) == 1, cold.stderr  # once, on stderr, not stdout
    assert NOTICE not in cold.stdout

    warm = _run(tmp_path)
    assert warm.returncode == 0 and warm.stdout.strip() == expected
    assert warm.stderr == "", warm.stderr  # nothing compiled, nothing said

    # Truncate every cache file of the kernel the command calls (index and data), as a
    # full disk or a killed writer would leave them.
    files = sorted(p for p in tmp_path.rglob("*") if p.name.startswith("chain.fk-"))
    assert any(p.suffix == ".nbi" for p in files) and any(p.suffix == ".nbc" for p in files)
    for p in files:
        p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 3])
    broken = _run(tmp_path)
    assert broken.returncode == 0, broken.stderr
    assert broken.stdout.strip() == expected
    assert "could not be read" in broken.stderr and "Traceback" not in broken.stderr
    assert len(broken.stderr.strip().splitlines()) <= 2  # the cache line (and the notice)

    again = _run(tmp_path)  # rebuilt: quiet again
    assert again.returncode == 0 and again.stdout.strip() == expected
    assert again.stderr == "", again.stderr


def test_read_only_and_writeable_arrays_share_one_compiled_kernel():
    T = np.eye(4)
    A = np.eye(4)
    e = np.empty(6)
    ik.pose_residual(T, A, e)
    T.flags.writeable = False
    A.flags.writeable = False
    ik.pose_residual(T, A, e)
    assert len(ik.pose_residual.overloads) == 1


EVERY_IK_CALLER = """
import numpy as np, dharm
from dharm.kernels import ik
robot = dharm.load("panda")
q = robot.qlim.mean(axis=1) + 0.2
T = robot.fk(q)
assert robot.ik(T, q + 0.05).success  # single solve (literal-free Python call)
path = robot.fk(q + np.linspace(0, 0.02, 5)[:, None])
path.flags.writeable = False  # read-only poses, as a Path holds them
assert robot.ik_path(path, q).success.all()  # compiled caller with literal arguments
print(len(ik._solve_verified.overloads))
"""


def test_every_ik_caller_shares_one_compiled_solver(tmp_path):
    # In a compiling process: shipped kernels would hold the solver inside their callers.
    run = _run(tmp_path, EVERY_IK_CALLER)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "1"


def test_serial_twins_give_the_parallel_kernels_bits_from_their_own_cache_files():
    robot = dharm.load("panda")
    Q = robot.random_q(70, seed=3)
    for what, size in ((B.FK, 16), (B.FRAMES, 16 * robot.n), (B.JACOBIAN_TOOL, 6 * robot.n)):
        par, ser = np.empty((len(Q), size)), np.empty((len(Q), size))
        B.blocks(robot.chain, Q, what, par)
        B.blocks_serial(robot.chain, Q, what, ser)
        np.testing.assert_array_equal(par, ser)
    assert B.blocks._cache._cache_file._index_path != B.blocks_serial._cache._cache_file._index_path


def test_a_slice_assignment_of_the_wrong_shape_names_both_shapes_and_numba_keeps_its_own():
    import numba
    import numba.np.arrayobj

    from dharm.kernels._jit import njit

    numbas = numba.np.arrayobj.raise_with_shape_context

    def put(W, J):
        W[:, :] = J
        return W[0, 0]

    kernel = njit(cache=True)(put)
    assert kernel(np.zeros((2, 3)), np.ones((2, 3))) == 1.0
    try:
        kernel(np.zeros((2, 3)), np.ones((3, 3)))
    except ValueError as exc:
        assert exc.args[1:] == ((3, 3), (2, 3)), exc.args  # input's shape, then target's
    else:
        raise AssertionError("a mismatched slice assignment went through")
    assert numba.np.arrayobj.raise_with_shape_context is numbas  # restored after compiling
    plain = numba.njit(put)  # numba's own functions keep numba's message
    try:
        plain(np.zeros((2, 3)), np.ones((3, 3)))
    except ValueError as exc:
        assert "(3, 3)" in str(exc) and len(exc.args) == 1, exc.args
    else:
        raise AssertionError("numba's slice assignment went through")
