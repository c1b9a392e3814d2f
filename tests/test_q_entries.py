"""A joint vector with an entry that is not a number is refused by that entry's index.

Every entry point that takes joint values shares one checker (`dharm.se3.as_real_array`):
None, text, a nested list or a complex value at q[k] gives
``q[k]: expected a number, got …``, never numpy's text (an object array or a list with
text named no entry; only None was named).
"""

from __future__ import annotations

import numpy as np
import pytest

import dharm

ROBOT = dharm.load("ur5")
Q = [0.1, -1.2, 1.4, -0.3, 0.8, 0.2]
T = ROBOT.fk(np.array(Q))

CALLS = {
    "fk": lambda q: ROBOT.fk(q),
    "jacobian": lambda q: ROBOT.jacobian(q),
    "joint_frames": lambda q: ROBOT.joint_frames(q),
    "parallel_index": lambda q: ROBOT.parallel_index(q),
    "measures": lambda q: dharm.measures(ROBOT, q),
    "ik q0": lambda q: ROBOT.ik(T, q0=q),
    "screen q0": lambda q: dharm.screen(ROBOT, dharm.motion.line(T, T, 0.01, dt=0.005), q),
    "escape q_now": lambda q: dharm.singularity.escape(ROBOT, T, q),
}
NAMES = {"ik q0": "q0", "screen q0": "q0", "escape q_now": "q_now"}


def _with(k, value, *, as_objects):
    q = list(Q)
    q[k] = value
    return np.array(q, dtype=object) if as_objects else q


@pytest.mark.parametrize("call", sorted(CALLS))
@pytest.mark.parametrize("as_objects", [False, True], ids=["list", "object array"])
@pytest.mark.parametrize(
    ("value", "shown"),
    [("a", "'a'"), ("1.5", "'1.5'"), (None, "None"), ([1.0], "[1.0]"), ({}, "{}")],
    ids=["text", "numeric text", "None", "nested list", "mapping"],
)
def test_an_entry_that_is_not_a_number_is_named_by_index(call, as_objects, value, shown):
    k = 4
    q = _with(k, value, as_objects=as_objects)
    before = list(q)
    with pytest.raises(dharm.InputError) as info:
        CALLS[call](q)
    name = NAMES.get(call, "q")
    assert str(info.value) == f"{name}[{k}]: expected a number, got {shown}"
    assert list(q) == before  # nothing changed


@pytest.mark.parametrize("call", ["fk", "jacobian", "ik q0"])
def test_a_stack_names_the_row_and_the_column(call):
    Qs = [list(Q), list(Q)]
    Qs[1][2] = "x"
    if call == "ik q0":
        with pytest.raises(dharm.InputError, match=r"^q0\[1, 2\]: expected a number, got 'x'$"):
            ROBOT.ik(np.stack([T, T]), q0=Qs)
        return
    with pytest.raises(dharm.InputError, match=r"^q\[1, 2\]: expected a number, got 'x'$"):
        CALLS[call](Qs)


def test_ragged_rows_are_refused_with_their_lengths():
    with pytest.raises(
        dharm.InputError, match=r"^q: expected rows of one length, got rows of 5, 6"
    ):
        ROBOT.fk([Q, Q[:5]])


def test_text_date_and_complex_arrays_are_refused():
    for q, message in (
        (np.array([str(v) for v in Q]), r"^q\[0\]: expected a number, got '0.1'$"),
        (np.zeros(6, dtype="M8[ns]"), r"^q: expected numbers, got dates or durations"),
        (np.array(Q) + [0, 0, 0, 1j, 0, 0], r"^q\[3\]: expected a real number, got a complex"),
    ):
        with pytest.raises(dharm.InputError, match=message):
            ROBOT.fk(q)


def test_numbers_of_other_types_still_pass():
    # Booleans too: numpy reads True as 1 in a list or a bool array, so an object array does.
    for q in (np.array(Q, dtype=object), [np.float32(v) for v in Q], [0] * 6, [True] + [0] * 5):
        assert np.allclose(ROBOT.fk(q), ROBOT.fk(np.array(q, dtype=float)))
