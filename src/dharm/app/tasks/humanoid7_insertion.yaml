# Built-in task: humanoid7 pushes a battery pack straight down into a slot, its elbow
# straightening almost fully on the way.
#
# Geometry (base frame: z up, J1 the vertical base-yaw axis, shoulder J2 0.10 m up):
# - start [0, 80, 0, -20, 0, 80, 0] deg keeps the arm in the x-z plane (J1 = J3 = J5 =
#   J7 = 0): upper arm pitched 80 deg forward from vertical, elbow bent 20 deg (elbow up),
#   wrist pitched so that the hand points straight down (J2 - J4 + J6 = 180 deg).
#   Flange at (0.5613, 0, 0.0252) m, wrist centre 0.08 m above it at shoulder height
#   (0.0052 m above the J2 axis), 0.5614 m from the shoulder.
# - the tool adds a 0.05 m gripper + pack along the hand axis: the TCP (the pack's
#   bottom face) starts at (0.5613, 0, -0.0248) m, pointing down (rpy 180, 0, 0).
# - the motion: approach 0.06 m down at 0.05 m/s, then insert 0.04 m further at
#   0.02 m/s, orientation fixed. The wrist centre moves on the same vertical line, so its
#   distance from the shoulder grows from 0.5614 m towards the stretched-arm length
#   0.30 + 0.27 = 0.57 m and the elbow J4 opens from -20 deg to -5.7 deg at the end.
#   The stretched elbow (J4 = 0, a rank loss of the arm) lies 4.2 mm below the end of
#   the insertion: the path ends just short of it.
# - measured (IK along the path from `start`, TCP moving from z -0.0248 to -0.1248 m):
#   P of the elbow pair J3-J5 (|cos J4|) 0.940 at the start, past 0.95 at t = 1.48 s
#   (0.046 m down), past 0.99 at t = 5.04 s (0.096 m down), 0.995 at the end;
#   sigma_min 0.040 at the start, below 0.02 at t = 4.71 s (0.091 m down), 0.0115 at
#   the end (condition 46 -> 159). Screening should flag the insertion.
# - no replanning can undo that alignment on this path (self-motion does not bend the
#   elbow, a detour moves the pack off its slot axis): `dharm check humanoid7_insertion`
#   reports it not safe (about 0.9 s past P 0.99) and advises moving the slot about
#   0.75 mm towards the shoulder, the smallest shift a screen confirms.
name: humanoid7_insertion
description: "humanoid7 pushes a battery pack 0.10 m straight down into a slot; the elbow straightens from -20 deg to -5.7 deg, 4 mm short of the stretched-elbow singularity (J4 = 0)."
robot: humanoid7
tool: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}
units: {length: m, angle: deg}
start: [0, 80, 0, -20, 0, 80, 0]
servo_period: 0.001
timing: minjerk
path:
  - {name: approach, type: line, by: {xyz: [0, 0, -0.06]}, speed: 0.05}
  - {name: insert, type: line, by: {xyz: [0, 0, -0.04]}, speed: 0.02}
thresholds: {p_warning: 0.95, p_critical: 0.99, sigma_warning: 0.02, sigma_critical: 0.005}
strategy: auto
controller: guarded
