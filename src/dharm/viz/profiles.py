"""Plots of singularity figures and joint speeds along a path."""

from __future__ import annotations

import numpy as np

from dharm.viz.output import pyplot


def _axes(ax):
    if ax is None:
        _, ax = pyplot().subplots(figsize=(8, 3))
    return ax


def plot_measures(t, m, *, thresholds=None, axes=None, title=""):
    """Plot P, condition and σ_min along a path on three stacked axes; return them.

    `m` is a Measures with arrays (N,); thresholds draw the 0.95/0.99 lines on P and the
    σ_min warning/critical lines.
    """
    from dharm.singularity.thresholds import Thresholds

    th = thresholds or Thresholds()
    if axes is None:
        _, axes = pyplot().subplots(3, 1, figsize=(8, 7), sharex=True)
    a_p, a_c, a_s = axes
    a_p.plot(t, m.parallel_index, color="C0", label="planned")
    a_p.axhline(th.p_warning, color="orange", ls="--", lw=1, label=f"warning {th.p_warning:g}")
    a_p.axhline(th.p_critical, color="red", ls="--", lw=1, label=f"critical {th.p_critical:g}")
    a_p.set_ylabel("parallel index P")
    a_p.legend(loc="lower right", fontsize=8)
    cond = np.where(np.isfinite(m.condition), m.condition, np.nan)
    a_c.semilogy(t, cond, color="C1")
    a_c.set_ylabel("condition σmax/σmin")
    a_s.plot(t, m.sigma_min, color="C2")
    a_s.axhline(th.sigma_warning, color="orange", ls="--", lw=1)
    a_s.axhline(th.sigma_critical, color="red", ls="--", lw=1)
    a_s.set_ylabel("σ_min")
    a_s.set_xlabel("t [s]")
    if title:
        a_p.set_title(title)
    return axes


def plot_joint_speeds(t, qd, qd_max, joint_names, *, ax=None, title=""):
    """Plot |q̇_i| / q̇max_i per joint with the limit line at 1; return the Axes."""
    ax = _axes(ax)
    ratio = np.abs(qd) / np.asarray(qd_max)
    for i, name in enumerate(joint_names):
        ax.plot(t, ratio[:, i], lw=1, label=name)
    ax.axhline(1.0, color="red", ls="--", lw=1, label="limit")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|q̇| / q̇max")
    ax.legend(loc="upper right", fontsize=7, ncol=4)
    if title:
        ax.set_title(title)
    return ax
