"""Which joint-axis pairs the parallel index watches, found from the arm's geometry.

A pair of joint axes is worth watching when it is not parallel by construction, the
joints between the two can line it up inside their limits, and the alignment costs the
arm something: on an arm of up to 6 axes the Jacobian loses rank there; on a redundant
arm either it loses rank, or the redundancy is spent (the self-motion no longer moves
the joints that set the alignment, so the arm cannot leave it by self-motion).

Found in three steps, cheapest first, all on a few batch evaluations of the chain:

1. Structure: the joint axes at a few random configurations. Pairs parallel at all of
   them are parallel by construction; pairs at a fixed angle can never line up; pairs
   with more than `MAX_BETWEEN` rotating joints between them are not tried. Axes
   parallel by construction form classes, and one pair per two classes is enough (P is
   the same for every pair of the two classes): the one with the fewest joints between.
2. Alignment: for each remaining pair, a damped Gauss-Newton descent on the joints
   between, from several random starts at once, drives |z_a × z_b| to 0 inside the
   limits (d z_b / d q_m = z_m × z_b for a revolute joint m between them).
3. Confirmation: the Jacobian at the aligned configurations (the other joints random):
   σ_min / σ_max ≤ 1e-7 (rank lost) or, with redundancy, the null space's rows of the
   aligning joints ≤ 1e-6 (redundancy spent), at most of them. Two axes that line up
   parallel but a little apart (at most `NEAR` of the arm's reach, as the 12 mm
   offsets of a Kinova Gen3) count too: their columns nearly coincide, so the arm
   nearly loses rank or its redundancy is nearly spent (σ_min is then small, not 0).

The result is cached per robot (robots are immutable) and per geometry.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from dharm.robot.watch import alignment
from dharm.singularity.angles import in_limits

__all__ = ["WatchedAxes", "WatchedPair", "alignment", "find_watched", "watched_axes"]

#: Starts of the alignment descent per pair (each with the other joints at random).
STARTS = 8
#: |sin| between two axes below this counts as lined up (URDF rpy values such as
#: 1.5708 keep some chains from lining up better than about 1e-11).
ALIGNED = 1e-9
#: σ_min / σ_max below this: the Jacobian has lost rank.
RANK_LOST = 1e-7
#: Null-space rows of the aligning joints below this: the redundancy is spent.
SPENT = 1e-6
#: Parallel axes this close (a share of the reach) nearly coincide: watched.
NEAR = 0.03
#: Pairs lined up by more rotating joints than this are not tried: on the arms tried
#: (6 and 7 axes, DH and URDF) no such pair costs anything where the nearer pairs do
#: not, and the bound keeps a long chain (a whole humanoid) from costing seconds.
MAX_BETWEEN = 3
_ITERATIONS = 60

RANK, REDUNDANCY = "rank", "redundancy"


@dataclass(frozen=True)
class WatchedPair:
    """A joint-axis pair whose alignment matters, as found from the geometry.

    joints: the two joint names. effect: "rank" (the arm loses rank when they line up)
    or "redundancy" (a redundant arm keeps its rank but its self-motion no longer moves
    the joints that set the alignment). set_by: the joints between the two that line
    them up; values: the distinct values of `set_by` found to line them up [rad]
    (one tuple per value found, at most four; each the full-turn copy inside the
    joint's limits, in (-π, π] where the limits allow). q: an aligned example (n,) [rad, m].
    share: the share of aligned samples where the effect held [-]. offset: the
    distance between the two axes when lined up [m] when the effect is only nearly
    there (at most `NEAR` of the reach); 0 when it is exact.
    """

    joints: tuple[str, str]
    effect: str
    set_by: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    q: np.ndarray
    share: float
    offset: float = 0.0

    @property
    def condition(self) -> str:
        """The aligning joint values in words, such as "J5 = 0°" or "J5 = 0° or 180°"."""
        if len(self.set_by) == 1:
            shown = " or ".join(f"{math.degrees(v[0]):.4g}°" for v in self.values)
            return f"{self.set_by[0]} = {shown}"
        v = self.values[0]
        shown = ", ".join(
            f"{j} = {math.degrees(x):.4g}°" for j, x in zip(self.set_by, v, strict=True)
        )
        return f"{', '.join(self.set_by)} set together (e.g. {shown})"

    def __str__(self) -> str:
        what = "the arm loses rank" if self.effect == RANK else "the redundancy is spent"
        if self.offset > 0:
            apart = f" ({self.offset * 1e3:.3g} mm apart)"
            what = what.replace("the arm ", "the arm nearly ").replace(
                "is spent", "is nearly spent"
            )
        else:
            apart = ""
        return f"{self.joints[0]} ∥ {self.joints[1]} at {self.condition}{apart}: {what}"


@dataclass(frozen=True)
class WatchedAxes:
    """What the parallel index watches on a robot, and how that was decided.

    groups: the joint-name groups P compares (``robot.watched``). origin: "declared"
    (the robot file's `singularity.pairs` or the `watched=` the model was built with)
    or "geometry" (found from the joint axes). found: the pairs the geometry finds
    (also for a declared model, for comparison). aligning: pairs that can line up but
    whose alignment costs nothing (not watched). note: a sentence for users; it says
    when no pair can line up, so that the state rests on σ_min alone.
    """

    groups: tuple[tuple[str, ...], ...]
    origin: str
    found: tuple[WatchedPair, ...]
    aligning: tuple[tuple[str, str], ...]
    note: str

    def __str__(self) -> str:
        lines = [self.note]
        lines += [f"  {p}" for p in self.found]
        return "\n".join(lines)


@dataclass(frozen=True)
class _Finding:
    pairs: tuple[WatchedPair, ...]
    aligning: tuple[tuple[str, str], ...]
    candidates: int


_by_robot: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_by_geometry: dict = {}


def find_watched(robot) -> tuple[WatchedPair, ...]:
    """Return the joint-axis pairs whose alignment loses rank or spends the redundancy.

    Found from the joint axes and confirmed on the Jacobian (see the module notes),
    whatever the model declares. Cached per robot and per geometry.
    """
    return _find(robot).pairs


def watched_axes(robot) -> WatchedAxes:
    """Return what `robot.watched` holds, where it came from, and what the geometry finds."""
    finding = _find(robot)
    declared = robot.watched_declared is not None
    groups = robot.watched
    if declared:
        shown = ", ".join("–".join(g) for g in groups)
        note = f"declared: watches {shown}" if groups else "declared: watches nothing"
        if not groups:
            note += "; the state rests on σ_min alone"
    elif groups:
        note = "found from the geometry: " + ", ".join("–".join(g) for g in groups)
    elif finding.candidates == 0:
        note = (
            "found from the geometry: no two joint axes can line up (each pair is parallel "
            "by construction or at a fixed angle); the state rests on σ_min alone"
        )
    else:
        note = (
            "found from the geometry: no alignment of two joint axes loses rank or spends "
            "the redundancy; the state rests on σ_min alone"
        )
    return WatchedAxes(
        groups=groups,
        origin="declared" if declared else "geometry",
        found=finding.pairs,
        aligning=finding.aligning,
        note=note,
    )


def _find(robot) -> _Finding:
    cached = _by_robot.get(robot)
    if cached is not None:
        return cached
    key = (robot.F.tobytes(), robot.joint_codes.tobytes(), robot.qlim.tobytes(), robot.joint_names)
    cached = _by_geometry.get(key)
    if cached is None:
        import numba

        # The batches here are a few hundred rows: starting threads for each of the
        # descent's steps costs far more than it saves (as figures.PARALLEL_FROM), and
        # the setting is the calling thread's own.
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            cached = _analyse(robot)
        finally:
            numba.set_num_threads(threads)
        if len(_by_geometry) > 64:
            _by_geometry.clear()
        _by_geometry[key] = cached
    _by_robot[robot] = cached
    return cached


def _analyse(robot) -> _Finding:
    n = robot.n
    revolute = np.array([t == "revolute" for t in robot.joint_types])
    Z = robot.joint_frames(robot.random_q(6, seed=7))[..., :3, 2]
    cos = np.abs(np.einsum("kia,kja->kij", Z, Z))
    parallel = (cos > 1 - 1e-9).all(axis=0)
    fixed = np.ptp(cos, axis=0) < 1e-9
    candidates = _candidates(n, parallel, fixed, revolute)
    if not candidates:
        return _Finding((), (), 0)
    Q, a, b, between = _align(robot, candidates, revolute)
    frames = robot.joint_frames(Q)
    Zq, Oq = frames[..., :3, 2], frames[..., :3, 3]
    rows = np.arange(len(Q))
    lined = np.linalg.norm(np.cross(Zq[rows, a], Zq[rows, b]), axis=1) < ALIGNED
    apart = np.linalg.norm(np.cross(Oq[rows, b] - Oq[rows, a], Zq[rows, a]), axis=1)
    effect, exact = _effect(robot, Q, between, apart <= NEAR * robot.reach)
    pairs, aligning = [], []
    names = robot.joint_names
    cos = np.abs(np.einsum("mia,mja->mij", Zq, Zq))
    for c in sorted(range(len(candidates)), key=lambda c: candidates[c][2].sum()):
        i, j, mask = candidates[c]
        sel = np.flatnonzero(lined[c * STARTS : (c + 1) * STARTS]) + c * STARTS
        # A sample where a pair already watched (set by fewer joints) is lined up too
        # says nothing about this pair: its cost is that pair's.
        for p in pairs:
            u, v = (names.index(x) for x in p.joints)
            sel = sel[cos[sel, u, v] < 1 - 1e-9]
        if sel.size == 0:
            continue
        kinds = effect[sel]
        hit = kinds != ""
        if hit.mean() < 0.5 or sel.size < 2:
            aligning.append((names[i], names[j]))
            continue
        set_by = np.flatnonzero(mask)
        kind = RANK if (kinds[hit] == RANK).mean() >= 0.5 else REDUNDANCY
        pairs.append(
            WatchedPair(
                joints=(names[i], names[j]),
                effect=kind,
                set_by=tuple(names[m] for m in set_by),
                values=_distinct(Q[sel][:, set_by], robot.qlim[set_by]),
                q=Q[sel[np.argmax(hit)]].copy(),
                share=float(hit.mean()),
                offset=_offset(exact[sel[hit]], apart[sel[hit]], robot.reach),
            )
        )
    return _Finding(tuple(pairs), tuple(aligning), len(candidates))


def _offset(exact, apart, reach) -> float:
    # 0 when the effect is exact, or the axes collinear to rounding (a URDF's rpy values
    # can keep the null space from vanishing to 1e-6); else their distance [m].
    d = float(np.median(apart))
    return 0.0 if exact.mean() >= 0.5 or d <= 1e-6 * reach else d


def _candidates(n, parallel, fixed, revolute):
    # One pair per two classes of axes parallel by construction: the one with the fewest
    # rotating joints between (P is the same for every pair of the two classes).
    cls = np.arange(n)
    for i in range(n):
        for j in range(i):
            if parallel[i, j]:
                cls[i] = cls[j]
                break
    best: dict = {}
    for i in range(n):
        for j in range(i + 1, n):
            if parallel[i, j] or fixed[i, j]:
                continue
            mask = np.zeros(n, bool)
            mask[i + 1 : j] = revolute[i + 1 : j] & ~parallel[j, i + 1 : j]
            if mask.sum() > MAX_BETWEEN:
                continue
            key = (min(cls[i], cls[j]), max(cls[i], cls[j]))
            rank = (int(mask.sum()), j - i)
            if key not in best or rank < best[key][0]:
                best[key] = (rank, (i, j, mask))
    return sorted((v[1] for v in best.values()), key=lambda c: (c[0], c[1]))


def _align(robot, candidates, revolute):
    # Damped Gauss-Newton on r = z_a × z_b over the joints between a and b, all
    # candidates and starts in one batch; each step at most 0.5 rad, clipped to the limits.
    m = len(candidates) * STARTS
    Q = robot.random_q(m, seed=11)
    a = np.repeat([c[0] for c in candidates], STARTS)
    b = np.repeat([c[1] for c in candidates], STARTS)
    between = np.repeat(np.array([c[2] for c in candidates]), STARTS, axis=0)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    rows = np.arange(m)
    eye = np.eye(robot.n)
    for _ in range(_ITERATIONS):
        Z = robot.joint_frames(Q)[..., :3, 2]
        za, zb = Z[rows, a], Z[rows, b]
        r = np.cross(za, zb)
        if (np.linalg.norm(r, axis=1) < ALIGNED * 1e-2).all():
            break
        dzb = np.cross(Z, zb[:, None, :])  # (m, n, 3): d z_b / d q_k for rotating joints
        G = np.cross(za[:, None, :], dzb) * between[:, :, None]  # (m, n, 3)
        H = np.einsum("mka,mla->mkl", G, G) + 1e-12 * eye
        g = np.einsum("mka,ma->mk", G, r)
        step = -np.linalg.solve(H, g[..., None])[..., 0] * between
        big = np.abs(step).max(axis=1, keepdims=True)
        step *= np.minimum(1.0, 0.5 / np.maximum(big, 1e-300))
        Q = np.clip(Q + step, lo, hi)
    return Q, a, b, between


def _effect(robot, Q, between, near) -> np.ndarray:
    # "rank", "redundancy" or "" per configuration (see the module notes); `near`:
    # the pair's axes lie within NEAR of the reach of each other.
    J = robot.jacobian(Q)
    U, s, Vt = np.linalg.svd(J)
    out = np.full(len(Q), "", dtype=object)
    rank_lost = s[:, -1] <= RANK_LOST * s[:, 0]
    exact = rank_lost.copy()
    if robot.n > 6:
        N = Vt[:, 6:, :]  # (m, n - 6, n): a basis of the self-motion
        moved = np.sqrt(np.einsum("mrk,mk->m", N * N, between.astype(float)))
        out[near | (moved <= SPENT)] = REDUNDANCY
        exact |= moved <= SPENT
        # Nearly collinear across a stretched elbow: nearly singular, not only spent.
        out[near & ~exact & (s[:, -1] <= 0.01 * s[:, 0])] = RANK
    else:
        out[near] = RANK
    out[rank_lost] = RANK
    return out, exact


def _distinct(V, qlim) -> tuple[tuple[float, ...], ...]:
    # Distinct aligning values (each wrapped to (-π, π], or the full-turn copy inside
    # the joint's limits `qlim` (k, 2) when the wrapped one is not), at most four,
    # smallest first.
    wrapped = np.round(np.angle(np.exp(1j * V)), 9) + 0.0
    wrapped[wrapped <= -math.pi + 1e-9] = math.pi
    out: list = []
    for row in wrapped[np.lexsort(wrapped.T[::-1])]:
        if not any(np.abs(np.angle(np.exp(1j * (row - o)))).max() < 1e-6 for o in out):
            out.append(row)
    return tuple(
        tuple(_reachable(float(x), lo, hi) for x, (lo, hi) in zip(row, qlim, strict=True))
        for row in out[:4]
    )


def _reachable(x, lo, hi) -> float:
    shown = in_limits(x, lo, hi)
    return x if shown is None else round(shown, 9) + 0.0
