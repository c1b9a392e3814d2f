"""Shared pieces of the `dharm` command: the Typer app, joint and pose parsing, output.

The options several commands share are in `dharm.cli.options`.
"""

from __future__ import annotations

import typer

from dharm.cli.options import DEG, JSON, NUMBERS, ROBOT, TIP, Q

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="dharm: serial robot arms from DH tables or URDF — kinematics, IK, singularities.",
    pretty_exceptions_enable=False,
    # Plain help text: rich markup would eat the units in square brackets ("[m]").
    rich_markup_mode=None,
)


#: Parameters that every command passes on from a shared option (`dharm.cli.options`).
SHARED_NAMES = {"tip_link": "--tip", "load: tip": "--tip"}


def renamed(text: str, names: dict[str, str]) -> str:
    """Return `text` with each parameter in `names` replaced by its option.

    An identifier (q_now, T_target) is replaced wherever it stands as a whole word; a
    plain word (margin, joint, dask) only where it names itself, before ":", "=" or "["
    ("margin = 5 mm", "joint[2]"), so the sentence keeps its words ("a dask cluster").
    Never inside a path or a quoted name (seed.npz, 'tip_link'). A key with a space is a
    phrase, replaced wherever it stands.
    """
    import re

    def pattern(keys, after):
        either = "|".join(map(re.escape, sorted(keys, key=len, reverse=True)))
        return rf"(?<![\w\-./\\'\"])({either}){after}"

    anywhere = r"(?![\w\-/\\'\"]|\.\w)"
    plain = [k for k in names if k.isalpha() and k.islower()]
    kinds = (
        ([k for k in names if " " in k], ""),
        ([k for k in names if " " not in k and k not in plain], anywhere),
        (plain, r"(?=[:\[]| ?=)"),
    )
    for keys, after in kinds:
        if keys:
            text = re.sub(pattern(keys, after), lambda m: names[m.group(1)], text)
    return text


def option_names(**names: str):
    """Decorate a command so that its errors name the options the user typed.

    The library names its parameters (``q_now: …``); a command passes them on from
    options (``--from``). ``@option_names(q_now="--from", max_step="--max-step")``
    rewrites each whole-word occurrence of a parameter in a DharmError's message (see
    `renamed`); the error keeps its class. `SHARED_NAMES` are rewritten for every command.
    """
    import functools

    from dharm.errors import DharmError

    def decorate(command):
        @functools.wraps(command)
        def run(*args, **kwargs):
            try:
                return command(*args, **kwargs)
            except DharmError as exc:
                exc.args = (renamed(str(exc), names),)
                raise

        return run

    return decorate


def console():
    from rich.console import Console

    return Console()


def print_json(data) -> None:
    """Print `data` as strict JSON (no NaN/Infinity literals: null or "inf")."""
    from dharm.io.jsontext import dumps

    print(dumps(data))


def numbers(text: str, option: str, count: int | None = None) -> list[float]:
    """Return the numbers of a comma/space separated option value, or raise InputError."""
    from dharm.errors import InputError

    expected = f"{count} comma-separated numbers" if count else "comma-separated numbers"
    try:
        values = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise InputError(f"{option}: expected {expected}, got {text!r}") from None
    if count is not None and len(values) != count:
        raise InputError(f"{option}: expected {expected}, got {len(values)} in {text!r}")
    return values


def joints_option(robot, text: str, degrees: bool, option: str):
    """Return joint values (n,) in SI from a comma-separated option such as ``--from``."""
    return joint_values(robot, numbers(text, option, robot.n), degrees, option=option)


def joint_values(robot, values, degrees: bool, *, option: str = "Q", limits: bool = True):
    """Return joint values (n,) in SI from the command line, checked against the limits.

    A value outside its joint's limits is refused; when the same number read in degrees
    would fit, the message asks whether ``--deg`` was meant.
    """
    import numpy as np

    from dharm.errors import InputError, ShapeError

    raw = np.array(values, dtype=float)
    if raw.shape != (robot.n,):
        raise ShapeError(
            f"{option}: expected {robot.n} joint values for {robot.name} "
            f"({', '.join(robot.joint_names)}), got {raw.size}"
        )
    if not np.isfinite(raw).all():
        raise InputError(f"{option}: expected finite joint values, got {values}")
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    q = np.where(revolute, np.radians(raw), raw) if degrees else raw
    if not limits:
        return q
    tol = 1e-9
    for i, name in enumerate(robot.joint_names):
        lo, hi = robot.qlim[i]
        if lo - tol <= q[i] <= hi + tol:
            continue
        if not revolute[i]:
            unit, scale = " m", 1.0
        else:
            unit, scale = ("°", 180 / np.pi) if degrees else (" rad", 1.0)
        got = f"{raw[i]:g}{unit}"
        msg = f"{option}: {got} is outside [{lo * scale:.4g}, {hi * scale:.4g}]{unit} for {name}"
        if revolute[i] and not degrees and lo - tol <= np.radians(raw[i]) <= hi + tol:
            msg += ": did you mean --deg?"
        raise InputError(msg)
    return q


def robot_at(robot: str, q, degrees: bool, tip: str | None):
    """Return (Robot, q (n,) in SI) for a command's ROBOT and Q, Q checked against the limits."""
    from dharm.io.files import load

    r = load(robot, tip=tip)
    return r, joint_values(r, q, degrees)


def command_at_q(run):
    """Register `run(r, q, *, deg, as_json)` as the command ``NAME ROBOT Q… [--deg] [--tip] [--json]``.

    The command loads ROBOT (the end link --tip of a URDF tree) and reads Q, in degrees
    with --deg, checked against the joint limits (`robot_at`); `run` gets the Robot and
    q (n,) in SI. Its name and docstring are the command's name and help.
    """

    def command(
        robot: str = ROBOT,
        q: list[float] = Q,
        deg: bool = DEG,
        tip: str = TIP,
        as_json: bool = JSON,
    ) -> None:
        r, qv = robot_at(robot, q, deg, tip)
        run(r, qv, deg=deg, as_json=as_json)

    command.__doc__ = run.__doc__
    app.command(run.__name__, context_settings=NUMBERS)(command)
    return run


def on_cluster(spec, work):
    """Return work(client): client None when spec is None, else a Dask client for spec."""
    if spec is None:
        return work(None)
    from dharm.distributed import session

    with session(spec) as client:
        return work(client)


def target_pose(values: list[float], degrees: bool):
    """Return T (4, 4) from X Y Z ROLL PITCH YAW [m; rad, or deg with --deg].

    Without --deg an angle beyond a full turn is refused with a hint: 180 read as
    radians is a pose nobody meant.
    """
    import math

    from dharm.errors import InputError
    from dharm.se3 import pose

    if len(values) != 6:
        raise InputError(f"pose: expected 6 numbers X Y Z ROLL PITCH YAW, got {len(values)}")
    if not degrees:
        for label, v in zip(("ROLL", "PITCH", "YAW"), values[3:], strict=True):
            if abs(v) > 2 * math.pi:
                raise InputError(
                    f"pose: {label} = {v:g} rad is more than a full turn: did you mean --deg?"
                )
    return pose(values[:3], rpy=values[3:], degrees=degrees)
