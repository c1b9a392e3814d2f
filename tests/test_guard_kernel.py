"""The guard's compiled cycle: options and state as records, one Jacobian per cycle, JSON states."""

from __future__ import annotations

import dataclasses
import inspect
import io
import json

import numpy as np
import pytest

import dharm
from dharm.errors import InputError
from dharm.io.jsontext import dumps, json_safe
from dharm.kernels.control import guard as kernel
from dharm.kernels.control import guarded, tracking
from dharm.kernels.control.options import (
    GUARD_OPTIONS,
    GUARD_STATE,
    TRACK_OPTIONS,
    guard_options,
    guard_state,
)
from dharm.motion.guard import Guard, GuardOptions, print_logger
from dharm.singularity import State, Thresholds

DT = 0.001
Q_UR5 = np.array([0.0, -1.2, 1.4, -1.6, 0.0, 0.3])


@pytest.fixture(scope="module")
def ur5():
    return dharm.load("ur5")


def test_guard_keywords_are_the_options_fields(ur5):
    # One source of truth: Guard's keywords are GuardOptions' fields, defaults included.
    params = inspect.signature(Guard).parameters
    keywords = [p.name for p in params.values() if p.kind is p.KEYWORD_ONLY]
    assert keywords == list(GuardOptions.names())
    for f in dataclasses.fields(GuardOptions):
        default = f.default_factory() if f.default is dataclasses.MISSING else f.default
        assert params[f.name].default == default
    with pytest.raises(InputError, match="lateny"):
        Guard(ur5, lateny=0.001)
    guard = Guard(ur5, latency=0.002, step_back_after=7)
    assert guard.latency == 0.002 and guard.step_back_after == 7
    guard.step_back_after = 3
    assert guard.options.step_back_after == 3
    with pytest.raises(InputError):
        guard.step_back_after = -1
    with pytest.raises(AttributeError):
        guard.latency = 0.1


def test_options_record_has_the_thresholds_of_their_one_source(ur5):
    th = Thresholds(p_warning=0.9, sigma_critical=0.001, condition_warning=40.0)
    rec = GuardOptions(thresholds=th, task_weights=(4, 4, 4, 1, 1, 1)).resolve(ur5).record
    assert rec.dtype == GUARD_OPTIONS and rec.shape == (1,)
    np.testing.assert_array_equal(rec[0]["th"], th.as_array())
    np.testing.assert_array_equal(rec[0]["sw"], [1, 1, 1, 0.5, 0.5, 0.5])
    assert (
        rec[0]["freeze_pair"] and not GuardOptions(freeze=[]).resolve(ur5).record[0]["freeze_pair"]
    )


def _as_records(a):
    # A view whose elements read fields as attributes (as numba's records do), so the
    # kernels' Python source runs as it is.
    return np.ascontiguousarray(a).view(np.recarray)


def _counted(real, calls: list):
    # `real` that appends to `calls` on each call: the Jacobians a cycle computes.
    def counted(*args):
        calls.append(1)
        return real(*args)

    return counted


def test_one_jacobian_per_guard_cycle_and_the_same_result(ur5, monkeypatch):
    calls = []
    counted = _counted(kernel._jacobian_into, calls)
    r = GuardOptions().resolve(ur5)
    v = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    compiled, python = guard_state(), _as_records(guard_state())
    for k, j5 in enumerate(np.linspace(0.3, -0.02, 12)):  # normal → warning → critical
        q = Q_UR5.copy()
        q[4] = j5
        qd_c, qd_p = np.zeros(6), np.zeros(6)
        args = (ur5.F, ur5.joint_codes, r.pairs, q, np.zeros(6), v, DT)
        limits = (ur5.qd_max, ur5.qlim, r.freeze)
        assert kernel.guard_step(*args, r.record, *limits, compiled, qd_c) == kernel.OK
        # Patched only around the Python source's run (a compile must not see it).
        with monkeypatch.context() as m:
            m.setattr(kernel, "_jacobian_into", counted)
            ok = kernel.guard_step.py_func(*args, _as_records(r.record), *limits, python, qd_p)
        assert ok == kernel.OK and len(calls) == k + 1
        np.testing.assert_array_equal(qd_p, qd_c)
        assert compiled.tolist() == python.tolist()
    assert compiled[0]["state"] == 2 and compiled[0]["frozen"] == 5  # J6 frozen


def test_one_jacobian_per_tracking_cycle_and_the_same_result(ur5, monkeypatch):
    calls = []
    counted = _counted(tracking._pose_jacobian, calls)
    q0 = Q_UR5.copy()
    q0[4] = 0.05
    T0 = ur5.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.01, 0.0, 0.005]
    path = dharm.motion.line(T0, T1, 0.02)
    opts = dharm.motion.TrackOptions()
    o = np.zeros(1, dtype=TRACK_OPTIONS)
    o[0] = opts.record(path)
    args = [
        ur5.F, ur5.joint_codes, dharm.motion.tracking.watched_pairs(ur5, None), path.poses,
        path.twists, path.dt, q0,
    ]  # fmt: skip
    rest = (np.sqrt(np.array(opts.task_weights)), ur5.qd_max, ur5.qlim)
    out_c, out_p = np.zeros((len(path) + 5, 19)), np.zeros((len(path) + 5, 19))
    M_c, status_c = guarded.track_guarded(*args, o[0], *rest, out_c)
    # The loop's and the cycle start's Python source, so the counted Jacobian is called.
    monkeypatch.setattr(tracking, "_pose_jacobian", counted)
    monkeypatch.setattr(tracking, "observe", tracking.observe.py_func)
    monkeypatch.setattr(guarded, "begin", tracking.begin.py_func)
    M_p, status_p = guarded.track_guarded.py_func(*args, _as_records(o)[0], *rest, out_p)
    assert (M_p, status_p) == (M_c, status_c) and M_c >= len(path)
    assert len(calls) == M_p  # one Jacobian per cycle (row), the figures' too
    np.testing.assert_array_equal(out_p[:M_p], out_c[:M_c])


def test_guard_state_record_starts_normal():
    s = guard_state()
    assert s.dtype == GUARD_STATE
    assert s[0]["state"] == 0 and s[0]["critical"] == 0 and s[0]["frozen"] == -1


def test_states_serialise_as_their_labels(ur5):
    step = Guard(ur5).step(Q_UR5, np.array([0.05, 0, 0.02, 0, 0.1, 0]), DT)
    assert step.state == State.CRITICAL
    assert json.loads(dumps({"state": step.state}))["state"] == "critical"
    assert json_safe([State.NORMAL, {State.WARNING: State.WARNING}]) == [
        "normal",
        {"warning": "warning"},
    ]
    record = step.to_dict()
    assert json.loads(dumps(record))["state"] == "critical"
    assert record["frozen"] == ["J6"] and record["qd"] == step.qd.tolist()
    out = io.StringIO()
    Guard(ur5, on_cycle=print_logger(out)).step(Q_UR5, np.zeros(6), DT)
    assert " critical " in out.getvalue()


def test_guard_options_record_takes_every_field():
    values = dict.fromkeys(GUARD_OPTIONS.names, 0.0)
    values.update(sw=np.ones(6), th=np.arange(6.0), freeze_pair=True)
    rec = guard_options(**values)
    assert rec[0]["freeze_pair"] and rec[0]["th"][5] == 5.0
    assert list(inspect.signature(guard_options).parameters) == list(GUARD_OPTIONS.names)
