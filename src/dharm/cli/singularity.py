"""`dharm measures`, `map`, `escape` and `singularities`."""

from __future__ import annotations

import math
import sys

import typer

from dharm.cli._common import (
    app,
    command_at_q,
    joint_values,
    joints_option,
    numbers,
    on_cluster,
    option_names,
    print_json,
    target_pose,
)
from dharm.cli.options import DASK, DEG, JSON, NUMBERS, ROBOT, TIP


@command_at_q
def measures(r, qv, *, deg: bool, as_json: bool) -> None:
    """Print σ_min, condition, manipulability and the parallel index at Q, with the state."""
    from dharm.singularity.measures import measures
    from dharm.singularity.thresholds import Thresholds, state

    m = measures(r, qv)
    th = Thresholds()
    st = state(m, th).label  # the State's own label, not a second list of them
    data = {
        "robot": r.name,
        "sigma_min": m.sigma_min,
        "sigma_max": m.sigma_max,
        "condition": m.condition,
        "manipulability": m.manipulability,
        "parallel_index": m.parallel_index,
        "watched": [list(g) for g in r.watched],
        "state": st,
    }
    if as_json:
        print_json(data)  # an infinite condition number is the string "inf"
        return
    for key in ("sigma_min", "condition", "manipulability", "parallel_index"):
        v = data[key]
        print(f"{key:15s} {v:.6g}" if math.isfinite(v) else f"{key:15s} inf")
    print(
        f"{'state':15s} {st} (P {th.p_warning:g}/{th.p_critical:g}, "
        f"σ_min {th.sigma_warning:g}/{th.sigma_critical:g})"
    )
    if not r.watched:
        from dharm.singularity.watched import watched_axes

        print(f"P watches nothing: {watched_axes(r).note}")


@app.command(name="map")
@option_names(joint="--joints", dask="--dask", **{"pass a larger max_points": "lower --res"})
def map_command(
    robot: str = ROBOT,
    joints: str = typer.Option(
        ..., "--joints", help="Joints to scan, comma separated (e.g. J4,J5,J6)."
    ),
    res: int = typer.Option(50, "--res", min=1, help="Grid points per joint."),
    out: str = typer.Option(None, "--out", help="Write the map to this .npz file."),
    png: str = typer.Option(None, "--png", help="Plot the map (slices) to this PNG."),
    html: str = typer.Option(
        None, "--html", help="Write a page with the critical region in 3-D (three joints)."
    ),
    at: str = typer.Option(
        None,
        "--at",
        help="Values of all joints, comma separated [rad, or deg with --deg; m]; the scanned "
        "joints' entries are ignored (default: 0 for every other joint).",
    ),
    deg: bool = DEG,
    tip: str = TIP,
    dask: str = DASK,
) -> None:
    """Scan the singularity measures over a grid of joints (each over its limits).

    Writes what is asked for: the map with --out, a picture with --png, a page with the
    critical region in 3-D with --html (any one alone is enough); with none, prints the
    summary only.
    """

    from dharm.errors import InputError
    from dharm.io.atomic import check_folder
    from dharm.io.files import load
    from dharm.singularity.scan import scan

    r = load(robot, tip=tip)
    names = [j.strip() for j in joints.split(",") if j.strip()]
    if not names:
        raise InputError(f"--joints: expected joint names such as J4,J6, got {joints!r}")
    ranges = {j: (*r.qlim[r.joint_index(j)], res) for j in names}
    fixed = None
    if at is not None:
        raw = numbers(at, "--at", r.n)
        for j in names:  # scanned joints take the grid's values, whatever --at says
            raw[r.joint_index(j)] = 0.0
        fixed = joint_values(r, raw, deg, option="--at")
    for target in (out, png, html):
        if target is not None:
            from pathlib import Path

            check_folder(Path(target).parent)
    smap = on_cluster(
        dask, lambda client: scan(r, ranges, fixed, progress=sys.stderr.isatty(), client=client)
    )
    crit = smap.critical_region()
    print(
        f"map of {r.name} over {', '.join(names)} ({crit.size} points): {crit.mean():.1%} critical, "
        f"{smap.warning_region().mean():.1%} warning"
    )
    if crit.all() and png is None:  # with --png, the plot itself warns
        import warnings

        from dharm.errors import SingularityWarning

        others = ", ".join(
            f"{n} = {v:.3g}"
            for n, v in zip(r.joint_names, smap.fixed, strict=True)
            if n not in names
        )
        warnings.warn(
            SingularityWarning(
                f"{r.name}: every point of the map is critical with {others}: the fixed joints "
                "make the arm singular whatever the scanned joints do; choose other values "
                "for them with --at"
            ),
            stacklevel=1,
        )
    if out is not None:
        smap.save(out)
        print(f"wrote {out}")
    if png is not None:
        _plot_map(smap, png)
        print(f"wrote {png}")
    if html is not None:
        from dharm.viz.map_html import write_map_html

        print(f"wrote {write_map_html(smap, html)}")
    if out is None and png is None and html is None:
        print("(nothing written: add --out MAP.npz, --png MAP.png and/or --html MAP.html)")


