"""IKOptions, the method table and IKSolver: equal options take one path, no silent fallback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dharm
from dharm.errors import InputError, NoClosedFormError
from dharm.ik import IKOptions, IKSolver
from dharm.ik.methods import METHODS
from dharm.ik.options import METHOD_NAMES


@pytest.fixture(scope="module")
def ur5():
    return dharm.load("ur5")


@pytest.fixture(scope="module")
def panda():
    return dharm.load("panda")


def _targets(robot, count, seed):
    Q = robot.random_q(count, seed=seed)
    return robot.fk(Q), robot.random_q(count, seed=seed + 1)


def test_options_are_checked_once_and_compare_by_value():
    a = IKOptions(mask=[1, 1, 1, 1, 1, 1], weights=np.ones(6))
    b = IKOptions(mask=(True,) * 6, weights=[1.0] * 6)
    assert a == b and hash(a) == hash(b)
    assert a.full_pose and np.array_equal(a.axis_weights, np.ones(6))
    assert not IKOptions(mask=[1, 1, 1, 0, 0, 0]).full_pose
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.tol_pos = 1.0
    assert a.replace(restarts=3).restarts == 3
    for bad in (
        {"tol_pos": 0.0},
        {"tol_rot": float("nan")},
        {"mask": [1, 1]},
        {"weights": [-1, 1, 1, 1, 1, 1]},
        {"mask": [0] * 6},
        {"restarts": -1},
        {"restarts": 2.0},
        {"max_iterations": 0},
        {"seed": -3},
        {"time_budget": 0},
        {"method": "fast"},
    ):
        with pytest.raises(InputError, match=next(iter(bad)).split("_")[0]):
            IKOptions(**bad)
    with pytest.raises(InputError, match="unknown options"):
        a.replace(tolerance=1.0)


def test_the_method_table_names_every_method_value():
    assert set(METHODS) | {"auto"} == set(METHOD_NAMES)
    assert all(METHODS[name].name == name for name in METHODS)


def test_equal_arguments_take_the_same_path(ur5):
    T, Q0 = _targets(ur5, 20, seed=3)
    for t, q0 in zip(T, Q0, strict=True):
        default = ur5.ik(t, q0)
        assert default.success and default.solver == "analytic"
        for same in ({"mask": [1] * 6}, {"weights": [1.0] * 6}, {"restarts": 50, "seed": 0}):
            other = ur5.ik(t, q0, **same)
            assert other.solver == "analytic"
            assert np.array_equal(other.q, default.q)
    # Leaving an axis out is another problem: the numerical solver takes it.
    assert ur5.ik(T[0], Q0[0], mask=[1, 1, 1, 0, 0, 0]).solver == "numerical"


def test_analytic_never_falls_back(ur5, panda):
    T, Q0 = _targets(panda, 1, seed=5)
    with pytest.raises(NoClosedFormError, match="no closed-form family"):
        panda.ik(T[0], Q0[0], method="analytic")
    assert issubclass(NoClosedFormError, InputError)
    with pytest.raises(NoClosedFormError, match="full pose"):
        ur5.ik(ur5.fk(np.zeros(6)), method="analytic", mask=[1, 1, 1, 0, 0, 0])
    # Limits that leave out every solution of a target: the closed form reports a failure
    # with its reason; "auto" hands the target to the numerical solver.
    q = np.array([0.3, -1.2, 1.0, -0.5, 0.8, 0.2])
    narrow = ur5.replace(qlim=np.column_stack([q + 0.05, q + 0.3]))
    res = narrow.ik(ur5.fk(q), q + 0.1, method="analytic")
    assert not res.success and res.solver == "analytic" and "closed form" in res.reason
    batch = narrow.ik(np.stack([ur5.fk(q)] * 2), q + 0.1, method="analytic")
    assert not batch.success.any() and set(batch.solver) == {"analytic"}
    auto = narrow.ik(ur5.fk(q), q + 0.1, restarts=2)
    assert auto.solver == "numerical" and not auto.success


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_a_solver_object_equals_robot_ik(name):
    robot = dharm.load(name)
    T, Q0 = _targets(robot, 6, seed=7)
    solver = robot.ik_solver(tol_pos=1e-7, restarts=10)
    assert isinstance(solver, IKSolver) and solver.options == IKOptions(tol_pos=1e-7, restarts=10)
    for t, q0 in zip(T, Q0, strict=True):
        a, b = solver.solve(t, q0), robot.ik(t, q0, tol_pos=1e-7, restarts=10)
        assert a.success and b.success and np.array_equal(a.q, b.q) and a.solver == b.solver
    batch = solver.solve(T, Q0)
    assert batch.success.all() and np.allclose(robot.fk(batch.q), T, atol=1e-6)
    for i in range(len(T)):
        assert np.array_equal(batch.q[i], solver.solve(T[i], Q0[i]).q)


@pytest.mark.parametrize("method", ["auto", "numerical"])
def test_the_fast_path_equals_the_checked_path(ur5, method):
    T, Q0 = _targets(ur5, 4, seed=9)
    for t, q0 in zip(T, Q0, strict=True):
        fast = ur5.ik(t, q0, method=method)
        for t2, q2 in ((t.tolist(), q0.tolist()), (np.asfortranarray(t), q0), (t[None][0], q0)):
            slow = ur5.ik(t2, q2, method=method)
            assert np.array_equal(fast.q, slow.q) and fast.solver == slow.solver


@pytest.mark.parametrize("method", ["auto", "analytic", "numerical"])
def test_bad_input_through_the_fast_path_is_refused(ur5, method):
    T = ur5.fk(np.zeros(6))
    with pytest.raises(InputError, match="T"):
        ur5.ik(T * 2.0, np.zeros(6), method=method)
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(InputError, match="T"):
        ur5.ik(bad, np.zeros(6), method=method)
    with pytest.raises(InputError, match="q0"):
        ur5.ik(T, np.full(6, np.nan), method=method)
