"""Plots of singularity maps (matplotlib, imported when a plot is made)."""

from __future__ import annotations

import warnings

import numpy as np

from dharm.errors import InputError, SingularityWarning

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


def held_text(smap, values: dict) -> str:
    """'J6 = 1.1 rad; fixed [rad, m]: J1 = 0, …': the joints a picture holds, with units."""
    units = dict(zip(smap.joints, smap.units, strict=True))
    sliced = [f"{name} = {values[name]:.3g} {units[name]}" for name in values]
    fixed = [
        f"{name} = {smap.fixed[i]:.3g}"
        for i, name in enumerate(smap.joint_names)
        if name not in smap.joints
    ]
    text = ", ".join(sliced)
    if fixed:
        text += ("; " if text else "") + "fixed [rad, m]: " + ", ".join(fixed)
    return text


def _mark_critical(a, x, y, mask) -> None:
    # Hatch the critical points and outline them in red (the state, not only the measure).
    if mask.any() and not mask.all():
        a.contourf(x, y, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"])
        a.contour(x, y, mask.astype(float), levels=[0.5], colors="#d7263d", linewidths=1.4)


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

    Every picture names its joints with units, and its title says which joints are held
    at which values. The critical region (the map's state, any figure past its critical
    threshold) is hatched and outlined in red. When every point of a picture is critical
    the panel says so and a `SingularityWarning` is issued: the fixed joints make the arm
    singular whatever the scanned ones do, so the picture shows nothing about them.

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
        critical = smap.critical_region()
        if critical.any():
            ax.fill_between(x, 0, 1, where=critical, transform=ax.get_xaxis_transform(),
                            color="#d7263d", alpha=0.15, label="critical", step="mid")  # fmt: skip
            ax.legend(loc="best", fontsize=8)
        if measure == "condition":
            ax.set_yscale("log")
        ax.set_xlabel(f"{joints[0]} [{units[joints[0]]}]")
        ax.set_ylabel(label)
        ax.set_title(f"{smap.robot}: {label} over {joints[0]}\n{held_text(smap, {})}", fontsize=9)
        _whole_slice(ax, smap, critical, {})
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
    critical_map = smap.critical_region()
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
        crit = critical_map[tuple(sel)]
        if joints.index(xj) > joints.index(yj):
            Z, crit = Z.T, crit.T
        Z, crit = np.ma.masked_invalid(Z).T, crit.T  # rows follow the y axis
        mesh = a.pcolormesh(axes_by[xj], axes_by[yj], Z, norm=norm, **style)
        if levels and Z.count() and np.ptp(Z.compressed()) > 0:
            a.contour(axes_by[xj], axes_by[yj], Z, levels=sorted(levels), colors="w",
                      linewidths=0.8, linestyles=["--", "-"][: len(levels)])  # fmt: skip
        _mark_critical(a, axes_by[xj], axes_by[yj], crit)
        a.set_xlabel(f"{xj} [{units[xj]}]")
        a.set_ylabel(f"{yj} [{units[yj]}]")
        held = {j: axes_by[j][index[j]] for j in rest}
        if k is not None:
            held[along] = axes_by[along][k]
        a.set_title(f"{smap.robot}: {label}\n{held_text(smap, held)}", fontsize=8)
        _whole_slice(a, smap, crit, held)
        if colorbar:
            a.figure.colorbar(mesh, ax=a, label=label)
    return axs[0] if len(axs) == 1 else axs


def _whole_slice(ax, smap, critical, held: dict) -> None:
    # A slice that is critical everywhere says nothing about the scanned joints: say so.
    if critical.size == 0 or not critical.all():
        return
    where = held_text(smap, held)
    ax.text(0.5, 0.5, "whole slice critical:\nthe fixed joints make\nthe arm singular here",
            transform=ax.transAxes, ha="center", va="center", fontsize=9, color="#d7263d",
            bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "#d7263d"})  # fmt: skip
    warnings.warn(
        SingularityWarning(
            f"{smap.robot}: every point of the map slice is critical with {where}; the fixed "
            "joints make the arm singular whatever the scanned joints do — choose other values "
            "for them (e.g. `dharm map --at`) to see the scanned joints' own singularities"
        ),
        stacklevel=3,
    )
