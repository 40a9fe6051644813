"""The front's path: bonded width wc(x) across the beam and the trenches along x.

The front sweeps the beam from the start edge (x = 0) to the far edge (x = 2R). At every
x the bondable surface across the beam is the width w minus the cavities cut by the line
x = const; its length is the bonded width wc(x), and the front sees the apparent adhesion
energy Eac(x) = Ea · wc(x) / w (docs/physics.md §2, §6; Ch. V measures it to hold within
10 %).

The cavities are the scene's ``[[cavity]]`` entries, expanded into rectangles and
polygons by :func:`bondlab.masks.cavity_shapes`, with the same conventions as the
simulator's rasterisation (:func:`bondlab.masks.cavity_depth`): a rectangle covers
``x0 <= x < x1``, ``y0 <= y < y1``; a polygon covers its interior by the even-odd rule;
on an infinitely wide (1D) plate only the cavities spanning the whole width count. Here
the line x = const is cut exactly (no y raster), so wc(x) is exact and the screen's stop
point does not depend on a grid.

A **trench** is an interval of x where wc = 0: a cavity across the whole width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bondlab.laws import apparent_energy
from bondlab.masks import cavity_shapes
from bondlab.params import Scene

__all__ = ["BeamPath", "Segment", "beam_path"]

#: A bonded width below this fraction of w is a trench (the cavity spans the width).
_TRENCH_REL = 1e-9


@dataclass(frozen=True)
class Segment:
    """A stretch of the path between two consecutive geometric breakpoints, m."""

    x0: float
    x1: float
    wc0: float
    wc1: float

    @property
    def is_trench(self) -> bool:
        """True when the cavity spans the whole width over the segment."""
        return max(self.wc0, self.wc1) <= 0.0


class BeamPath:
    """Bonded width wc(x) of a scene along the front's path.

    Parameters
    ----------
    scene : Scene
        Beam (length 2R, width w) and its cavities.
    shapes : tuple of (list, list), optional
        The cavities as ``(rects, polys)`` in the beam frame (:func:`bondlab.masks.cavity_shapes`),
        instead of the scene's: the path of a subset of them (:mod:`bondlab.design.floor`
        leaves out the cavities whose floor the plate reaches).

    Attributes
    ----------
    length : float
        Path length 2R, m.
    width : float
        Beam width w, m (1.0 as a unit width for an infinitely wide plate).
    breakpoints : ndarray
        Sorted x where wc(x) may change slope or jump: 0, 2R and every shape's x
        extremities and vertices inside the beam, m.
    floors : list of FloorCheck
        The depth checks of its cavities' floors, set by
        :func:`bondlab.design.floor.bonded_path` (empty otherwise).
    """

    floors: list
    #: The screen's samples of this path, cached by :func:`bondlab.design.screen._samples`
    #: (absent until then).
    _screen_samples: tuple[np.ndarray, np.ndarray, np.ndarray]

    def __init__(self, scene: Scene, shapes: tuple[list, list] | None = None):
        self.length = scene.plate.length
        self.one_d = scene.plate.is_1d
        self.width = 1.0 if self.one_d else scene.plate.width
        rects, polys = ([], []) if shapes is None else (list(shapes[0]), list(shapes[1]))
        for cav in scene.cavities if shapes is None else ():
            r, p = cavity_shapes(cav)
            rects += r
            polys += p
        if self.one_d:  # only full-width cavities exist on the infinitely wide plate
            rects = [(x0, x1, 0.0, 1.0) for x0, x1, y0, y1 in rects
                     if math.isinf(y0) and math.isinf(y1)]
            polys = []
        self._rects = np.array([(x0, x1, max(y0, 0.0), min(y1, self.width))
                                for x0, x1, y0, y1 in rects], dtype=float).reshape(-1, 4)
        self._polys = [(np.asarray(xs, float), np.asarray(ys, float)) for xs, ys in polys]
        xs: list[float] = [0.0, self.length, *self._rects[:, 0], *self._rects[:, 1]]
        for px, _ in self._polys:
            xs += list(px)
        self.breakpoints: np.ndarray = np.unique(np.clip(np.asarray(xs, float), 0.0,
                                                         self.length))
        self.segments = self._segments()
        self.floors = []

    # -- bonded width -------------------------------------------------------------------
    def _intervals(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Covered y intervals ``(lo, hi)`` of shape ``(len(x), m)``; empty ones are 0, 0."""
        los, his = [], []
        for x0, x1, y0, y1 in self._rects:
            inside = (x >= x0) & (x < x1)
            los.append(np.where(inside, y0, 0.0))
            his.append(np.where(inside, y1, 0.0))
        for px, py in self._polys:
            qx, qy = np.roll(px, -1), np.roll(py, -1)
            X = x[:, None]
            crosses = ((px <= X) & (X < qx)) | ((qx <= X) & (X < px))
            dx = np.where(qx != px, qx - px, 1.0)
            yc = py + (qy - py) * (X - px) / dx
            yc = np.where(crosses, yc, np.inf)
            yc.sort(axis=1)  # crossings first, the even-odd pairs (y_2k, y_2k+1) cover
            for k in range(0, yc.shape[1] - 1, 2):
                lo, hi = yc[:, k], yc[:, k + 1]
                ok = np.isfinite(hi)
                los.append(np.where(ok, np.clip(lo, 0.0, self.width), 0.0))
                his.append(np.where(ok, np.clip(hi, 0.0, self.width), 0.0))
        if not los:
            z = np.zeros((x.size, 0))
            return z, z
        return np.column_stack(los), np.column_stack(his)

    def bonded_width(self, x) -> np.ndarray:
        """Bonded width wc(x) = w − length of the union of the cavities on the line x, m.

        Parameters
        ----------
        x : float or ndarray
            Positions along the path, m.

        Returns
        -------
        ndarray
            wc, m, same shape as ``x``.
        """
        x = np.asarray(x, dtype=float)
        flat = np.atleast_1d(x).ravel()
        lo, hi = self._intervals(flat)
        if lo.shape[1] == 0:
            return np.full(x.shape, self.width)
        order = np.argsort(lo, axis=1)
        lo = np.take_along_axis(lo, order, axis=1)
        hi = np.take_along_axis(hi, order, axis=1)
        reach = np.maximum.accumulate(hi, axis=1)  # union by a sweep in y
        prev = np.concatenate([np.zeros((flat.size, 1)), reach[:, :-1]], axis=1)
        covered = np.maximum(hi - np.maximum(lo, prev), 0.0).sum(axis=1)
        wc = np.clip(self.width - covered, 0.0, self.width)
        wc[wc <= _TRENCH_REL * self.width] = 0.0
        return wc.reshape(x.shape)

    def apparent_energy(self, Ea: float, x) -> np.ndarray:
        """Eac(x) = Ea · wc(x) / w, J m⁻² (docs/physics.md §2)."""
        return apparent_energy(Ea, self.bonded_width(x), self.width)

    # -- segments and trenches -----------------------------------------------------------
    def _segments(self) -> tuple[Segment, ...]:
        bp = self.breakpoints
        if bp.size < 2:
            return ()
        eps = 1e-9 * self.length
        left = self.bonded_width(np.minimum(bp[:-1] + eps, bp[1:]))
        right = self.bonded_width(np.maximum(bp[1:] - eps, bp[:-1]))
        mid = self.bonded_width(0.5 * (bp[:-1] + bp[1:]))
        segs = []
        for a, b, w0, w1, wm in zip(bp[:-1], bp[1:], left, right, mid, strict=True):
            if b - a <= 0.0:
                continue
            if wm <= 0.0:
                w0 = w1 = 0.0
            segs.append(Segment(float(a), float(b), float(w0), float(w1)))
        return tuple(segs)

    def trenches(self) -> list[tuple[float, float]]:
        """Intervals ``(x1, x2)`` of the path where wc = 0 (a cavity across the width), m."""
        out: list[list[float]] = []
        for s in self.segments:
            if not s.is_trench:
                continue
            if out and abs(out[-1][1] - s.x0) <= 1e-12:
                out[-1][1] = s.x1
            else:
                out.append([s.x0, s.x1])
        return [(a, b) for a, b in out]

    def in_trench(self, x: np.ndarray) -> np.ndarray:
        """True where ``x`` lies in a trench (``x1 <= x < x2``)."""
        x = np.asarray(x, dtype=float)
        hit = np.zeros(x.shape, dtype=bool)
        for a, b in self.trenches():
            hit |= (x >= a) & (x < b)
        return hit

    def zones(self) -> list[Segment]:
        """Bonded stretches between the trenches, merged where wc is constant and equal."""
        out: list[Segment] = []
        for s in self.segments:
            if s.is_trench:
                continue
            last = out[-1] if out else None
            if (last is not None and abs(last.x1 - s.x0) <= 1e-12
                    and last.wc0 == last.wc1 == s.wc0 == s.wc1):
                out[-1] = Segment(last.x0, s.x1, last.wc0, s.wc1)
            else:
                out.append(s)
        return out


def beam_path(scene: Scene) -> BeamPath:
    """The :class:`BeamPath` of a scene."""
    return BeamPath(scene)
