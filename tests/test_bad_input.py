"""Bad input at the API edge: kinematics calls, Robot.from_dh and robot.check().

Every rejection is a DharmError subclass whose message says where the problem is; no
numpy or numba exception ever reaches the caller, and the caller's arrays stay untouched.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dharm

SETTINGS = settings(max_examples=80, deadline=None)

# UR5 (standard DH, m/rad), with limits of ±π so that the clean table has no findings.
UR5_TABLE = [
    [0.0, 0.089159, 0.0, math.pi / 2],
    [0.0, 0.0, -0.425, 0.0],
    [0.0, 0.0, -0.39225, 0.0],
    [0.0, 0.10915, 0.0, math.pi / 2],
    [0.0, 0.09465, 0.0, -math.pi / 2],
    [0.0, 0.0823, 0.0, 0.0],
]


def _ur5_like():
    return dharm.Robot.from_dh(UR5_TABLE, name="ur5_like")


def _mixed():
    # Modified DH with a prismatic joint, a reversed joint, a base and a tool.
    table = [
        [0.0, 0.3, 0.0, 0.0],
        [0.2, 0.1, 0.05, -math.pi / 2],
        [0.0, 0.0, 0.25, 0.0],
        [0.0, 0.2, 0.0, math.pi / 2],
    ]
    base = np.eye(4)
    base[:3, 3] = [0.1, -0.2, 0.05]
    tool = np.eye(4)
    tool[2, 3] = 0.08
    return dharm.Robot.from_dh(
        table,
        convention="modified",
        joint_types="RPRR",
        qlim=[[-3, 3], [0, 0.4], [-2, 2], [-3, 3]],
        directions=[1, 1, -1, 1],
        base=base,
        tool=tool,
        name="mixed",
    )


ROBOTS = {"ur5_like": _ur5_like(), "mixed": _mixed()}


def _fk(r, q):
    return r.fk(q)


def _jac_world(r, q):
    return r.jacobian(q)


def _jac_tool(r, q):
    return r.jacobian(q, frame="tool")


def _frames(r, q):
    return r.joint_frames(q)


def _links(r, q):
    return r.link_transforms(q)


METHODS = {
    "fk": (_fk, lambda n: (4, 4)),
    "jacobian": (_jac_world, lambda n: (6, n)),
    "jacobian_tool": (_jac_tool, lambda n: (6, n)),
    "joint_frames": (_frames, lambda n: (n, 4, 4)),
    "link_transforms": (_links, lambda n: (n, 4, 4)),
}

robot_names = pytest.mark.parametrize("robot_name", sorted(ROBOTS))
method_names = pytest.mark.parametrize("method", sorted(METHODS))


# ----------------------------------------------------------------------------- kinematics calls
@robot_names
@method_names
@pytest.mark.parametrize("delta", [-1, 1, 3])
def test_wrong_length_q_is_a_shape_error(robot_name, method, delta):
    robot = ROBOTS[robot_name]
    call, _ = METHODS[method]
    for q in (np.zeros(robot.n + delta), np.zeros((3, robot.n + delta))):
        with pytest.raises(dharm.ShapeError) as info:
            call(robot, q)
        msg = str(info.value)
        assert "q" in msg and str(robot.n) in msg and str(q.shape) in msg


@robot_names
@method_names
@pytest.mark.parametrize("q", [0.5, np.float64(0.5), np.array(0.5), 3, None])
def test_scalar_q_is_a_shape_error(robot_name, method, q):
    with pytest.raises(dharm.ShapeError, match=r"q: expected shape"):
        METHODS[method][0](ROBOTS[robot_name], q)


@robot_names
@method_names
def test_non_numeric_q_is_an_input_error(robot_name, method):
    robot = ROBOTS[robot_name]
    call, _ = METHODS[method]
    for q in (
        "J1",
        ["a"] * robot.n,
        [0.0] * (robot.n - 1) + ["x"],
        {"J1": 0.0},
        [[0.0], [1.0, 2.0]],
    ):
        with pytest.raises(dharm.InputError) as info:
            call(robot, q)
        assert str(info.value).startswith("q")


@robot_names
@method_names
def test_none_entries_are_an_input_error(robot_name, method):
    robot = ROBOTS[robot_name]
    with pytest.raises(dharm.InputError, match=r"q\[0\]"):
        METHODS[method][0](robot, [None] * robot.n)


@robot_names
@method_names
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_q_names_the_index(robot_name, method, value):
    robot = ROBOTS[robot_name]
    call, _ = METHODS[method]
    k = robot.n - 2
    q = np.full(robot.n, 0.1)
    q[k] = value
    with pytest.raises(dharm.InputError) as info:
        call(robot, q)
    assert not isinstance(info.value, dharm.ShapeError)
    assert f"q[{k}]" in str(info.value)


@robot_names
@method_names
def test_one_nan_in_a_stack_names_its_index(robot_name, method):
    robot = ROBOTS[robot_name]
    call, _ = METHODS[method]
    Q = robot.random_q((3, 4), seed=1)
    Q[2, 1, robot.n - 1] = math.nan
    with pytest.raises(dharm.InputError) as info:
        call(robot, Q)
    assert f"q[2, 1, {robot.n - 1}]" in str(info.value)


@robot_names
@pytest.mark.parametrize("frame", ["base", "World", "", None, 0, ["world"]])
def test_unknown_jacobian_frame_is_an_input_error(robot_name, frame):
    robot = ROBOTS[robot_name]
    with pytest.raises(dharm.InputError) as info:
        robot.jacobian(np.zeros(robot.n), frame=frame)
    assert "frame" in str(info.value) and "world" in str(info.value)


def test_array_as_jacobian_frame_is_an_input_error():
    # Was a bug: numpy's "truth value of an array is ambiguous" ValueError escaped.
    robot = ROBOTS["ur5_like"]
    with pytest.raises(dharm.InputError, match="frame"):
        robot.jacobian(np.zeros(robot.n), frame=np.array(["world", "tool"]))


@method_names
def test_complex_q_is_an_input_error(method):
    # Was a bug: the imaginary part was dropped with only numpy's ComplexWarning.
    robot = ROBOTS["ur5_like"]
    for q in (
        np.full(robot.n, 0.1 + 0.5j),
        [0.1 + 0.5j] * robot.n,
        np.zeros((2, robot.n), complex),
    ):
        with pytest.raises(dharm.InputError, match="complex") as info:
            METHODS[method][0](robot, q)
        assert str(info.value).startswith("q")


@robot_names
@method_names
def test_caller_arrays_are_never_mutated_and_read_only_input_works(robot_name, method):
    robot = ROBOTS[robot_name]
    call, tail = METHODS[method]
    for q in (robot.random_q(seed=2), robot.random_q((2, 3), seed=3)):
        q0 = q.copy()
        q.flags.writeable = False
        out = call(robot, q)
        np.testing.assert_array_equal(q, q0)
        assert out.shape == q.shape[:-1] + tail(robot.n)
        # The result is the caller's to keep: writing to it must not change the model.
        if out.flags.writeable:
            out[...] = 0.0
        np.testing.assert_array_equal(call(robot, q0), call(robot, q0.copy()))
    # Non-contiguous views and other dtypes give the same answer as a clean float64 copy.
    big = robot.random_q((robot.n, 4), seed=4)
    view = big.T[::2]  # (2, n), strided
    np.testing.assert_allclose(call(robot, view), call(robot, np.ascontiguousarray(view)))
    ints = np.zeros(robot.n, dtype=np.int32)
    np.testing.assert_allclose(call(robot, ints), call(robot, np.zeros(robot.n)))


def _q_arrays(n):
    # Random shapes, often ending in n; random dtypes; entries sometimes NaN/inf.
    def shape_for(base):
        return st.one_of(st.just(base), st.just(base[:-1] + (n,)) if base else st.just((n,)))

    shapes = hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=7).flatmap(shape_for)
    dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.bool_])

    def array_for(args):
        shape, dtype = args
        if dtype in (np.float64, np.float32):
            elements = st.floats(-10, 10, width=32) | st.sampled_from(
                [math.nan, math.inf, -math.inf]
            )
        elif dtype is np.int64:
            elements = st.integers(-5, 5)
        else:
            elements = st.booleans()
        return hnp.arrays(dtype, shape, elements=elements)

    return st.tuples(shapes, dtypes).flatmap(array_for)


@robot_names
@method_names
@SETTINGS
@given(data=st.data())
def test_random_shapes_either_work_or_raise_a_dharm_error(robot_name, method, data):
    robot = ROBOTS[robot_name]
    call, tail = METHODS[method]
    q = data.draw(_q_arrays(robot.n), label="q")
    q0 = q.copy()
    good_shape = q.ndim >= 1 and q.shape[-1] == robot.n
    finite = bool(np.isfinite(q.astype(np.float64)).all())
    try:
        out = call(robot, q)
    except dharm.ShapeError:
        assert not good_shape
    except dharm.InputError as exc:
        assert good_shape and not finite, exc
    else:
        assert good_shape and finite
        assert out.shape == q.shape[:-1] + tail(robot.n)
        assert out.dtype == np.float64
        assert np.isfinite(out).all()
    np.testing.assert_array_equal(q, q0)


_JUNK = st.recursive(
    st.none() | st.booleans() | st.floats() | st.integers(-3, 3) | st.text(max_size=3),
    lambda children: (
        st.lists(children, max_size=7) | st.dictionaries(st.text(max_size=2), children)
    ),
    max_leaves=20,
)


@robot_names
@method_names
@SETTINGS
@given(q=_JUNK)
def test_random_python_objects_never_raise_a_foreign_exception(robot_name, method, q):
    robot = ROBOTS[robot_name]
    try:
        out = METHODS[method][0](robot, q)
    except dharm.DharmError as exc:
        assert isinstance(exc, (dharm.ShapeError, dharm.InputError))
    else:
        assert out.shape == np.shape(q)[:-1] + METHODS[method][1](robot.n)


# ----------------------------------------------------------------------------- Robot.from_dh
GOOD3 = [[0.0, 0.3, 0.0, math.pi / 2], [0.0, 0.0, 0.4, 0.0], [0.0, 0.0, 0.3, 0.0]]


def _with(table, row, col, value):
    t = [list(r) for r in table]
    t[row][col] = value
    return t


@pytest.mark.parametrize(
    "table, words",
    [
        ([[0.0, 0.3, 0.0]] * 3, ["DH table", "(3, 3)"]),
        ([[0.0, 0.3, 0.0, 0.0, 1.0]] * 2, ["DH table", "(2, 5)"]),
        ([[0.0, 0.3, 0.0, 0.0], [0.0, 0.3, 0.0]], ["DH table"]),
        ([], ["DH table"]),
        (np.zeros((0, 4)), ["DH table", "(0, 4)"]),
        ([0.0, 0.3, 0.0, 0.0], ["DH table", "(4,)"]),
        (np.zeros((2, 3, 4)), ["DH table"]),
        (None, ["DH table"]),
        ("theta d a alpha", ["DH table"]),
        ([["0", "x", "0", "0"]], ["DH table"]),
        (_with(GOOD3, 1, 3, math.nan), ["row 2", "alpha"]),
        (_with(GOOD3, 2, 0, math.inf), ["row 3", "theta"]),
        (_with(GOOD3, 0, 1, -math.inf), ["row 1", "d"]),
        (_with(GOOD3, 1, 2, math.nan), ["row 2", "a"]),
    ],
)
def test_from_dh_bad_tables(table, words):
    with pytest.raises(dharm.ModelError) as info:
        dharm.Robot.from_dh(table)
    for w in words:
        assert w in str(info.value)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"joint_types": "RRX"}, ["joint 3", "type", "X"]),
        ({"joint_types": "RRRR"}, ["joint types: expected 3 letters R/P", "'RRRR' (4 letters)"]),
        ({"joint_types": "RP"}, ["joint types: expected 3 letters R/P", "'RP' (2 letters)"]),
        ({"joint_types": ["revolute", "spherical", "revolute"]}, ["joint 2", "spherical"]),
        ({"joint_types": ["revolute", "prismatic"]}, ["joint types", "3"]),
        ({"qlim": [-1.0, 1.0]}, ["qlim", "(3, 2)"]),
        ({"qlim": [[-1.0, 1.0]] * 2}, ["qlim", "(2, 2)"]),
        ({"qlim": [[-1.0, 0.0, 1.0]] * 3}, ["qlim", "(3, 3)"]),
        ({"qlim": [[-1.0, 1.0], [1.0, -1.0], [-1.0, 1.0]]}, ["J2", "limits"]),
        ({"qlim": [[-1.0, 1.0], [-1.0, 1.0], [math.nan, 1.0]]}, ["J3", "limits"]),
        ({"qlim": [["a", "b"]] * 3}, ["qlim"]),
        ({"qd_max": [1.0, 1.0, 0.0]}, ["J3", "speed"]),
        ({"qd_max": [1.0, -2.0, 1.0]}, ["J2", "speed"]),
        ({"qd_max": [1.0, math.nan, 1.0]}, ["J2", "speed"]),
        ({"qd_max": [1.0, 1.0]}, ["qd_max", "(3,)"]),
        ({"directions": [1, 0, 1]}, ["directions"]),
        ({"directions": [1, 2, 1]}, ["directions"]),
        ({"directions": [1, -1]}, ["directions"]),
        ({"names": ["a", "b", "a"]}, ["names", "'a'"]),
        ({"names": ["a", "b"]}, ["names", "3"]),
        ({"convention": "craig"}, ["convention", "craig"]),
        ({"watched": [["J1", "J9"]]}, ["singularity", "J9"]),
        ({"watched": [["J1"]]}, ["singularity"]),
    ],
)
def test_from_dh_bad_options_name_the_field(kwargs, words):
    with pytest.raises(dharm.ModelError) as info:
        dharm.Robot.from_dh(GOOD3, **kwargs)
    for w in words:
        assert w in str(info.value)


def _not_homogeneous():
    T = np.eye(4)
    T[3, 1] = 0.5
    return T


def _sheared():
    T = np.eye(4)
    T[0, 1] = 0.3
    return T


@pytest.mark.parametrize("which", ["base", "tool"])
@pytest.mark.parametrize(
    "make", [_not_homogeneous, _sheared, lambda: np.diag([1.0, -1.0, 1.0, 1.0])]
)
def test_from_dh_rejects_a_non_homogeneous_base_or_tool(which, make):
    with pytest.raises(dharm.DharmError) as info:
        dharm.Robot.from_dh(GOOD3, **{which: make()})
    assert which in str(info.value)


@pytest.mark.parametrize("which", ["base", "tool"])
@pytest.mark.parametrize(
    "value", [_not_homogeneous(), np.eye(3), "eye", np.full((4, 4), math.nan)], ids=str
)
def test_from_dh_bad_base_or_tool_is_a_model_error(which, value):
    # Was a bug: PoseError/InputError instead of ModelError.
    with pytest.raises(dharm.ModelError, match=which):
        dharm.Robot.from_dh(GOOD3, **{which: value})


@pytest.mark.parametrize(
    "kwargs, field",
    [({"joint_types": 5}, "joint types"), ({"names": 5}, "names"), ({"watched": 5}, "watched")],
)
def test_from_dh_non_iterable_options_are_model_errors(kwargs, field):
    # Was a bug: TypeError ('int' object is not iterable).
    with pytest.raises(dharm.ModelError, match=field):
        dharm.Robot.from_dh(GOOD3, **kwargs)


def test_from_dh_does_not_mutate_its_arguments():
    table = np.array(GOOD3)
    qlim = np.array([[-1.0, 1.0]] * 3)
    base = np.eye(4)
    copies = [a.copy() for a in (table, qlim, base)]
    robot = dharm.Robot.from_dh(table, qlim=qlim, base=base, directions=[1, -1, 1])
    for a, a0 in zip((table, qlim, base), copies, strict=True):
        np.testing.assert_array_equal(a, a0)
    # The robot holds its own read-only copies.
    table[0, 1] = 99.0
    qlim[0, 0] = -99.0
    assert robot.dh.rows[0, 1] == 0.3 and robot.qlim[0, 0] == -1.0
    with pytest.raises(ValueError):
        robot.qlim[0, 0] = 5.0


def test_limits_ending_in_negative_zero():
    """Limits [0.0, -0.0] (lower == upper) once made numpy's uniform() refuse the width."""
    robot = dharm.Robot.from_dh(GOOD3, qlim=[[-1.0, 1.0], [0.0, -0.0], [-1.0, 1.0]])
    q = robot.random_q(4, seed=0)
    assert q.shape == (4, 3) and (q[:, 1] == 0.0).all()
    assert any("cannot move" in f.message for f in robot.check())