def _plot_map(smap, png) -> None:
    import numpy as np

    from dharm.viz.maps import plot_slices
    from dharm.viz.output import pyplot, write_png

    pyplot()
    result = plot_slices(smap)
    first = result[0] if isinstance(result, (list, tuple, np.ndarray)) else result
    write_png(first.figure, png)


@app.command(context_settings=NUMBERS)
@option_names(
    q_now="--from", T_target="the target X Y Z ROLL PITCH YAW", margin="--margin", max_step="--max-step",
    measure="--measure",
)  # fmt: skip
def escape(
    robot: str = ROBOT,
    pose_values: list[float] = typer.Argument(
        ..., metavar="X Y Z ROLL PITCH YAW", help="Target tool pose."
    ),
    start: str = typer.Option(
        ...,
        "--from",
        help="Current joint values, comma separated [rad, or deg with --deg; m]: the arm "
        "at the target pose (its tool within --margin of it).",
    ),
    margin: float = typer.Option(0.005, "--margin", help="Displacement of the tool [m]."),
    max_step: float = typer.Option(
        1.0,
        "--max-step",
        help="Largest joint move that is still an escape, not a branch change [rad or m].",
    ),
    measure: str = typer.Option("parallel_index", "--measure", help="parallel_index or sigma_min."),
    deg: bool = DEG,
    tip: str = TIP,
    as_json: bool = JSON,
) -> None:
    """Find the tool displacement that best moves the arm away from a singularity."""
    from dharm.io.files import load
    from dharm.singularity.escapes import escape as find_escape

    r = load(robot, tip=tip)
    q_now = joints_option(r, start, deg, "--from")
    T = target_pose(pose_values, deg)
    e = find_escape(r, T, q_now, margin, measure=measure, max_step=max_step)
    data = {
        "direction": e.direction.tolist(),
        "margin_m": e.margin,
        "measure": e.measure,
        "value_now": e.value_now,
        "value": e.value,
        "improvement": e.improvement,
        "reached": int(e.reached.sum()),
        "samples": int(e.reached.size),
    }
    if as_json:
        print_json(data)
        return
    d = e.direction
    print(
        f"best direction [{d[0]: .4f} {d[1]: .4f} {d[2]: .4f}] at {margin * 1e3:g} mm: {measure} {e.value_now:.6g} → {e.value:.6g}"
    )
    print(
        f"({data['reached']} of {data['samples']} sampled directions reachable without a branch change)"
    )


@app.command()
@option_names(seeds="--seeds", dask="--dask")
def singularities(
    robot: str = ROBOT,
    seeds: int = typer.Option(256, "--seeds", help="Random starts of the search."),
    tip: str = TIP,
    as_json: bool = JSON,
    dask: str = DASK,
) -> None:
    """Search the joint space for the arm's singular families (the catalogue)."""
    from dharm.io.files import load
    from dharm.singularity.families import catalog

    r = load(robot, tip=tip)
    fams = on_cluster(dask, lambda client: catalog(r, seeds=seeds, client=client))
    if as_json:
        print_json(
            [
                {
                    "name": f.name,
                    "kind": f.kind,
                    "joints": list(f.joints),
                    "values": list(f.values),
                    "q": f.q.tolist(),
                    "sigma_min": f.sigma_min,
                    "aligned": f.aligned,
                    "verified": f.verified,
                    "count": f.count,
                }
                for f in fams
            ]
        )
        return
    print(f"{len(fams)} singular families of {r.name} found from {seeds} seeds:")
    for f in fams:
        q = " ".join(f"{v:.4g}" for v in f.q)
        seen = f"{f.count:4d}×" if f.count else "    –"  # "–": from the watched pairs
        print(f"  {seen} {f.name}\n        e.g. q = [{q}] rad, σ_min {f.sigma_min:.1e}")
        print(f"        checked: {f.verified}")
