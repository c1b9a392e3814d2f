"""Where an arm's singularities are: search the joint space, find each one's cause, name it.

Many seeds inside the limits are driven to σ_min = 0 by Newton steps on the smallest
singular value (its gradient is uᵀ (∂J/∂q_k) v, with ∂J/∂q_k by central differences of
the batch Jacobian). For each singular configuration found, its cause is the smallest
set of joints whose values alone make the arm singular: with those joints held and all
the others drawn at random inside the limits, σ_min stays ≤ 1e-6 (sets of up to six
joints, never all, are tried, fewest first). The kinds in `dharm.singularity.kinds` then name the
cause (wrist, elbow, shoulder, workspace boundary, or a combination), and
configurations with the same kind and cause joints form one family. On a redundant arm
the alignments that spend the redundancy without a rank loss are families too
(``redundancy spent``), found by `dharm.singularity.watched`.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from dharm.errors import InputError
from dharm.parallel import chunk_size, map_batches
from dharm.singularity.angles import degrees_text
from dharm.singularity.kinds import Scene, classify
from dharm.singularity.kinds.geometry import wrist_centre
from dharm.singularity.measures import measures

#: σ_min below this counts as singular [mixed m/rad, rad/rad].
SINGULAR = 1e-7
#: σ_min at most this wherever the cause holds (the other joints at random).
VERIFIED = 1e-6
#: |cos| above this: two joint axes line up.
ALIGNED = 1 - 1e-6
#: Random draws of the other joints that check a cause.
DRAWS = 6
#: Causes of up to this many joints are looked for (and never all of them).
MAX_CAUSE = 6
_FD = 1e-6


@dataclass(frozen=True)
class SingularFamily:
    """One kind of singularity of an arm, with the joint condition that causes it.

    name: kind and condition in words (``"wrist: J5 = 0° (J4 ∥ J6)"``, ``"elbow: J3 =
    -76.95° (stretched)"``, ``"shoulder: wrist centre on the J1 axis"``). kind: the kind
    alone ("wrist", "elbow", "shoulder", "workspace boundary", "redundancy spent", or
    several joined by " + "). q: an example configuration [rad, m]; sigma_min there.
    aligned: joint-name pairs whose axes are parallel there (not always parallel).
    joints: the joints of the cause, with their values at q in `values` [rad, m]
    (empty when no joint-value cause was found: the name then rests on the example's
    geometry). verified: how the family was checked, in words. count: how many seeds
    ended in this family (0 for a "redundancy spent" family, found from the watched
    pairs rather than by the search).
    """

    name: str
    q: np.ndarray
    sigma_min: float
    aligned: tuple[tuple[str, str], ...]
    joints: tuple[str, ...]
    values: tuple[float, ...]
    count: int
    kind: str = ""
    verified: str = ""


def _smallest(J):
    # Smallest of the min(6, n) singular values, and its left/right singular vectors.
    U, s, Vt = np.linalg.svd(J)
    k = s.shape[-1] - 1
    return s[:, k], U[:, :, k], Vt[:, k, :]


def _gradient(robot, Q, u, v):
    n = robot.n
    steps = np.eye(n) * _FD
    Jp = robot.jacobian(Q[:, None, :] + steps)
    Jm = robot.jacobian(Q[:, None, :] - steps)
    dJ = (Jp - Jm) / (2 * _FD)  # (S, n, 6, n)
    return np.einsum("sr,skrc,sc->sk", u, dJ, v)


def _parallel_by_construction(robot) -> np.ndarray:
    Z = robot.joint_frames(robot.random_q(4, seed=12345))[..., :3, 2]  # (4, n, 3)
    cos = np.abs(np.einsum("kia,kja->kij", Z, Z))
    return (cos > ALIGNED).all(axis=0)


def catalog(
    robot, *, seeds: int = 256, iterations: int = 80, seed: int = 0, client=None
) -> list[SingularFamily]:
    """Return the arm's singular families found from `seeds` random starts, most frequent first.

    Every family is singular at its example (σ_min ≤ 1e-7) and, when it names a joint
    condition, wherever that condition holds (checked at random values of the other
    joints); "redundancy spent" families keep σ_min > 0 and are checked instead by the
    aligned joints' coinciding Jacobian columns. `client`: a ``dask.distributed.Client``
    (see `dharm.distributed`): the search from the seeds runs in chunks on its workers,
    with the same families as a local run. Raises InputError for bad options.
    """
    if not isinstance(seeds, (int, np.integer)) or seeds < 1:
        raise InputError(f"seeds: expected a positive integer, got {seeds!r}")
    if not isinstance(iterations, (int, np.integer)) or iterations < 1:
        raise InputError(f"iterations: expected a positive integer, got {iterations!r}")
    Qs, sig = _search(robot, seeds, iterations, seed, client)
    causes = _causes(robot, Qs, seed)
    structural = _parallel_by_construction(robot)
    frames = robot.joint_frames(Qs) if len(Qs) else np.zeros((0, robot.n, 4, 4))
    names = robot.joint_names
    groups: dict = {}
    for k in range(len(Qs)):
        Z, O = frames[k, :, :3, 2], frames[k, :, :3, 3]
        cos = np.abs(Z @ Z.T)
        aligned = tuple(
            (i, j)
            for i in range(robot.n)
            for j in range(i + 1, robot.n)
            if cos[i, j] > ALIGNED and not structural[i, j]
        )
        scene = Scene(robot, Qs[k], causes[k], aligned, Z, O, wrist_centre(O, Z), robot.reach)
        kind, name = classify(scene)
        key = (kind, causes[k], _shape(name))
        g = groups.get(key)
        if g is None:
            groups[key] = [k, 1, name, aligned]
        else:
            g[1] += 1
            if sig[k] < sig[g[0]]:
                g[0], g[2], g[3] = k, name, aligned
    out = []
    for (kind, cause, _), (k, count, name, aligned) in groups.items():
        how = (
            f"σ_min ≤ {VERIFIED:g} at {DRAWS} draws of the other joints with "
            + ", ".join(names[i] for i in cause)
            + " held"
            if cause
            else "σ_min at the example"
        )
        out.append(
            SingularFamily(
                name=name,
                q=Qs[k].copy(),
                sigma_min=float(sig[k]),
                aligned=tuple((names[i], names[j]) for i, j in aligned),
                joints=tuple(names[i] for i in cause),
                values=tuple(float(Qs[k, i]) for i in cause),
                count=count,
                kind=kind,
                verified=how,
            )
        )
    out += _spent(robot)
    out.sort(key=lambda f: -f.count)
    return out


def _search(robot, seeds, iterations, seed, client=None):
    # Seeds driven to σ_min = 0 here or, in chunks, on a Dask client; the singular ones.
    Q = robot.random_q(seeds, seed=seed)
    if client is None:
        Q = _descend(robot, Q, iterations)
    else:
        # A seed costs ~80 Jacobian passes: small chunks, on the kernels' 32-row blocks.
        rows = chunk_size(len(Q), client, align=32, smallest=32)
        Q = map_batches(
            functools.partial(_descend, robot), Q, client=client, chunk=rows, iterations=iterations
        )
    sig = _smallest(robot.jacobian(Q))[0]
    found = sig < SINGULAR
    return Q[found], sig[found]


def _descend(robot, Q, iterations):
    # Newton on σ_min(q) = 0 over a batch of seeds at once, each step at most 0.3 rad so
    # seeds do not leap across the space. Every row moves on its own: any split of the
    # batch gives the same rows.
    Q = np.array(Q)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    for _ in range(iterations):
        sig, u, v = _smallest(robot.jacobian(Q))
        active = sig > SINGULAR * 1e-3
        if not active.any():
            break
        g = _gradient(robot, Q[active], u[active], v[active])
        norm2 = (g * g).sum(axis=1)
        step = -(sig[active] / np.maximum(norm2, 1e-30))[:, None] * g
        big = np.abs(step).max(axis=1, keepdims=True)
        step *= np.minimum(1.0, 0.3 / np.maximum(big, 1e-30))
        Q[active] = np.clip(Q[active] + step, lo, hi)
    return Q


def _causes(robot, Qs, seed) -> list[tuple[int, ...]]:
    # The fewest joints whose values keep σ_min ≤ VERIFIED at DRAWS random draws of the
    # others; () when no set of up to MAX_CAUSE joints does. One batch per set size.
    n = robot.n
    out: list = [None] * len(Qs)
    todo = np.arange(len(Qs))
    draws = robot.random_q(DRAWS, seed=seed + 1)
    for size in range(1, min(MAX_CAUSE, n - 1) + 1):
        if todo.size == 0:
            break
        subsets = list(itertools.combinations(range(n), size))
        mask = np.zeros((len(subsets), n), bool)
        for s, sub in enumerate(subsets):
            mask[s, list(sub)] = True
        # (configs, subsets, draws, n): the held joints from the config, the rest drawn.
        Q = np.where(mask[None, :, None, :], Qs[todo][:, None, None, :], draws[None, None])
        ok = (measures(robot, Q).sigma_min <= VERIFIED).all(axis=2)
        for t, k in enumerate(todo):
            hit = np.flatnonzero(ok[t])
            if hit.size:
                out[k] = subsets[int(hit[0])]
        todo = np.array([k for k in todo if out[k] is None], dtype=int)
    return [c if c is not None else () for c in out]


def _shape(name: str) -> str:
    # A family's name without its numbers: repeated finds of one condition (J5 = 0° and
    # J5 = 180° alike) stay one family; a stretched and a folded elbow are two.
    return "".join(ch for ch in name if not (ch.isdigit() or ch in ".-−"))


def _spent(robot) -> list[SingularFamily]:
    # Redundant arms: each exact alignment that spends the redundancy, at its example.
    from dharm.singularity.watched import REDUNDANCY, find_watched

    if robot.n <= 6:
        return []
    out = []
    for p in find_watched(robot):
        if p.effect != REDUNDANCY or p.offset > 0:
            continue
        i, j = (robot.joint_index(x) for x in p.joints)
        part = "shoulder" if j <= 2 else "wrist" if i >= robot.n - 3 else "elbow"
        J = robot.jacobian(p.q)
        gap = min(np.abs(J[:, i] - J[:, j]).max(), np.abs(J[:, i] + J[:, j]).max())
        values = ", ".join(
            f"{m} = {degrees_text(p.q[k], *robot.qlim[k])}"
            for m, k in ((m, robot.joint_index(m)) for m in p.set_by)
        )
        out.append(
            SingularFamily(
                name=f"redundancy spent ({part}): {values} ({p.joints[0]} ∥ {p.joints[1]})",
                q=p.q.copy(),
                sigma_min=float(measures(robot, p.q).sigma_min),
                aligned=(p.joints,),
                joints=p.set_by,
                values=tuple(float(p.q[robot.joint_index(m)]) for m in p.set_by),
                count=0,
                kind="redundancy spent",
                verified=(
                    f"the {p.joints[0]} and {p.joints[1]} columns coincide (to {gap:.1e}); "
                    "the self-motion does not move " + ", ".join(p.set_by)
                ),
            )
        )
    return out
