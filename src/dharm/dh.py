"""Denavit–Hartenberg front-end: one link's transform and the compile to the canonical chain.

Rows are ``theta d a alpha`` in both conventions [rad, m, m, rad]:

- standard:  A_i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)        (the motion first)
- modified:  A_i = Rx(α_{i-1}) · Tx(a_{i-1}) · Rz(θ_i) · Tz(d_i)  (Craig; row i holds
  θ_i, d_i, a_{i-1}, α_{i-1}; the fixed part first)

For a revolute joint θ_i = theta_i + direction_i · q_i; for a prismatic joint
d_i = d_i + direction_i · q_i. ``theta``/``d`` of the row are the joint's offset.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from dharm.errors import ModelError


class Convention(str, Enum):
    """Which DH convention a table is written in."""

    STANDARD = "standard"
    MODIFIED = "modified"

    @classmethod
    def parse(cls, value) -> Convention:
        try:
            return cls(value.value if isinstance(value, Enum) else str(value).lower())
        except ValueError:
            raise ModelError(
                f"convention: expected 'standard' or 'modified', got {value!r}"
            ) from None


def rz(t):
    """Return Rz(t) (..., 4, 4) for angles t (...) [rad]."""
    c, s = np.cos(t), np.sin(t)
    T = np.zeros(np.shape(t) + (4, 4))
    T[..., 0, 0] = c
    T[..., 0, 1] = -s
    T[..., 1, 0] = s
    T[..., 1, 1] = c
    T[..., 2, 2] = 1.0
    T[..., 3, 3] = 1.0
    return T


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    T = np.zeros(np.shape(t) + (4, 4))
    T[..., 0, 0] = 1.0
    T[..., 1, 1] = c
    T[..., 1, 2] = -s
    T[..., 2, 1] = s
    T[..., 2, 2] = c
    T[..., 3, 3] = 1.0
    return T


def translation(x, y, z):
    """Return the translations (..., 4, 4) by x, y, z (broadcast) [m]."""
    shape = np.broadcast_shapes(np.shape(x), np.shape(y), np.shape(z))
    T = np.zeros(shape + (4, 4))
    T[..., 0, 0] = T[..., 1, 1] = T[..., 2, 2] = T[..., 3, 3] = 1.0
    T[..., 0, 3] = x
    T[..., 1, 3] = y
    T[..., 2, 3] = z
    return T


def dh_transform(theta, d, a, alpha, *, convention="standard") -> np.ndarray:
    """Return one link's 4x4 transform from its DH parameters [rad, m, m, rad].

    Arguments broadcast, so arrays give a stack (..., 4, 4). In the modified convention
    `a` and `alpha` are a_{i-1} and α_{i-1}, as written in row i of the table.
    """
    conv = Convention.parse(convention)
    theta, d, a, alpha = (np.asarray(v, dtype=np.float64) for v in (theta, d, a, alpha))
    zero = np.zeros(np.broadcast_shapes(theta.shape, d.shape, a.shape, alpha.shape))
    if conv is Convention.STANDARD:
        return rz(theta + zero) @ translation(a + zero, 0.0, d + zero) @ _rx(alpha + zero)
    return _rx(alpha + zero) @ translation(a + zero, 0.0, d + zero) @ rz(theta + zero)


def compile_dh(table, convention, types, directions, base, tool) -> np.ndarray:
    """Return the canonical chain's fixed transforms F (n + 1, 4, 4) for a DH table.

    `table` (n, 4) holds theta, d, a, alpha [rad, m]; `types` (n,) 0 revolute / 1 prismatic;
    `directions` (n,) ±1; `base`, `tool` (4, 4).
    """
    conv = Convention.parse(convention)
    n = table.shape[0]
    theta, d, a, alpha = table.T
    F = np.empty((n + 1, 4, 4))
    # The row's theta and d commute with the motion about/along z, so each row's whole
    # transform at q = 0 becomes the fixed part beside the motion.
    links = dh_transform(theta, d, a, alpha, convention=conv)
    if conv is Convention.STANDARD:  # A_i = M_i · L_i
        F[0] = base
        F[1:] = links
        F[n] = F[n] @ tool
    else:  # A_i = L_i · M_i
        F[:n] = links
        F[0] = base @ F[0]
        F[n] = tool
    return flip_directions(F, directions)


_RX_PI = np.diag([1.0, -1.0, -1.0, 1.0])


def flip_directions(F: np.ndarray, directions) -> np.ndarray:
    """Fold joint directions into F: M(-q) = Rx(π) · M(q) · Rx(π) for both joint types."""
    F = F.copy()
    for i, sign in enumerate(directions):
        if sign < 0:
            F[i] = F[i] @ _RX_PI
            F[i + 1] = _RX_PI @ F[i + 1]
    return F


#: Former private names, still read by `dharm.robot.links`.
_rz = rz
_translation = translation
