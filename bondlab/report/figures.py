"""Figure plumbing (no pyplot state) and the figure of a model run.

The plumbing (:func:`axes_or_new`, :func:`save_figure`, :func:`close_figure`) lives in
:mod:`bondlab._figures`, below the layers, and is re-exported here. bondlab never selects
a matplotlib backend; every plotting function takes ``ax=`` (draw into the caller's axes)
and returns the Figure it drew on.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bondlab._figures import axes_or_new, close_figure, save_figure

__all__ = ["axes_or_new", "close_figure", "plot_simulation", "save_figure",
           "save_simulation_figure"]


def plot_simulation(result, ax=None):
    """Front position x(t) with the steady fit, and gap profiles near the front.

    Parameters
    ----------
    result : bondlab.sim.result.SimulationResult
    ax : pair of Axes, optional
        Axes for x(t) and for the profiles (a new two-panel figure when omitted).

    Returns
    -------
    Figure
    """
    own = ax is None
    fig, (ax1, ax2) = axes_or_new(ax, figsize=(11, 4), ncols=2)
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
    if own:
        fig.tight_layout()
    return fig


def save_simulation_figure(result, path: str | Path) -> Path:
    """Write :func:`plot_simulation` of a result to a PNG file (atomically).

    Parameters
    ----------
    result : bondlab.sim.result.SimulationResult
    path : str or Path
        PNG file to write.

    Returns
    -------
    Path
    """
    return save_figure(plot_simulation(result), path)
