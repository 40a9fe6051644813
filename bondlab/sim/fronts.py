"""Where the bonding front is: the contact line of a gap profile (docs/physics.md §3).

(:func:`gap_front` was ``front_position`` before, the name of the IR-profile locator
:func:`bondlab.vision.front.front_position`; the old name is kept for one release.)
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["bonded_spans", "gap_front"]


def __getattr__(name: str) -> object:
    if name == "front_position":
        warnings.warn("bondlab.sim.fronts.front_position is deprecated and will be removed "
                      "in the next release; use gap_front", DeprecationWarning, stacklevel=2)
        return gap_front
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def gap_front(x: np.ndarray, gap: np.ndarray, z0: float, tol: float) -> float:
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


def bonded_spans(x: np.ndarray, gap: np.ndarray, z0: float, tol: float,
                 adhesive: np.ndarray | None = None) -> list[tuple[float, float]]:
    """The bonded stretches of a gap profile, (x_start, x_end) each, m.

    A node is bonded where |gap − z0| < tol; cavity nodes (``adhesive`` 0) bridge two
    bonded stretches (a front crosses a trench), but a stretch needs one bonded node. More
    than one stretch means islands: the plate touched down ahead of the front (on the
    crest of a wavy substrate) and bonded there, with air trapped between.
    """
    ok = np.abs(gap - z0) < tol
    bridge = ok | (np.zeros_like(ok) if adhesive is None else np.asarray(adhesive) == 0)
    spans, i, n = [], 0, x.size
    while i < n:
        if not bridge[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and bridge[j + 1]:
            j += 1
        if ok[i:j + 1].any():
            spans.append((float(x[i]), float(x[j])))
        i = j + 1
    return spans
