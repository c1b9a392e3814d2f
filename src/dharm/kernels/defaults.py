"""Default numbers of the self-motion kernels, importable without loading numba.

`dharm.kernels.nullspace` uses them and re-exports them; option classes above the
kernels (`dharm.motion.controllers.TrackOptions`) take their defaults from here.
"""

#: Default activation of the alignment objective: watched pairs with |cos| above it
#: (about 26°) push the self-motion; the warning threshold 0.95 is 18°, critical 8°.
P_ON = 0.9
#: Default share of each joint's speed limit the self-motion may use.
SPEED_SHARE = 0.5
#: Default cap of the gradient step [rad per unit of slope] when following a path.
GRADIENT_GAIN = 0.1
