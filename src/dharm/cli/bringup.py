"""`dharm selftest`, `dharm compare` and `dharm calibrate tcp|identify`: bringing up an arm."""

from __future__ import annotations

import inspect

import typer

from dharm.calibrate.identify import HOLDOUT
from dharm.cli._common import app, joints_option, option_names, print_json
from dharm.cli.options import DEG, JSON, ROBOT, TIP

calibrate_app = typer.Typer(
    no_args_is_help=True,
    help="Calibrate from measurements: the tool centre point, or the arm's parameters.",
)
app.add_typer(calibrate_app, name="calibrate")

DATA = typer.Argument(..., help="CSV of measurements (layout: README, 'Bring-up and calibration').")
WITH = typer.Option(
    ..., "--robot", help="The nominal robot: built-in name or .yaml/.json/.urdf file."
)
OUT = typer.Option(None, "--out", help="Write the corrected robot file here (.yaml or .json).")
MM = typer.Option(False, "--mm", help="Positions x y z in the file are in millimetres.")


@app.command()
@option_names(samples="--samples")
def selftest(
    robot: str = ROBOT,
    tip: str = TIP,
    png: str = typer.Option(None, "--png", help="Write one PNG per joint sweep into this folder."),
    samples: int = typer.Option(20, "--samples", help="Random configurations for FK→IK→FK."),
    as_json: bool = JSON,
) -> None:
    """Self-test a model: zero pose, unit circles, sweeps, FK→IK→FK, findings. Exits 1 on a failure."""
    from dharm.bringup import selftest as run
    from dharm.io.files import load

    r = load(robot, tip=tip)
    if png is not None:
        from dharm.io.atomic import check_folder

        check_folder(png)
    rep = run(r, samples=samples)
    paths = rep.write_pngs(png) if png is not None else []
    if as_json:
        print_json(
            {
                "robot": r.name,
                "passed": rep.passed,
                "zero_pose": {
                    "joint_origins": rep.zero_frames[:, :3, 3].tolist(),
                    "joint_axes": rep.zero_frames[:, :3, 2].tolist(),
                    "tool": rep.zero_tool.tolist(),
                },
                "joints": [
                    {
                        "joint": j.joint,
                        "passed": j.passed,
                        "unit_circle": j.unit_circle,
                        "fit": j.fit,
                        "radius": j.radius,
                        "residual": j.residual,
                        "axis_error": j.axis_error,
                        "center_offset": j.center_offset,
                    }
                    for j in rep.joints
                ],
                "round_trip": vars(rep.round_trip) | {"passed": rep.round_trip.passed},
                "findings": [str(f) for f in rep.findings],
                "self_checks": [
                    {"name": c.name, "passed": c.passed, "worst": c.worst} for c in rep.checks
                ],
                "png": [str(p) for p in paths],
            }
        )
    else:
        print(rep)
        for p in paths:
            print(f"wrote {p}")
    if not rep.passed:
        raise typer.Exit(1)


@app.command()
@option_names(samples="--samples")
def compare(
    a: str = typer.Argument(..., help="The model under test (its rows are named)."),
    b: str = typer.Argument(..., help="The reference model of the same arm."),
    at: list[str] = typer.Option(
        None, "--at", help="Also compare at these joint values (repeatable)."
    ),
    deg: bool = DEG,
    tip: str = TIP,
    samples: int = typer.Option(20, "--samples", help="Random configurations."),
    as_json: bool = JSON,
) -> None:
    """Compare two models of one arm: pose differences and likely causes row by row. Exits 1 when they differ."""
    import numpy as np

    from dharm.bringup import compare as run
    from dharm.io.files import load

    # --tip picks the end link of whichever model is a URDF (a robot file has no links).
    ra, rb = (load(m, tip=tip if str(m).lower().endswith(".urdf") else None) for m in (a, b))
    Q = None
    if at:
        Q = np.array([joints_option(ra, v, deg, "--at") for v in at])
    rep = run(ra, rb, Q=Q, samples=samples)
    if as_json:
        print_json(
            {
                "a": ra.name,
                "b": rb.name,
                "same": rep.same,
                "geometry_same": rep.geometry_same,
                "configurations": [
                    {"label": lbl, "q": q.tolist(), "pos_error": float(dp), "rot_error": float(dr)}
                    for lbl, q, dp, dr in zip(
                        rep.labels, rep.Q, rep.pos_error, rep.rot_error, strict=True
                    )
                ],
                "causes": [
                    {"row": c.row, "joint": c.joint, "kind": c.kind, "detail": c.detail}
                    for c in rep.causes
                ],
            }
        )
    else:
        print(rep)
    if not rep.same:
        raise typer.Exit(1)


