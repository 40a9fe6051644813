"""Matplotlib figures of model results (Agg backend, written atomically as PNG)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bondlab._files import atomic_write

__all__ = ["save_figure", "save_simulation_figure"]


def save_figure(fig, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure to PNG through a temp file, then close it."""
    out = atomic_write(Path(path), lambda p: fig.savefig(p, dpi=dpi, format="png"))
    plt.close(fig)
    return out


def save_simulation_figure(result, path: str | Path) -> Path:
    """Front position x(t) with the steady fit, and gap profiles near the front.

    Parameters
    ----------
    result : bondlab.sim.result.SimulationResult
    path : str or Path
        PNG file to write.
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    t = result.front["t_s"].to_numpy()
    x = result.front["x_front_m"].to_numpy()
    ax1.plot(t, x * 1e3, lw=1.5, label="front (|g − z0| < 15 nm)")
    if result.velocity_m_s is not None:
        t0, t1 = result.window_s
        sel = (t >= t0) & (t <= t1)
        if sel.any():
            c = np.polyfit(t[sel], x[sel], 1)
            ax1.plot(t[sel], np.polyval(c, t[sel]) * 1e3, "--",
                     label=f"fit {result.velocity_m_s * 1e3:.3f} mm/s")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("front position (mm)")
    ax1.set_title(f"{result.scene.name}: {result.status}")
    ax1.legend()
    prof = result.profiles
    if len(prof):
        for t_s, grp in prof.groupby("t_s"):
            ax2.semilogy(grp["x_m"] * 1e3, np.maximum(grp["gap_m"], 1e-10) * 1e6,
                         lw=1, label=f"{t_s:.2f} s")
        ax2.set_xlabel("x (mm)")
        ax2.set_ylabel("gap (µm)")
        ax2.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return save_figure(fig, path)