# ----------------------------------------------------------------------------- robot.check()
def _where(findings):
    return [f.where for f in findings]


def test_clean_ur5_like_table_has_no_findings():
    assert _ur5_like().check() == []


def test_a_length_typed_in_millimetres_is_found_in_its_row():
    table = [list(r) for r in UR5_TABLE]
    table[3][1] = 150.0  # 150 "m" beside others of ~0.3 m: typed in mm
    findings = dharm.Robot.from_dh(table).check()
    rows = [w for w in _where(findings) if w.startswith("row")]
    assert rows and all(w.startswith("row 4") for w in rows)
    assert any("row 4" in w and "d" in w.split(")")[-1] for w in rows)
    assert any("millimetres" in f.message for f in findings)


def test_an_alpha_in_degrees_in_a_radian_table_is_found():
    table = [list(r) for r in UR5_TABLE]
    table[4][3] = 90.0  # degrees typed into a radian table
    findings = dharm.Robot.from_dh(table).check()
    assert any(w.startswith("row 5") and "alpha" in w for w in _where(findings))
    assert not any(
        w.startswith(("row 1", "row 2", "row 3", "row 4", "row 6")) for w in _where(findings)
    )


def test_limits_wider_than_a_turn_are_found():
    qlim = [[-math.pi, math.pi]] * 6
    qlim[2] = [-2 * math.pi, 2 * math.pi]
    findings = dharm.Robot.from_dh(UR5_TABLE, qlim=qlim).check()
    assert _where(findings) == ["joint J3 limits"]
    assert "turn" in findings[0].message


