# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Simulator convergence (1D, infinitely wide plate)
#
# The adhesive zone at the front is only ~0.3 mm long: coarse grids pin the front
# (docs/physics.md §5). Here a short run (1 s simulated) at three resolutions, each halving
# the cell size near the front, and the Richardson estimate of the converged velocity.
# (Short and coarse so that it runs in seconds; BENCHMARKS.md has the full study. At 1 s
# the front is still leaving its initiation transient, so its mean velocity over the fit
# window is above the steady v∞ of IV.2 — what converges here is the discretisation.)

# %%

import numpy as np
import pandas as pd
from IPython.display import display

from bondlab.laws import scene_laws
from bondlab.params import load_scene
from bondlab.sim.models import predict
from bondlab.sim.run import Resolution

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

scene = load_scene("thesis_beam_1d", ["run.t_end=1.0"])
rows = []
for cells in (0.75, 1.5, 3.0):
    res = Resolution.for_scene(scene, cells)
    p = predict(scene, "1d", resolution=res, error_estimate=False)
    rows.append({"cells_per_zone": cells, "h_m": res.h_fine, "velocity_m_s": p.velocity_m_s,
                 "wall_s": p.wall_s})
table = pd.DataFrame(rows)
display(table)

# %%
v = table["velocity_m_s"].to_numpy()
order = np.log2(abs(v[0] - v[1]) / abs(v[1] - v[2]))
v_extrapolated = v[2] + (v[2] - v[1]) / (2**order - 1)
print(f"observed order {order:.2f}; extrapolated v = {v_extrapolated * 1e3:.3f} mm/s; "
      f"v∞ = √2·v1D = {scene_laws(scene)['v_inf_m_s'] * 1e3:.3f} mm/s (IV.2, steady)")
