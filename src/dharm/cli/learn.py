"""`dharm learn`: train a learned IK warm start for a robot (needs the `learn` extra)."""

from __future__ import annotations

import typer

from dharm.cli._common import app, option_names, print_json
from dharm.cli.options import JSON, ROBOT, TIP


@app.command()
@option_names(
    seed="--seed", hidden="--hidden", epochs="--epochs", p_weight="--p-weight",
    time_limit="--time-limit", val_fraction="the validation share",
)  # fmt: skip
def learn(
    robot: str = ROBOT,
    samples: int = typer.Option(100_000, "--samples", help="Monte-Carlo samples to draw."),
    out: str = typer.Option(..., "--out", help="Model file to write (.npz)."),
    epochs: int = typer.Option(40, "--epochs", help="Most passes over the data."),
    hidden: str = typer.Option("", "--hidden", help="Hidden layer widths (default 64,32)."),
    p_weight: float = typer.Option(100.0, "--p-weight", help="Weight of the P penalty (0: none)."),
    augment: int = typer.Option(0, "--augment", help="Jittered copies (±0.02 rad) per sample."),
    noise: bool = typer.Option(False, "--noise", help="Pose noise ±5 mm, ±2° on the inputs."),
    time_limit: float = typer.Option(None, "--time-limit", help="Stop training after [s]."),
    seed: int = typer.Option(0, "--seed", help="Random seed (data and training)."),
    data_out: str = typer.Option(None, "--data-out", help="Also save the data set (.npz)."),
    tip: str = TIP,
    as_json: bool = JSON,
) -> None:
    """Draw a data set, train the network on CPU, write the model (for ik warm_start)."""
    from dharm.checks import check_count
    from dharm.errors import InputError
    from dharm.io.files import load
    from dharm.learn import HIDDEN, SEED_POSE_NOISE, make_dataset, train
    from dharm.learn.model import check_npz_path
    from dharm.learn.training import check_options

    r = load(robot, tip=tip)
    try:
        widths = tuple(int(h) for h in hidden.split(",")) if hidden.strip() else HIDDEN
    except ValueError:
        raise InputError(
            f"--hidden: expected comma-separated widths such as 128,64, got {hidden!r}"
        ) from None
    # Every option is checked before the data set is drawn: a typo fails in a second,
    # not after minutes of sampling.
    n = check_count(samples, name="--samples", lo=1) * (1 + check_count(augment, name="--augment"))
    check_options(
        n, hidden=widths, epochs=epochs, p_weight=p_weight, seed=seed, time_limit=time_limit
    )
    check_npz_path(out, name="--out")
    if data_out is not None:
        check_npz_path(data_out, name="--data-out")
    show = not as_json
    data = make_dataset(
        r,
        samples,
        seed=seed,
        augment=augment,
        pose_noise=SEED_POSE_NOISE if noise else None,
        progress=show,
        out=data_out,
    )
    model = train(
        r, data, hidden=widths, epochs=epochs, p_weight=p_weight, seed=seed,
        time_limit=time_limit, progress=show,
    )  # fmt: skip
    path = model.save(out)
    i = model.info
    if as_json:
        print_json({"robot": r.name, "out": str(path), **i})
        return
    print(
        f"{r.name}: {i['samples']} samples ({i['data']['dropped_p']} dropped with P > {i['data']['p_max']}), "
        f"hidden {i['hidden']}, {i['epochs']} epochs ({i['stopped_by']}, best {i['best_epoch']}), "
        f"{i['seconds']:.1f} s"
    )
    print(f"validation: mse {i['val_mse']:.3g} rad², P penalty {i['val_penalty']:.3g}")
    print(f"wrote {path}  (use: robot.ik(T, q0, warm_start=dharm.learn.load({str(path)!r})))")
