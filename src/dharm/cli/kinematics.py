"""`dharm fk` and `dharm ik`."""

from __future__ import annotations

import json

import typer

from dharm.cli._common import DEG, JSON, NUMBERS, ROBOT, TIP, app, joint_values


@app.command(context_settings=NUMBERS)
def fk(
    robot: str = ROBOT,
    q: list[float] = typer.Argument(
        ..., help="Joint values, base to tool [rad, or deg with --deg; m]."
    ),
    deg: bool = DEG,
    tip: str = TIP,
    as_json: bool = JSON,
) -> None:
    """Print the tool pose T_base_tool for joint values Q."""
    from dharm.io.files import load
    from dharm.se3 import as_quat, as_xyz_rpy

    r = load(robot, tip=tip)
    qv = joint_values(r, q, deg)
    T = r.fk(qv)
    xyz, rpy = as_xyz_rpy(T, degrees=deg)
    if as_json:
        out = {"robot": r.name, "q": qv.tolist(), "T_base_tool": T.tolist(), "xyz": xyz.tolist()}
        out["rpy_deg" if deg else "rpy"] = rpy.tolist()
        out["quat_xyzw"] = as_quat(T).tolist()
        print(json.dumps(out))
        return
    unit = "deg" if deg else "rad"
    # Adding 0.0 turns -0.0 into 0.0 so the printout shows no "-0.000000".
    print(f"xyz [m]     {xyz[0] + 0.0: .6f} {xyz[1] + 0.0: .6f} {xyz[2] + 0.0: .6f}")
    print(f"rpy [{unit}]   {rpy[0] + 0.0: .6f} {rpy[1] + 0.0: .6f} {rpy[2] + 0.0: .6f}")
    print("T_base_tool")
    for row in T + 0.0:
        print("  " + " ".join(f"{v: .9f}" for v in row))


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
        False, "--all", help="Every solution, nearest to --from first."
    ),
    start: str = typer.Option(
        None, "--from", help="Start / reference joint values, comma separated."
    ),
    tip: str = TIP,
    as_json: bool = JSON,
) -> None:
    """Solve inverse kinematics for a tool pose. Exits 1 when no solution is found."""
    import numpy as np

    from dharm.errors import InputError
    from dharm.io.files import load
    from dharm.se3 import pose

    r = load(robot, tip=tip)
    if len(pose_values) != 6:
        raise InputError(f"pose: expected 6 numbers X Y Z ROLL PITCH YAW, got {len(pose_values)}")
    T = pose(pose_values[:3], rpy=pose_values[3:], degrees=deg)
    q_from = None
    if start is not None:
        try:
            values = [float(v) for v in start.replace(",", " ").split()]
        except ValueError:
            raise InputError(
                f"--from: expected {r.n} comma-separated numbers, got {start!r}"
            ) from None
        q_from = joint_values(r, values, deg)
    revolute = np.array([t == "revolute" for t in r.joint_types])

    def show(q):
        return np.where(revolute, np.degrees(q), q) if deg else q

    unit = "deg" if deg else "rad"
    if all_solutions:
        Q = r.ik_all(T, q_from)
        if as_json:
            print(json.dumps({"robot": r.name, "solutions": show(Q).tolist(), "unit": unit}))
        else:
            print(
                f"{len(Q)} solution(s) inside the limits [{unit}], nearest first:"
                if len(Q)
                else "no solution inside the limits"
            )
            for q in show(Q):
                print("  " + " ".join(f"{v: .6f}" for v in q))
        if not len(Q):
            raise typer.Exit(1)
        return
    res = r.ik(T, q_from)
    if as_json:
        print(
            json.dumps(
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
        )
    else:
        print("solved" if res.success else "NOT solved: " + res.reason)
        print(f"q [{unit}] " + " ".join(f"{v: .6f}" for v in show(res.q)))
        print(
            f"error: {res.pos_error:.2e} m, {res.rot_error:.2e} rad ({res.iterations} iterations, {res.restarts} restarts)"
        )
    if not res.success:
        raise typer.Exit(1)
