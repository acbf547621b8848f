# %% [markdown]
# # cpr_sim quick start
#
# Solve the default RFRFR robot, look at its stability, flood a small joint-space
# map and follow a motor ramp with the reference model. Every cell runs in a
# notebook (Jupyter, VS Code: the `# %%` markers) or as a plain script; figures
# are `matplotlib.figure.Figure` objects, displayed by the notebook and saved
# only when asked. `tests/test_examples.py` runs this file.

# %%
import numpy as np

from cpr_sim import load_robot
from cpr_sim.energy import analyse, build_model, solve_fgsp

robot = load_robot()                            # the default robot file (paper prototype)
model = build_model(robot, variant="spatial")   # or "planar"
eq = solve_fgsp(model, np.radians([-40.0, -140.0]))
assert eq.success, eq.message                   # a failed solve says why (eq.status, eq.message)
eq

# %%
a = analyse(eq)            # stability (reduced Hessian), Type-1 / Type-2 / leg singularities, strain
a

# %%
from cpr_sim.plots.chains import plot_equilibrium

fig = plot_equilibrium(eq)   # a Figure; plot_equilibrium(eq, "shape.svg") also writes a file
fig

# %% [markdown]
# ## A small joint-space map
# A coarse 15 × 15 flood of the default joint-space window (the CLI's
# `cpr-sim workspace --space js --grid 200` draws the paper's Fig. 6/7).

# %%
from matplotlib.figure import Figure

from cpr_sim.maps import compute_map
from cpr_sim.maps.flood import FloodSettings, default_grid
from cpr_sim.plots.maps import draw_map

GRID = 15
wmap = compute_map(model, default_grid("js", GRID), workers=1, settings=FloodSettings(progress=False))
fig = Figure(figsize=(5.5, 5))
draw_map(fig.subplots(), wmap, title=f"spatial model, JS {GRID} x {GRID}")
fig

# %% [markdown]
# ## A motor ramp
# Open the clamps symmetrically from (−50, −130)° towards (90, −270)°: the
# reference model reports where stability is lost (TL, out of plane).

# %%
from cpr_sim.energy.ramp import run_ramp
from cpr_sim.plots.history import plot_history
from cpr_sim.ramps import Ramp

ramp = Ramp.from_degrees((-50.0, -130.0), (90.0, -270.0), steps=35)
history = run_ramp(robot, ramp, progress=False)
print(history.status, "-", history.message)
plot_history(history)
