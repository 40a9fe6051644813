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
# # Design rules in numbers: how much bow a pattern tolerates, how wide a bonding guide
#
# The thesis ends with guidelines in prose: cavities lower the apparent adhesion energy
# Eac = Ea·wc/w (Ch. V, within 10 %), a bow costs El = 2 D b²/R⁴ (IV.16), and a trench
# stops the front when the plate does not come back into adhesion range beyond it
# (waviness, docs/physics.md §6). `bondlab design`'s static screen turns them into
# numbers in milliseconds; one 1D simulation on each side of a margin confirms it
# (`bondlab.design.confirm`). Everything here is on the thesis beam (table II.2: 2R =
# 200 mm, w = 20 mm, D = 5.55 J, Ea = 40 mJ/m²) with its weight, and the pattern masks
# of model/masks.

# %%
import dataclasses
import math

import numpy as np
import pandas as pd
from IPython.display import display

from bondlab.design import screen, substrate_of
from bondlab.design.command import load_target, with_substrate
from bondlab.design.confirm import confirm_margin
from bondlab.design.margin import margin
from bondlab.design.path import BeamPath
from bondlab.design.substrate import Substrate
from bondlab.params import Cavity, Scene

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

# %% [markdown]
# ## 1. The largest bow a pattern tolerates
#
# The screen's bow margin, bisected from a flat substrate: the largest bow b at which
# the front still sweeps the whole beam. Without the plate's weight it is the closed
# form El = Eac(min), b = R² sqrt(Eac_min / (2D)) (IV.16 with Eac = Ea·wc_min/w); the
# weight of the free plate beyond the front relieves part of the cost (the screen's
# front cost), most where the narrowest bonded width is far from the far edge.

# %%
rows = []
for name in ("thesis_beam", "tournament_B1", "tournament_B2", "tournament_B3",
             "tournament_B6", "tournament_B7", "triangle"):
    scene = load_target(name)
    path = BeamPath(scene)
    R, D, Ea = scene.plate.R, scene.plate.D, scene.adhesion.Ea
    wc_min = float(path.bonded_width(np.linspace(0, path.length, 4001)[:-1]).min())
    flat = Substrate(shape="flat", R=R)
    m = margin("bow", scene, flat, Ea, path)
    Eac_min = Ea * wc_min / path.width
    rows.append({"pattern": name, "wc_min_over_w": wc_min / path.width,
                 "Eac_min_mJ_m2": Eac_min * 1e3,
                 "b_max_um": m["critical"] * 1e6,
                 "b_max_weightless_um": R**2 * math.sqrt(Eac_min / (2 * D)) * 1e6})
tolerance = pd.DataFrame(rows)
display(tolerance.round(3))

# %% [markdown]
# The rule: the tolerated bow goes as the square root of the narrowest bonded fraction,
# b_max = R² sqrt(Ea·(wc_min/w) / (2D)). A flat beam takes 600 µm (its binding point is
# the far edge, where the weight relieves nothing); the tournament beams with 25, 50 and
# 70 % cavities take 523, 428 and 332 µm (B6 and B7 as B2 and B3: the margin sees the
# bonded fraction, not the stripes' count), and the triangle, down to 10 % at its base,
# 197 µm — 190 µm without the weight: its base is 30 mm from the far edge, where the
# weight of the free plate still carries a little of the cost.
#
# One dynamic confirmation (1D, coarse cells, the triangle's cavities as Eac = Ea·wc/w):
# a run just inside the margin must bond fully, one just outside must stop.

# %%
scene = with_substrate(load_target("triangle"), 100e-6, None, None)
sub = substrate_of(scene)
m = margin("bow", scene, sub, scene.adhesion.Ea)
check = confirm_margin("bow", scene, sub, m, model="1d", cells_per_zone=1.5)
print(f"triangle: b_max = {m['critical'] * 1e6:.1f} um; confirmation at "
      f"± {check['delta_rel']:.0%}:")
