"""The picture of a stopped front annotated with what :func:`measure_unbonded` found."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from bondlab.vision.unbonded import UnbondedLength

__all__ = ["annotate_unbonded"]


def annotate_unbonded(image, result: UnbondedLength, path: str | os.PathLike) -> Path:
    """Write a PNG of the picture with the blade edge, fringes and contact point marked.

    The file is written to a temporary name in the same folder and renamed, so a failed
    write leaves nothing behind.

    Parameters
    ----------
    image : array_like, 2D
        The measured picture.
    result : UnbondedLength
        Output of :func:`bondlab.vision.unbonded.measure_unbonded`.
    path : str or path-like
        Output PNG path.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.figure import Figure  # no backend needed (none is chosen)

    img = np.asarray(image, dtype=np.float64)
    out = Path(path)
    rows, cols = img.shape
    mm_per_px = result.m_per_px * 1e3
    fig = Figure(figsize=(10, max(2.5, 10 * rows / cols + 1.2)))
    ax = fig.add_subplot()
    ax.imshow(img, cmap="gray", extent=(-0.5 * mm_per_px, (cols - 0.5) * mm_per_px,
                                        (rows - 0.5) * mm_per_px, -0.5 * mm_per_px))
    for rec in result.lines.to_dict("records"):
        y = rec["y_m"] * 1e3
        ax.axhline(y, color="tab:blue", lw=0.5, alpha=0.6)
        ex = result.extrema.get(rec["line"], np.array([]))
        ax.plot(ex * 1e3, np.full(ex.shape, y), "|", color="tab:orange", ms=6)
        ax.plot(rec["x_blade_m"] * 1e3, y, "v", color="tab:red", ms=7)
        ax.plot(rec["x_fringe_m"] * 1e3, y, "o", mfc="none", color="yellow", ms=7)
        ax.plot(rec["x_contact_m"] * 1e3, y, "x", color="cyan", ms=7)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"L = {result.L * 1e3:.3f} ± {result.L_u * 1e3:.3f} mm   "
                 f"(Lc = {result.Lc * 1e3:.3f}, a = {result.a * 1e3:.3f}, "
                 f"b = {result.b * 1e3:.3f} mm)   ▼ blade  ○ 1st fringe  × contact")
    out.parent.mkdir(parents=True, exist_ok=True)
    from bondlab._files import atomic_write  # temp name, 0644, cleaned up on failure

    return atomic_write(out, lambda p: fig.savefig(p, dpi=120, format="png"))
