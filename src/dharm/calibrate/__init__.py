"""Calibration from measurements: the tool centre point (pivot) and the arm's parameters.

- `tcp(flange_poses)`: the tool offset from flange poses that touch one fixed point;
- `identify(robot, Q, measured)`: DH parameters, joint zero offsets, base and tool from
  joint readings and measured tool positions or poses (least squares).
"""

from dharm.calibrate.identify import IdentifyResult, identify
from dharm.calibrate.tcp import TCPResult, tcp

__all__ = ["IdentifyResult", "TCPResult", "identify", "tcp"]
