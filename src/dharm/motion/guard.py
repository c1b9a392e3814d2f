"""The real-time guard: bounded joint velocities near singularities, one servo cycle at a time.

A user's own servo loop (1 kHz) calls `Guard.step` with the joints it reads and the tool
twist it wants; the guard answers with joint velocities that stay bounded, a state and
the singularity figures. Per cycle:

1. Predict where the arm will be when the command lands: q + q̇_prev·latency (bus delay),
   q̇_prev the previous command (or the measured joint speed, `step(…, qd=…)`).
2. Evaluate σ_min, condition, manipulability and the parallel index P there and classify
   normal / warning / critical with hysteresis: a state is entered when a figure passes
   its `Thresholds` value (P ≥ 0.95 or σ_min ≤ 0.02 for warning, P ≥ 0.99 or σ_min ≤ 0.005
   for critical by default) and left only once every figure is back beyond a band
   (`hysteresis=(0.02, 1.2)`: P below 0.93 / 0.97, σ_min above 1.2 × the threshold).
3. Solve for q̇: normal — task-weighted damped least squares with a small damping
   (`damping_min`); warning — damping scheduled by σ_min, rising smoothly from 0 at
   `sigma_damping` to `damping` at σ_min = 0; critical — the same with the joint that
   whips frozen (q̇ = 0), the others solving the task alone. By default that is the
   later joint of the aligned watched pair (J6 of a UR or Puma wrist at J5 = 0, J7 of an
   S-R-S wrist at J6 = 0, J5 of a stretched S-R-S elbow): at the alignment its column
   duplicates its partner's, so holding it removes the ill-conditioned direction, while
   the joints between — the elbow, the wrist's middle joint — keep holding the position
   (as in seed 000 §3.3). `freeze=[…]` names the joints instead; `[]` freezes none.
4. Always keep the limits: joints at a position limit do not move further, and q̇ is
   scaled uniformly (direction kept) so that every |q̇_i| ≤ q̇max_i.

Recovery. With the default ``recovery="freeze"`` the guard keeps freezing, and when
critical persists for more than `step_back_after` cycles the step recommends
``action == "step_back"``. With ``recovery="step_back"`` the guard steps back at once:
on entering critical it plans `Guard.plan_step_back` — the tool retreats along its own
−x axis (2 mm) with the elbow bent further (5°), solved by the Levenberg–Marquardt kernel
with the elbow held — and commands the joints towards that target (at most half their
speed limits) until they are there; when that solve cannot hold the tool's position
it falls back to moving the elbow alone.

Bad input — NaN or infinite values, values beyond ±1e150 (whose products overflow, e.g.
``np.full(6, 1e307)``), a masked array with masked entries, or an input for which the
solution does not come out finite — raises InputError naming the argument and leaves
the guard's state (state, critical count, previous command) untouched: the next step
works as if the bad one had not been made. Everything numeric in a cycle happens in one
compiled call (`dharm.kernels.control.guard_step`) on one Jacobian.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from dharm._repr import short_repr
from dharm.errors import InputError, ShapeError
from dharm.motion.path import check_positive
from dharm.motion.step_back import AUTO, STEP_BACK, StepBack, elbow_index, plan_step_back
from dharm.motion.tracking import DAMPING, TASK_WEIGHTS, check_task_weights, watched_pairs
from dharm.se3 import as_real_array, check_finite
from dharm.singularity.thresholds import State

__all__ = ["STATES", "Guard", "GuardStep", "PrintLogger", "StepBack", "print_logger"]

#: The guard's states, indexed by the state code (0, 1, 2); each equals its label.
STATES = (State.NORMAL, State.WARNING, State.CRITICAL)
#: Default smallest damping [m] (the normal state's).
DAMPING_MIN = 1e-3
#: Default hysteresis: (band below the P thresholds [-], factor above the σ thresholds [-]).
HYSTERESIS = (0.02, 1.2)
#: Default number of consecutive critical cycles before a step-back is recommended.
STEP_BACK_AFTER = 50
#: Default per-joint gain factor for frozen joints in critical.
GAIN_SCALE = 0.3
#: Recovery behaviours in critical.
RECOVERIES = ("freeze", "step_back")
#: Share of each joint's speed limit a step-back moves at [-], and its feedback gain,
#: as a fraction of the servo rate (as `tracking.GAIN_PER_CYCLE`).
STEP_BACK_SPEED = 0.5
STEP_BACK_GAIN_PER_CYCLE = 0.1
#: A step-back target counts as reached within this joint distance [rad, m].
STEP_BACK_REACHED = 1e-4


@dataclass(frozen=True, slots=True)
class GuardStep:
    """What the guard says for one cycle.

    qd (n,) joint velocities to command [rad/s, m/s], finite and within the speed limits
    (read-only); state: a `State`, NORMAL, WARNING or CRITICAL (equal to its label
    "normal" | "warning" | "critical", as before); sigma_min, condition,
    manipulability, parallel_index: the figures at the predicted configuration;
    gain_scale (n,) factor for each joint's torque-loop gains (1.0, or the guard's
    `gain_scale` for frozen joints); frozen: names of the joints held still; action:
    "none" (normal), "damp" (warning, or critical with nothing to freeze), "freeze"
    (critical) or "step_back" (critical for more than `step_back_after` cycles:
    consider `Guard.step_back`; with ``recovery="step_back"``: stepping back now);
    damping: the λ used [m]; speed_scale: the uniform factor applied to keep the speed
    limits (1: none); target: the step-back joint target (n,) being moved to, or None.
    """

    __repr__ = short_repr

    qd: np.ndarray
    state: State
    sigma_min: float
    condition: float
    manipulability: float
    parallel_index: float
    gain_scale: np.ndarray
    frozen: tuple[str, ...]
    action: str
    damping: float
    speed_scale: float
    target: np.ndarray | None = None


class PrintLogger:
    """An `on_cycle` hook that writes the state, P and the condition number to a stream."""

    __slots__ = ("cycle", "every", "stream")

    def __init__(self, stream=None, every: int = 1):
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise InputError(f"every: expected a whole number of cycles ≥ 1, got {every!r}")
        self.stream = sys.stdout if stream is None else stream
        self.every = int(every)
        self.cycle = 0

    def __call__(self, step: GuardStep) -> None:
        if self.cycle % self.every == 0:
            frozen = f" frozen={','.join(step.frozen)}" if step.frozen else ""
            self.stream.write(
                f"cycle {self.cycle:7d} {step.state:8s} P={step.parallel_index:.4f} "
                f"cond={step.condition:.4g} sigma_min={step.sigma_min:.4g}{frozen}\n"
            )
        self.cycle += 1


def print_logger(stream=None, every: int = 1) -> PrintLogger:
    """Return an `on_cycle` hook printing P and the condition number every `every` cycles.

    `stream` defaults to sys.stdout (looked up when the logger is made).
    """
    return PrintLogger(stream, every)


class Guard:
    """The real-time singularity guard for one robot (see the module docstring).

    Options (keyword-only): thresholds (`dharm.singularity.Thresholds`); latency [s]
    (≥ 0, default 0); freeze: joint names to freeze in critical (default the rule above;
    [] freezes nothing); gain_scale (0.3) for frozen joints; recovery "freeze" (default)
    or "step_back" (step back at once on entering critical); step_back (distance [m],
    elbow angle [rad]) = (0.002, 5°); step_back_after (50 cycles); elbow: the joint the
    step-back bends (default J4 on arms with 7 or more joints, else J3; None: no bend);
    hysteresis (P band, σ factor) = (0.02, 1.2); task_weights (6,) [x y z rx ry rz]
    (default position first, as in `track`); damping [m] = 0.05 (largest, at σ_min = 0);
    damping_min [m] = 0.001 (always); sigma_damping [m/rad] (default twice
    thresholds.sigma_warning: where the scheduled damping starts); joints: the pairs P
    watches (default the model's); on_cycle: a callable receiving every `GuardStep`.
    """

    def __init__(
        self,
        robot,
        *,
        thresholds=None,
        latency: float = 0.0,
        freeze=None,
        gain_scale: float = GAIN_SCALE,
        step_back=STEP_BACK,
        step_back_after: int = STEP_BACK_AFTER,
        recovery: str = "freeze",
        elbow=AUTO,
        on_cycle=None,
        hysteresis=HYSTERESIS,
        task_weights=TASK_WEIGHTS,
        damping: float = DAMPING,
        damping_min: float = DAMPING_MIN,
        sigma_damping: float | None = None,
        joints=None,
    ):
        from dharm.kernels import control
        from dharm.singularity.thresholds import Thresholds

        th = Thresholds() if thresholds is None else thresholds
        if not isinstance(th, Thresholds):
            raise InputError(f"thresholds: expected a Thresholds, got {type(th).__name__}")
        if latency != 0:
            latency = check_positive(latency, name="latency", unit="s")
        gain_scale = check_positive(gain_scale, name="gain_scale", unit="-")
        if gain_scale > 1:
            raise InputError(f"gain_scale: expected a factor in (0, 1], got {gain_scale}")
        band, factor = _pair(hysteresis, "hysteresis", "(P band, σ factor)")
        if not (0 <= band < 1 and factor >= 1):
            raise InputError(
                f"hysteresis: expected a P band in [0, 1) and a σ factor ≥ 1, got {hysteresis!r}"
            )
        dist, angle = _pair(step_back, "step_back", "(distance [m], elbow angle [rad])")
        if dist < 0 or angle < 0:
            raise InputError(f"step_back: expected a distance and an angle ≥ 0, got {step_back!r}")
        if isinstance(step_back_after, bool) or not isinstance(step_back_after, (int, np.integer)):
            raise InputError(
                f"step_back_after: expected a number of cycles, got {step_back_after!r}"
            )
        if step_back_after < 0:
            raise InputError(f"step_back_after: expected ≥ 0 cycles, got {step_back_after}")
        if not (isinstance(recovery, str) and recovery in RECOVERIES):
            raise InputError(f"recovery: expected one of {list(RECOVERIES)}, got {recovery!r}")
        if on_cycle is not None and not callable(on_cycle):
            raise InputError(f"on_cycle: expected a callable or None, got {on_cycle!r}")
        damping = check_positive(damping, name="damping", unit="m")
        damping_min = check_positive(damping_min, name="damping_min", unit="m")
        sigma_damping = (
            2.0 * th.sigma_warning
            if sigma_damping is None
            else check_positive(sigma_damping, name="sigma_damping", unit="m/rad")
        )
        n = robot.n
        self._robot = robot
        self._thresholds = th
        self._latency = float(latency)
        self._gain_scale = gain_scale
        self._elbow = elbow_index(robot, elbow)
        self.step_back_distance = dist  # [m], read when `step_back` is called
        self.step_back_angle = angle  # [rad]
        self.step_back_after = int(step_back_after)  # [cycles], read every cycle
        self._recovery = recovery
        self._target = None  # the step-back target being moved to (recovery="step_back")
        self._stepped = False  # a step-back was made in this critical episode
        self.on_cycle = on_cycle
        self._k = control
        self._pairs = watched_pairs(robot, joints)
        self._freeze = np.zeros(n, dtype=np.bool_)
        if freeze is not None:
            if isinstance(freeze, str) or not hasattr(freeze, "__iter__"):
                raise InputError(f"freeze: expected a list of joint names, got {freeze!r}")
            for name in freeze:
                self._freeze[robot.joint_index(name)] = True
        p = np.zeros(control.GUARD_PARAMS)
        p[control.G_LATENCY] = self._latency
        p[control.G_LAMBDA_MIN] = damping_min
        p[control.G_LAMBDA_MAX] = damping
        p[control.G_SIGMA_DAMPING] = sigma_damping
        p[control.G_P_WARNING] = th.p_warning
        p[control.G_P_CRITICAL] = th.p_critical
        p[control.G_S_WARNING] = th.sigma_warning
        p[control.G_S_CRITICAL] = th.sigma_critical
        p[control.G_C_WARNING] = th.condition_warning or 0.0
        p[control.G_C_CRITICAL] = th.condition_critical or 0.0
        p[control.G_P_BAND] = band
        p[control.G_S_FACTOR] = factor
        p[control.G_RCOND] = 1e-12
        p[control.G_DEFAULT_FREEZE] = 1.0 if freeze is None else 0.0
        self._params = p
        self._sw = np.sqrt(check_task_weights(task_weights))
        self._io = np.zeros(2, dtype=np.int64)
        self._qd = np.zeros(n)
        self._frozen = np.zeros(n, dtype=np.bool_)
        self._out = np.zeros(control.GUARD_FIGURES)
        self._prev = np.zeros(n)  # the command the latency prediction starts from
        ones = np.ones(n)
        ones.flags.writeable = False
        self._masks = {bytes(n): ((), ones)}

    # ------------------------------------------------------------------ settings
    @property
    def robot(self):
        """The robot guarded."""
        return self._robot

    @property
    def thresholds(self):
        """The `Thresholds` the states are classified with."""
        return self._thresholds

    @property
    def latency(self) -> float:
        """The bus delay the configuration is predicted over [s]."""
        return self._latency

    @property
    def gain_scale(self) -> float:
        """The gain factor given to frozen joints in critical [-]."""
        return self._gain_scale

    @property
    def recovery(self) -> str:
        """What the guard does in critical: "freeze" or "step_back" (at once)."""
        return self._recovery

    @property
    def elbow(self) -> int | None:
        """0-based index of the joint `step_back` bends (None: no bend)."""
        return self._elbow

    # ------------------------------------------------------------------ state
    @property
    def state(self) -> State:
        """The current `State`: NORMAL, WARNING or CRITICAL (equal to its label)."""
        return STATES[int(self._io[0])]

    @property
    def critical_cycles(self) -> int:
        """Consecutive cycles spent critical so far (0 when not critical)."""
        return int(self._io[1])

    def reset(self) -> None:
        """Forget the state, the critical count and the previous command (a fresh start)."""
        self._io[:] = 0
        self._prev[:] = 0.0
        self._target = None
        self._stepped = False

    # ------------------------------------------------------------------ cycle
    def step(self, q, v_desired, dt: float, *, qd=None) -> GuardStep:
        """Return the guarded joint velocities for one servo cycle.

        q (n,) the joints read now [rad, m]; v_desired (6,) the wanted tool twist
        [vx vy vz wx wy wz] in base axes [m/s, rad/s]; dt the servo period [s]; qd (n,)
        optional measured joint velocities for the latency prediction (default the
        previous command). Raises ShapeError/InputError for wrong shapes, NaN, infinite,
        huge (beyond ±1e150) or masked values, or dt ≤ 0, and then changes nothing.
        """
        n = self.robot.n
        q = _vector(q, n, "q")
        v = _vector(v_desired, 6, "v_desired")
        prev = self._prev if qd is None else _vector(qd, n, "qd")
        if not (isinstance(dt, (float, int)) and 0 < dt < math.inf) or isinstance(dt, bool):
            dt = check_positive(dt, name="dt", unit="s")
        k = self._k
        status = k.guard_step(
            self.robot.F,
            self.robot.joint_codes,
            self._pairs,
            q,
            prev,
            v,
            float(dt),
            self._params,
            self._sw,
            self.robot.qd_max,
            self.robot.qlim,
            self._freeze,
            self._io,
            self._qd,
            self._frozen,
            self._out,
        )
        if status != k.OK:
            _refuse(status == k.OVERFLOW, (("q", q), ("v_desired", v), ("qd", prev)), qd)
        state = int(self._io[0])
        target = self._recovering(q, state, float(dt))
        out = self._out.tolist()
        self._prev[:] = self._qd
        qd_out = self._qd.copy()
        qd_out.flags.writeable = False
        key = self._frozen.tobytes()
        entry = self._masks.get(key)
        if entry is None:
            entry = self._mask_entry(key)
        if target is not None:
            action = "step_back"
        elif state == 2:
            if self._io[1] > self.step_back_after:
                action = "step_back"
            else:
                action = "freeze" if entry[0] else "damp"
        else:
            action = "damp" if state == 1 else "none"
        result = GuardStep(
            qd_out,
            STATES[state],
            out[0],
            out[1],
            out[2],
            out[3],
            entry[1],
            entry[0],
            action,
            out[4],
            out[5],
            target,
        )
        if self.on_cycle is not None:
            self.on_cycle(result)
        return result

    def _recovering(self, q, state: int, dt: float):
        # recovery="step_back": plan on entering critical (once per critical episode) and
        # overwrite the cycle's command with a move towards the target until it is reached.
        if self._recovery != "step_back":
            return None
        if state != 2 and self._target is None:
            self._stepped = False
        if state == 2 and self._target is None and not self._stepped:
            self._target = self.plan_step_back(q).q
            self._target.flags.writeable = False
            self._stepped = True
        target = self._target
        if target is None:
            return None
        gap = target - q
        if np.abs(gap).max() <= STEP_BACK_REACHED:
            self._target = None
            return None
        cmd = (STEP_BACK_GAIN_PER_CYCLE / dt) * gap
        ratio = float(np.max(np.abs(cmd) / self.robot.qd_max))
        if ratio > STEP_BACK_SPEED:
            cmd *= STEP_BACK_SPEED / ratio
        self._qd[:] = cmd
        self._frozen[:] = False
        self._out[self._k.O_SCALE] = min(1.0, STEP_BACK_SPEED / ratio) if ratio > 0 else 1.0
        return target

    def _mask_entry(self, key: bytes):
        mask = np.frombuffer(key, dtype=np.bool_)
        names = tuple(name for name, f in zip(self.robot.joint_names, mask, strict=True) if f)
        gains = np.where(mask, self.gain_scale, 1.0)
        gains.flags.writeable = False
        self._masks[key] = (names, gains)
        return names, gains

    # ------------------------------------------------------------------ step back
    def step_back(self, q) -> np.ndarray:
        """Return the joint target (n,) [rad, m] of `plan_step_back` (see there)."""
        return self.plan_step_back(q).q

    def plan_step_back(self, q) -> StepBack:
        """Plan a move that backs the tool away from a singularity; return a `StepBack`.

        The tool retreats `step_back` distance (2 mm) along its own −x axis (the x axis of
        T_base_tool(q)) and the elbow joint bends by the step-back angle (5°) towards
        folded, i.e. in the direction that brings the tool closer to the shoulder (J2's
        origin). The elbow's new value is held exactly (a joint mask of the one
        Levenberg–Marquardt kernel, `dharm.kernels.ik`) and the remaining joints put the
        tool at the retreated position, keeping its orientation as well as they can:
        position weighted far above orientation (so a near-singular wrist is not whipped
        for the last fraction of a degree), then the position polished exactly. When that
        solve cannot bring the tool within 1 µm of the retreated position (an arm that
        cannot hold the position with the elbow fixed, a pose out of reach) the
        single-joint fallback bends the elbow alone (method "elbow only"). The target is
        clipped into the joint limits. The manoeuvre follows the source material's
        recovery recipe (`dharm.motion.step_back`); it is a suggestion to move to, not a
        guarantee of leaving the singularity.
        """
        q = _vector(q, self.robot.n, "q")
        check_finite(q, name="q")
        return plan_step_back(
            self.robot,
            q,
            distance=self.step_back_distance,
            angle=self.step_back_angle,
            elbow=self.elbow,
        )


def _refuse(overflow: bool, named, qd_given) -> None:
    # Name the input a guard cycle refused (nothing was changed).
    for name, a in named:
        if name == "qd" and qd_given is None:
            continue
        check_finite(a, name=name)
    from dharm.kernels.control import HUGE

    for name, a in named:
        if name == "qd" and qd_given is None:
            continue
        big = np.flatnonzero(np.abs(a) > HUGE)
        if big.size:
            i = int(big[0])
            raise InputError(
                f"{name}[{i}] is {a[i]:.3g}: expected a magnitude ≤ {HUGE:g} "
                "(larger values overflow the guard's arithmetic)"
            )
    sizes = ", ".join(f"max |{name}| = {np.abs(a).max():.3g}" for name, a in named)
    raise InputError(
        f"v_desired: the guard's joint velocities overflow for this input ({sizes}); "
        "expected a twist a servo loop can command"
        if overflow
        else f"guard input refused ({sizes})"
    )


def _vector(x, size: int, name: str) -> np.ndarray:
    if isinstance(x, np.ma.MaskedArray):
        hidden = np.flatnonzero(np.ma.getmaskarray(x))
        if hidden.size:
            raise InputError(
                f"{name}[{int(hidden[0])}] is masked: expected plain numbers "
                "(fill or drop the masked entries before calling the guard)"
            )
        x = np.ma.getdata(x)
    a = x if type(x) is np.ndarray and x.dtype == np.float64 else as_real_array(x, name=name)
    if a.shape != (size,):
        raise ShapeError(f"{name}: expected shape ({size},), got shape {a.shape}")
    if not (a.flags.c_contiguous and a.flags.writeable):
        # One array type for the compiled kernel (a read-only or strided view would
        # compile a second specialisation).
        a = a.copy()
    return a


def _pair(value, name: str, what: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected two numbers {what}, got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(f"{name}: expected two finite numbers {what}, got {value!r}")
    return a, b
