"""The S17B3 spacer experiment (thesis V.5): the screen's prediction bands.

A flat top beam carrying the triangle cavity (wc from 20 mm at the vertex to 2 mm at the
base), Ea = 30 mJ/m², bonds onto a bottom beam clamped over a spacer of height H = 200,
350, 400, 500 µm. The bottom beam's bow b lies somewhere in [H/3, H] (the plastic support
gives way; docs/physics.md §6). For each H, :func:`spacer_bands` screens b over that band
and says whether and where the front stops, and the bonded width wc there.

Two geometries of the bottom beam (eqs. IV.14/IV.15 on each branch):

* ``SCENE``: what the scene files ``model/scenes/S17B3_H*.toml`` express — the clamp at the
  start edge, the spacer at x = Rb = 90 mm, the bottom beam flat (s = b) after it;
* ``BENCH``: Fig. IV.31 as the thesis describes the Ch. V set-up — the spacer at x = 85 mm,
  the bottom beam clamped at both ends, Rb = 9 cm on each side (so at x = −5 mm and
  x = 175 mm: ASSUMED, the clamp positions are not given), the profile coming back down
  after the spacer;
* ``PAIR``: the bottom beam as a deformable wafer (the thesis wafer, two-plate model),
  clamped at the start edge and at the far edge (x = 200 mm) and lifted by b at the spacer
  (x = 85 mm), as the simulator's ``support = "spacer"`` holds it; its shape, and the cost
  of the front on it, come from :mod:`bondlab.design.clamped`, not from IV.14.

The thesis observed: no stop at H = 200 µm; a stop before the spacer at 500 µm; a stop
after it at 350 and 400 µm. These bands are a prediction, not fitted to that.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from bondlab.design.clamped import ClampedBottom
from bondlab.design.path import BeamPath
from bondlab.design.screen import screen
from bondlab.design.substrate import Substrate
from bondlab.params import Plate, Scene

__all__ = ["BENCH", "H_VALUES", "PAIR", "SCENE", "outcome", "spacer_bands", "summarise_bands"]

#: The scene files' spacer: clamp at x = 0, spacer at x = Rb = 90 mm, flat after it.
SCENE = Substrate(shape="spacer", Rb=0.09, x_spacer=0.09, far_clamp=False)
#: The Ch. V bench: spacer at 85 mm, clamped at both ends, Rb = 9 cm each side (assumed).
BENCH = Substrate(shape="spacer", Rb=0.09, x_spacer=0.085, far_clamp=True)
#: A deformable bottom wafer (the thesis plate's D) clamped at 0 and 200 mm, lifted at 85 mm.
PAIR = Substrate(shape="flat", clamped=ClampedBottom(D_b=Plate().D, length=Plate().length,
                                                     spacer_x=0.085))
#: The spacer heights of sample S17B3, m.
H_VALUES = (200e-6, 350e-6, 400e-6, 500e-6)


def outcome(stop_x: float | None, x_spacer: float) -> str:
    """Classify a stop: ``bonds fully``, ``no start`` (x = 0), ``before`` / ``after`` the spacer."""
    if stop_x is None:
        return "bonds fully"
    if stop_x <= 0.0:
        return "no start (x = 0)"
    return "stops before the spacer" if stop_x < x_spacer else "stops after the spacer"


def spacer_bands(scene: Scene, geometry: Substrate, H_values=H_VALUES, Ea: float = 0.030,
                 samples: int = 61) -> pd.DataFrame:
    """Screen every H and b in [H/3, H]: stop x, wc there and the outcome.

    Parameters
    ----------
    scene : Scene
        The top beam with its triangle cavity (e.g. ``S17B3_H200``; its bow is replaced).
    geometry : Substrate
        :data:`SCENE`, :data:`BENCH` or :data:`PAIR` (its bow, or its spacer's lift,
        is replaced by each b).
    H_values : sequence of float
        Spacer heights, m.
    Ea : float
        Adhesion energy, J m⁻².
    samples : int
        Values of b per band, from H/3 to H.

    Returns
    -------
    DataFrame
        One row per (H, b): ``H_m``, ``b_m``, ``bonds_fully``, ``stop_x_m`` (NaN: bonds
        fully), ``wc_at_stop_m``, ``outcome``, ``robust`` (same verdict over Eac ± 10 %).
    """
    path = BeamPath(scene)
    geometry = dataclasses.replace(geometry, R=scene.plate.R)
    rows = []
    for H in H_values:
        for b in np.linspace(H / 3.0, H, samples):
            res = screen(scene, geometry.with_deviation(float(b)), Ea=Ea, path=path)
            x = res.verdict.stop_x
            rows.append({"H_m": H, "b_m": float(b), "bonds_fully": x is None,
                         "stop_x_m": np.nan if x is None else x,
                         "wc_at_stop_m": np.nan if x is None else float(path.bonded_width(x)),
                         "outcome": outcome(x, geometry.x_spacer), "robust": res.robust})
    return pd.DataFrame(rows)


def summarise_bands(bands: pd.DataFrame) -> pd.DataFrame:
    """One row per (H, outcome): the b range, the stop x range and the wc range, m."""
    out = []
    for (H, what), grp in bands.groupby(["H_m", "outcome"], sort=False):
        out.append({"H_m": H, "outcome": what, "b_min_m": grp["b_m"].min(),
                    "b_max_m": grp["b_m"].max(), "stop_x_min_m": grp["stop_x_m"].min(),
                    "stop_x_max_m": grp["stop_x_m"].max(),
                    "wc_min_m": grp["wc_at_stop_m"].min(),
                    "wc_max_m": grp["wc_at_stop_m"].max()})
    return pd.DataFrame(out)
