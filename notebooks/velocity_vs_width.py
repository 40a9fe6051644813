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
# # Velocity vs width against the 2D law (IV.6)
#
# A small synthetic campaign: beams of three widths, two cycles each, whose true
# velocities follow the 2D law at Ea + 24 mJ/m² (the thesis's offset) with 4 % scatter.
# The batch tracks them; the comparison fits the offset back, with its uncertainty.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from bondlab.batch import run_batch
from bondlab.compare import FreeParameter, calibrate, measurements_from_samples, sweep
from bondlab.params import load_scene
from bondlab.report.plots import plot_velocity_vs_width
from bondlab.synth.campaign import render_campaign

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

work = Path(tempfile.mkdtemp())
truth = render_campaign(work / "campaign", samples=[(0.01, 0.04), (0.02, 0.04), (0.04, 0.04)],
                        cycles=2, blade_times_s=(), n_frames=10, seed=5)
batch = run_batch(work / "campaign", work / "out", workers=1)
display(batch.samples[["sample", "n_cycles", "velocity_m_s", "velocity_u_m_s"]])

# %% [markdown]
# ## Fit the Ea offset

# %%
base = load_scene("thesis_beam")
fit = calibrate(measurements_from_samples(batch.samples, base),
                [FreeParameter("adhesion.Ea", "offset")])
offset = fit.values["adhesion.Ea_offset"]
print(f"offset = {offset * 1e3:.1f} ± {fit.uncertainties['adhesion.Ea_offset'] * 1e3:.1f} "
      f"mJ/m² (truth {truth['offset_J_m2'] * 1e3:.0f}), chi2/dof = {fit.chi2_red:.2f}")
display(fit.residuals)

# %% [markdown]
# ## The models over the widths (law; cached by scene digest)

# %%
fitted = base.with_overrides([f"adhesion.Ea={0.04 + offset!r}"])
models = sweep(fitted, "plate.width", [0.01, 0.02, 0.04], workers=1, cache_dir=work / "cache")
# bondlab's plots draw into the axes they are given (``ax=``) and return the Figure; here
# pyplot makes the axes, so the notebook shows the figure inline.
fig, ax = plt.subplots(figsize=(8.4, 4.2))
plot_velocity_vs_width(batch.samples, base, offset_J_m2=offset, sweep=models, ax=ax)
fig.tight_layout()
