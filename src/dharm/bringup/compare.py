"""`compare(a, b)`: two models of one arm, their pose differences and the likely causes.

Poses are compared at the zero, middle and given configurations and at random ones. The
joint-axis geometry is compared up to a constant base and tool transform through the
DH rows `dharm.todh.line_rows` puts on each model's axes (row 1's a and α, all of rows
2 … n−1). Causes are searched on model `a`'s table: a flipped α sign, a reversed joint,
a length typed in millimetres; each candidate is kept only when undoing it brings the
geometry much closer to `b`'s. What is left is named row by row as an offset, a length
or a twist difference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm.errors import InputError
from dharm.todh import line_rows, rebuild

#: Geometry entries closer than this [m or rad] count as equal.
GEOMETRY_TOL = 1e-6
FIELDS = ("θ", "d", "a", "α")


@dataclass(frozen=True)
class Cause:
    """One likely cause of a difference: the row (1-based) and joint of model a, and what."""

    row: int
    joint: str
    kind: str  # "alpha sign" | "joint direction" | "length unit" | "offset" | "length" | "twist"
    detail: str

    def __str__(self) -> str:
        return f"row {self.row} ({self.joint}): {self.kind} — {self.detail}"


@dataclass(frozen=True)
class CompareReport:
    """Pose differences and the causes found; `same` when poses and geometry agree.

    `labels` (k,) name the configurations `Q` (k, n) compared; `pos_error` (k,) [m] and
    `rot_error` (k,) [rad] are the tool pose differences there. `rows_a`, `rows_b` (n, 4):
    the axis-geometry rows of each model, `invariant` (n, 4) which entries do not depend
    on base and tool. `causes`: likely causes, row by row. When the axes agree,
    `base_offset` and `tool_offset` (4, 4) are the constant transforms with
    ``b.fk(q) = base_offset · a.fk(q) · tool_offset`` (None otherwise).
    """

    a: object
    b: object
    labels: tuple[str, ...]
    Q: np.ndarray
    pos_error: np.ndarray
    rot_error: np.ndarray
    rows_a: np.ndarray
    rows_b: np.ndarray
    invariant: np.ndarray
    causes: tuple[Cause, ...]
    base_offset: np.ndarray | None = None
    tool_offset: np.ndarray | None = None

    @property
    def geometry_same(self) -> bool:
        return _worst(self.rows_a, self.rows_b, self.invariant) < GEOMETRY_TOL

    @property
    def same(self) -> bool:
        return (
            self.geometry_same
            and float(self.pos_error.max()) < 1e-9
            and float(self.rot_error.max()) < 1e-9
        )

    def __str__(self) -> str:
        lines = [
            f"compare {self.a.name} with {self.b.name}: {'same' if self.same else 'different'}"
        ]
        rand = np.array([label.startswith("random") for label in self.labels])
        for label, dp, dr in zip(self.labels, self.pos_error, self.rot_error, strict=True):
            if not label.startswith("random"):
                lines.append(
                    f"  at {label:<10} Δposition {dp * 1e3:12.4f} mm   Δrotation {np.degrees(dr):9.4f}°"
                )
        if rand.any():
            dp, dr = self.pos_error[rand].max(), self.rot_error[rand].max()
            lines.append(
                f"  {int(rand.sum())} random, worst Δposition {dp * 1e3:.4f} mm   Δrotation {np.degrees(dr):.4f}°"
            )
        if self.geometry_same:
            lines.append(
                "joint axes: same geometry"
                + ("" if self.same else "; the poses differ by a base or tool transform")
            )
            if not self.same and self.base_offset is not None:
                lines.append(
                    f"  b = base_offset · a · tool_offset, base_offset {_xyz_rpy(self.base_offset)}"
                )
                lines.append(f"  {'':33}tool_offset {_xyz_rpy(self.tool_offset)}")
        else:
            lines.append("joint axes differ (up to base and tool):")
        lines += [f"  {c}" for c in self.causes]
        return "\n".join(lines)


def _xyz_rpy(T) -> str:
    from dharm.se3 import as_xyz_rpy

    xyz, rpy = as_xyz_rpy(T, degrees=True)
    xyz, rpy = np.round(xyz, 12) + 0.0, np.round(rpy, 9) + 0.0  # no "-0.000"
    return f"xyz [{' '.join(f'{v * 1e3:.3f}' for v in xyz)}] mm, rpy [{' '.join(f'{v:.3f}' for v in rpy)}]°"


def _offsets(a, b, Qs):
    # With the axes alike, the two models differ only in their first and last DH frames:
    # b's first frame is a's moved by a constant, and so is its last one.
    from dharm.dh import dh_transform
    from dharm.se3 import inverse
    from dharm.todh import dh_frames

    Da, Db = dh_frames(a), dh_frames(b)
    ra, rb = line_rows(a), line_rows(b)
    first = dh_transform(rb[0, 0] - ra[0, 0], rb[0, 1] - ra[0, 1], 0.0, 0.0)
    last = dh_transform(rb[-1, 0] - ra[-1, 0], rb[-1, 1] - ra[-1, 1], 0.0, 0.0)
    X = Db[0] @ first @ inverse(Da[0])
    tool_a = inverse(Da[-1]) @ a.fk(np.zeros(a.n))
    tool_b = inverse(Db[-1]) @ b.fk(np.zeros(b.n))
    Y = inverse(tool_a) @ last @ tool_b
    err = float(np.abs(X @ a.fk(Qs) @ Y - b.fk(Qs)).max())
    return (X, Y) if err < 1e-9 * max(1.0, b.reach) else (None, None)


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _raw_diff(ra, rb):
    d = ra - rb
    d[:, [0, 3]] = _wrap(d[:, [0, 3]])
    return d


def _align(ra, rb):
    # Where two axes (nearly) intersect, the sign of the normal between them follows a
    # hair's breadth of offset: frame k's x turned over is the same geometry
    # (a, α → −a, −α; θ_k, θ_k+1 → +π). Take, row by row, the reading closer to b.
    ra = ra.copy()
    for k in range(len(ra) - 1):
        alt = ra.copy()
        alt[k, 2:] = -alt[k, 2:]
        alt[k : k + 2, 0] += np.pi
        now = np.abs(_raw_diff(ra[k : k + 2], rb[k : k + 2])).sum()
        if np.abs(_raw_diff(alt[k : k + 2], rb[k : k + 2])).sum() < now:
            ra = alt
    return ra


def _diff(ra, rb):
    return _raw_diff(_align(ra, rb), rb)


def _worst(ra, rb, mask) -> float:
    return float(np.abs(_diff(ra, rb))[mask].max(initial=0.0))


def _score(ra, rb, mask, scale) -> float:
    d = np.abs(_diff(ra, rb))
    d[:, 1:3] /= scale
    d[d < GEOMETRY_TOL] = 0.0
    return float(d[mask].sum())


def _invariant(n) -> np.ndarray:
    mask = np.ones((n, 4), dtype=bool)
    mask[0, :2] = False  # row 1's θ and d follow the base
    mask[-1] = False  # the last row follows the tool
    return mask


def _candidates(r):
    # (kind, row index, detail, robot with that slip undone) on r's own table.

    rows, dirs = r.dh.rows, r.directions

    def build(new_rows=rows, new_dirs=dirs):
        return rebuild(r, rows=new_rows, directions=new_dirs)

    for i in range(r.n):
        if abs(rows[i, 3]) > GEOMETRY_TOL and abs(abs(rows[i, 3]) - np.pi) > GEOMETRY_TOL:
            new = rows.copy()
            new[i, 3] = -new[i, 3]
            yield (
                "alpha sign",
                i,
                f"α = {np.degrees(rows[i, 3]):g}° looks like {np.degrees(-rows[i, 3]):g}°",
                build(new),
            )
        flipped = dirs.copy()
        flipped[i] = -flipped[i]
        yield (
            "joint direction",
            i,
            "the joint turns the other way (direction −1 ↔ +1)",
            build(new_dirs=flipped),
        )
        for c, field in ((1, "d"), (2, "a")):
            if abs(rows[i, c]) > 1e-3:
                new = rows.copy()
                new[i, c] /= 1000.0
                yield (
                    "length unit",
                    i,
                    f"{field} = {rows[i, c]:g} m looks typed in millimetres ({rows[i, c] / 1000:g} m)",
                    build(new),
                )


def compare(a, b, *, Q=None, samples: int = 20, seed: int = 0) -> CompareReport:
    """Return the comparison of two models `a` and `b` of one arm (see the module docstring).

    Args:
        a: the model under test (its rows are the ones named in the causes).
        b: the reference model (a URDF, the vendor's table, a built-in).
        Q: extra configurations (n,) or (k, n) [rad, m] to compare at.
        samples: random configurations inside `a`'s limits.
        seed: for the random configurations.

    Raises InputError when the models have different joint counts or types, or for bad Q.
    """
    if a.n != b.n or a.joint_types != b.joint_types:
        raise InputError(
            f"compare: expected two models of one arm, got {a.name} with joints {''.join(t[0].upper() for t in a.joint_types)} "
            f"and {b.name} with {''.join(t[0].upper() for t in b.joint_types)}"
        )
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, bool) or samples < 0:
        raise InputError(f"samples: expected a non-negative integer, got {samples!r}")
    n = a.n
    configs = [np.zeros(n), a.qlim.mean(axis=1)]
    labels = ["zero", "middle"]
    if Q is not None:
        extra = np.atleast_2d(a.check_q(Q, name="Q"))
        configs += list(extra)
        labels += [f"Q{i + 1}" for i in range(len(extra))]
    rand = a.random_q(samples, seed=seed)
    configs += list(rand)
    labels += [f"random{i + 1}" for i in range(samples)]
    Qs = np.array(configs)
    from dharm.se3 import pose_error

    dp, dr = pose_error(a.fk(Qs), b.fk(Qs))
    A = a if a.dh is not None else a.to_dh()
    rows_a, rows_b = line_rows(A), line_rows(b)
    mask = _invariant(n)
    scale = max(b.reach, 1e-3)
    causes = []
    score = _score(rows_a, rows_b, mask, scale)
    for _ in range(4):  # a few slips at most; more means the models are not of one arm
        if score == 0.0:
            break
        found = []
        for kind, i, detail, fixed in _candidates(A):
            s = _score(line_rows(fixed), rows_b, mask, scale)
            if s < 0.5 * score:
                found.append((s, kind, i, detail, fixed))
        if not found:
            break
        # Some slips look alike up to a base transform (α of J1–J2 flipped ≅ J1 reversed
        # and the base turned over): among equally good ones, the poses decide.
        low = min(f[0] for f in found) + GEOMETRY_TOL
        poses_b = b.fk(Qs)
        score, kind, i, detail, A = min(
            (f for f in found if f[0] <= low),
            key=lambda f: float(np.abs(f[4].fk(Qs) - poses_b).sum()),
        )
        causes.append(Cause(i + 1, A.joint_names[i], kind, detail))
    rows_fixed = line_rows(A)
    d = _diff(rows_fixed, rows_b)
    for i in range(n):
        for f, field in enumerate(FIELDS):
            if not mask[i, f] or abs(d[i, f]) < GEOMETRY_TOL:
                continue
            angle = field in ("θ", "α")
            value = f"{np.degrees(d[i, f]):+.4f}°" if angle else f"{d[i, f] * 1e3:+.4f} mm"
            is_offset = (field == "θ" and A.joint_types[i] == "revolute") or (
                field == "d" and A.joint_types[i] == "prismatic"
            )
            kind = "offset" if is_offset else ("twist" if field == "α" else "length")
            causes.append(
                Cause(
                    i + 1,
                    A.joint_names[i],
                    kind,
                    f"{field} differs by {value} (a − b, DH of the axes)",
                )
            )
    X = Y = None
    if not causes:
        X, Y = _offsets(a, b, Qs)
    return CompareReport(a, b, tuple(labels), Qs, dp, dr, rows_a, rows_b, mask, tuple(causes), X, Y)
