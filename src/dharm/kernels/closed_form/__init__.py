"""Closed-form inverse kinematics on the canonical chain (numba): every solution.

Three families, each written directly on the fixed transforms ``F`` (offsets, joint
directions, base and tool are already folded in), one file each:

- `spherical` (``SPHERICAL_6R``, Pieper): axes 4, 5, 6 meet in one point, axes 2 ∥ 3.
- `ur` (``UR_6R``): axes 2 ∥ 3 ∥ 4, axes 5 and 6 meet (UR-type offset wrist).
- `srs` (``SRS_7R_Q3``, ``SRS_7R_PSI``): axes 1, 2, 3 meet at the shoulder, 5, 6, 7 at
  the wrist; the redundancy is a free parameter, joint 3's angle or the arm angle ψ.

They are assembled from the sub-problems of `subproblems`. `geo` is a small per-robot
array of constants found once from the geometry (points fixed in the tool frame and in
joint frames), see `dharm.ik.analytic`. `select` verifies the raw candidates by FK,
removes duplicates and adds the 2π-shifted copies inside the limits; `nearest` picks the
reading nearest a reference; `solvers` holds the compiled entry points.
"""
