"""Former home of the closed-form IK kernels: now `dharm.kernels.closed_form`.

The names below keep working for code that imported them from here.
"""

from dharm.kernels.closed_form.select import (  # noqa: F401
    BAD_POSE,
    OK,
    PER_VALUE,
    SPHERICAL_6R,
    SRS_7R_PSI,
    SRS_7R_Q3,
    UR_6R,
)
from dharm.kernels.closed_form.solvers import solve, solve_batch  # noqa: F401
from dharm.kernels.closed_form.spherical import spherical_6r  # noqa: F401
from dharm.kernels.closed_form.srs import srs_7r, srs_7r_psi  # noqa: F401
from dharm.kernels.closed_form.subproblems import (  # noqa: F401
    ELBOW_SINGULAR,
    SHOULDER_SINGULAR,
    WRIST_SINGULAR,
    wrap,
)
from dharm.kernels.closed_form.ur import ur_6r  # noqa: F401
