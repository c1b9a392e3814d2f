"""`Guard`: one servo cycle at a time, on the options of `GuardOptions`.

See `dharm.motion.guard` for what a cycle does. Everything numeric in a cycle happens in
one compiled call (`dharm.kernels.control.guard.guard_step`) on one Jacobian; this
module checks the inputs, keeps the state between cycles and builds the `GuardStep`.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import MISSING, fields, replace

import numpy as np

from dharm.errors import InputError, ShapeError
from dharm.motion.guard.options import GuardOptions
from dharm.motion.guard.recovery import Recovery
from dharm.motion.guard.result import STATES, GuardStep
from dharm.motion.guard.step_back import StepBack, plan_step_back
from dharm.motion.path import check_positive
from dharm.se3 import as_real_array, check_finite
from dharm.singularity.thresholds import CRITICAL, WARNING, State

__all__ = ["Guard"]


class _Option:
    # A `Guard` attribute that reads the `GuardOptions` field of its name (one source of
    # truth: the options); `writable` ones set it through `dataclasses.replace`, which
    # checks the new value as the options were checked.
    def __init__(self, doc: str, *, writable: bool = False):
        self.__doc__ = doc
        self.writable = writable

    def __set_name__(self, owner, name: str) -> None:
        self.name = name

    def __get__(self, guard, owner=None):
        return self if guard is None else getattr(guard._options, self.name)

    def __set__(self, guard, value) -> None:
        if not self.writable:
            raise AttributeError(f"Guard.{self.name} is read-only (make a new Guard)")
        guard._options = replace(guard._options, **{self.name: value})


class Guard:
    """The real-time singularity guard for one robot (see `dharm.motion.guard`).

    ``Guard(robot, **options)``: the keyword-only options are the fields of
    `GuardOptions` (documented there; the signature is theirs), checked once;
    `Guard.from_options(robot, options)` takes a ready `GuardOptions`.

    Raises:
        InputError: an unknown option, an option out of range or naming an unknown joint.
    """

    def __init__(self, robot, **options):
        try:
            checked = GuardOptions(**options)
        except TypeError:
            unknown = sorted(set(options) - set(GuardOptions.names()))
            raise InputError(
                f"Guard: unknown option(s) {unknown}; expected options {list(GuardOptions.names())}"
            ) from None
        self._setup(robot, checked)

    @classmethod
    def from_options(cls, robot, options: GuardOptions) -> Guard:
        """Return a guard for `robot` with ready `options` (a `GuardOptions`)."""
        if not isinstance(options, GuardOptions):
            raise InputError(f"options: expected a GuardOptions, got {type(options).__name__}")
        guard = cls.__new__(cls)
        guard._setup(robot, options)
        return guard

    def _setup(self, robot, options: GuardOptions) -> None:
        from dharm.kernels.control import guard as kernel
        from dharm.kernels.control.options import guard_state

        self._robot = robot
        self._options = options
        self._resolved = options.resolve(robot)
        self._k = kernel
        self.on_cycle = options.on_cycle
        self._recovery = Recovery() if options.recovery == "step_back" else None
        self._s = guard_state()  # the state carried between cycles, and the last findings
        self._qd = np.zeros(robot.n)
        self._prev = np.zeros(robot.n)  # the command the latency prediction starts from
        self._masks: dict = {}  # GUARD_STATE.frozen code -> (frozen names, gain factors)

    # ------------------------------------------------------------------ settings
    @property
    def robot(self):
        """The robot guarded."""
        return self._robot

    @property
    def options(self) -> GuardOptions:
        """The guard's `GuardOptions`."""
        return self._options

    thresholds = _Option("The `Thresholds` the states are classified with.")
    latency = _Option("The bus delay the configuration is predicted over [s].")
    gain_scale = _Option("The gain factor given to frozen joints in critical [-].")
    recovery = _Option('What the guard does in critical: "freeze" or "step_back" (at once).')
    step_back_after = _Option(
        "Critical cycles before a step-back is recommended (settable).", writable=True
    )

    @property
    def elbow(self) -> int | None:
        """0-based index of the joint `step_back` bends (None: no bend)."""
        return self._resolved.elbow

    @property
    def step_back_distance(self) -> float:
        """How far a step-back retreats along the tool's −x [m]."""
        return self._options.step_back[0]

    @step_back_distance.setter
    def step_back_distance(self, value: float) -> None:
        self._options = replace(self._options, step_back=(value, self.step_back_angle))

    @property
    def step_back_angle(self) -> float:
        """How far a step-back bends the elbow [rad]."""
        return self._options.step_back[1]

    @step_back_angle.setter
    def step_back_angle(self, value: float) -> None:
        self._options = replace(self._options, step_back=(self.step_back_distance, value))

    # ------------------------------------------------------------------ state
    @property
    def state(self) -> State:
        """The current `State`: NORMAL, WARNING or CRITICAL (equal to its label)."""
        return STATES[int(self._s[0]["state"])]

    @property
    def critical_cycles(self) -> int:
        """Consecutive cycles spent critical so far (0 when not critical)."""
        return int(self._s[0]["critical"])

    def reset(self) -> None:
        """Forget the state, the critical count and the previous command (a fresh start)."""
        from dharm.kernels.control.options import guard_state

        self._s[:] = guard_state()
        self._prev[:] = 0.0
        if self._recovery is not None:
            self._recovery.reset()

    # ------------------------------------------------------------------ cycle
    def step(self, q, v_desired, dt: float, *, qd=None) -> GuardStep:
        """Return the guarded joint velocities for one servo cycle.

        Args:
            q: (n,) the joints read now [rad, m].
            v_desired: (6,) the wanted tool twist [vx vy vz wx wy wz] in base axes
                [m/s, rad/s].
            dt: the servo period [s].
            qd: (n,) measured joint velocities for the latency prediction [rad/s, m/s]
                (default the previous command).

        Returns:
            A `GuardStep`.

        Raises:
            ShapeError, InputError: wrong shapes, NaN, infinite, huge (beyond ±1e150) or
                masked values, or dt ≤ 0; the guard's state is then left unchanged.
        """
        robot = self._robot
        n = robot.n
        q = _vector(q, n, "q")
        v = _vector(v_desired, 6, "v_desired")
        prev = self._prev if qd is None else _vector(qd, n, "qd")
        if not (isinstance(dt, (float, int)) and 0 < dt < math.inf) or isinstance(dt, bool):
            dt = check_positive(dt, name="dt", unit="s")
        k, r = self._k, self._resolved
        status = k.guard_step(
            robot.F, robot.joint_codes, r.pairs, q, prev, v, float(dt), r.record,
            robot.qd_max, robot.qlim, r.freeze, self._s, self._qd,
        )  # fmt: skip
        if status != k.OK:
            _refuse(status == k.OVERFLOW, (("q", q), ("v_desired", v), ("qd", prev)), qd)
        state, critical, frozen, _pair, sigma, cond, manip, P, damping, scale = self._s.item()
        target = None
        if self._recovery is not None:
            target, moving = self._recovery.command(
                self.step_back, q, state, float(dt), robot.qd_max, self._qd
            )
            if target is not None:
                scale, frozen = moving, k.FROZEN_NONE
        self._prev[:] = self._qd
        qd_out = self._qd.copy()
        qd_out.flags.writeable = False
        names, gains = self._masks.get(frozen) or self._mask_entry(frozen)
        if target is not None:
            action = "step_back"
        elif state == CRITICAL:
            if critical > self._options.step_back_after:
                action = "step_back"
            else:
                action = "freeze" if names else "damp"
        else:
            action = "damp" if state == WARNING else "none"
        result = GuardStep(
            qd_out, STATES[state], sigma, cond, manip, P, gains, names, action, damping, scale,
            target,
        )  # fmt: skip
        if self.on_cycle is not None:
            self.on_cycle(result)
        return result

    def _mask_entry(self, frozen: int):
        # Names and gain factors of one `GUARD_STATE.frozen` code, made once and shared.
        if frozen == self._k.FROZEN_MASK:
            mask = self._resolved.freeze
        else:
            mask = np.arange(self._robot.n) == frozen  # FROZEN_NONE matches no joint
        names = tuple(name for name, f in zip(self._robot.joint_names, mask, strict=True) if f)
        gains = np.where(mask, self.gain_scale, 1.0)
        gains.flags.writeable = False
        self._masks[frozen] = (names, gains)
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
        Levenberg–Marquardt kernel) and the remaining joints put the tool at the
        retreated position, keeping its orientation as well as they can: position
        weighted far above orientation (so a near-singular wrist is not whipped for the
        last fraction of a degree), then the position polished exactly. When that solve
        cannot bring the tool within 1 µm of the retreated position (an arm that cannot
        hold the position with the elbow fixed, a pose out of reach) the single-joint
        fallback bends the elbow alone (method "elbow only"). The target is clipped into
        the joint limits. The manoeuvre follows the source material's recovery recipe
        (`dharm.motion.guard.step_back`); it is a suggestion to move to, not a guarantee
        of leaving the singularity.
        """
        q = _vector(q, self._robot.n, "q")
        check_finite(q, name="q")
        return plan_step_back(
            self._robot,
            q,
            distance=self.step_back_distance,
            angle=self.step_back_angle,
            elbow=self.elbow,
        )


def _signature() -> inspect.Signature:
    # Guard(robot, **options)'s signature: the fields of GuardOptions, keyword-only, so
    # help() and inspect show the real options while the dataclass stays their one home.
    P = inspect.Parameter
    params = [P("self", P.POSITIONAL_OR_KEYWORD), P("robot", P.POSITIONAL_OR_KEYWORD)]
    for f in fields(GuardOptions):
        default = f.default_factory() if f.default is MISSING else f.default
        params.append(P(f.name, P.KEYWORD_ONLY, default=default, annotation=f.type))
    return inspect.Signature(params)


Guard.__init__.__signature__ = _signature()


def _refuse(overflow: bool, named, qd_given) -> None:
    # Name the input a guard cycle refused (nothing was changed).
    from dharm.kernels.control.guard import HUGE

    named = [(name, a) for name, a in named if not (name == "qd" and qd_given is None)]
    for name, a in named:
        check_finite(a, name=name)
    for name, a in named:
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
