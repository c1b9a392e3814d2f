# Built-in default task: a KUKA LBR iiwa 14 carries a part 0.40 m up and across, tool
# orientation fixed, at a peak tool speed of 0.5 m/s.
#
# What it shows, in one run (figures from `dharm check iiwa14_transfer`):
# - the straight line drives the wrist through J6 = 0, where J5 and J7 line up
#   (P = 1.0000): the screen flags the plan unsafe ahead of time, 0.58 s before the
#   first critical sample;
# - a plain pseudo-inverse tracking the plan (the baseline) needs J3 at about 1.45x
#   its speed limit (100 deg/s) to get through;
# - null-space replanning (self-motion of the redundant seventh axis, the tool exactly
#   on the path) keeps J6 away from 0: the executed plan stays below P 0.95 after the
#   start, within every joint speed limit, on the path to well under 0.1 mm; verdict safe.
name: iiwa14_transfer
description: "iiwa14 carries a part 0.40 m up and across at 0.5 m/s, orientation fixed; the straight line passes the wrist alignment J5 || J7 (J6 = 0) that a plain pseudo-inverse crosses at 1.45x the J3 speed limit; null-space replanning keeps the tool on the line and the wrist clear."
robot: iiwa14
units: {length: m, angle: deg}
start: [-25, 60, 32, -87, 20, -20, -16]
servo_period: 0.001
timing: minjerk
path:
  - {name: transfer, type: line, by: {xyz: [0.05, 0.09, 0.39]}, speed: 0.5}
thresholds: {p_warning: 0.95, p_critical: 0.99, sigma_warning: 0.02, sigma_critical: 0.005}
strategy: auto
controller: guarded
