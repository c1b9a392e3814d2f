"""Training the learned IK network on CPU (torch): MSE plus a parallel-index penalty.

loss = mean |q_pred − q|² [rad²] + p_weight · mean(max(0, P(q_pred) − p_threshold)²),
P computed by the differentiable FK of `dharm.learn.torch_kinematics`. Adam, a fixed
seed, the learning rate halved when the validation loss stalls, early stopping on a
validation split; the best epoch's weights are kept and exported to a `LearnedIK`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from dharm.checks import check_count
from dharm.errors import InputError
from dharm.kernels.defaults import P_WARNING
from dharm.learn.dataset import Dataset
from dharm.learn.model import LearnedIK, input_scaling

#: Hidden layer widths (see the README's "Learned IK warm start" for the measurements).
HIDDEN = (64, 32)
#: Most passes over the data by default (the default set trains in minutes on 2 cores).
EPOCHS = 40
#: Samples drawn by default (`dharm learn`, the benchmark).
DEFAULT_SAMPLES = 100_000
#: Weight of the P penalty. The seed article's 0.1 changes nothing measurable here: the
#: MSE is about 0.7 rad² while (P − 0.95)² is at most 0.0025, so the penalty is 10⁻⁵ of
#: the loss. 100 halves the share of proposals with P > 0.95 on humanoid7 (31% → 15%)
#: for 4% more solver iterations (README, "Learned IK warm start").
P_WEIGHT = 100.0
SEED_P_WEIGHT = 0.1
#: The seed article's threshold on P for the penalty (the warning line).
P_THRESHOLD = P_WARNING
#: Weight of an optional pose-error term, (|Δp| / reach)² + ½‖ΔR‖²_F of the proposal's
#: FK against the target; 0 by default (the loss of the seed article). On proposals
#: from a nearby configuration it bought nothing measurable (humanoid7: 5.2 → 5.5 cm).
POSE_WEIGHT = 0.0


def _check_hidden(hidden) -> tuple[int, ...]:
    try:
        widths = tuple(int(h) for h in hidden)
    except (TypeError, ValueError):
        widths = ()
    if (
        not widths
        or any(h < 1 for h in widths)
        or any(isinstance(h, bool) or float(h) != int(h) for h in hidden)
    ):
        raise InputError(f"hidden: expected one or more positive layer widths, got {hidden!r}")
    return widths


def _check_number(value, name: str, lo: float, *, integer: bool = False, inclusive: bool = True):
    ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
    ok = ok and math.isfinite(value) and (value >= lo if inclusive else value > lo)
    if ok and integer:
        ok = float(value) == int(value)
    if not ok:
        kind = "an integer" if integer else "a number"
        raise InputError(f"{name}: expected {kind} {'≥' if inclusive else '>'} {lo}, got {value!r}")
    return int(value) if integer else float(value)


@dataclass(frozen=True)
class _Settings:
    """`train`'s options once checked: the layers, the passes, the loss, when to stop.

    n_val: samples held out for validation; time_limit [s] or None; the rest as in `train`.
    """

    widths: tuple[int, ...]
    epochs: int
    batch_size: int
    lr: float
    p_weight: float
    pose_weight: float
    p_threshold: float
    n_val: int
    patience: int
    seed: int
    time_limit: float | None
    progress: bool


def check_options(n_samples: int, **options) -> None:
    """Raise InputError for the first of `train`'s keyword options it would refuse.

    `options` as `train` takes them (the rest at `train`'s defaults), for a data set of
    `n_samples` samples: `dharm learn` checks them before drawing the data set, so that
    a bad option fails in a second, not after minutes of sampling.
    """
    import inspect

    params = inspect.signature(train).parameters
    defaults = {k: p.default for k, p in params.items() if p.kind is p.KEYWORD_ONLY}
    for name in options.keys() - defaults.keys():
        raise InputError(f"{name}: not an option of train; expected some of {sorted(defaults)}")
    _settings(n_samples, {**defaults, **options})


def _settings(n_samples: int, o: dict) -> _Settings:
    # `train`'s options `o` (by name), checked, for a data set of n_samples samples.
    val_fraction = _check_number(o["val_fraction"], "val_fraction", 0, inclusive=False)
    n_val = int(round(n_samples * val_fraction))
    if not 0 < n_val < n_samples:
        raise InputError(
            f"val_fraction: {val_fraction:g} of {n_samples} samples holds out {n_val} for "
            "validation; expected at least one sample for validation and one for training "
            "(draw more samples)"
        )
    return _Settings(
        widths=_check_hidden(o["hidden"]),
        epochs=_check_number(o["epochs"], "epochs", 1, integer=True),
        batch_size=_check_number(o["batch_size"], "batch_size", 1, integer=True),
        lr=_check_number(o["lr"], "lr", 0, inclusive=False),
        p_weight=_check_number(o["p_weight"], "p_weight", 0),
        pose_weight=_check_number(o["pose_weight"], "pose_weight", 0),
        p_threshold=_check_number(o["p_threshold"], "p_threshold", 0),
        n_val=n_val,
        patience=_check_number(o["patience"], "patience", 1, integer=True),
        seed=check_count(o["seed"], name="seed"),
        time_limit=(
            None
            if o["time_limit"] is None
            else _check_number(o["time_limit"], "time_limit", 0, inclusive=False)
        ),
        progress=o["progress"],
    )


def train(
    robot,
    data: Dataset,
    *,
    hidden=HIDDEN,
    epochs: int = EPOCHS,
    batch_size: int = 512,
    lr: float = 2e-3,
    p_weight: float = P_WEIGHT,
    pose_weight: float = POSE_WEIGHT,
    p_threshold: float = P_THRESHOLD,
    val_fraction: float = 0.1,
    patience: int = 8,
    seed: int = 0,
    time_limit: float | None = None,
    progress: bool = False,
) -> LearnedIK:
    """Return a LearnedIK trained on `data` for `robot` (torch, CPU).

    `hidden`: widths of the ReLU layers; `epochs`: the most passes over the training
    split; `patience`: epochs without a better validation loss before stopping;
    `time_limit` [s]: stop after the epoch that passes it. `p_weight` = 0 trains
    without the parallel-index penalty; `pose_weight` > 0 adds the proposal's pose error
    (see `POSE_WEIGHT`). `seed`: an integer ≥ 0. Raises InputError on bad options or a
    data set made for another arm.
    """
    import torch

    if not isinstance(data, Dataset):
        raise InputError(f"data: expected a dharm.learn.Dataset, got {type(data).__name__}")
    if data.robot_name != robot.name or data.q.shape[1:] != (robot.n,):
        raise InputError(
            f"data: expected samples for {robot.name} ({robot.n} joints), got {data.robot_name} {data.q.shape}"
        )
    options = dict(
        hidden=hidden, epochs=epochs, batch_size=batch_size, lr=lr, p_weight=p_weight,
        pose_weight=pose_weight, p_threshold=p_threshold, val_fraction=val_fraction,
        patience=patience, seed=seed, time_limit=time_limit, progress=progress,
    )  # fmt: skip
    cfg = _settings(len(data), options)

    threads = torch.get_num_threads()
    # One thread: these tensors are small, and on a shared machine a second torch thread
    # waiting for a busy core made each step 25 times slower (measured).
    torch.set_num_threads(1)
    try:
        return _fit(torch, robot, data, cfg)
    finally:
        torch.set_num_threads(threads)


def _fit(torch, robot, data, cfg: _Settings) -> LearnedIK:
    from dharm.kernels.mlp import features_batch
    from dharm.learn.torch_kinematics import TorchChain
    from dharm.singularity.measures import watched_pairs

    t0 = time.perf_counter()
    torch.manual_seed(cfg.seed)
    norm = input_scaling(robot)
    X = features_batch(norm, np.ascontiguousarray(data.T), np.ascontiguousarray(data.q_current))
    order = np.random.default_rng(cfg.seed).permutation(len(data))
    val, fit = order[: cfg.n_val], order[cfg.n_val :]
    f32 = torch.float32
    X_t = torch.as_tensor(X, dtype=f32)
    q_t = torch.as_tensor(data.q, dtype=f32)
    mid = torch.as_tensor(norm[4 : 4 + robot.n], dtype=f32)
    half = torch.as_tensor(norm[4 + robot.n :], dtype=f32)
    chain = TorchChain(robot, watched_pairs(robot), dtype=f32)

    layers, width = [], X.shape[1]
    for h in cfg.widths:
        layers += [torch.nn.Linear(width, h, dtype=f32), torch.nn.ReLU()]
        width = h
    last = torch.nn.Linear(width, robot.n, dtype=f32)
    torch.nn.init.zeros_(last.weight)  # start at the middle of the limits
    torch.nn.init.zeros_(last.bias)
    net = torch.nn.Sequential(*layers, last)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    sched = torch.optim.lr_scheduler.ReduceLROnPlateau(
        opt, factor=0.5, patience=max(1, cfg.patience // 4)
    )

    T_t = torch.as_tensor(data.T[:, :3, :], dtype=f32)
    reach = float(robot.reach)

    def losses(idx):
        q_pred = mid + half * net(X_t[idx])
        mse = ((q_pred - q_t[idx]) ** 2).mean()
        loss = mse
        if cfg.pose_weight > 0:
            # Pose error of the proposal: (|Δp| / reach)² + ½‖ΔR‖²_F (≈ angle² when small).
            T_pred, Z = chain.fk(q_pred)
            d = T_pred[:, :3, :] - T_t[idx]
            pose = (d[:, :, 3] ** 2).sum(1) / reach**2 + 0.5 * (d[:, :, :3] ** 2).sum((1, 2))
            loss = loss + cfg.pose_weight * pose.mean()
        else:
            Z = chain.axes(q_pred)
        if cfg.p_weight == 0:
            return loss, mse, torch.zeros(())
        excess = torch.relu(chain.parallel_index(q_pred, Z) - cfg.p_threshold)
        pen = (excess**2).mean()
        return loss + cfg.p_weight * pen, mse, pen

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        f"[bold]train {robot.name}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[status]}"),
        console=Console(stderr=True),
        disable=not cfg.progress,
    )
    task = bar.add_task("train", total=cfg.epochs, status="")
    best = (math.inf, None, 0, 0.0, 0.0)
    stop, rng, ran = "epochs", np.random.default_rng(cfg.seed + 1), 0
    val_t = torch.as_tensor(val)
    with bar:
        for epoch in range(cfg.epochs):
            net.train()
            perm = torch.as_tensor(rng.permutation(fit))
            for s in range(0, len(perm), cfg.batch_size):
                loss, _, _ = losses(perm[s : s + cfg.batch_size])
                opt.zero_grad()
                loss.backward()
                opt.step()
            net.eval()
            with torch.no_grad():
                v, v_mse, v_pen = (float(x) for x in losses(val_t))
            sched.step(v)
            ran = epoch + 1
            if v < best[0]:
                state = {k: t.detach().clone() for k, t in net.state_dict().items()}
                best = (v, state, ran, v_mse, v_pen)
            bar.update(task, advance=1, status=f"val mse {v_mse:.2e} [rad²]  P pen {v_pen:.1e}")
            if ran - best[2] >= cfg.patience:
                stop = "early stopping"
                break
            if cfg.time_limit is not None and time.perf_counter() - t0 > cfg.time_limit:
                stop = "time limit"
                break
    net.load_state_dict(best[1])
    params = np.concatenate(
        [
            np.concatenate(
                [m.weight.detach().double().numpy().ravel(), m.bias.detach().double().numpy()]
            )
            for m in net
            if isinstance(m, torch.nn.Linear)
        ]
    )
    info = {
        "samples": len(data),
        "validation": int(cfg.n_val),
        "hidden": list(cfg.widths),
        "epochs": ran,
        "best_epoch": best[2],
        "stopped_by": stop,
        "val_loss": best[0],
        "val_mse": best[3],
        "val_penalty": best[4],
        "p_weight": cfg.p_weight,
        "pose_weight": cfg.pose_weight,
        "p_threshold": cfg.p_threshold,
        "lr": cfg.lr,
        "batch_size": cfg.batch_size,
        "seed": cfg.seed,
        "seconds": time.perf_counter() - t0,
        "torch_threads": 1,
        "data": data.info,
    }
    return LearnedIK(
        robot_name=robot.name,
        F=robot.F,
        joint_types=robot.joint_types,
        qlim=robot.qlim,
        params=params,
        dims=np.array([X.shape[1], *cfg.widths, robot.n]),
        norm=norm,
        info=info,
    )


def torch_forward(model: LearnedIK, T, q_current) -> np.ndarray:
    """Return the proposal computed by torch (float64) from the exported weights (N, n).

    The reference the compiled forward pass is tested against.
    """
    import torch

    from dharm.kernels.mlp import features_batch

    X = torch.as_tensor(features_batch(model.norm, T, q_current))
    k, a = 0, X
    dims = model.dims
    for i in range(len(dims) - 1):
        W = torch.as_tensor(model.params[k : k + dims[i] * dims[i + 1]]).reshape(
            dims[i + 1], dims[i]
        )
        k += dims[i] * dims[i + 1]
        b = torch.as_tensor(model.params[k : k + dims[i + 1]])
        k += dims[i + 1]
        a = torch.nn.functional.linear(a, W, b)
        if i < len(dims) - 2:
            a = torch.relu(a)
    mid = torch.as_tensor(model.norm[4 : 4 + model.n])
    half = torch.as_tensor(model.norm[4 + model.n :])
    return (mid + half * a).numpy()
