"""Figure plumbing shared by every layer that draws (no pyplot state, no backend chosen).

bondlab never selects a matplotlib backend: figures are :class:`matplotlib.figure.Figure`
objects made directly (they render to PNG without any GUI backend), so importing bondlab in
a notebook leaves the user's backend alone. Every plotting function of bondlab takes
``ax=`` (draw into the caller's axes) and returns the Figure it drew on. This module sits
below the layers (vision, energy, report) so that each of them can use it.

Examples
--------
>>> fig, ax = axes_or_new(None, figsize=(3, 2))
>>> _ = ax.plot([0, 1], [0, 1])
>>> axes_or_new(ax)[0] is fig
True
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from bondlab._files import atomic_write

__all__ = ["axes_or_new", "close_figure", "save_figure", "write_png"]


def axes_or_new(ax=None, *, figsize=(6.4, 4.2), ncols: int = 1):
    """The figure and axes to draw on: the caller's ``ax``, or a new pyplot-free Figure.

    Parameters
    ----------
    ax : Axes or sequence of Axes, optional
        Axes to draw into (``ncols`` of them for a multi-panel figure).
    figsize : (float, float)
        Size in inches of a new figure.
    ncols : int
        Panels side by side in a new figure.

    Returns
    -------
    (Figure, Axes or ndarray of Axes)

    Raises
    ------
    ValueError
        ``ax`` does not hold ``ncols`` Axes.
    """
    if ax is None:
        fig = Figure(figsize=figsize)
        axes = fig.subplots(1, ncols)
        return fig, axes
    if ncols > 1:
        axes = np.asarray(ax, dtype=object).ravel()
        if axes.size != ncols:
            raise ValueError(f"ax: expected {ncols} Axes, got {axes.size}")
        return axes[0].figure, axes
    return ax.figure, ax


def close_figure(fig) -> None:
    """Release a figure that pyplot may be holding (a no-op for plain Figures)."""
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close(fig)


def write_png(fig, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure to PNG through a temp file (atomic); the figure stays open."""
    return atomic_write(Path(path), lambda p: fig.savefig(p, dpi=dpi, format="png"))


def save_figure(fig, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure to PNG through a temp file (atomic), then release it."""
    out = write_png(fig, path, dpi)
    close_figure(fig)
    return out
