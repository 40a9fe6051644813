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
# # Bonding over a bow: why the front is faster or slower (1D)
#
# The thesis says the elastic cost of bending the plate onto a bowed bottom wafer,
# El = 2 D b²/R⁴ (IV.16), is paid out of the adhesion energy, so the front should go as
# a flat one with Ea − El: v/v_flat = ((Ea − El)/Ea)^(5/4) (v ∝ Ea^(5/4), IV.1). The
# simulator's energy audit (docs/physics.md §3) says where the adhesion work of each run
# really goes: the bending energy stored, the plate's weight coming down, and the air's
# viscous dissipation, which is what drives the front. Short and coarse runs here (1D,
# 1.5 cells per adhesive zone, 3 s) so that the notebook runs in seconds; the full table
# (3 cells, 5 s, both starts, 2D) is `python bench/bow.py --2d --markdown`.

# %%
import numpy as np
import pandas as pd
from IPython.display import display

from bondlab.laws import bow_elastic_energy
from bondlab.params import load_scene
from bondlab.sim.run import Resolution, simulate_1d

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

base = load_scene("thesis_beam_1d", ["run.t_end=3.0"])
rows = []
for g in (9.81, 0.0):
    for b in (0.0, 200e-6, 400e-6):
        s = base.with_overrides([f"gravity.g={g}", "substrate.shape=bow", f"substrate.bow={b}"])
        r = simulate_1d(s, Resolution.for_scene(s, 1.5), error_estimate=False)
        a = r.energy_audit
        x = r.front["x_front_m"].to_numpy()
        t = r.front["t_s"].to_numpy()
        bonded = float(x[-1] - np.interp(a["t_start_s"], t, x))  # m of bonded length
        El = float(bow_elastic_energy(b, s.plate.R, s.plate.D))
        rows.append({"g": g, "b_um": b * 1e6, "v_mm_s": r.velocity_m_s * 1e3,
                     "law": ((s.adhesion.Ea - El) / s.adhesion.Ea) ** 1.25,
                     "bending_per_area": a["bending_energy_J_per_m"] / bonded,
                     "weight_per_area": -a["gravitational_potential_J_per_m"] / bonded,
                     "drive_per_area": a["viscous_dissipation_J_per_m"] / bonded,
                     "residual_rel": a["residual_rel"]})
table = pd.DataFrame(rows)
flat = table[table.b_um == 0].set_index("g")
table["v_ratio"] = table.v_mm_s / table.g.map(flat.v_mm_s)
table["drive_law"] = (table.drive_per_area / table.g.map(flat.drive_per_area)) ** 1.25
table["channel"] = table.v_ratio / table.drive_law
display(table.round(4))

# %% [markdown]
# Reading the table (energies in J/m² of bonded plate, Ea = 0.04):
#
# * Without gravity the bending cost is El (0.0178 J/m² at 400 µm, 44 % of Ea) and the
#   drive left for the air follows the Ea − El law (`drive_law` ≈ `law`); the front is
#   nevertheless faster than the law (`channel` > 1): over the dome the gap ahead of the
#   front opens faster, so the same drive pushes the air out at a higher velocity.
# * With gravity the plate's weight coming down onto the dome pays back more than the
#   bending cost (`weight_per_area`), and the front is faster than on a flat wafer. (This
#   audit covers the whole run, start included, where the straight plate first falls onto
#   the dome; `bench/bow.py` audits the steady part alone.)
# * The audit closes (`residual_rel` under 1 % even at these coarse cells), so these are
#   the run's own numbers, not a fit.

# %%
worst = table.residual_rel.max()
print(f"largest audit residual: {worst:.2e} of the adhesion work")

# %% [markdown]
# ## A deformable bottom wafer (the two-plate model, 1D and 2D)
#
# With `[substrate] deformable = true` the bottom wafer bends too (bondlab.sim.pair,
# bondlab.sim.pair2d): the gap is u_top − u_bottom, and the bottom wafer feels −p, −Matt
# and its own weight on its support (clamped at both ends, over a spacer, free, or lying
# on a chuck). The
# audit then counts both wafers' bending. The runs are minutes long, so they are in
# `bench/bow.py` rather than here:
#
# * `python bench/bow.py --pair2d --bows 0 --t-end 3 --cells 1.5 --markdown` (and
#   `--bows 100`, `200`, `400`): the 2D thesis beam onto a bowed bottom wafer as thick as
#   itself, clamped at both ends in its natural shape. At 400 µm the bottom wafer takes
#   part of the bending (26 % of Ea is stored, against 35 % on a fixed bow), the weight
#   pays 18 %, and the front is 1.06× the flat pair's.
# * `python bench/bow.py --spacer --cells 1.5 --markdown` (one `--heights` each, in
#   parallel): Tab. IV.4's spacer bench in 1D (a flat bottom wafer as thick as the top
#   one, clamped at both ends, lifted by a rigid spacer of height H at 85 mm, Ea =
#   56 mJ/m², conformed start). A rigid spacer (b = H) stops the front before the spacer
#   (at 81, 76 and 72 mm for H = 350, 450, 600 µm, the Ea − El law's verdict); at the
#   thesis's b ≈ H/3 (117, 150, 200 µm) it runs at 1.02, 1.01 and 0.98× the flat pair:
#   the two wafers' bending (3–12 % of Ea) is largely paid back by the weight (3–6 %).
#   The measured fronts (32–43 mm/s at every H) thus point at the compliant support.
# * `python bench/bow.py --chuck --2d --cells 1.5 --t-end 3 --markdown` (and `--chuck
#   --cells 3` for 1D): the same bowed bottom wafer lying on a chuck
#   (`substrate.support = "chuck"`). The two wafers' weight presses it flat, so the top
#   plate hardly bends onto a dome: in 2D v(b) = 1, 1.017, 1.023 and 1.033× flat at b =
#   0, 100, 200 and 400 µm, bending within ±0.7 % of Ea, where the fixed dome's Ea − El
#   law falls to 0.48 (1D: within 5 %).
