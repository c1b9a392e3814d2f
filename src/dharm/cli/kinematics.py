"""`dharm fk` and `dharm ik`."""

from __future__ import annotations

import numpy as np
import typer

from dharm.cli._common import app, command_at_q, joints_option, print_json, target_pose
from dharm.cli.options import DEG, JSON, NUMBERS, ROBOT, TIP

#: cos(pitch) below which `dharm fk` prints a pose as gimbal lock: its pitch reads
#: ±90.000000° at six decimals (in degrees or radians).
PRINTED_LOCK = 1e-8


@command_at_q
def fk(r, qv, *, deg: bool, as_json: bool) -> None:
    """Print the tool pose T_base_tool for joint values Q (inside the joint limits)."""
    from dharm.se3 import as_quat, as_xyz_rpy

    T = r.fk(qv)
    # A pitch that prints as ±90.000000° is gimbal lock for the reader: roll folded into
    # yaw, and said so (otherwise the split of one turn follows rounding noise).
    xyz, rpy = as_xyz_rpy(T, degrees=deg, gimbal_lock=PRINTED_LOCK)
    locked = bool(np.hypot(T[0, 0], T[1, 0]) <= PRINTED_LOCK)
    if as_json:
        out = {"robot": r.name, "q": qv.tolist(), "T_base_tool": T.tolist(), "xyz": xyz.tolist()}
        out["rpy_deg" if deg else "rpy"] = rpy.tolist()
        out["gimbal_lock"] = locked
        out["quat_xyzw"] = as_quat(T).tolist()
        print_json(out)
        return
    unit = "deg" if deg else "rad"
    print(f"xyz [m]     {_fixed(xyz, 6)}")
    print(f"rpy [{unit}]   {_fixed(rpy, 6)}")
    if locked:
        turn = "yaw − roll" if rpy[1] > 0 else "yaw + roll"
        print(
            f"  gimbal lock (pitch {'+' if rpy[1] > 0 else '-'}90°): roll and yaw turn about "
            f"one axis, only {turn} is defined; shown with roll = 0"
        )
    print("T_base_tool")
    for row in T:
        print("  " + _fixed(row, 9))


def _fixed(values, digits: int) -> str:
    """Values with `digits` decimals; a value that rounds to zero prints as 0, never -0."""
    # Rounding first turns -1e-17 into -0.0, and adding 0.0 turns -0.0 into 0.0.
    return " ".join(f"{v: .{digits}f}" for v in np.round(values, digits) + 0.0)


@app.command(context_settings=NUMBERS)
def ik(
    robot: str = ROBOT,
    pose_values: list[float] = typer.Argument(
        ...,
        metavar="X Y Z ROLL PITCH YAW",
        help="Target tool pose: xyz [m], rpy [rad, or deg with --deg].",
    ),
    deg: bool = DEG,
    all_solutions: bool = typer.Option(
        False,
        "--all",
        help="Every distinct solution (whole-turn copies folded), nearest to --from "
        "(or to zero) first.",
    ),
    copies: bool = typer.Option(
        False, "--copies", help="With --all: also list each solution's whole-turn (2π) copies."
    ),
    start: str = typer.Option(
        None,
        "--from",
        help="Start / reference joint values, comma separated [rad, or deg with --deg; m].",
    ),
    warm: str = typer.Option(
        None, "--warm-start", help="Learned IK model (.npz from `dharm learn`) seeding the solver."
    ),
    tip: str = TIP,
    as_json: bool = JSON,
) -> None:
    """Solve inverse kinematics for a tool pose. Exits 1 when no solution is found."""
    import numpy as np

    from dharm.errors import InputError
    from dharm.io.files import load

    r = load(robot, tip=tip)
    if copies and not all_solutions:
        raise InputError("--copies: lists the copies of --all's solutions; add --all")
    T = target_pose(pose_values, deg)
    q_from = None
    if start is not None:
        q_from = joints_option(r, start, deg, "--from")
    revolute = np.array([t == "revolute" for t in r.joint_types])

    def show(q):
        return np.where(revolute, np.degrees(q), q) if deg else np.asarray(q)

    unit = "deg" if deg else "rad"
    if all_solutions:
        _print_all(r, T, q_from, copies, as_json, show, unit)
        return
    if warm is not None:
        from dharm.learn.model import load as load_model

        res = r.ik(T, q_from, warm_start=load_model(warm))
    else:
        res = r.ik(T, q_from)
    if as_json:
        print_json(
            {
                "robot": r.name,
                "success": res.success,
                "q": show(res.q).tolist(),
                "unit": unit,
                "pos_error": res.pos_error,
                "rot_error": res.rot_error,
                "iterations": res.iterations,
                "restarts": res.restarts,
                "reason": res.reason,
            }
        )
    else:
        print("solved" if res.success else "NOT solved: " + res.reason)
        print(f"q [{unit}] " + " ".join(f"{v: .6f}" for v in show(res.q)))
        print(
            f"error: {res.pos_error:.2e} m, {res.rot_error:.2e} rad ({res.iterations} iterations, {res.restarts} restarts)"
        )
    if not res.success:
        raise typer.Exit(1)


def _print_all(r, T, q_from, copies, as_json, show, unit) -> None:
    sols = r.ik_all(T, q_from)
    distinct, groups = sols.distinct, sols.copies
    near = "--from" if q_from is not None else "zero"
    if as_json:
        data = {
            "robot": r.name,
            "unit": unit,
            "nearest_to": near,
            "solver": sols.solver,
            "solutions": show(distinct).tolist(),
            "copies": [len(g) - 1 for g in groups],
        }
        if copies:
            data["all"] = [show(g).tolist() for g in groups]
        print_json(data)
    elif not len(sols):
        print("no solution inside the limits")
    else:
        extra = len(sols) - len(distinct)
        folded = (
            f"; {extra} whole-turn copies folded (--copies lists them)"
            if extra and not copies
            else ""
        )
        # A redundant arm's solutions are a continuum: the rows are a sample of it.
        what = "distinct solution(s)" if r.n <= 6 else "solutions sampled (of infinitely many)"
        print(
            f"{len(distinct)} {what} inside the limits [{unit}], nearest to {near} first{folded}:"
        )
        for q, g in zip(show(distinct), groups, strict=True):
            more = (
                f"   (+{len(g) - 1} cop{'y' if len(g) == 2 else 'ies'})"
                if len(g) > 1 and not copies
                else ""
            )
            print("  " + " ".join(f"{v: .6f}" for v in q) + more)
            if copies:
                for c in show(g[1:]):
                    print("    copy " + " ".join(f"{v: .6f}" for v in c))
    if not len(sols):
        raise typer.Exit(1)
