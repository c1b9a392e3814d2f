"""Differentiable forward kinematics and parallel index in torch, over the canonical chain.

The same chain as `dharm.kernels.chain`: ``T = F_0 · M_1(q_1) · F_1 · … · M_n(q_n) · F_n``
with M_i a rotation about (revolute) or a translation along (prismatic) the local z
axis; joint i's axis in the base frame is the z column of ``F_0 · M_1 · … · F_{i-1}``.
Tested against dharm's kernels to 1e-10 in float64. This module imports torch: only
training loads it.
"""

from __future__ import annotations

import numpy as np
import torch


class TorchChain:
    """A robot's chain as torch tensors, for FK and P on batches of q (B, n) [rad, m]."""

    def __init__(self, robot, pairs: np.ndarray, dtype=torch.float64):
        self.F = torch.tensor(np.array(robot.F), dtype=dtype)
        self.revolute = [t == "revolute" for t in robot.joint_types]
        self.pairs = torch.as_tensor(np.asarray(pairs, dtype=np.int64).reshape(-1, 2))
        self.dtype = dtype

    def fk(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return (T_base_tool (B, 4, 4), joint axes in the base frame (B, n, 3))."""
        B = q.shape[0]
        A = self.F[0].expand(B, 4, 4)
        axes = []
        zero = torch.zeros(B, dtype=q.dtype)
        one = torch.ones(B, dtype=q.dtype)
        for i, revolute in enumerate(self.revolute):
            axes.append(A[:, :3, 2])  # M_i turns about or slides along z: z is unchanged
            qi = q[:, i]
            if revolute:
                c, s = torch.cos(qi), torch.sin(qi)
                rows = (c, -s, zero, zero, s, c, zero, zero, zero, zero, one, zero)
            else:
                rows = (one, zero, zero, zero, zero, one, zero, zero, zero, zero, one, qi)
            last = (zero, zero, zero, one)
            M = torch.stack(rows + last, dim=1).reshape(B, 4, 4)
            A = A @ M @ self.F[i + 1]
        return A, torch.stack(axes, dim=1)

    def axes(self, q: torch.Tensor) -> torch.Tensor:
        """Return the joint axes in the base frame (B, n, 3), from rotations alone.

        Cheaper than `fk` for training: a turn about z only mixes the first two columns.
        """
        B = q.shape[0]
        R = self.F[0, :3, :3].expand(B, 3, 3)
        axes = []
        for i, revolute in enumerate(self.revolute):
            axes.append(R[:, :, 2])
            if revolute:
                c = torch.cos(q[:, i])[:, None]
                s = torch.sin(q[:, i])[:, None]
                x, y = R[:, :, 0], R[:, :, 1]
                R = torch.stack((c * x + s * y, c * y - s * x, R[:, :, 2]), dim=2)
            R = R @ self.F[i + 1, :3, :3]
        return torch.stack(axes, dim=1)

    def parallel_index(self, q: torch.Tensor, axes: torch.Tensor | None = None) -> torch.Tensor:
        """Return P (B,): the largest |z_i · z_j| over the watched pairs (0 without pairs).

        `axes` (B, n, 3): the joint axes of q when already computed (by `fk`).
        """
        if self.pairs.shape[0] == 0:
            return torch.zeros(q.shape[0], dtype=q.dtype)
        Z = self.axes(q) if axes is None else axes
        dots = (Z[:, self.pairs[:, 0]] * Z[:, self.pairs[:, 1]]).sum(-1).abs()
        return dots.max(dim=1).values.clamp(max=1.0)
