"""Pictures of the arm and its risk: 3-D arm plots, sweeps, animations, map and profile plots.

matplotlib (and plotly, for the HTML report) load inside the functions, so importing
this package stays cheap.
"""

from dharm.viz.animation import animate
from dharm.viz.arm import plot_robot, plot_sweep

__all__ = ["animate", "plot_robot", "plot_sweep"]