def test_a_chain_of_zero_lengths_is_found():
    table = [[0.0, 0.0, 0.0, math.pi / 2]] * 4
    findings = dharm.Robot.from_dh(table).check()
    assert "chain" in _where(findings)


def test_findings_print_where_and_what():
    table = [list(r) for r in UR5_TABLE]
    table[0][1] = 89.159
    findings = dharm.Robot.from_dh(table).check()
    assert findings
    assert str(findings[0]).startswith(findings[0].where + ": ")


# ----------------------------------------------------------------------------- fuzzed edges
MASKED = {
    "one entry masked": lambda q: np.ma.masked_array(q, mask=[0, 1] + [0] * (len(q) - 2)),
    "nothing masked": lambda q: np.ma.masked_array(q),
    "an empty masked stack": lambda q: np.ma.masked_array(np.zeros((0, len(q)))),
}


@pytest.mark.parametrize("make", MASKED.values(), ids=MASKED.keys())
@pytest.mark.parametrize("method", ["fk", "jacobian", "joint_frames", "parallel_index"])
def test_masked_arrays_are_refused(make, method):
    robot = _ur5_like()
    with pytest.raises(dharm.InputError, match="masked array"):
        getattr(robot, method)(make(np.full(robot.n, 0.3)))
    with pytest.raises(dharm.InputError, match="masked array"):
        dharm.measures(robot, make(np.full(robot.n, 0.3)))


