"""Pivot calibration: the tool centre point from flange poses that touch one fixed point."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from dharm.errors import CalibrationWarning, InputError
from dharm.se3 import check_pose

#: Fewest poses the pivot problem needs (3 give the point only when nothing is noisy).
MIN_POSES = 4
#: Poses recommended for a tool offset good to a tenth of a millimetre.
RECOMMENDED_POSES = 20
#: Spread of the flange orientations [rad] below which the offset is poorly determined.
MIN_SPREAD = np.radians(15.0)


@dataclass(frozen=True)
class TCPResult:
    """The tool offset found by pivot calibration, and how well the poses determine it.

    `tool` (4, 4): T_flange_tool, translation = the tip in flange axes [m], rotation
    identity (touching a point does not fix the tool's orientation). `pivot` (3,): the
    touched point in the base frame [m]. `residuals` (m,): each pose's distance [m] from
    the common point. `rms` [m]. `spread` [rad]: the largest angle between two flange
    orientations. `condition`: of the stacked least-squares system (large = poses too alike).
    """

    tool: np.ndarray
    pivot: np.ndarray
    residuals: np.ndarray
    rms: float
    spread: float
    condition: float

    @property
    def offset(self) -> np.ndarray:
        """The tip in flange axes (3,) [m]."""
        return self.tool[:3, 3]

    def apply(self, robot):
        """Return `robot` with this tool (a URDF chain becomes its DH description first)."""
        from dharm.todh import rebuild

        return rebuild(robot if robot.dh is not None else robot.to_dh(), tool=self.tool)

    def __str__(self) -> str:
        t = self.offset * 1e3
        worst = int(np.argmax(self.residuals))
        return (
            f"tool offset [mm]: {t[0]:.3f} {t[1]:.3f} {t[2]:.3f}  pivot [mm]: "
            f"{' '.join(f'{v:.3f}' for v in self.pivot * 1e3)}\n"
            f"{len(self.residuals)} poses, RMS {self.rms * 1e3:.4f} mm, worst pose {worst + 1} "
            f"{self.residuals[worst] * 1e3:.4f} mm, orientation spread {np.degrees(self.spread):.1f}°, "
            f"condition {self.condition:.3g}"
        )


def tcp(flange_poses) -> TCPResult:
    """Return the tool offset from flange poses (m, 4, 4) that all touch one fixed point.

    Solves R_i · t + p_i = c for the tip t (flange axes) and the point c (base frame) by
    linear least squares. Needs at least 4 poses (20 recommended), turned
    about the point in different directions; poses whose orientations span less than
    15° raise a `CalibrationWarning` (the offset along the common axis is then guessed).

    Raises InputError (too few poses, not poses), PoseError (a matrix not a transform).
    """
    T = check_pose(flange_poses, name="flange_poses")
    if T.ndim != 3:
        raise InputError(f"flange_poses: expected a stack (m, 4, 4), got shape {T.shape}")
    m = T.shape[0]
    if m < MIN_POSES:
        raise InputError(
            f"flange_poses: expected at least {MIN_POSES} poses ({RECOMMENDED_POSES} recommended), got {m}"
        )
    R, p = T[:, :3, :3], T[:, :3, 3]
    A = np.concatenate([R, np.broadcast_to(-np.eye(3), (m, 3, 3))], axis=2).reshape(3 * m, 6)
    x, *_ = np.linalg.lstsq(A, -p.reshape(-1), rcond=None)
    s = np.linalg.svd(A, compute_uv=False)
    condition = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    t, c = x[:3], x[3:]
    residuals = np.linalg.norm(R @ t + p - c, axis=1)
    # Largest angle between two orientations: cos θ = (tr(R_iᵀ R_j) − 1) / 2.
    traces = np.einsum("iab,jab->ij", R, R)
    spread = float(np.arccos(np.clip((traces.min() - 1) / 2, -1.0, 1.0)))
    if spread < MIN_SPREAD or not np.isfinite(condition) or condition > 1e6:
        warnings.warn(
            f"tcp: the {m} flange orientations span only {np.degrees(spread):.1f}° (condition "
            f"{condition:.3g}): tilt the tool about the point in several directions, by 20–40°",
            CalibrationWarning,
            stacklevel=2,
        )
    tool = np.eye(4)
    tool[:3, 3] = t
    return TCPResult(tool, c, residuals, float(np.sqrt(np.mean(residuals**2))), spread, condition)
