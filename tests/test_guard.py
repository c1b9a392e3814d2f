"""The real-time guard: bounded, finite joint velocities, states with hysteresis, recovery."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dharm
from dharm.errors import InputError, ShapeError
from dharm.motion.guard import Guard, GuardStep, print_logger
from dharm.singularity import Thresholds

DT = 0.001
SPEED_TOL = 1e-9
Q_UR5 = np.array([0.0, -1.2, 1.4, -1.6, 0.0, 0.3])  # J5 = 0: exactly singular


@pytest.fixture(scope="module")
def ur5():
    return dharm.load("ur5")


@pytest.fixture(scope="module")
def lwr4():
    return dharm.load("lwr4")


def ur5_at(j5_deg):
    q = Q_UR5.copy()
    q[4] = math.radians(j5_deg)
    return q


def test_exact_singularity_gives_finite_bounded_output(ur5):
    J = ur5.jacobian(Q_UR5)
    U, S, _ = np.linalg.svd(J)
    assert S[-1] < 1e-12  # the configuration really is singular
    lost = U[:, -1]  # the twist no joint velocity can produce
    twists = [lost, 10 * lost, np.array([0.05, 0, 0.02, 0, 0.1, 0]), np.full(6, 1e6)]
    for freeze in (None, []):
        guard = Guard(ur5, freeze=freeze)
        for v in twists:
            step = guard.step(Q_UR5, v, DT)
            assert np.isfinite(step.qd).all()
            assert (np.abs(step.qd) <= ur5.qd_max * (1 + SPEED_TOL)).all()
            assert step.state == "critical"
            assert step.condition == math.inf
            assert step.parallel_index == pytest.approx(1.0)
            assert np.isfinite([step.sigma_min, step.manipulability, step.damping]).all()


def test_normal_state_follows_the_twist(ur5):
    q = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    v = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    step = Guard(ur5).step(q, v, DT)
    assert step.state == "normal" and step.action == "none"
    assert step.frozen == ()
    np.testing.assert_array_equal(step.gain_scale, 1.0)
    # Small damping only: the tool moves as asked, to well under a percent.
    np.testing.assert_allclose(ur5.jacobian(q) @ step.qd, v, atol=1e-3 * np.abs(v).max())


def test_random_cycles_never_exceed_speed_limits(ur5, lwr4):
    rng = np.random.default_rng(7)
    for robot in (ur5, lwr4):
        guard = Guard(robot, latency=0.002)
        for _ in range(300):
            q = robot.random_q(seed=int(rng.integers(2**31)))
            v = rng.normal(size=6) * rng.choice([0.01, 1.0, 100.0])
            step = guard.step(q, v, DT)
            assert np.isfinite(step.qd).all()
            assert (np.abs(step.qd) <= robot.qd_max * (1 + SPEED_TOL)).all()
            assert step.state in ("normal", "warning", "critical")


def test_hysteresis_on_the_parallel_index(ur5):
    # σ thresholds at 0 leave P alone in charge; on a UR5 P = |cos J5| (J4 against J6).
    guard = Guard(ur5, thresholds=Thresholds(sigma_warning=0.0, sigma_critical=0.0))
    angles = np.r_[np.linspace(30, 2, 141), np.linspace(2, 30, 141)]
    got, expected, state = [], [], "normal"
    for k, a in enumerate(angles):
        step = guard.step(ur5_at(a), np.zeros(6), DT)
        P = step.parallel_index
        assert P == pytest.approx(abs(math.cos(math.radians(a))), abs=1e-12)
        # The documented bands: enter at 0.95 / 0.99, leave below 0.93 / 0.97.
        if P >= 0.99:
            state = "critical"
        elif state == "critical" and P >= 0.97:
            state = "critical"
        elif P >= 0.95 or (state != "normal" and P >= 0.93):
            state = "warning"
        else:
            state = "normal"
        got.append(step.state)
        expected.append(state)
        if k == 0:
            assert step.state == "normal"
    assert got == expected
    rising, falling = got[:141], got[141:]
    # Critical is entered at 8.1° and left at 14.1°: more critical samples on the way back.
    assert 0 < rising.count("critical") < falling.count("critical")
    # Falling, the states are left later (at smaller P) than they were entered.
    first_warning = angles[got.index("warning")]
    last_warning = angles[len(got) - 1 - got[::-1].index("warning")]
    assert last_warning > first_warning


def test_hysteresis_on_sigma(ur5):
    # P out of the way (1.0 with no band needs exact alignment): σ_min alone decides.
    th = Thresholds(p_warning=1.0, p_critical=1.0)
    guard = Guard(ur5, thresholds=th, hysteresis=(0.0, 1.2))
    angles = np.r_[np.linspace(25, 1, 121), np.linspace(1, 25, 121)]
    state = "normal"
    for a in angles:
        step = guard.step(ur5_at(a), np.zeros(6), DT)
        s = step.sigma_min
        if s <= th.sigma_critical or (state == "critical" and s <= 1.2 * th.sigma_critical):
            state = "critical"
        elif s <= th.sigma_warning or (state != "normal" and s <= 1.2 * th.sigma_warning):
            state = "warning"
        else:
            state = "normal"
        assert step.state == state, (a, s)


def test_critical_freezes_the_whipping_joint_of_the_aligned_wrist(ur5):
    guard = Guard(ur5)
    v = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    q = ur5_at(1.0)
    step = guard.step(q, v, DT)
    assert step.state == "critical"
    # J4 ∥ J6: J6 is held, J4 and J5 (between) keep working with the arm.
    assert step.frozen == ("J6",)
    assert step.action == "freeze"
    assert step.qd[5] == 0.0
    assert np.abs(step.qd[:5]).min() > 0
    np.testing.assert_array_equal(step.gain_scale, [1, 1, 1, 1, 1, 0.3])
    # The ill-conditioned direction is gone: the free columns are well conditioned …
    J = ur5.jacobian(q)
    s_all = np.linalg.svd(J, compute_uv=False)
    s_free = np.linalg.svd(J[:, :5], compute_uv=False)
    assert s_free[-1] > 10 * s_all[-1]
    # … and the position is held as well as with every joint free.
    free = Guard(ur5, freeze=[]).step(q, v, DT)
    err = np.linalg.norm(J[:3] @ step.qd - v[:3])
    assert err <= np.linalg.norm(J[:3] @ free.qd - v[:3]) + 1e-3 * np.linalg.norm(v[:3])


@pytest.mark.parametrize(
    ("name", "q", "frozen", "kept"),
    [
        # humanoid7 stretched elbow (J3 ∥ J5 at J4 = 0): J5 held, the elbow J4 kept.
        ("humanoid7", [0.1, 0.7, 0.2, 0.02, 0.3, 0.9, 0.1], ("J5",), "J4"),
        # lwr4 wrist J5 ∥ J7 at J6 = 0: J7 held.
        ("lwr4", [0.2, 0.6, 0.3, -1.3, 0.2, 0.01, 0.1], ("J7",), "J4"),
    ],
)
def test_default_freeze_keeps_the_elbow(name, q, frozen, kept):
    robot = dharm.load(name)
    step = Guard(robot).step(np.array(q), np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1]), DT)
    assert step.state == "critical"
    assert step.frozen == frozen
    assert kept not in step.frozen
    assert step.qd[robot.joint_index(kept)] != 0.0


def test_critical_freezes_the_joints_named(ur5):
    guard = Guard(ur5, freeze=["J5", "J6"], gain_scale=0.5)
    step = guard.step(ur5_at(1.0), np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1]), DT)
    assert step.frozen == ("J5", "J6")
    np.testing.assert_array_equal(step.qd[4:], 0.0)
    assert step.qd[3] != 0.0
    np.testing.assert_array_equal(step.gain_scale, [1, 1, 1, 1, 0.5, 0.5])
    # Frozen only in critical.
    far = guard.step(ur5_at(40.0), np.array([0.05, 0, 0, 0, 0, 0]), DT)
    assert far.state == "normal" and far.frozen == () and far.qd[4] != 0.0


def test_step_back_recommended_after_k_critical_cycles(ur5):
    guard = Guard(ur5, step_back_after=3)
    actions = [guard.step(Q_UR5, np.zeros(6), DT).action for _ in range(6)]
    assert actions == ["freeze"] * 3 + ["step_back"] * 3
    assert guard.critical_cycles == 6
    guard.reset()
    assert guard.state == "normal" and guard.critical_cycles == 0


def test_latency_prediction_warns_earlier(ur5):
    # Drive J5 towards 0 through the twist that turns J5 alone.
    def cycles_to_warning(latency):
        guard = Guard(ur5, latency=latency)
        q = ur5_at(30.0)
        for k in range(5000):
            v = ur5.jacobian(q) @ np.array([0, 0, 0, 0, -0.5, 0])
            step = guard.step(q, v, DT)
            if step.state != "normal":
                return k, q[4]
            q = q + step.qd * DT
        raise AssertionError("never warned")

    k_now, j5_now = cycles_to_warning(0.0)
    k_ahead, j5_ahead = cycles_to_warning(0.1)
    assert k_ahead < k_now
    assert j5_ahead > j5_now  # warned while still further from the singularity
    # 0.1 s at 0.5 rad/s is 0.05 rad of look-ahead: 100 cycles of 0.5 mrad.
    assert 80 < k_now - k_ahead < 120


def test_measured_speed_drives_the_prediction(ur5):
    guard = Guard(ur5, latency=0.1)
    q = ur5_at(22.0)  # normal now, warning once J5 is under 18°
    assert guard.step(q, np.zeros(6), DT, qd=np.zeros(6)).state == "normal"
    towards = np.array([0, 0, 0, 0, -1.0, 0])  # 0.1 s ahead: J5 ≈ 16°
    assert guard.step(q, np.zeros(6), DT, qd=towards).state == "warning"


def test_on_cycle_receives_every_step(ur5):
    seen = []
    guard = Guard(ur5, on_cycle=seen.append)
    steps = [guard.step(ur5_at(a), np.zeros(6), DT) for a in np.linspace(30, 0, 25)]
    assert len(seen) == 25
    assert all(a is b for a, b in zip(seen, steps, strict=True))
    assert all(isinstance(s, GuardStep) for s in seen)


def test_print_logger_prints_p_and_condition(ur5):
    out = io.StringIO()
    guard = Guard(ur5, on_cycle=print_logger(out, every=2))
    for a in (30, 20, 10, 5, 0):
        guard.step(ur5_at(a), np.zeros(6), DT)
    lines = out.getvalue().splitlines()
    assert len(lines) == 3  # cycles 0, 2 and 4
    assert all("P=" in line and "cond=" in line for line in lines)
    assert "critical" in lines[-1] and "cond=inf" in lines[-1]
    with pytest.raises(InputError, match="every"):
        print_logger(out, every=0)


def test_step_back_retreats_along_tool_minus_x_and_bends_the_elbow(ur5):
    guard = Guard(ur5)
    assert ur5.joint_names[guard.elbow] == "J3"
    q = ur5_at(0.5)
    target = guard.step_back(q)
    T0, T1 = ur5.fk(q), ur5.fk(target)
    np.testing.assert_allclose(T1[:3, 3], T0[:3, 3] - 0.002 * T0[:3, 0], atol=1e-9)
    assert abs(target[2] - q[2]) == pytest.approx(math.radians(5), abs=1e-12)
    # Bent towards folded: the tool comes closer to the shoulder (J2's origin).
    shoulder = ur5.joint_frames(q)[1, :3, 3]
    bent = q.copy()
    bent[2] = target[2]
    unbent = q.copy()
    unbent[2] = 2 * q[2] - target[2]
    d = [np.linalg.norm(ur5.fk(x)[:3, 3] - shoulder) for x in (bent, unbent)]
    assert d[0] < d[1]
    assert ur5.within_limits(target)


def test_step_back_is_configurable(lwr4):
    assert Guard(lwr4).elbow == 3  # J4 by default on a 7-axis arm
    guard = Guard(lwr4, step_back=(0.005, math.radians(8)), elbow="J4")
    q = np.array([0.2, 0.6, 0.3, -0.05, 0.2, 0.9, 0.1])
    target = guard.step_back(q)
    T0, T1 = lwr4.fk(q), lwr4.fk(target)
    np.testing.assert_allclose(T1[:3, 3], T0[:3, 3] - 0.005 * T0[:3, 0], atol=1e-9)
    assert target[3] - q[3] == pytest.approx(-math.radians(8), abs=1e-12)  # away from J4 = 0
    no_bend = Guard(lwr4, elbow=None).step_back(q)
    np.testing.assert_allclose(lwr4.fk(no_bend)[:3, 3], T0[:3, 3] - 0.002 * T0[:3, 0], atol=1e-9)


def test_position_limits_hold_in_the_guard(ur5):
    qlim = ur5.qlim.copy()
    q = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    qlim[0] = [-1.0, q[0]]  # J1 at its upper limit
    robot = ur5.replace(qlim=qlim)
    J = robot.jacobian(q)
    v = J @ np.array([1.0, 0, 0, 0, 0, 0])  # a twist best made by turning J1 up
    step = Guard(robot).step(q, v, DT)
    assert step.qd[0] <= 0.0
    assert np.abs(step.qd[1:]).max() > 0


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda g: g.step(Q_UR5[:5], np.zeros(6), DT), ShapeError, "q"),
        (lambda g: g.step(Q_UR5, np.zeros(5), DT), ShapeError, "v_desired"),
        (lambda g: g.step(Q_UR5, np.array([0, 0, np.nan, 0, 0, 0]), DT), InputError, "v_desired"),
        (lambda g: g.step(np.full(6, np.inf), np.zeros(6), DT), InputError, r"q\[0\]"),
        (lambda g: g.step(Q_UR5, np.zeros(6), 0.0), InputError, "dt"),
        (lambda g: g.step(Q_UR5, np.zeros(6), DT, qd=np.zeros(3)), ShapeError, "qd"),
        (lambda g: g.step_back(Q_UR5[:3]), ShapeError, "q"),
    ],
)
def test_bad_cycle_input(ur5, call, error, match):
    with pytest.raises(error, match=match):
        call(Guard(ur5))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"latency": -0.001}, "latency"),
        ({"freeze": ["J9"]}, "joint"),
        ({"freeze": "J5"}, "freeze"),
        ({"gain_scale": 0.0}, "gain_scale"),
        ({"gain_scale": 2.0}, "gain_scale"),
        ({"hysteresis": (0.02,)}, "hysteresis"),
        ({"hysteresis": (0.02, 0.5)}, "hysteresis"),
        ({"step_back": (-0.002, 0.1)}, "step_back"),
        ({"step_back_after": 2.5}, "step_back_after"),
        ({"on_cycle": 3}, "on_cycle"),
        ({"thresholds": {"p_warning": 0.9}}, "thresholds"),
        ({"damping": 0}, "damping"),
        ({"task_weights": np.ones(5)}, "task_weights"),
        ({"elbow": "J10"}, "joint"),
    ],
)
def test_bad_guard_options(ur5, kwargs, match):
    with pytest.raises(InputError, match=match):
        Guard(ur5, **kwargs)


def test_step_result_is_immutable(ur5):
    step = Guard(ur5).step(Q_UR5, np.zeros(6), DT)
    with pytest.raises(AttributeError):
        step.state = "normal"
    with pytest.raises(ValueError):
        step.qd[0] = 1.0


# --------------------------------------------------------------------------- bad input
BAD = st.sampled_from([np.nan, np.inf, -np.inf, 1e307, -1e200, 1e151])


def _state(guard):
    return (guard.state, guard.critical_cycles, guard._prev.copy())


@settings(max_examples=40, deadline=None, derandomize=True)
@given(which=st.sampled_from(["q", "v_desired", "qd"]), at=st.integers(0, 5), bad=BAD)
def test_non_finite_or_overflowing_input_is_refused_and_changes_nothing(which, at, bad):
    ur5 = dharm.load("ur5")
    guard = Guard(ur5, latency=0.002)
    q, v = ur5_at(3.0), np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    first = guard.step(q, v, DT)
    before = _state(guard)
    args = {"q": q.copy(), "v_desired": v.copy(), "qd": np.zeros(6)}
    args[which][at] = bad
    with pytest.raises(InputError, match=rf"{which}\[{at}\]"):
        guard.step(args["q"], args["v_desired"], DT, qd=args["qd"])
    after = _state(guard)
    assert before[:2] == after[:2]
    np.testing.assert_array_equal(before[2], after[2])
    # The next step works, as if the bad one had not been made.
    again = guard.step(q, v, DT)
    assert np.isfinite(again.qd).all()
    assert (np.abs(again.qd) <= ur5.qd_max * (1 + SPEED_TOL)).all()
    assert again.state == first.state
    twin = Guard(ur5, latency=0.002)
    twin.step(q, v, DT)
    np.testing.assert_array_equal(again.qd, twin.step(q, v, DT).qd)


def test_the_reported_overflow_case(ur5):
    guard = Guard(ur5)
    q = np.array([0.3, -1.4, 1.6, -1.8, -1.2, 0.4])
    with pytest.raises(InputError, match=r"v_desired\[0\].*1e\+307"):
        guard.step(q, np.full(6, 1e307), DT)
    step = guard.step(q, np.full(6, 0.01), DT)  # no error about a `qd` never passed
    assert np.isfinite(step.qd).all() and step.speed_scale <= 1.0


@settings(max_examples=30, deadline=None, derandomize=True)
@given(at=st.integers(0, 5), scale=st.sampled_from([1e-3, 1.0, 1e3, 1e8, 1e140]))
def test_large_finite_twists_give_finite_limited_velocities(at, scale):
    ur5 = dharm.load("ur5")
    guard = Guard(ur5)
    v = np.zeros(6)
    v[at] = scale
    for q in (ur5_at(0.0), ur5_at(30.0)):
        step = guard.step(q, v, DT)
        assert np.isfinite(step.qd).all()
        assert (np.abs(step.qd) <= ur5.qd_max * (1 + SPEED_TOL)).all()


@settings(max_examples=20, deadline=None, derandomize=True)
@given(which=st.sampled_from(["q", "v_desired"]), at=st.integers(0, 5))
def test_masked_input_is_refused(which, at):
    ur5 = dharm.load("ur5")
    guard = Guard(ur5)
    q, v = ur5_at(20.0), np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    guard.step(q, v, DT)
    before = _state(guard)
    args = {"q": np.ma.masked_array(q.copy()), "v_desired": np.ma.masked_array(v.copy())}
    args[which][at] = np.nan
    args[which][at] = np.ma.masked
    with pytest.raises(InputError, match=rf"{which}\[{at}\] is masked"):
        guard.step(args["q"], args["v_desired"], DT)
    assert _state(guard)[:2] == before[:2]
    # A masked array without masked entries is its data.
    plain = Guard(ur5).step(q, v, DT)
    masked = Guard(ur5).step(np.ma.masked_array(q), np.ma.masked_array(v), DT)
    np.testing.assert_array_equal(plain.qd, masked.qd)


# --------------------------------------------------------------------------- recovery
def test_recovery_step_back_at_once(ur5):
    guard = Guard(ur5, recovery="step_back")
    q = ur5_at(0.5)
    v = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.0])
    step = guard.step(q, v, DT)
    assert step.state == "critical" and step.action == "step_back"
    assert step.target is not None
    np.testing.assert_allclose(step.target, guard.step_back(q))
    assert (np.abs(step.qd) <= 0.5 * ur5.qd_max * (1 + SPEED_TOL)).all()
    assert 0 < step.speed_scale <= 1.0
    assert step.frozen == ()
    # Following the commands brings the joints to the target, then the guard resumes.
    for _ in range(2000):
        if step.target is None:
            break
        q = q + step.qd * DT
        step = guard.step(q, v, DT)
    assert step.target is None
    assert np.abs(q - guard.step_back(ur5_at(0.5))).max() < 1e-3
    assert ur5.within_limits(q)


def test_step_back_falls_back_to_the_elbow_alone(ur5):
    # A retreat of 2 m cannot be reached: the single-joint fallback bends the elbow only.
    guard = Guard(ur5, step_back=(2.0, math.radians(5)))
    q = ur5_at(0.5)
    plan = guard.plan_step_back(q)
    assert plan.method == "elbow only"
    assert plan.pos_error > 1e-6 and "elbow" in plan.reason
    changed = np.flatnonzero(plan.q != q)
    assert changed.tolist() == [guard.elbow]
    assert abs(plan.q[guard.elbow] - q[guard.elbow]) == pytest.approx(math.radians(5))
    ok = Guard(ur5).plan_step_back(q)
    assert ok.method == "retreat" and ok.pos_error <= 1e-6 and ok.reason == ""


def test_bad_recovery_option(ur5):
    with pytest.raises(InputError, match="recovery"):
        Guard(ur5, recovery="panic")


def test_options_record_gives_the_same_guard(ur5):
    from dharm.motion.guard import GuardOptions
    from dharm.singularity import State

    options = GuardOptions(latency=0.002, freeze=("J6",), hysteresis=(0.01, 1.5))
    a = Guard.from_options(ur5, options)
    b = Guard(ur5, latency=0.002, freeze=["J6"], hysteresis=(0.01, 1.5))
    assert a.options == b.options == options
    v = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    for j5 in (10.0, 1.0, 0.2, 3.0, 12.0):
        sa, sb = a.step(ur5_at(j5), v, DT), b.step(ur5_at(j5), v, DT)
        np.testing.assert_array_equal(sa.qd, sb.qd)
        assert sa.state == sb.state and isinstance(sa.state, State)
        assert sa.state == str(sa.state) and sa.state == State.of(str(sa.state))
    with pytest.raises(AttributeError):
        options.latency = 0.0  # frozen


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"latency": -1.0}, "latency"),
        ({"recovery": "panic"}, "recovery"),
        ({"freeze": "J6"}, "freeze"),
    ],
)
def test_options_are_checked_without_a_robot(kwargs, match):
    from dharm.motion.guard import GuardOptions

    with pytest.raises(InputError, match=match):
        GuardOptions(**kwargs)
    with pytest.raises(InputError, match="GuardOptions"):
        Guard.from_options(dharm.load("ur5"), kwargs)
