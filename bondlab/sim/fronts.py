"""Where the bonding front is: the contact line of a gap profile (docs/physics.md §3)."""

from __future__ import annotations

import numpy as np

__all__ = ["front_position"]


def front_position(x: np.ndarray, gap: np.ndarray, z0: float, tol: float) -> float:
    """The front: largest x where |gap − z0| < tol, interpolated to the crossing (m).

    Returns ``x[0]`` when nothing is bonded but the start edge.
    """
    d = np.abs(gap - z0)
    bonded = np.nonzero(d < tol)[0]
    if bonded.size == 0:
        return float(x[0])
    i = int(bonded[-1])
    if i + 1 >= x.size:
        return float(x[-1])
    frac = (tol - d[i]) / (d[i + 1] - d[i])
    return float(x[i] + frac * (x[i + 1] - x[i]))