def test_a_masked_target_is_refused():
    robot = _ur5_like()
    T = robot.fk(np.full(robot.n, 0.3))
    with pytest.raises(dharm.InputError, match="T: expected a plain array"):
        robot.ik(np.ma.masked_array(T, mask=np.eye(4, dtype=bool)), np.zeros(robot.n))


@pytest.mark.parametrize(
    "q, words",
    [
        ([10**400, 0, 0, 0, 0, 0], "float range"),
        (np.array([0, 0, 0, 0, 0, "a"], dtype=object), r"\[5\]: expected a number, got 'a'"),
        (np.array([[0.0] * 6, [0.0]], dtype=object), "expected rows of one length"),
        (np.array([0, 0, 0, 0, 0, 10**400], dtype=object), "float range"),
    ],
)
def test_overflowing_and_object_arrays_are_input_errors(q, words):
    robot = _ur5_like()
    for call in (robot.fk, robot.jacobian, lambda x: robot.ik(robot.fk(np.zeros(6)), x)):
        with pytest.raises(dharm.InputError, match=words):
            call(q)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_a_numpy_matrix_is_read_as_a_plain_array():
    robot = _ur5_like()
    q = np.full(robot.n, 0.3)
    T = robot.fk(np.matrix(q))  # a (1, 6) stack: the batch kernel, equal to rounding
    assert T.shape == (1, 4, 4) and type(T) is np.ndarray
    assert np.abs(T[0] - robot.fk(q)).max() < 1e-15


