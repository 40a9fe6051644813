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
# # bondlab quickstart
#
# A scene, its closed-form laws and the cheapest adequate model; then a synthetic IR
# recording, tracked to a front velocity. Everything is SI inside; names carry units.

# %%
import tempfile
from pathlib import Path

import numpy as np

from bondlab.compare import choose_model, predict_scene
from bondlab.io import open_sequence
from bondlab.laws import scene_laws
from bondlab.params import load_scene
from bondlab.synth import WaveSpec, render_sequence
from bondlab.vision.track import front_velocity, track_fronts

np.seterr(all="raise")  # floating-point trouble is an error, as in the tests

# %% [markdown]
# ## The thesis beam (table II.2) and its laws

# %%
scene = load_scene("thesis_beam")
laws = scene_laws(scene)
print(f"v1D = {laws['v1D_m_s'] * 1e3:.2f} mm/s, 2D law at w = 2 cm: "
      f"{laws['v2D_m_s'] * 1e3:.2f} mm/s, d = {laws['d_m'] * 1e3:.2f} mm")

# %% [markdown]
# ## Which model answers this scene, at what cost?

# %%
choice, prediction = predict_scene(scene)
print(choice.model, "-", choice.reason)
print(f"v = {prediction.velocity_m_s * 1e3:.2f} mm/s, predicted cost "
      f"{choice.predicted_cost_s:.1g} s")
bowed = scene.with_overrides(["substrate.shape='bow'", "substrate.bow=30e-6"])
print(choose_model(bowed).reason)

# %% [markdown]
# ## A synthetic recording, tracked

# %%
folder = Path(tempfile.mkdtemp()) / "wave"
truth = render_sequence(WaveSpec(shape=(48, 200), n_frames=12, velocity_m_s=0.02,
                                 px_per_mm_x=5.0, supersample=1), folder)
with open_sequence(folder, px_per_mm=5.0) as seq:
    track = track_fronts(seq)
velocity = front_velocity(track)
print(velocity.status, f"{velocity.velocity_m_s * 1e3:.3f} ± "
      f"{velocity.velocity_u_m_s * 1e3:.3f} mm/s (truth {truth['velocity_m_s'] * 1e3} mm/s)")
assert abs(velocity.velocity_m_s - truth["velocity_m_s"]) < 0.01 * truth["velocity_m_s"]
