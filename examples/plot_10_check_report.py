"""
The main job: a check and its report
====================================

`run_check` does what ``dharm check`` does: it screens the default task's path, replans
it, tracks the final plan and judges it against stated criteria; `write_outputs` writes
``report.json``, the self-contained ``report.html`` and the rest. Here the verdict's
criteria and the measures along the executed trajectory.
"""

import tempfile

import matplotlib.pyplot as plt
import numpy as np

import dharm
from dharm.app import resolve_task, run_check, write_outputs

result = run_check(resolve_task())  # the built-in default task
print("verdict:", result.verdict)
for c in result.criteria:
    print(f"  {'ok ' if c.ok else 'NOT'} {c.name}: {c.text}")
files = write_outputs(result, tempfile.mkdtemp())
print("wrote", ", ".join(f.name for f in files))

tr = result.trajectory
m = dharm.measures(result.task.robot, tr.q)
fig, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
axes[0].plot(tr.t, m.parallel_index)
axes[0].axhline(0.99, ls="--", color="r")
axes[0].set_ylabel("P")
axes[1].plot(tr.t[: len(tr.qd)], np.abs(tr.qd) / result.task.robot.qd_max)
axes[1].axhline(1.0, ls="--", color="k")
axes[1].set_ylabel("|q̇| / q̇max")
axes[1].set_xlabel("t [s]")
plt.tight_layout()