def _parameter(name: str, annotation: type, default) -> inspect.Parameter:
    return inspect.Parameter(
        name, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=default, annotation=annotation
    )


#: The parameters of every `dharm calibrate` command, in the order its help lists them;
#: a command's own options come before --tip.
_MEASURED = (
    _parameter("data", str, DATA),
    _parameter("robot", str, WITH),
    _parameter("out", str, OUT),
    _parameter("deg", bool, DEG),
    _parameter("mm", bool, MM),
    _parameter("tip", str, TIP),
)


def _calibration(name: str):
    """Register `fit(r, m, data, **options) -> Robot` as the command `dharm calibrate NAME`.

    The command reads the nominal robot (--robot, --tip) and the measurements taken on it
    from DATA (`dharm.io.measurements`, --deg, --mm), passes them to `fit` with fit's own
    options (its parameters after `data`, declared as Typer options), and writes the robot
    `fit` returns to --out. `fit`'s docstring is the command's help.
    """

    def register(fit):
        def command(data, robot, out, deg, mm, tip, **options) -> None:
            from dharm.io.files import load, save
            from dharm.io.measurements import read_measurements

            r = load(robot, tip=tip)
            corrected = fit(r, read_measurements(data, r, degrees=deg, mm=mm), data, **options)
            if out is not None:
                print(f"wrote {save(corrected, out)}")

        own = list(inspect.signature(fit, eval_str=True).parameters.values())[3:]
        command.__signature__ = inspect.Signature([*_MEASURED[:-1], *own, _MEASURED[-1]])
        command.__doc__ = fit.__doc__
        calibrate_app.command(name)(command)
        return fit

    return register


@_calibration("tcp")
def calibrate_tcp(r, m, data: str):
    """Pivot calibration: the tool offset from poses touching one point (flange poses or joint readings)."""
    import numpy as np

    from dharm.calibrate import tcp
    from dharm.errors import DataFileError
    from dharm.se3 import inverse

    if m.poses is not None:
        flange = m.poses
    elif m.Q is not None:
        flange = r.fk(m.Q) @ inverse(r.tool)
    else:
        raise DataFileError(
            f"{data}: expected flange poses (x y z qx qy qz qw) or joint readings ({', '.join(r.joint_names)})"
        )
    res = tcp(np.ascontiguousarray(flange))
    print(res)
    return res.apply(r)


@_calibration("identify")
def calibrate_identify(
    r,
    m,
    data: str,
    holdout: float = typer.Option(
        HOLDOUT, "--holdout", help="Fraction of poses kept out of the fit to validate it."
    ),
):
    """Identify DH parameters, joint zero offsets, base and tool from joint readings and measured tool positions."""
    from dharm.calibrate import identify
    from dharm.errors import DataFileError

    if m.Q is None or m.positions is None:
        raise DataFileError(
            f"{data}: expected joint columns ({', '.join(r.joint_names)}) and the measured x y z"
        )
    res = identify(r, m.Q, m.poses if m.poses is not None else m.positions, holdout=holdout)
    print(res)
    return res.robot
