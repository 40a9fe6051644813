"""``bondlab design --out``: the mask with the stop point, Eac(x) and El(x), and the tables.

Figures are built on :class:`matplotlib.figure.Figure` objects (no pyplot, no backend
change) and written atomically; tables go through :func:`bondlab._files.write_table`
(CSV and Parquet).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle

from bondlab._files import atomic_write, write_table
from bondlab.design.screen import ScreenResult
from bondlab.masks import cavity_shapes
from bondlab.params import Scene

__all__ = ["screen_figure", "write_design_outputs"]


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


def screen_figure(res: ScreenResult, scene: Scene) -> Figure:
    """The mask (top) and Eac(x), El(x) along the path (bottom), with the stop point."""
    fig = Figure(figsize=(10, 6))
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[1, 2])
    width = res.path.width
    _draw_mask(ax1, scene, width)
    v = res.verdict
    title = "bonds fully" if v.bonds_fully else f"stops at x = {v.stop_x * 1e3:.2f} mm"
    ax1.set_title(f"{scene.name}: {title} (static screen)")
    x_mm = res.x * 1e3
    ax2.plot(x_mm, res.Eac * 1e3, lw=1.5, label="Eac = Ea·wc/w")
    ax2.fill_between(x_mm, res.Eac * 0.9e3, res.Eac * 1.1e3, alpha=0.2, lw=0,
                     label="Eac ± 10 % (Ch. V)")
    ax2.plot(x_mm, res.El * 1e3, lw=1.5, label=f"El ({res.substrate.label})")
    for t in res.trenches:
        ax2.axvspan(t.x1 * 1e3, t.x2 * 1e3, color="tab:gray", alpha=0.4, lw=0)
    if not v.bonds_fully:
        for ax in (ax1, ax2):
            ax.axvline(v.stop_x * 1e3, color="tab:red", lw=1.2)
        ax2.plot([v.stop_x * 1e3], [float(res.path.apparent_energy(res.Ea, v.stop_x)) * 1e3],
                 "o", color="tab:red", label="stop")
    ax2.set_xlabel("x along the path (mm)")
    ax2.set_ylabel("energy (mJ/m²)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    return fig


def write_design_outputs(res: ScreenResult, scene: Scene, record: dict, out_dir: Path) -> list:
    """Write ``design.png`` and the ``path``, ``zones``, ``features`` tables; return paths."""
    fig = screen_figure(res, scene)
    png = atomic_write(Path(out_dir) / "design.png",
                       lambda p: fig.savefig(p, dpi=120, format="png"))
    path = pd.DataFrame({"x_m": res.x, "wc_m": res.wc, "Eac_J_m2": res.Eac,
                         "El_J_m2": res.El})
    written = [png, *write_table(path, out_dir, "path")]
    zone_cols = ["x0_m", "x1_m", "wc_start_m", "wc_end_m", "bonded_ratio_start",
                 "bonded_ratio_end", "Eac_min_J_m2", "El_max_J_m2", "reached", "velocity_m_s"]
    feat_cols = ["kind", "x1_m", "x2_m", "width_m", "substrate_drop_m", "gravity_sag_m",
                 "gap_m", "range_m", "rebonds", "reached", "crossing_time_s", "stall_s"]
    for stem, rows, cols in (("zones", record["zones"], zone_cols),
                             ("features", record["features"], feat_cols)):
        df = pd.DataFrame(rows, columns=cols)
        for c in ("velocity_m_s", "crossing_time_s", "stall_s", "wc_start_m", "wc_end_m"):
            if c in df:  # dynamic-tier columns: empty (not computed), typed for Parquet
                df[c] = df[c].astype("float64")
        written += write_table(df, out_dir, stem)
    return written