@pytest.mark.parametrize("seed", [2**64, 2**63, -1, 1.5, np.array([0, 1]), "0", True])
def test_bad_seeds_are_input_errors(seed):
    panda = dharm.load("panda")  # numerical IK: the seed reaches the kernel
    T = panda.fk(np.full(7, 0.3))
    with pytest.raises(dharm.InputError, match="seed"):
        panda.ik(T, np.zeros(7), seed=seed)
    with pytest.raises(dharm.InputError, match="seed"):
        panda.ik_all(T, seed=seed, method="numerical")
    with pytest.raises(dharm.InputError, match="seed"):
        panda.random_q(3, seed=seed)


def test_the_largest_seed_works():
    panda = dharm.load("panda")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.5])
    res = panda.ik(panda.fk(q), np.zeros(7), seed=2**63 - 1)
    assert np.isfinite(res.q).all()


@pytest.mark.parametrize("name", ["ur5", "panda", "planar3"])
def test_ik_toward_an_absurd_target_returns_finite_q_and_says_why(name):
    robot = dharm.load(name)
    T = np.eye(4)
    T[:3, 3] = 1e308
    res = robot.ik(T, None)
    assert not res.success and np.isfinite(res.q).all() and "unreachable" in res.reason
    assert "inf" not in res.reason
    batch = robot.ik(np.stack([T, T]), None)
    assert not batch.success.any() and np.isfinite(batch.q).all()


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"table": [[0, 1e308, 0, 0], [0, 0, 1, 0]]}, "row 1, d: 1e\\+308 m"),
        ({"table": [[0, 0, 0, 0], [0, 0, -2e5, 0]]}, "row 2, a"),
        (
            {"table": [[0, 0.3, 0, 0]], "tool": np.diag([1.0, 1, 1, 1]) + np.eye(4, k=3) * 1e308},
            "tool",
        ),
        ({"table": [[0, 0.3, 0, 0]], "joint_types": "P", "qlim": [[-1e300, 1e300]]}, "prismatic"),
        ({"table": [[0, 10**400, 0, 0]]}, "DH table"),
        ({"table": [[0, 0.3, 0, 0]], "qlim": [[-(10**400), 1]]}, "qlim"),
    ],
)
def test_from_dh_refuses_sizes_no_robot_has(kwargs, words):
    table = kwargs.pop("table")
    with pytest.raises(dharm.ModelError, match=words):
        dharm.Robot.from_dh(table, **kwargs)
