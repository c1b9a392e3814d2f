"""Batch kernels (blocks of configurations, polynomial sin/cos) against the single kernels.

A stack of configurations runs through `dharm.kernels.chain_blocks`; one
configuration runs through the single-configuration kernels (libm sin/cos). The two must
agree for every batch size (whole blocks, ragged tails, empty), every quadrant, huge
angles (which take the single-configuration path inside the batch), both joint kinds and
both Jacobian frames; and ``out=`` must write in place or refuse clearly.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

import dharm
from _robots import mixed_robot
from dharm.kernels import chain_blocks as chain

POSE_TOL = 1e-15
JAC_TOL = 1e-14
SIZES = [0, 1, 31, 32, 33, 1000]

ROBOTS = {
    "panda": lambda: dharm.load("panda"),
    "lwr4": lambda: dharm.load("lwr4"),
    "mixed": mixed_robot,
}


@pytest.fixture(scope="module", params=list(ROBOTS))
def robot(request):
    return ROBOTS[request.param]()


def _prismatic(robot):
    return np.array([t == "prismatic" for t in robot.joint_types])


def _random_q(robot, N, scale, seed):
    # Revolute joints uniform in ±scale [rad]; prismatic joints in ±1 m (a stroke of
    # `scale` metres would only scale the absolute differences with the arm's size).
    rng = np.random.default_rng(seed)
    Q = rng.uniform(-scale, scale, (N, robot.n))
    p = _prismatic(robot)
    Q[:, p] = rng.uniform(-1.0, 1.0, (N, int(p.sum())))
    return Q


def _loop(fn, Q, **kw):
    # The single-configuration kernel, one row at a time.
    return np.array([fn(q, **kw) for q in Q]).reshape(Q.shape[:-1] + fn(Q[0], **kw).shape)


def _assert_batch_equals_loop(robot, Q):
    for fn, kw, tol in (
        (robot.fk, {}, POSE_TOL),
        (robot.joint_frames, {}, POSE_TOL),
        (robot.jacobian, {"frame": "world"}, JAC_TOL),
        (robot.jacobian, {"frame": "tool"}, JAC_TOL),
    ):
        batch = fn(Q, **kw)
        loop = _loop(fn, Q, **kw)
        assert batch.shape == loop.shape
        err = np.abs(batch - loop).max()
        assert err <= tol, f"{fn.__name__}{kw}: max |batch - single| = {err:.3e}"


# ----------------------------------------------------------------------- agreement
@pytest.mark.parametrize("N", SIZES)
def test_batch_equals_single_for_random_q(robot, N):
    Q = _random_q(robot, N, 4 * math.pi, seed=N)
    for fn, tail in ((robot.fk, (4, 4)), (robot.jacobian, (6, robot.n))):
        assert fn(Q).shape == (N, *tail)
    if N:
        _assert_batch_equals_loop(robot, Q)


def test_batch_equals_single_near_multiples_of_half_pi(robot):
    # Every quadrant boundary of the range reduction, exactly and a few ulps or a tiny
    # angle either side (sin/cos near 0 and ±1 must keep their absolute accuracy).
    k = np.arange(-16, 17)
    centres = k * (math.pi / 2)
    near = [
        centres,
        np.nextafter(centres, np.inf),
        np.nextafter(centres, -np.inf),
        centres + 1e-12,
        centres - 1e-9,
        centres + math.pi / 4,  # the reduction's own boundary |r| = π/4
        np.nextafter(centres + math.pi / 4, np.inf),
    ]
    values = np.concatenate(near)
    rng = np.random.default_rng(1)
    Q = rng.choice(values, size=(4 * len(values), robot.n))
    p = _prismatic(robot)
    Q[:, p] = rng.uniform(-1.0, 1.0, (len(Q), int(p.sum())))
    _assert_batch_equals_loop(robot, Q)


@pytest.mark.parametrize("scale", [1e3, 1e5, 1e7])
def test_batch_equals_single_for_large_angles(robot, scale):
    # 1e3 and 1e5 run the polynomial (its bound is chain.Q_FAST = 1e5); 1e7 takes the
    # single-configuration path for its block.
    Q = _random_q(robot, 200, scale, seed=int(math.log10(scale)))
    _assert_batch_equals_loop(robot, Q)


#: A few units in the last place of 1: how far two compilations of one formula may part.
ULPS = 4 * np.finfo(np.float64).eps


def test_large_angle_blocks_use_the_single_kernel(robot):
    # A block with one revolute value beyond Q_FAST (or exactly at it, just past it) runs
    # the single kernel configuration by configuration. Other blocks of the same batch
    # stay on the block path and still agree to rounding. "The same code" is not "the
    # same bits": LLVM may fuse multiply-adds differently where the single kernel is
    # inlined into the batch loop, and did on one machine (2.2e-16 apart), so the slow
    # blocks are held to a few ulp, far tighter than the block path's polynomial.
    B = chain.B
    Q = _random_q(robot, 3 * B + 5, 4 * math.pi, seed=7)
    revolute = int(np.flatnonzero(~_prismatic(robot))[0])
    Q[B + 3, revolute] = 3e7  # block 1
    Q[3 * B + 1, revolute] = np.nextafter(chain.Q_FAST, np.inf)  # the ragged last block
    Q[5, revolute] = -chain.Q_FAST  # block 0: at the bound, still the polynomial
    slow = np.r_[B : 2 * B, 3 * B : len(Q)]
    for fn, kw in ((robot.fk, {}), (robot.jacobian, {}), (robot.jacobian, {"frame": "tool"})):
        batch = fn(Q, **kw)
        loop = _loop(fn, Q, **kw)
        assert np.abs(batch[slow] - loop[slow]).max() <= ULPS * max(1.0, np.abs(loop).max())
        assert np.abs(batch - loop).max() <= (POSE_TOL if fn is robot.fk else JAC_TOL)
    frames, frames_loop = robot.joint_frames(Q)[slow], _loop(robot.joint_frames, Q)[slow]
    assert np.abs(frames - frames_loop).max() <= ULPS * max(1.0, np.abs(frames_loop).max())


def test_prismatic_joint_translates_the_tool_in_a_batch():
    robot = mixed_robot()
    p = int(np.flatnonzero(_prismatic(robot))[0])
    Q = _random_q(robot, 40, 3.0, seed=3)
    Q2 = Q.copy()
    Q2[:, p] += 0.25
    T, T2 = robot.fk(Q), robot.fk(Q2)
    # The tool moves 0.25 m along the prismatic joint's axis, orientation unchanged.
    axis = robot.joint_frames(Q)[:, p, :3, 2]
    assert np.abs(T2[:, :3, 3] - T[:, :3, 3] - 0.25 * axis).max() < 1e-14
    assert np.abs(T2[:, :3, :3] - T[:, :3, :3]).max() < 1e-15
    J = robot.jacobian(Q)
    assert np.abs(J[:, :3, p] - axis).max() < 1e-15 and not J[:, 3:, p].any()


def test_leading_dimensions_and_strided_input(robot):
    Q = _random_q(robot, 2 * 3 * 35, 4 * math.pi, seed=11).reshape(2, 3, 35, robot.n)
    _assert_batch_equals_loop(robot, Q.reshape(-1, robot.n))
    assert robot.fk(Q).shape == (2, 3, 35, 4, 4)
    strided = np.asfortranarray(Q)[:, ::2]
    np.testing.assert_array_equal(robot.jacobian(strided), robot.jacobian(strided.copy()))


# ----------------------------------------------------------------------- sin/cos
@njit(cache=False)
def _block_sincos(x):
    B = chain.B
    s = np.empty(x.shape[0])
    c = np.empty(x.shape[0])
    ls = np.empty(B)
    lc = np.empty(B)
    for j in range(0, x.shape[0], B):
        chain._sincos_lanes(x[j : j + B], ls, lc)
        s[j : j + B] = ls
        c[j : j + B] = lc
    return s, c


@pytest.mark.parametrize("scale", [1e-300, 1e-8, math.pi / 4, 4 * math.pi, 1e3, 1e5])
def test_block_sincos_is_within_an_ulp_of_libm(scale):
    x = np.random.default_rng(2).uniform(-scale, scale, 64 * chain.B)
    s, c = _block_sincos(x)
    # sin/cos ∈ [-1, 1]: one ulp of 1 bounds the error; tiny angles are exact.
    assert np.abs(s - np.sin(x)).max() <= 2.0**-52
    assert np.abs(c - np.cos(x)).max() <= 2.0**-52
    assert np.abs(s * s + c * c - 1.0).max() <= 4 * 2.0**-52


# ----------------------------------------------------------------------- out=
CALLS = {
    "fk": (lambda r, q, **kw: r.fk(q, **kw), lambda n: (4, 4)),
    "jacobian": (lambda r, q, **kw: r.jacobian(q, **kw), lambda n: (6, n)),
    "jacobian_tool": (lambda r, q, **kw: r.jacobian(q, frame="tool", **kw), lambda n: (6, n)),
    "joint_frames": (lambda r, q, **kw: r.joint_frames(q, **kw), lambda n: (n, 4, 4)),
}


@pytest.mark.parametrize("name", list(CALLS))
@pytest.mark.parametrize("lead", [(), (0,), (1,), (33,), (2, 17)])
def test_out_is_written_in_place_and_returned(robot, name, lead):
    call, tail = CALLS[name]
    Q = _random_q(robot, int(np.prod(lead)), 4 * math.pi, seed=5).reshape(*lead, robot.n)
    expected = call(robot, Q)
    out = np.full(lead + tail(robot.n), np.nan)
    got = call(robot, Q, out=out)
    assert got is out
    np.testing.assert_array_equal(out, expected)
    # Reusing the buffer for other configurations overwrites every entry.
    Q2 = Q + 0.5
    call(robot, Q2, out=out)
    np.testing.assert_array_equal(out, call(robot, Q2))


@pytest.mark.parametrize("name", list(CALLS))
def test_out_rejects_what_it_cannot_write_into(robot, name):
    call, tail = CALLS[name]
    Q = _random_q(robot, 10, 1.0, seed=6)
    shape = (10, *tail(robot.n))
    good = np.empty(shape)
    bad = {
        "shape": np.empty((11, *tail(robot.n))),
        "shape of one configuration": np.empty(tail(robot.n)),
        "float32": np.empty(shape, dtype=np.float32),
        "big-endian": np.empty(shape, dtype=">f8"),
        "Fortran order": np.asfortranarray(good),
        "strided view": np.empty((20, *tail(robot.n)))[::2],
        "list": good.tolist(),
    }
    read_only = np.empty(shape)
    read_only.flags.writeable = False
    bad["read-only"] = read_only
    for why, out in bad.items():
        with pytest.raises(dharm.InputError, match="out") as info:
            call(robot, Q, out=out)
        assert str(info.value).startswith("out"), why
    # Wrong-shape errors are also ShapeErrors, and say which shape was expected.
    with pytest.raises(dharm.ShapeError, match=str(shape).replace("(", r"\(").replace(")", r"\)")):
        call(robot, Q, out=bad["shape"])
    # A single configuration takes the result's own shape.
    with pytest.raises(dharm.ShapeError):
        call(robot, Q[0], out=good)
    assert call(robot, Q[0], out=np.empty(tail(robot.n))).shape == tail(robot.n)


def test_out_must_not_overlap_q(robot):
    buf = np.zeros(40 * 16)
    Q = buf[: 40 * robot.n].reshape(40, robot.n)
    with pytest.raises(dharm.InputError, match="share memory"):
        robot.fk(Q, out=buf.reshape(40, 4, 4))


# ----------------------------------------------------------------------- bad input
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("use_out", [False, True])
def test_non_finite_entry_in_a_stack_is_named(robot, bad, use_out):
    Q = _random_q(robot, 70, 1.0, seed=8).reshape(2, 35, robot.n)
    Q[1, 33, robot.n - 1] = bad
    for name, (call, tail) in CALLS.items():
        out = np.full((2, 35, *tail(robot.n)), 7.0)
        kw = {"out": out} if use_out else {}
        with pytest.raises(dharm.InputError, match=rf"q\[1, 33, {robot.n - 1}\]"):
            call(robot, Q, **kw)
        # Nothing was written before the refusal.
        assert (out == 7.0).all(), name


# ----------------------------------------------------------------------- numba cache
_CACHE_STEPS = {
    # What each fresh process calls. Caching the writing kernels in one process and the
    # allocating ones in another, then loading both, is the order that made an earlier
    # version (a cached plain function wrapping the parallel kernel) segfault.
    "into": "r.jacobian(Q, out=np.empty((40, 6, 7))); r.fk(Q, out=np.empty((40, 4, 4)))",
    "alloc": "r.jacobian(Q); r.fk(Q)",
    "both": "assert np.abs(r.jacobian(Q)[5] - r.jacobian(Q[5])).max() < 1e-14; "
    "assert np.abs(r.fk(Q, out=np.empty((40, 4, 4)))[7] - r.fk(Q[7])).max() < 1e-15",
}


def test_batch_kernels_survive_numbas_cache_across_processes(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    for step, calls in _CACHE_STEPS.items():
        code = (
            "import numpy as np, dharm\n"
            "r = dharm.load('panda'); Q = r.random_q(40, seed=0)\n"
            f"{calls}\nprint('ok')\n"
        )
        proc = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=900, env=env
        )
        assert proc.returncode == 0 and proc.stdout.strip() == "ok", (
            f"step {step!r}: exit {proc.returncode}: {proc.stderr[-2000:]}"
        )
