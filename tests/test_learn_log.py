"""learn.from_log never returns an empty data set without a word: degrees and bad logs."""

from __future__ import annotations

import numpy as np
import pytest

import dharm
from dharm import learn


@pytest.fixture(scope="module")
def arm():
    return dharm.load("humanoid7")


def _log(arm, rows=300):
    t = np.linspace(0, 3, rows)[:, None]
    return 0.6 * np.sin(t * np.arange(1, arm.n + 1) * 0.7) + 0.3


def _write(path, q, header=None):
    np.savetxt(path, q, delimiter=",", header=header or "", comments="")
    return path


@pytest.mark.parametrize("with_header", [True, False])
def test_a_log_in_degrees_is_refused_with_the_hint_and_read_with_degrees_true(
    arm, tmp_path, with_header
):
    q = _log(arm)
    header = ",".join(f"q_{j}" for j in arm.joint_names) if with_header else None
    rad = learn.from_log(_write(tmp_path / "rad.csv", q, header), arm, lag=5)
    deg_path = _write(tmp_path / "deg.csv", np.degrees(q), header)
    with pytest.raises(dharm.InputError, match="degrees=True") as info:
        learn.from_log(deg_path, arm, lag=5)
    assert "deg.csv" in str(info.value) and "outside the joint limits" in str(info.value)
    deg = learn.from_log(deg_path, arm, lag=5, degrees=True)
    assert len(deg) == len(rad) > 0
    assert np.allclose(deg.q, rad.q, atol=1e-9)


def test_a_log_left_empty_by_the_filters_is_an_error_saying_why(arm, tmp_path):
    q = _log(arm)
    q[:, 0] = arm.qlim[0, 1] + 0.5  # J1 beyond its limit in every row (not degrees)
    with pytest.raises(dharm.InputError, match="no sample kept") as info:
        learn.from_log(_write(tmp_path / "out.csv", q), arm, lag=5)
    assert "outside the joint limits" in str(info.value)


def test_a_header_of_other_joint_names_names_the_robots_joints(arm, tmp_path):
    q = _log(arm)
    header = ",".join(f"joint_{k}" for k in range(arm.n))
    with pytest.raises(dharm.InputError, match="q_J1 or J1") as info:
        learn.from_log(_write(tmp_path / "named.csv", q, header), arm)
    assert ", ".join(arm.joint_names) in str(info.value)


@pytest.mark.parametrize(
    ("option", "value"), [("seed", -1), ("augment", -1), ("jitter", -0.1), ("p_max", 2)]
)
def test_from_log_checks_the_options_it_shares_with_make_dataset(arm, tmp_path, option, value):
    # One home for both: a bad seed, augment or jitter was numpy's ValueError or passed.
    path = _write(tmp_path / "log.csv", _log(arm))
    with pytest.raises(dharm.InputError, match=f"^{option}: expected") as info:
        learn.from_log(path, arm, lag=5, **{option: value})
    assert repr(value) in str(info.value)
    with pytest.raises(dharm.InputError, match=f"^{option}: expected"):
        learn.make_dataset(arm, 10, **{option: value})
