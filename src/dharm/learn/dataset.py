"""Training data for learned IK: (target pose, current configuration) -> configuration.

`make_dataset` samples the arm (Monte Carlo inside the limits); `from_log` reads a
user's recorded joint trajectory. Both drop samples past a parallel-index threshold,
can add pose noise and joint-jitter copies, and save to .npz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dharm.checks import check_count, check_pair
from dharm.errors import InputError
from dharm.kernels.defaults import P_CRITICAL
from dharm.learn.log import read_log
from dharm.learn.model import atomic_savez, check_npz_path
from dharm.parallel import run_chunks

#: The seed article's pose noise: ±5 mm per axis, up to 2° about a random axis [m, rad].
SEED_POSE_NOISE = (0.005, math.radians(2.0))
#: The seed article's joint jitter for augmented copies [rad, m].
SEED_JITTER = 0.02
#: Samples whose configuration has P above this are dropped (the seed's critical line).
P_MAX = P_CRITICAL
FORMAT = "dharm-learned-ik-data/1"


@dataclass(frozen=True, eq=False)
class Dataset:
    """Samples for learned IK, N rows.

    T (N, 4, 4): the target poses the network sees (with noise, if any).
    q_current (N, n) [rad, m]: where the arm is when asked.
    q (N, n) [rad, m]: the answer to learn, a configuration inside the limits whose FK is
        the noiseless target.
    robot_name: the arm. info: how the set was made.
    """

    T: np.ndarray
    q_current: np.ndarray
    q: np.ndarray
    robot_name: str
    info: dict

    def __post_init__(self):
        T, qc, q = (np.asarray(a, dtype=np.float64) for a in (self.T, self.q_current, self.q))
        if q.ndim != 2 or T.shape != (len(q), 4, 4) or qc.shape != q.shape:
            raise InputError(
                f"data set: expected T (N, 4, 4), q_current (N, n) and q (N, n), got {T.shape}, {qc.shape}, {q.shape}"
            )
        if not (np.isfinite(T).all() and np.isfinite(qc).all() and np.isfinite(q).all()):
            raise InputError("data set: expected finite numbers, got NaN or inf")
        for name, a in (("T", T), ("q_current", qc), ("q", q)):
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return len(self.q)

    def save(self, path) -> Path:
        """Write the data set to a .npz file (atomically); return its path."""
        import json

        p = Path(path)
        arrays = {
            "format": np.array(FORMAT),
            "T": self.T,
            "q_current": self.q_current,
            "q": self.q,
            "robot_name": np.array(self.robot_name),
            "info": np.array(json.dumps(self.info)),
        }
        atomic_savez(p, arrays)
        return p


def load_dataset(path) -> Dataset:
    """Return the Dataset saved at `path` by `Dataset.save`."""
    import json

    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        if str(data["format"]) != FORMAT:
            raise KeyError("format")
        return Dataset(
            data["T"],
            data["q_current"],
            data["q"],
            str(data["robot_name"]),
            json.loads(str(data["info"])),
        )
    except (OSError, ValueError, KeyError) as exc:
        raise InputError(f"{p}: expected a learned IK data set ({FORMAT}), got {exc!r}") from None


def _check_noise(pose_noise):
    if pose_noise is None:
        return None
    what = "None or (position [m], rotation [rad])"
    pos, rot = check_pair(pose_noise, name="pose_noise", expected=what)
    if pos < 0 or rot < 0:
        raise InputError(f"pose_noise: expected two numbers ≥ 0, got {pose_noise!r}")
    return pos, rot


def _check_fraction(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= 1:
        raise InputError(f"{name}: expected a number in (0, 1], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class _Sampling:
    # The options `make_dataset` and `from_log` share (what `_finish` does to samples and
    # the seed of its draws), checked here once for both, the first bad one named:
    # augment, pose_noise, p_max, jitter [rad, m], seed.
    seed: int
    pose_noise: tuple[float, float] | None
    augment: int
    jitter: float
    p_max: float

    def __post_init__(self):
        jitter = self.jitter
        checked = {
            "augment": check_count(self.augment, name="augment", lo=0),
            "pose_noise": _check_noise(self.pose_noise),
            "p_max": _check_fraction(self.p_max, "p_max"),
        }
        if (
            isinstance(jitter, bool)
            or not isinstance(jitter, (int, float))
            or not 0 <= jitter < math.inf
        ):
            raise InputError(f"jitter: expected a finite number ≥ 0 [rad, m], got {jitter!r}")
        # numpy refuses a negative seed in its own words
        checked["seed"] = check_count(self.seed, name="seed")
        for name, value in checked.items():
            object.__setattr__(self, name, value)


def _noisy(T, pose_noise, rng):
    # Position offsets uniform per axis; a rotation about a random axis by up to rot.
    from scipy.spatial.transform import Rotation

    pos, rot = pose_noise
    out = T.copy()
    out[:, :3, 3] += rng.uniform(-pos, pos, size=(len(T), 3))
    axis = rng.normal(size=(len(T), 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    R = Rotation.from_rotvec(axis * rng.uniform(0.0, rot, size=(len(T), 1))).as_matrix()
    out[:, :3, :3] = R @ T[:, :3, :3]
    return out


def _finish(robot, T, qc, q, o: _Sampling, rng):
    # Jittered copies (FK of the jittered q), the P filter, then noise on the inputs only.
    augment, jitter = o.augment, o.jitter
    if augment:
        qa = np.repeat(q, augment, axis=0)
        qa += rng.uniform(-jitter, jitter, size=qa.shape)
        qa = np.clip(qa, robot.qlim[:, 0], robot.qlim[:, 1])
        q = np.concatenate([q, qa])
        qc = np.concatenate([qc, np.repeat(qc, augment, axis=0)])
        T = np.concatenate([T, robot.fk(qa)])
    keep = robot.parallel_index(q) <= o.p_max
    T, qc, q = T[keep], qc[keep], q[keep]
    if o.pose_noise is not None:
        T = _noisy(T, o.pose_noise, rng)
    return T, qc, q, int((~keep).sum())


def _chunk_samples(robot, m: int, seeds, q_home, o: _Sampling):
    # m samples: targets, current configurations, answers from one descent from q_home.
    T = robot.fk(robot.random_q(m, seed=seeds[0]))
    qc = robot.random_q(m, seed=seeds[1])
    res = robot.ik(T, q_home, restarts=0, method="numerical")
    ok = np.asarray(res.success)
    q = res.q[ok]
    # The pose of the answer itself (within 1e-6 of the drawn one).
    part = _finish(robot, robot.fk(q), qc[ok], q, o, np.random.default_rng(seeds[2]))
    return (*part, int((~ok).sum()))


def _progress(enabled: bool, what: str, total: int):
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    progress = Progress(
        f"[bold]{what}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),  # results go to stdout, progress beside them
        disable=not enabled,
    )
    return progress, progress.add_task(what, total=total)


def home(robot, *, seed: int = 0) -> np.ndarray:
    """Return the label seed: of 1,000 uniform draws, the one with the largest σ_min and P ≤ 0.5.

    Away from every singular family, so that the solutions found from it (the answers
    the network learns) tend to stay away too. Deterministic for a robot and a seed.
    """
    from dharm.singularity.measures import measures

    Q = robot.random_q(1000, seed=seed)
    m = measures(robot, Q)
    score = np.where(m.parallel_index <= 0.5, m.sigma_min, -np.inf)
    if not np.isfinite(score).any():
        score = -m.parallel_index
    return Q[int(np.argmax(score))]


def make_dataset(
    robot,
    n: int,
    *,
    seed: int = 0,
    pose_noise: tuple[float, float] | None = None,
    augment: int = 0,
    jitter: float = SEED_JITTER,
    p_max: float = P_MAX,
    chunk: int = 50_000,
    progress: bool = False,
    out=None,
    client=None,
) -> Dataset:
    """Return a Monte-Carlo data set of about `n` samples for `robot`'s learned IK.

    Each sample: q* drawn uniformly inside the limits, its pose T = fk(q*) (batch FK), a
    current configuration drawn uniformly and independently, and as the answer the
    solution the verified solver reaches in one descent from `home(robot)` (a seed far
    from singularities; samples where that descent fails are dropped): a single-valued
    answer per pose, which a 7-axis arm's many solutions would otherwise blur.
    `augment` jittered copies per sample (answer ± `jitter` [rad, m], FK again); samples
    whose answer has P > `p_max` are dropped; `pose_noise` (position [m], rotation
    [rad], e.g. `SEED_POSE_NOISE`) perturbs the input poses only. Work runs in chunks of
    `chunk` samples, with a rich progress bar when `progress`. `out`: a path to save
    the set to (.npz). `info` counts what was kept and dropped. `client`: a
    ``dask.distributed.Client`` (see `dharm.distributed`): the chunks run on its workers
    and the set is identical to a local run with the same seed.
    """
    n = check_count(n, name="n", lo=1)
    chunk = check_count(chunk, name="chunk", lo=1)
    o = _Sampling(seed, pose_noise, augment, jitter, p_max)
    if out is not None:
        check_npz_path(out, name="out")  # before the sampling, not after it
    rng = np.random.default_rng(o.seed)
    q_home = home(robot, seed=o.seed)
    # Each chunk draws from its own seeds, so a chunk gives the same samples wherever it runs.
    spans = [(start, min(chunk, n - start)) for start in range(0, n, chunk)]
    seeds = rng.integers(2**63, size=(len(spans), 3))
    args = [
        (robot, m, tuple(int(x) for x in seeds[k]), q_home, o) for k, (_, m) in enumerate(spans)
    ]
    if client is not None:
        parts = run_chunks(
            client,
            _chunk_samples,
            args,
            label=f"data set {robot.name}",
            describe=lambda k: f"samples {spans[k][0]}–{spans[k][0] + spans[k][1] - 1}",
            progress=progress,
        )
    else:
        parts = []
        bar, task = _progress(progress, f"data set {robot.name}", n)
        with bar:
            for a in args:
                parts.append(_chunk_samples(*a))
                bar.advance(task, a[1])
    dropped = sum(p[3] for p in parts)
    failed = sum(p[4] for p in parts)
    T, qc, q = (np.concatenate([p[i] for p in parts]) for i in range(3))
    info = {
        "source": "monte-carlo",
        "samples": n,
        "kept": len(q),
        "dropped_p": dropped,
        "dropped_unsolved": failed,
        "home": q_home.tolist(),
        "augment": o.augment,
        "jitter": o.jitter,
        "pose_noise": None if o.pose_noise is None else list(o.pose_noise),
        "p_max": o.p_max,
        "seed": o.seed,
    }
    data = Dataset(T, qc, q, robot.name, info)
    if out is not None:
        data.save(out)
    return data


def from_log(
    path,
    robot,
    *,
    lag: int = 10,
    window: int = 11,
    polyorder: int = 3,
    seed: int = 0,
    pose_noise: tuple[float, float] | None = None,
    augment: int = 0,
    jitter: float = SEED_JITTER,
    p_max: float = P_MAX,
    degrees: bool = False,
    out=None,
) -> Dataset:
    """Return a data set from a recorded joint trajectory (CSV), for fine-tuning.

    The CSV's header names the joint columns, ``q_<joint>`` (dharm's trajectory CSV) or
    ``<joint>``, or it holds exactly n bare columns; values in rad and m, or revolute
    columns in degrees with `degrees=True` (`dharm.learn.log`).

    The columns are smoothed by a Savitzky–Golay filter (scipy, `window` samples,
    polynomial order `polyorder`); sample k's answer is the smoothed q_k, its target
    fk(q_k), its current configuration the smoothed q_{k − lag} (where the arm was
    `lag` samples earlier). Samples outside the limits or past `p_max` are dropped;
    `pose_noise`, `augment` and `jitter` as in `make_dataset`.

    Raises:
        InputError: a bad file or option; a log that looks like degrees without
            `degrees=True`; no sample kept (saying how many rows fell outside the
            limits and past `p_max`).
    """
    from scipy.signal import savgol_filter

    lag = check_count(lag, name="lag", lo=1)
    window = check_count(window, name="window", lo=3)
    polyorder = check_count(polyorder, name="polyorder", lo=0)
    if window % 2 == 0 or polyorder >= window:
        raise InputError(
            f"window, polyorder: expected an odd window above the order, got {window}, {polyorder}"
        )
    o = _Sampling(seed, pose_noise, augment, jitter, p_max)
    if out is not None:
        check_npz_path(out, name="out")  # before the sampling, not after it
    raw = read_log(path, robot, degrees=degrees)
    if len(raw) < max(window, lag + 1):
        raise InputError(
            f"{path}: expected at least {max(window, lag + 1)} rows (window {window}, lag {lag}), got {len(raw)}"
        )
    q_all = savgol_filter(raw, window, polyorder, axis=0)
    q, qc = q_all[lag:], q_all[:-lag]
    inside = robot.within_limits(q) & robot.within_limits(qc)
    q, qc = q[inside], qc[inside]
    T, qc, q, dropped = _finish(robot, robot.fk(q), qc, q, o, np.random.default_rng(o.seed))
    if not len(q):
        raise InputError(
            f"{path}: no sample kept of {len(raw) - lag}: {int((~inside).sum())} outside the "
            f"joint limits of {robot.name}, {dropped} past p_max = {o.p_max}"
        )
    info = {
        "source": str(path),
        "rows": len(raw),
        "kept": len(q),
        "outside_limits": int((~inside).sum()),
        "dropped_p": dropped,
        "degrees": bool(degrees),
        "lag": lag,
        "window": window,
        "polyorder": polyorder,
        "augment": o.augment,
        "pose_noise": None if o.pose_noise is None else list(o.pose_noise),
        "p_max": o.p_max,
    }
    data = Dataset(T, qc, q, robot.name, info)
    if out is not None:
        data.save(out)
    return data
