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
# # Adhesion energy from a stopped front, with its budget
#
# A front stopped on a 310 µm blade (DCB test): the unbonded length L = Lc + a + b is
# read from the picture, then E = 3 Ee tw³ tb² / (16 L⁴) (I.3) with its error budget
# (thesis III.3.2), and L(t) → Ea(t) for pictures taken at several times.

# %%

import numpy as np
from IPython.display import display

from bondlab.energy import energy_budget, energy_series, plot_energy_series
from bondlab.synth.blade import render_stopped_front
from bondlab.vision.unbonded import measure_unbonded

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

stopped = render_stopped_front(0.0625, tb_m=310e-6, b_m=1e-3, mm_per_px=0.05, rows=60,
                               supersample=1, rng=1)
measured = measure_unbonded(stopped.image, mm_per_px=0.05, tb=310e-6, b=1e-3)
print(f"Lc = {measured.Lc * 1e3:.2f} mm, a = {measured.a * 1e3:.2f} mm, "
      f"L = {measured.L * 1e3:.2f} ± {measured.L_u * 1e3:.2f} mm (truth 62.50 mm)")

# %% [markdown]
# ## The budget: linear worst case (the thesis's 10.7 %) and GUM root-sum-square

# %%
for method in ("linear", "rss"):
    budget = energy_budget(method, tb=310e-6, Lc=measured.Lc, Lc_u=0.5e-3, a=measured.a,
                           a_u=0.1 * measured.a, b=1e-3, b_u=50e-6)
    print(f"{method}: E = {budget.energy * 1e3:.1f} mJ/m² ± {budget.u_rel * 100:.1f} %")
display(budget.table)

# %% [markdown]
# ## L(t) → Ea(t)

# %%
t_s = np.array([60.0, 600.0, 6000.0])
L_m = np.array([0.0720, 0.0679, 0.0640])
series = energy_series(t_s, L_m, 310e-6)
ax = plot_energy_series(series, label="Ea from L (I.3)")
display(ax.figure)
display(series)
