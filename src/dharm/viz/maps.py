"""Plots of singularity maps (matplotlib, imported when a plot is made)."""

from __future__ import annotations

import numpy as np

from dharm.errors import InputError

__all__ = ["plot_slices"]

_MEASURES = ("sigma_min", "sigma_max", "condition", "manipulability", "parallel_index")
_LABELS = {
    "sigma_min": "σ_min",
    "sigma_max": "σ_max",
    "condition": "condition σ_max/σ_min",
    "manipulability": "manipulability",
    "parallel_index": "parallel index P",
}


def _threshold_levels(smap, measure) -> list[float]:
    th = smap.thresholds
    if measure == "parallel_index":
        return [th.p_warning, th.p_critical]
    if measure == "sigma_min":
        return [th.sigma_critical, th.sigma_warning]
    if measure == "condition":
        return [c for c in (th.condition_warning, th.condition_critical) if c is not None]
    return []


def _nearest(axis, value, joint) -> int:
    if not np.isfinite(value) or not axis[0] - 1e-12 <= value <= axis[-1] + 1e-12:
        raise InputError(
            f"{joint}: expected a value inside the scanned range [{axis[0]}, {axis[-1]}], "
            f"got {value!r}"
        )
    return int(np.argmin(np.abs(axis - value)))


def plot_slices(
    smap,
    ax=None,
    measure: str = "parallel_index",
    *,
    along: str | None = None,
    at=None,
    where: dict | None = None,
    thresholds: bool = True,
    colorbar: bool = True,
    **style,
):
    """Plot a measure of a `SingularityMap`: a curve, an image, or images sliced along a joint.

    A 1-D map gives a curve, a 2-D map an image over its two joints. A map of three or
    more joints gives one image per value in `at` of the joint `along` (default: the
    third scanned joint; `at` defaults to four values spread over its range, each
    snapped to the nearest grid value). Joints beyond these three are held at `where`
    ({joint: value}, default the middle of their range). The thresholds of the map are
    drawn as contour lines (curve: horizontal lines) unless `thresholds=False`; points
    where the condition number is infinite are left blank. `style` goes to
    ``pcolormesh`` (image) or ``plot`` (curve).

    ax: an Axes for a single panel, a sequence of Axes (one per value of `at`), or None
    for a new figure. Returns: the Axes, or a list of Axes for several panels.
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    if measure not in _MEASURES:
        raise InputError(f"measure: expected one of {list(_MEASURES)}, got {measure!r}")
    joints = list(smap.joints)
    data = np.asarray(getattr(smap, measure))
    units = dict(zip(joints, smap.units, strict=True))
    axes_by = dict(zip(joints, smap.axes, strict=True))
    levels = _threshold_levels(smap, measure) if thresholds else []
    label = _LABELS[measure]

    if len(joints) == 1:
        if ax is None:
            _, ax = plt.subplots()
        x = axes_by[joints[0]]
        ax.plot(x, np.where(np.isfinite(data), data, np.nan), **style)
        for level in levels:
            ax.axhline(level, color="0.3", linestyle="--", linewidth=0.8)
        if measure == "condition":
            ax.set_yscale("log")
        ax.set_xlabel(f"{joints[0]} [{units[joints[0]]}]")
        ax.set_ylabel(label)
        ax.set_title(smap.robot)
        return ax

    if along is None:
        along = joints[2] if len(joints) >= 3 else None
    if along is not None and along not in joints:
        raise InputError(f"along: expected one of the scanned joints {joints}, got {along!r}")
    image = [j for j in joints if j != along][:2]
    rest = [j for j in joints if j not in image and j != along]
    where = {} if where is None else dict(where)
    unknown = set(where) - set(rest)
    if unknown:
        raise InputError(f"where: expected joints from {rest}, got {sorted(unknown)}")
    index = {
        j: _nearest(axes_by[j], where[j], j) if j in where else len(axes_by[j]) // 2 for j in rest
    }
    if along is None:
        panels = [None]
    else:
        grid = axes_by[along]
        values = (
            np.linspace(grid[0], grid[-1], min(4, len(grid))) if at is None else np.atleast_1d(at)
        )
        panels = [_nearest(grid, float(v), along) for v in values]

    if ax is None:
        _, created = plt.subplots(
            1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False, layout="constrained"
        )
        axs = list(created[0])
    else:
        axs = list(np.atleast_1d(ax))
        if len(axs) != len(panels):
            raise InputError(f"ax: expected {len(panels)} Axes, one per slice, got {len(axs)}")

    finite = data[np.isfinite(data)]
    if measure == "condition":
        lo = max(float(finite.min()), 1.0) if finite.size else 1.0
        hi = float(finite.max()) if finite.size else 10.0
        norm = LogNorm(vmin=lo, vmax=max(hi, lo * 10))
    else:
        norm = None
        style.setdefault("vmin", float(finite.min()) if finite.size else 0.0)
        style.setdefault("vmax", float(finite.max()) if finite.size else 1.0)
    style.setdefault("shading", "nearest")
    xj, yj = image
    for a, k in zip(axs, panels, strict=True):
        sel = []
        for j in joints:
            if j in image:
                sel.append(slice(None))
            elif j == along:
                sel.append(k)
            else:
                sel.append(index[j])
        Z = data[tuple(sel)]
        if joints.index(xj) > joints.index(yj):
            Z = Z.T
        Z = np.ma.masked_invalid(Z).T  # rows follow the y axis
        mesh = a.pcolormesh(axes_by[xj], axes_by[yj], Z, norm=norm, **style)
        if levels and Z.count() and np.ptp(Z.compressed()) > 0:
            a.contour(axes_by[xj], axes_by[yj], Z, levels=sorted(levels), colors="w",
                      linewidths=0.8, linestyles=["--", "-"][: len(levels)])  # fmt: skip
        a.set_xlabel(f"{xj} [{units[xj]}]")
        a.set_ylabel(f"{yj} [{units[yj]}]")
        title = smap.robot if k is None else f"{along} = {axes_by[along][k]:.3g} {units[along]}"
        a.set_title(title)
        if colorbar:
            a.figure.colorbar(mesh, ax=a, label=label)
    return axs[0] if len(axs) == 1 else axs
