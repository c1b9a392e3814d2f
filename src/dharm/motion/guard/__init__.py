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
compiled call (`dharm.kernels.control.guard.guard_step`) on one Jacobian.

Modules: `options` (`GuardOptions`, checked once), `cycle` (`Guard`), `result`
(`GuardStep` and the printing hook), `recovery` (stepping back at once), `step_back`
(planning the step-back).
"""

from dharm.motion.guard.cycle import Guard
from dharm.motion.guard.options import (
    DAMPING_MIN,
    GAIN_SCALE,
    HYSTERESIS,
    RECOVERIES,
    STEP_BACK_AFTER,
    GuardOptions,
)
from dharm.motion.guard.recovery import (
    STEP_BACK_GAIN_PER_CYCLE,
    STEP_BACK_REACHED,
    STEP_BACK_SPEED,
)
from dharm.motion.guard.result import STATES, GuardStep, PrintLogger, print_logger
from dharm.motion.guard.step_back import StepBack

__all__ = [
    "DAMPING_MIN",
    "GAIN_SCALE",
    "HYSTERESIS",
    "RECOVERIES",
    "STATES",
    "STEP_BACK_AFTER",
    "STEP_BACK_GAIN_PER_CYCLE",
    "STEP_BACK_REACHED",
    "STEP_BACK_SPEED",
    "Guard",
    "GuardOptions",
    "GuardStep",
    "PrintLogger",
    "StepBack",
    "print_logger",
]