for side in ("safe", "fail"):
    c = check[side]
    stop = "bonds fully" if c["dynamic_bonds_fully"] else f"stops at {c['x_final_m'] * 1e3:.1f} mm"
    print(f"  {side}: b = {c['value'] * 1e6:.1f} um -> simulation {stop}, "
          f"{c['cpu_s']:.1f} s CPU")
print("confirmed:", check["confirmed"])

# %% [markdown]
# ## 2. The narrowest bonding guide that lets a trench be crossed
#
# A trench across the whole width stops the front on a wavy substrate when the plate,
# leaving the trench's near edge along the substrate's tangent, is still more than 3β
# above it at the far edge (bondlab.design.trench). A *bonding guide* is a bonded lane of
# width wg left across the trench, centred on the beam: the front then never leaves the
# surface, and the trench becomes a stretch of low Eac = Ea·wg/w that must still pay
# the front's elastic cost there. The narrowest guide is wg = w · max El / Ea over the
# trench; the screen bisects it, and the closed form checks it.
#
# A 3 mm trench at x = 140 mm (on the dome half of one period of waviness, n = 1).


# %%
def trench_scene(wg: float, x1: float = 0.14, ell: float = 3e-3) -> Scene:
    """The thesis beam with a trench interrupted by a bonded guide of width wg."""
    base = Scene()
    w = base.plate.width
    lo = Cavity(kind="rect", x0=x1, x1=x1 + ell, y0=-math.inf, y1=0.5 * (w - wg),
                depth=0.75e-6)
    hi = Cavity(kind="rect", x0=x1, x1=x1 + ell, y0=0.5 * (w + wg), y1=math.inf,
                depth=0.75e-6)
    cav = (lo, hi) if wg > 0 else (dataclasses.replace(lo, y1=math.inf),)
    return dataclasses.replace(base, name=f"guide_{wg * 1e3:g}mm", cavities=cav)


def crosses(wg: float, a: float) -> bool:
    sc = with_substrate(trench_scene(wg), None, f"{a},1", None)
    return screen(sc, substrate_of(sc)).verdict.bonds_fully


def narrowest_guide(a: float, tol: float = 1e-6) -> float:
    """Smallest wg (m) at which the screen lets the front cross (0: no guide needed)."""
    if crosses(0.0, a):
        return 0.0
    lo, hi = 0.0, Scene().plate.width
    if not crosses(hi * (1 - 1e-9), a):
        return math.nan
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if crosses(mid, a) else (mid, hi)
    return hi


rows = []
for a_um in (10, 20, 40, 60, 80, 100):
    a = a_um * 1e-6
    sc = with_substrate(trench_scene(1e-3), None, f"{a},1", None)
    sub, p = substrate_of(sc), sc.plate
    x = np.linspace(0.14, 0.143, 301)
    cost = sub.front_cost(x, p.D, -sc.G, p.length).max()
    rows.append({"a_um": a_um, "full_trench_crossed": crosses(0.0, a),
                 "guide_mm": narrowest_guide(a) * 1e3,
                 "closed_form_mm": p.width * cost / sc.adhesion.Ea * 1e3})
guides = pd.DataFrame(rows)
display(guides.round(3))

# %% [markdown]
# At 10 µm of waviness the plate comes back into range after the 3 mm trench by itself;
# from 20 µm on a guide is needed, and its width grows as the square of the amplitude
# (El ∝ a² k⁴): 0.29 mm at 20 µm, 1.6 mm at 40 µm, 3.9 mm at 60 µm, 11.6 mm at 100 µm.
# The bisected and the closed-form widths agree to the bisection tolerance (1 µm).

# %%
assert np.allclose(guides.guide_mm[guides.guide_mm > 0],
                   guides.closed_form_mm[guides.guide_mm > 0], atol=2e-3)
assert check["confirmed"]
print("design rules computed; the margin confirmed by the simulation")
