"""The parameters identification fits: DH rows, base and tool, and their analytic Jacobian.

The vector is ``[θ_1 d_1 a_1 α_1 … θ_n d_n a_n α_n, base (6), tool (6)]``: corrections
added to the nominal DH rows [rad, m], a small world-frame motion ``(x y z rx ry rz)``
that moves the base, and a small tool-frame motion that moves the tool [m, rad]. A row's
θ (revolute) or d (prismatic) correction is that joint's zero offset (encoder
calibration).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dharm.dh import Convention, dh_transform
from dharm.errors import ModelError
from dharm.todh import rebuild

FIELDS = ("θ", "d", "a", "α")
_RX_PI = np.diag([1.0, -1.0, -1.0, 1.0])


def small_motion(xi) -> np.ndarray:
    """Return the (4, 4) transform of a motion (x, y, z, rx, ry, rz) [m, rad] (rotation vector)."""
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(xi[3:]).as_matrix()
    T[:3, 3] = xi[:3]
    return T


@dataclass(frozen=True)
class Model:
    """A DH robot opened up for fitting: `robot_at(x)` is the robot with corrections x."""

    nominal: object  # Robot with a DH table
    names: tuple[str, ...]  # one per parameter, e.g. "J2 θ (zero offset)", "base x"
    angular: np.ndarray  # (k,) True where the parameter is an angle [rad]

    @classmethod
    def of(cls, robot) -> Model:
        if robot.dh is None:
            raise ModelError(
                f"{robot.name}: identification needs a DH model; use robot.to_dh() first"
            )
        names, angular = [], []
        for j, joint in enumerate(robot.joint_names):
            variable = "θ" if robot.joint_types[j] == "revolute" else "d"
            for f in FIELDS:
                names.append(f"{joint} {f}" + (" (zero offset)" if f == variable else ""))
                angular.append(f in ("θ", "α"))
        for where in ("base", "tool"):
            for c in ("x", "y", "z", "rx", "ry", "rz"):
                names.append(f"{where} {c}")
                angular.append(c.startswith("r"))
        return cls(robot, tuple(names), np.array(angular))

    @property
    def size(self) -> int:
        return len(self.names)

    def robot_at(self, x):
        r = self.nominal
        n = r.n
        return rebuild(
            r,
            rows=r.dh.rows + x[: 4 * n].reshape(n, 4),
            base=small_motion(x[4 * n : 4 * n + 6]) @ r.base,
            tool=r.tool @ small_motion(x[4 * n + 6 :]),
        )

    def jacobian(self, robot, Q) -> np.ndarray:
        """Return d[p; ω]/dx (m, 6, k) of the tool at Q (m, n) for `robot` = robot_at(x).

        Rows: tool position [m] then orientation (world-frame rotation) [rad].
        """
        n = robot.n
        rows = robot.dh.rows
        J = robot.joint_frames(Q)  # (m, n, 4, 4), z along each joint's positive motion
        T = robot.fk(Q)
        p = T[:, :3, 3]
        flip = np.where((robot.directions < 0)[:, None, None], _RX_PI, np.eye(4))
        fixed = dh_transform(*rows.T, convention=robot.dh.convention)  # (n, 4, 4) at q = 0
        base = np.broadcast_to(robot.base, (len(Q), 1, 4, 4))
        if robot.dh.convention is Convention.STANDARD:
            # Frame before row j: the base, then joint frame j-1 · flip · its row.
            after = J @ flip @ fixed  # frame after row j (m, n, 4, 4)
            before = np.concatenate([base, after[:, :-1]], axis=1)
            z_th, o_th = before[..., :3, 2], before[..., :3, 3]
            x_al, o_al = after[..., :3, 0], after[..., :3, 3]
        else:
            after = J @ flip
            before = np.concatenate([base, after[:, :-1]], axis=1)
            x_al, o_al = before[..., :3, 0], before[..., :3, 3]
            z_th, o_th = after[..., :3, 2], after[..., :3, 3]
        out = np.zeros((len(Q), 6, self.size))
        rel = p[:, None, :]
        k = np.arange(n) * 4
        out[:, :3, k] = np.swapaxes(np.cross(z_th, rel - o_th), 1, 2)
        out[:, 3:, k] = np.swapaxes(z_th, 1, 2)
        out[:, :3, k + 1] = np.swapaxes(z_th, 1, 2)
        out[:, :3, k + 2] = np.swapaxes(x_al, 1, 2)
        out[:, :3, k + 3] = np.swapaxes(np.cross(x_al, rel - o_al), 1, 2)
        out[:, 3:, k + 3] = np.swapaxes(x_al, 1, 2)
        b = 4 * n
        eye = np.broadcast_to(np.eye(3), (len(Q), 3, 3))
        out[:, :3, b : b + 3] = eye
        out[:, :3, b + 3 : b + 6] = -_skew(p)  # ω × p = -[p]× ω
        out[:, 3:, b + 3 : b + 6] = eye
        R = T[:, :3, :3]
        out[:, :3, b + 6 : b + 9] = R
        out[:, 3:, b + 9 : b + 12] = R
        return out


def _skew(p) -> np.ndarray:
    S = np.zeros(p.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -p[..., 2], p[..., 1]
    S[..., 1, 0], S[..., 1, 2] = p[..., 2], -p[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -p[..., 1], p[..., 0]
    return S
