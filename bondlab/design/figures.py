"""``bondlab design --out``: the mask with the front's isochrones and the stop, Eac(x), El(x).

With the dynamic tier the mask carries the simulated front at equal time steps
(:data:`ISOCHRONES` of them from the start to the end of the run): the front on every row
across the beam from a 2D run, a straight front across it from a 1D run; the simulated
stop is a red cross, the screen's a red line. The ``front`` table (``t_s``,
``x_front_m``; 2D: ``lines`` too, ``t_s``, ``y_m``, ``x_front_m``) is written beside the
``path``, ``zones`` and ``features`` tables.

Figures are built on :class:`matplotlib.figure.Figure` objects (no pyplot, no backend
change) and written atomically; tables go through :func:`bondlab._files.write_table`
(CSV and Parquet).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle

from bondlab._files import atomic_write, write_table
from bondlab.design.screen import ScreenResult
from bondlab.masks import cavity_shapes
from bondlab.params import Scene

__all__ = ["ISOCHRONES", "draw_isochrones", "screen_figure", "write_design_outputs"]

#: Isochrones drawn on the mask (equal time steps).
ISOCHRONES = 10


def _draw_mask(ax, scene: Scene, width: float) -> None:
    """Cavities in the beam plane (mm), clipped to the beam."""
    ax.add_patch(Rectangle((0, 0), scene.plate.length * 1e3, width * 1e3, fill=False, lw=1))
    for cav in scene.cavities:
        rects, polys = cavity_shapes(cav)
        for x0, x1, y0, y1 in rects:
            y0, y1 = max(y0, 0.0), min(y1, width)
            ax.add_patch(Rectangle((x0 * 1e3, y0 * 1e3), (x1 - x0) * 1e3, (y1 - y0) * 1e3,
                                   color="tab:gray", lw=0))
        for xs, ys in polys:
            ax.add_patch(Polygon([(x * 1e3, y * 1e3) for x, y in zip(xs, ys, strict=True)],
                                 closed=True, color="tab:gray", lw=0))
    ax.set_xlim(0, scene.plate.length * 1e3)
    ax.set_ylim(0, width * 1e3)
    ax.set_ylabel("y (mm)")


def draw_isochrones(ax, dyn, width: float) -> list[float]:
    """The simulated front at :data:`ISOCHRONES` equal time steps on the mask (mm); times."""
    import numpy as np

    t_last = float(dyn.front["t_s"].iloc[-1])
    times = np.linspace(0.0, t_last, ISOCHRONES + 1)[1:]
    cmap = matplotlib.colormaps["viridis"]
    for k, t in enumerate(times):
        color = cmap(k / max(len(times) - 1, 1))
        if dyn.lines is not None:
            lines = dyn.lines
            tk = lines["t_s"].unique()
            near = tk[np.argmin(np.abs(tk - t))]
            row = lines[lines["t_s"] == near]
            ax.plot(row["x_front_m"] * 1e3, row["y_m"] * 1e3, color=color, lw=1)
        else:
            x = float(np.interp(t, dyn.front["t_s"], dyn.front["x_front_m"]))
            ax.plot([x * 1e3, x * 1e3], [0, width * 1e3], color=color, lw=1)
    ax.text(0.99, 0.02, f"isochrones every {times[0]:.3g} s ({dyn.model})",
            transform=ax.transAxes, ha="right", va="bottom", fontsize=7)
    if dyn.stop_x is not None:
        ax.plot([dyn.stop_x * 1e3], [0.5 * width * 1e3], "x", color="tab:red", ms=9, mew=2)
    return [float(t) for t in times]


def screen_figure(res: ScreenResult, scene: Scene, dyn=None) -> Figure:
    """The mask (top; with the dynamic run's isochrones) and Eac(x), El(x) (bottom)."""
    fig = Figure(figsize=(10, 6))
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[1, 2])
    width = res.path.width
    _draw_mask(ax1, scene, width)
    stop_x = res.verdict.stop_x  # None: bonds fully
    title = "bonds fully" if stop_x is None else f"stops at x = {stop_x * 1e3:.2f} mm"
    title = f"{scene.name}: {title} (static screen)"
    if dyn is not None:
        draw_isochrones(ax1, dyn, width)
        sim = ("bonds fully" if dyn.bonds_fully else "undecided" if dyn.bonds_fully is None
               else f"stops at x = {dyn.stop_x * 1e3:.2f} mm")
        title += f"; simulation ({dyn.model}): {sim}"
    ax1.set_title(title, fontsize=10)
    x_mm = res.x * 1e3
    ax2.plot(x_mm, res.Eac * 1e3, lw=1.5, label="Eac = Ea·wc/w")
    ax2.fill_between(x_mm, res.Eac * 0.9e3, res.Eac * 1.1e3, alpha=0.2, lw=0,
                     label="Eac ± 10 % (Ch. V)")
    ax2.plot(x_mm, res.El * 1e3, lw=1.5, label=f"El at the front ({res.substrate.label})")
    for t in res.trenches:
        ax2.axvspan(t.x1 * 1e3, t.x2 * 1e3, color="tab:gray", alpha=0.4, lw=0)
    if stop_x is not None:
        for ax in (ax1, ax2):
            ax.axvline(stop_x * 1e3, color="tab:red", lw=1.2)
        ax2.plot([stop_x * 1e3], [float(res.path.apparent_energy(res.Ea, stop_x)) * 1e3],
                 "o", color="tab:red", label="stop (screen)")
    ax2.set_xlabel("x along the path (mm)")
    ax2.set_ylabel("energy (mJ/m²)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    return fig


def write_design_outputs(res: ScreenResult, scene: Scene, record: dict, out_dir: Path,
                         dyn=None) -> list:
    """Write ``design.png`` and the ``path``, ``zones``, ``features`` tables (and with a
    dynamic run ``front``, 2D ``lines``); return the paths."""
    fig = screen_figure(res, scene, dyn)
    png = atomic_write(Path(out_dir) / "design.png",
                       lambda p: fig.savefig(p, dpi=120, format="png"))
    path = pd.DataFrame({"x_m": res.x, "wc_m": res.wc, "Eac_J_m2": res.Eac,
                         "El_J_m2": res.El})
    written = [png, *write_table(path, out_dir, "path")]
    zone_cols = ["x0_m", "x1_m", "wc_start_m", "wc_end_m", "bonded_ratio_start",
                 "bonded_ratio_end", "Eac_min_J_m2", "El_max_J_m2", "reached", "velocity_m_s"]
    feat_cols = ["kind", "x1_m", "x2_m", "width_m", "substrate_drop_m", "gravity_sag_m",
                 "gap_m", "range_m", "rebonds", "reached", "arrival_s", "crossing_time_s",
                 "stall_s"]
    for stem, rows, cols in (("zones", record["zones"], zone_cols),
                             ("features", record["features"], feat_cols)):
        df = pd.DataFrame(rows, columns=cols)
        for c in ("velocity_m_s", "arrival_s", "crossing_time_s", "stall_s", "wc_start_m",
                  "wc_end_m"):
            if c in df:  # dynamic-tier columns: empty when not computed, typed for Parquet
                df[c] = df[c].astype("float64")
        written += write_table(df, out_dir, stem)
    if dyn is not None:
        written += write_table(dyn.front.reset_index(drop=True), out_dir, "front")
        if dyn.lines is not None:
            written += write_table(dyn.lines.reset_index(drop=True), out_dir, "lines")
    return written
