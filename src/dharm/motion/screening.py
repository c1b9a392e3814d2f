"""Look-ahead screening: where along a planned path does the arm meet a singularity?

The path is solved in joint space once (branch-consistent, each sample warm-started
from the last), then all four measures and a state are computed at every sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from dharm._repr import short_repr
from dharm._views import view
from dharm.errors import InputError
from dharm.kernels.defaults import P_CRITICAL, P_WARNING
from dharm.motion.path import Path
from dharm.robot.watch import alignment
from dharm.se3 import as_real_array, check_finite
from dharm.singularity.measures import Measures, measures
from dharm.singularity.thresholds import (
    CRITICAL,
    NORMAL,
    STATE_NAMES,
    UNREACHABLE,
    WARNING,
    State,
    Thresholds,
    state,
)

#: The start configuration must put the tool this close to the path's first pose [m, rad].
START_TOLERANCE = 1e-4
#: Default rule: more than this fraction of samples at or over the warning threshold fails.
MAX_WARNING_FRACTION = 0.05


@dataclass(frozen=True)
class ScreenReport:
    """What screening found along a path.

    q (N, n) joint solution [rad, m]; measures: the four figures per sample;
    states (N,) int64 `State` codes: 0 normal / 1 warning / 2 critical / 3 unreachable;
    first_warning, first_critical: sample indices (-1: none) — first_critical is the
    first critical *or* unreachable sample; lead_samples / lead_seconds: how far the
    first warning comes before it (-1 when there is nothing to lead to);
    warning_fraction: share of samples at warning or worse; qd_peak (n,) peak joint
    speed the plan needs [rad/s, m/s] and speed_ratio (n,) that over the limits;
    verdict "safe" | "unsafe"; reasons: why, in words.
    """

    __repr__ = short_repr

    t: np.ndarray
    q: np.ndarray
    measures: Measures
    states: np.ndarray
    first_warning: int
    first_critical: int
    lead_samples: int
    lead_seconds: float
    warning_fraction: float
    qd_peak: np.ndarray
    speed_ratio: np.ndarray
    verdict: str
    reasons: tuple[str, ...]
    thresholds: Thresholds = field(default_factory=Thresholds)

    @property
    def safe(self) -> bool:
        """True when the plan passes the screening rule."""
        return self.verdict == "safe"

    def _repr_html_(self) -> str:
        """A notebook shows the figures and the profile (drawn by `dharm.viz.views`)."""
        return view(self, "text/html")

    def summary(self) -> dict:
        """Return the headline figures as plain Python values (for JSON)."""
        m = self.measures
        return {
            "verdict": self.verdict,
            "reasons": list(self.reasons),
            "samples": int(len(self.t)),
            "first_warning": self.first_warning,
            "first_warning_time": float(self.t[self.first_warning])
            if self.first_warning >= 0
            else None,
            "first_critical": self.first_critical,
            "lead_samples": self.lead_samples,
            "lead_seconds": self.lead_seconds,
            "warning_fraction": self.warning_fraction,
            "peak_parallel_index": float(np.max(m.parallel_index)),
            "min_sigma_min": float(np.min(m.sigma_min)),
            "max_condition": float(np.max(m.condition)),
            "min_manipulability": float(np.min(m.manipulability)),
            "peak_speed_ratio": float(np.max(self.speed_ratio)),
            "states": {s.label: int((self.states == s).sum()) for s in State},
        }


def screen(
    robot,
    path: Path,
    q0,
    *,
    warn: float = P_WARNING,
    critical: float = P_CRITICAL,
    thresholds: Thresholds | None = None,
    max_warning_fraction: float = MAX_WARNING_FRACTION,
    tol_pos: float = 1e-6,
    tol_rot: float = 1e-6,
) -> ScreenReport:
    """Screen `path` from the configuration q0: solve it, measure it, judge it.

    `warn`/`critical` are the parallel-index thresholds (shortcut for `thresholds`).
    """
    if not isinstance(path, Path):
        raise InputError(f"path: expected a dharm.motion.Path, got {type(path).__name__}")
    if thresholds is not None and (warn != P_WARNING or critical != P_CRITICAL):
        raise InputError("screen: give either warn/critical or thresholds, not both")
    th = thresholds if thresholds is not None else _shortcut(warn, critical)
    q0 = robot.check_start(q0)
    from dharm.se3 import pose_error

    dp, dr = pose_error(robot.fk(q0), path.poses[0])
    if dp > START_TOLERANCE or dr > START_TOLERANCE:
        raise InputError(
            f"q0: puts the tool {dp:.3g} m and {dr:.3g} rad away from the path's first pose; "
            f"expected the start of the path (within {START_TOLERANCE:g})"
        )
    sol = robot.ik_path(path.poses, q0, tol_pos=tol_pos, tol_rot=tol_rot)
    report = screen_joints(
        robot,
        path.t,
        sol.q,
        reached=sol.success,
        thresholds=th,
        max_warning_fraction=max_warning_fraction,
    )
    if sol.jumps.size == 0:
        return report
    k = int(sol.jumps[0])
    jump = f"the joint solution jumps at sample {k} (t = {path.t[k]:.3f} s): a branch change or a pass near a singularity"
    return replace(report, verdict="unsafe", reasons=report.reasons + (jump,))


def _shortcut(warn, critical) -> Thresholds:
    # screen's warn/critical are Thresholds' p_warning/p_critical: say so by their names.
    try:
        return Thresholds(p_warning=warn, p_critical=critical)
    except InputError:
        raise InputError(
            f"warn, critical: expected 0 ≤ warn ≤ critical ≤ 1 (thresholds on P), "
            f"got warn={warn!r}, critical={critical!r}"
        ) from None


def screen_joints(
    robot,
    t,
    q,
    *,
    reached=None,
    thresholds: Thresholds | None = None,
    max_warning_fraction: float = MAX_WARNING_FRACTION,
) -> ScreenReport:
    """Screen a joint trajectory q (N, n) sampled at times t (N,) [s].

    `reached` (N,) marks samples whose pose was met (default all).
    """
    th = thresholds or Thresholds()
    t = as_real_array(t, name="t")
    q = robot.check_q(q)
    if q.ndim != 2 or t.shape != (len(q),) or len(t) < 2:
        raise InputError(
            f"screen: expected t (N,) and q (N, {robot.n}) with N ≥ 2, got {t.shape} and {q.shape}"
        )
    check_finite(t, name="t")
    check_finite(q, name="q")
    if not (np.diff(t) > 0).all():
        raise InputError("t: expected strictly increasing sample times [s]")
    if isinstance(max_warning_fraction, bool) or not (
        isinstance(max_warning_fraction, (int, float)) and 0 <= max_warning_fraction <= 1
    ):
        raise InputError(
            f"max_warning_fraction: expected a fraction in [0, 1], got {max_warning_fraction!r}"
        )
    reached = np.ones(len(t), bool) if reached is None else np.asarray(reached, bool)
    if reached.shape != t.shape:
        raise InputError(f"reached: expected shape {t.shape}, got {reached.shape}")
    m = measures(robot, q)
    states = np.asarray(state(m, th)).astype(np.int64)
    states[~reached] = UNREACHABLE
    risky = states >= WARNING
    first_warning = int(np.argmax(risky)) if risky.any() else -1
    bad = states >= CRITICAL
    first_critical = int(np.argmax(bad)) if bad.any() else -1
    lead = first_critical - first_warning if first_critical >= 0 and first_warning >= 0 else -1
    dt = np.diff(t)
    qd = np.abs(np.diff(q, axis=0)) / dt[:, None]
    qd_peak = qd.max(axis=0)
    ratio = qd_peak / robot.qd_max
    fraction = float(risky.mean())
    reasons = []
    if (~reached).any():
        reasons.append(
            f"{int((~reached).sum())} samples unreachable, the first at t = {t[np.argmax(~reached)]:.3f} s"
        )
    n_critical = int((states == CRITICAL).sum())
    if n_critical:
        reasons.append(
            f"{n_critical} critical samples, the first at t = {t[np.argmax(states == CRITICAL)]:.3f} s"
            + _cause(robot, t, q, m, states == CRITICAL, th.p_warning)
        )
    if fraction > max_warning_fraction:
        reasons.append(
            f"{fraction:.1%} of samples at warning or worse (limit {max_warning_fraction:.0%})"
        )
    fast = np.flatnonzero(ratio > 1.0)
    if fast.size:
        j = int(fast[np.argmax(ratio[fast])])
        reasons.append(
            f"joint {robot.joint_names[j]} needs {qd_peak[j]:.3g} against its limit {robot.qd_max[j]:.3g} ({ratio[j]:.1f}×)"
        )
    return ScreenReport(
        t=t,
        q=q,
        measures=m,
        states=states,
        first_warning=first_warning,
        first_critical=first_critical,
        lead_samples=int(lead),
        lead_seconds=float(t[first_critical] - t[first_warning]) if lead >= 0 else -1.0,
        warning_fraction=fraction,
        qd_peak=qd_peak,
        speed_ratio=ratio,
        verdict="unsafe" if reasons else "safe",
        reasons=tuple(reasons),
        thresholds=th,
    )


def _cause(robot, t, q, m, critical, p_warning) -> str:
    # The worst critical sample and what makes it so: the watched pair that lines up
    # (highest P), or σ_min when no watched pair is past its threshold.
    P = np.asarray(m.parallel_index).reshape(-1)
    idx = np.flatnonzero(critical)
    k = int(idx[np.argmax(P[idx])])
    pair = alignment(robot, q[k], p_min=0.0) if P[k] > 0 else ""
    if pair and P[k] >= p_warning:
        return f"; worst at t = {t[k]:.3f} s, where {pair} line up"
    k = int(idx[np.argmin(np.asarray(m.sigma_min).reshape(-1)[idx])])
    smin = float(np.asarray(m.sigma_min).reshape(-1)[k])
    return f"; worst at t = {t[k]:.3f} s (σ_min {smin:.2g}, no watched pair lined up)"


__all__ = ["NORMAL", "STATE_NAMES", "UNREACHABLE", "ScreenReport", "screen", "screen_joints"]
