"""Default numbers of the self-motion kernels, importable without loading numba.

`dharm.kernels.nullspace` uses them and re-exports them; option classes above the
kernels (`dharm.motion.controllers.TrackOptions`, `dharm.singularity.Thresholds`) and the
IK's note on a failure near a singularity (`dharm.ik.diagnose`, which sits below
`dharm.singularity`) take their defaults from here.
"""

#: Default state thresholds on the parallel index P [-]: warning about 18°, critical 8°.
P_WARNING = 0.95
P_CRITICAL = 0.99
#: Default state thresholds on σ_min [m/rad and rad/rad mixed].
SIGMA_WARNING = 0.02
SIGMA_CRITICAL = 0.005

#: Default activation of the alignment objective: watched pairs with |cos| above it
#: (about 26°) push the self-motion; the warning threshold 0.95 is 18°, critical 8°.
P_ON = 0.9
#: Default share of each joint's speed limit the self-motion may use.
SPEED_SHARE = 0.5
#: Default cap of the gradient step [rad per unit of slope] when following a path.
GRADIENT_GAIN = 0.1
