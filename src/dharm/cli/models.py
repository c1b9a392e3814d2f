"""`dharm robots` and `dharm info`: the built-in models and one model in detail."""

from __future__ import annotations

import math

import typer

from dharm.cli._common import app, console
from dharm.cli.options import JSON, ROBOT, TIP
from dharm.io.jsontext import dumps


@app.command()
def robots() -> None:
    """List the built-in robots."""
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    from dharm.io.files import load
    from dharm.models import list_models

    table = Table("name", "joints", "convention", box=box.SIMPLE_HEAD)
    table.add_column("description", overflow="fold")
    for name in list_models():
        r = load(name)
        first = r.description.split(". ")[0].rstrip(".")  # `dharm info NAME` has the rest
        convention = r.dh.convention.value if r.dh else "urdf"
        table.add_row(name, str(r.n), convention, escape(first))
    console().print(table)


@app.command()
def info(robot: str = ROBOT, tip: str = TIP, as_json: bool = JSON) -> None:
    """Show a robot's DH table, limits, watched pairs, check findings and self-checks.

    Exits 1 when a kinematic self-check fails.
    """
    from dharm.diagnostics import self_checks
    from dharm.io.files import load

    r = load(robot, tip=tip)
    findings = r.check()
    checks = self_checks(r)
    if as_json:
        print(dumps(_info_dict(r, findings, checks), indent=2))
    else:
        _print_info(r, findings, checks)
    if not all(c.passed for c in checks):
        raise typer.Exit(1)


def _info_dict(r, findings, checks) -> dict:
    from dharm.singularity.watched import watched_axes

    axes = watched_axes(r)
    return {
        "name": r.name,
        "n": r.n,
        "description": r.description,
        "source": r.source,
        "convention": r.dh.convention.value if r.dh else None,
        "joints": [
            {"name": nm, "type": t, "limits": r.qlim[i].tolist(), "speed": float(r.qd_max[i])}
            for i, (nm, t) in enumerate(zip(r.joint_names, r.joint_types, strict=True))
        ],
        "dh": r.dh.rows.tolist() if r.dh else None,
        "dh_derived": None if r.dh else _derived_rows(r),
        "watched": [list(g) for g in r.watched],
        "watched_origin": axes.origin,
        "watched_note": axes.note,
        "watched_found": [
            {
                "joints": list(p.joints),
                "effect": p.effect,
                "set_by": list(p.set_by),
                "condition": p.condition,
            }
            for p in axes.found
        ],
        "findings": [str(f) for f in findings],
        "self_checks": [
            {"name": c.name, "passed": c.passed, "worst": c.worst, "bound": c.bound} for c in checks
        ],
    }


def _cell(v: float) -> str:
    # A derived table's rounding residue (-7.2e-16°) is shown as the 0 it is.
    return f"{0.0 if abs(v) < 1e-9 else v:.6g}"


def _print_info(r, findings, checks) -> None:
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    con = console()
    origin = f"{r.dh.convention.value} DH" if r.dh else "URDF chain"
    con.print(f"[bold]{escape(r.name)}[/bold]: {r.n} joints, {origin}")
    if r.description:
        con.print(escape(r.description))
    if r.source:
        con.print(f"[dim]source: {escape(r.source)}[/dim]")
    deg = 180 / math.pi
    dh = _derived_dh(r, con)
    # Every cell folds rather than being cut with "…", so a narrow terminal loses nothing.
    heads = ("joint", "type", "θ [°]", "d [m]", "a [m]", "α [°]", "limits", "speed", "dir")
    table = Table(box=box.SIMPLE_HEAD, pad_edge=False)
    for head in heads:
        align = "left" if head in heads[:2] else "right"
        table.add_column(escape(head), overflow="fold", justify=align)
    # Long joint names (a URDF's shoulder_lift_joint) in a narrow terminal would fold
    # every column's numbers across lines: the table then says J1…Jn, a legend the names.
    legend = max(map(len, r.joint_names)) > max(8, con.width - 67)
    names = [f"J{i + 1}" for i in range(r.n)] if legend else r.joint_names
    for i, name in enumerate(names):
        rev = r.joint_types[i] == "revolute"
        unit = (deg, "°") if rev else (1.0, " m")
        lo, hi = r.qlim[i] * unit[0]
        lim = f"±{hi:.4g}{unit[1]}" if lo == -hi else f"{lo:.4g}…{hi:.4g}{unit[1]}"
        speed = f"{r.qd_max[i] * unit[0]:.4g}{unit[1]}/s"
        row = (
            [
                _cell(dh.rows[i, 0] * deg),
                _cell(dh.rows[i, 1]),
                _cell(dh.rows[i, 2]),
                _cell(dh.rows[i, 3] * deg),
            ]
            if dh
            else ["—"] * 4
        )
        kind = "R" if rev else "P"  # the legend is printed under the table
        table.add_row(name, kind, *row, lim, speed, f"{r.directions[i]:+.0f}")
    con.print(table)
    if legend:
        con.print(
            "joints: " + ", ".join(f"J{i + 1} {escape(nm)}" for i, nm in enumerate(r.joint_names)),
            highlight=False,
        )
    con.print("[dim]type: R revolute, P prismatic[/dim]")
    if r.dh is not None and r.dh.convention.value == "modified":
        con.print("[dim]modified DH: row i holds θ_i, d_i, a_{i-1}, α_{i-1}[/dim]")
    from dharm.singularity.watched import watched_axes

    axes = watched_axes(r)
    watched = ", ".join("–".join(g) for g in axes.groups) or "nothing"
    how = "declared by the model" if axes.origin == "declared" else "found from the geometry"
    con.print(f"parallel index watches: {escape(watched)} ({how})", highlight=False)
    if not axes.groups:
        con.print(f"  {escape(axes.note)}", highlight=False)
    for p in axes.found:
        con.print(f"  geometry: {escape(str(p))}", highlight=False)
    # A legal but unusual choice (J6 turning ±400°) is a note, as `dharm check` says, not
    # a warning mark beside the findings against the model.
    blocking = [f for f in findings if getattr(f, "blocking", True)]
    if blocking:
        con.print("[yellow]check findings:[/yellow]")
        for f in blocking:
            con.print(f"  [yellow]![/yellow] {escape(str(f))}")
    else:
        con.print("check findings: none")
    for f in findings:
        if not getattr(f, "blocking", True):
            con.print(f"  note (not blocking): {escape(str(f))}", highlight=False)
    for c in checks:
        mark = "[green]ok[/green]" if c.passed else "[red]FAIL[/red]"
        con.print(
            f"self-check {mark} {c.name}: {c.worst:.2e} (bound {c.bound:.0e})", highlight=False
        )


def _derived_dh(r, con):
    # A URDF chain shows the standard DH table `to_dh` derives (its base and tool aside).
    if r.dh is not None:
        return r.dh
    from dharm.errors import ModelError

    try:
        derived = r.to_dh()
    except ModelError as exc:
        con.print(f"[dim]no DH table: {exc}[/dim]")
        return None
    con.print("[dim]DH table derived by robot.to_dh() (standard; joint directions folded in)[/dim]")
    return derived.dh


def _derived_rows(r):
    # The standard DH rows robot.to_dh() derives for a URDF chain, or None when it refuses.
    from dharm.errors import ModelError

    try:
        return r.to_dh().dh.rows.tolist()
    except ModelError:
        return None
