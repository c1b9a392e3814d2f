"""Identification: correct a DH model's parameters from joint readings and measured tool poses.

Least squares (scipy.optimize.least_squares, analytic Jacobian from `params.Model` on the
whole stack of configurations) over the DH rows, joint zero offsets, base and tool. The
parameters the data cannot tell apart (the base's turn about J1 and J1's zero offset,
offsets along parallel axes, the tool's orientation when only positions are measured, …)
are found before the fit and left at their nominal values; the result names them and
gives the condition number of the ones fitted.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from dharm.calibrate.params import Model
from dharm.errors import CalibrationWarning, InputError, ShapeError
from dharm.se3 import check_array, check_pose

#: A parameter whose Jacobian column is this close (relative) to the span of the ones
#: kept before it cannot be identified from the data.
RANK_TOL = 1e-4
#: Fraction of the poses `identify` keeps out of the fit, to validate it, unless told.
HOLDOUT = 0.2


@dataclass(frozen=True)
class IdentifyResult:
    """The corrected robot and how well the measurements determined it.

    `robot`: the corrected model (same DH convention as the nominal one). `parameters`:
    names of the fitted parameters; `delta` (k,): their corrections [rad or m]; `dropped`:
    names left at nominal because the data cannot identify them; `condition`: of the
    scaled Jacobian of the fitted parameters (lengths [m], angles [rad] × the arm's
    reach). `rms_before` / `rms_after` [m]: RMS tool position error on the fit poses;
    `holdout_rms_before` / `holdout_rms_after` [m]: the same on held-out poses (None when
    none were held out). `residuals` (m,) [m]: position error of every pose after the fit.
    `holdout` (h,): indices of the held-out poses. `std` (k,): each correction's standard
    error [rad or m], from the fit's residual scatter.
    """

    robot: object
    parameters: tuple[str, ...]
    delta: np.ndarray
    dropped: tuple[str, ...]
    condition: float
    rms_before: float
    rms_after: float
    holdout_rms_before: float | None
    holdout_rms_after: float | None
    residuals: np.ndarray
    holdout: np.ndarray
    std: np.ndarray

    def correction(self, name: str) -> float:
        """Return the correction [rad or m] found for the parameter `name` (0 when dropped)."""
        if name in self.parameters:
            return float(self.delta[self.parameters.index(name)])
        if name in self.dropped:
            return 0.0
        raise InputError(
            f"parameter: expected one of {list(self.parameters + self.dropped)}, got {name!r}"
        )

    def __str__(self) -> str:
        lines = [
            f"fit RMS {self.rms_before * 1e3:.4f} mm → {self.rms_after * 1e3:.4f} mm "
            f"({len(self.residuals) - len(self.holdout)} poses)"
        ]
        if self.holdout_rms_after is not None:
            lines.append(
                f"held-out RMS {self.holdout_rms_before * 1e3:.4f} mm → "
                f"{self.holdout_rms_after * 1e3:.4f} mm ({len(self.holdout)} poses)"
            )
        lines.append(f"{len(self.parameters)} parameters fitted, condition {self.condition:.3g}")
        for name, d, e in zip(self.parameters, self.delta, self.std, strict=True):
            angle = name.split()[1] in ("θ", "α") or name.split()[1].startswith("r")
            value = (
                f"{np.degrees(d):+.4f}° ± {np.degrees(e):.4f}°"
                if angle
                else f"{d * 1e3:+.4f} ± {e * 1e3:.4f} mm"
            )
            lines.append(f"  {name}: {value}")
        if self.dropped:
            lines.append(
                "not identifiable from these data (kept nominal): " + ", ".join(self.dropped)
            )
        return "\n".join(lines)


def _priority(model: Model, robot) -> list[int]:
    # Joint zero offsets first (encoder calibration), then the link geometry, then base
    # and tool: among parameters that move the tool alike, the earlier one is fitted.
    n = robot.n
    zero = [4 * j + (0 if robot.joint_types[j] == "revolute" else 1) for j in range(n)]
    geometry = [4 * j + f for j in range(n) for f in (2, 3)]
    other = [4 * j + (1 if robot.joint_types[j] == "revolute" else 0) for j in range(n)]
    return zero + geometry + other + list(range(4 * n, model.size))


def _select(J: np.ndarray, order: list[int]) -> list[int]:
    # Greedy Gram–Schmidt in priority order: keep a column when it adds a new direction.
    basis: list[np.ndarray] = []
    kept = []
    top = float(np.linalg.norm(J, axis=0).max())
    for i in order:
        c = J[:, i].copy()
        for b in basis:
            c -= (b @ c) * b
        for b in basis:  # twice is enough (Kahan)
            c -= (b @ c) * b
        norm = float(np.linalg.norm(c))
        if norm > RANK_TOL * top:
            basis.append(c / norm)
            kept.append(i)
    return sorted(kept)


def _check_data(robot, Q, measured):
    Q = check_array(Q, name="Q", shape_tail=(robot.n,))
    if Q.ndim != 2:
        raise ShapeError(f"Q: expected joint readings (m, {robot.n}), got shape {Q.shape}")
    meas = check_array(measured, name="measured")
    if meas.shape == (len(Q), 3):
        poses = False
    elif meas.shape == (len(Q), 4, 4):
        meas = check_pose(meas, name="measured")
        poses = True
    else:
        raise ShapeError(
            f"measured: expected tool positions ({len(Q)}, 3) or poses ({len(Q)}, 4, 4) for "
            f"{len(Q)} joint readings, got shape {meas.shape}"
        )
    return Q, meas, poses


def identify(
    robot,
    Q,
    measured,
    *,
    holdout: float = HOLDOUT,
    seed: int = 0,
    rotation_weight: float = 0.1,
) -> IdentifyResult:
    """Return the robot corrected to fit measured tool positions (m, 3) or poses (m, 4, 4).

    Args:
        robot: the nominal model (a DH robot; a URDF chain goes through `robot.to_dh()`).
        Q: joint readings (m, n) [rad, m], as the encoders gave them.
        measured: the tool positions [m] or poses measured at Q, in the robot's world frame.
        holdout: fraction of the poses kept out of the fit to validate it (0 for none).
        seed: the random split into fit and held-out poses.
        rotation_weight: metres per radian of orientation error, when poses are given.

    Returns: IdentifyResult (corrected robot, corrections, dropped parameters, RMS before
    and after on fit and held-out poses, condition number).

    Raises ShapeError / InputError for data of the wrong shape, too few poses, or a bad
    option; ModelError for a robot without a DH description that cannot get one.
    """
    if robot.dh is None:
        robot = robot.to_dh()
    Q, meas, poses = _check_data(robot, Q, measured)
    if not (isinstance(holdout, (int, float)) and 0 <= holdout < 0.9):
        raise InputError(f"holdout: expected a fraction in [0, 0.9), got {holdout!r}")
    if not (isinstance(rotation_weight, (int, float)) and rotation_weight > 0):
        raise InputError(
            f"rotation_weight: expected a positive number [m/rad], got {rotation_weight!r}"
        )
    m = len(Q)
    order = np.random.default_rng(seed).permutation(m)
    n_out = int(round(holdout * m))
    test, fit = np.sort(order[:n_out]), np.sort(order[n_out:])
    model = Model.of(robot)
    per_pose = 6 if poses else 3
    if per_pose * len(fit) < model.size // 2:
        raise InputError(
            f"Q: {len(fit)} fit poses give {per_pose * len(fit)} equations for up to {model.size} "
            f"parameters; expected at least {model.size // (2 * per_pose) + 1} (30–50 recommended)"
        )

    def residual(x, idx):
        T = model.robot_at(x).fk(Q[idx])
        r = T[:, :3, 3] - meas[idx, :3, 3] if poses else T[:, :3, 3] - meas[idx]
        if not poses:
            return r.reshape(-1)
        from scipy.spatial.transform import Rotation

        R = T[:, :3, :3] @ np.swapaxes(meas[idx, :3, :3], 1, 2)
        w = Rotation.from_matrix(R).as_rotvec() * rotation_weight
        return np.concatenate([r, w], axis=1).reshape(-1)

    def jac_full(x, idx):
        J = model.jacobian(model.robot_at(x), Q[idx])
        if poses:
            J[:, 3:] *= rotation_weight
            return J.reshape(-1, model.size)
        return J[:, :3].reshape(-1, model.size)

    scale = np.where(model.angular, max(robot.reach, 1e-3), 1.0)
    x0 = np.zeros(model.size)
    J0 = jac_full(x0, fit) * scale
    kept = _select(J0, _priority(model, robot))
    s = np.linalg.svd(J0[:, kept], compute_uv=False)
    condition = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    if condition > 1e4:
        warnings.warn(
            f"identify: the fitted parameters are poorly determined (condition {condition:.3g}): "
            "measure more poses spread over the joint ranges",
            CalibrationWarning,
            stacklevel=2,
        )

    def full(z):
        x = np.zeros(model.size)
        x[kept] = z
        return x

    from scipy.optimize import least_squares

    sol = least_squares(
        lambda z: residual(full(z), fit),
        np.zeros(len(kept)),
        jac=lambda z: jac_full(full(z), fit)[:, kept],
        method="lm",
        x_scale=1.0 / scale[kept],
        xtol=1e-12,
        ftol=1e-12,
    )
    x = full(sol.x)
    corrected = model.robot_at(x).replace(
        source=f"{robot.source} · identified from {len(fit)} poses".strip(" ·")
    )

    def rms(xv, idx):
        if len(idx) == 0:
            return None
        r = residual(xv, idx).reshape(len(idx), per_pose)[:, :3]
        return float(np.sqrt(np.mean(np.sum(r**2, axis=1))))

    dof = max(sol.fun.size - len(kept), 1)
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * float(sol.fun @ sol.fun) / dof
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        std = np.full(len(kept), np.inf)
    everything = np.arange(m)
    errors = np.linalg.norm(residual(x, everything).reshape(m, per_pose)[:, :3], axis=1)
    return IdentifyResult(
        robot=corrected,
        parameters=tuple(model.names[i] for i in kept),
        delta=sol.x.copy(),
        dropped=tuple(model.names[i] for i in range(model.size) if i not in kept),
        condition=condition,
        rms_before=rms(x0, fit),
        rms_after=rms(x, fit),
        holdout_rms_before=rms(x0, test),
        holdout_rms_after=rms(x, test),
        residuals=errors,
        holdout=test,
        std=std,
    )
