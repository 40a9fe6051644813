"""Non-uniform 1D grids that put the resolution where the bonding front is.

The adhesive zone at the front is only ``ℓ = (D β² / (2 Ea))^(1/4)`` long (≈ 0.29 mm for
table II.2) and cells must be well below it there, or the front pins on the grid
(docs/physics.md §5). Elsewhere the plate is smooth and cells can be millimetres long. A
:class:`Grid1D` is a uniform fine zone ``[0, x_fine]`` followed by a geometrically growing
coarse zone up to the far edge, and a :class:`FineZonePolicy` says where the fine zone of a
time run goes and when it moves.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

__all__ = [
    "FineZonePolicy",
    "Grid1D",
    "adhesive_zone_length",
    "banded_nodes",
    "dual_cell_widths",
    "front_zone_grid",
    "graded_offsets",
    "zone_grid",
]


def adhesive_zone_length(D: float, beta: float, Ea: float) -> float:
    """Length of the adhesive zone at the front, ℓ = (D β² / (2 Ea))^(1/4), m."""
    return (D * beta**2 / (2.0 * max(Ea, 1e-12))) ** 0.25


@dataclass(frozen=True)
class Grid1D:
    """Nodes ``x`` (m, increasing, first at 0 and last at the far edge).

    Attributes
    ----------
    x : ndarray
        Node positions.
    h_fine : float
        Cell size of the fine zone, m.
    x_fine : float
        End of the fine zone, m.
    x_fine_start : float
        Start of the fine zone, m.
    """

    x: np.ndarray
    h_fine: float
    x_fine: float
    x_fine_start: float = 0.0

    @property
    def n(self) -> int:
        return self.x.size

    @property
    def fully_fine(self) -> bool:
        """True when the fine zone already reaches the far edge."""
        return self.x_fine >= self.x[-1] - 1.5 * self.h_fine

    @property
    def h(self) -> np.ndarray:
        """Cell lengths, ``n − 1`` values."""
        return np.diff(self.x)

    def second_derivative_weights(self):
        """Weights ``(a, b, c)`` of f''(x_i) ≈ a f_{i−1} + b f_i + c f_{i+1} at every node.

        The three-point formula on a non-uniform grid (conservative flux form); rows 0
        and n − 1 are zero (boundaries are handled by the problem).
        """
        h = self.h
        hm, hp = h[:-1], h[1:]
        a = np.zeros(self.n)
        c = np.zeros(self.n)
        a[1:-1] = 2.0 / (hm * (hm + hp))
        c[1:-1] = 2.0 / (hp * (hm + hp))
        return a, -(a + c), c


def dual_cell_widths(z: np.ndarray) -> np.ndarray:
    """Widths of the dual cells of nodes ``z``: from mid-cell to mid-cell, half at the ends.

    They are the weights under which the three-point formulas are symmetric (the
    finite-volume view of :meth:`Grid1D.second_derivative_weights`).
    """
    h = np.diff(z)
    dc = np.empty(z.size)
    dc[1:-1] = 0.5 * (h[:-1] + h[1:])
    dc[0], dc[-1] = 0.5 * h[0], 0.5 * h[-1]
    return dc


def graded_offsets(h0: float, span: float, growth: float, h_max: float) -> np.ndarray:
    """Offsets 0 < d1 < … = span of cells growing from h0 by ``growth`` (capped at h_max).

    Parameters
    ----------
    h0 : float
        The cell before the first offset, m (the first cell is ``h0 · growth``).
    span : float
        Where the last offset lands, exactly, m.
    growth : float
        Ratio of successive cells.
    h_max : float
        Largest cell, m.

    Returns
    -------
    ndarray
        The offsets (empty when ``span ≤ 0``).
    """
    if span <= 0:
        return np.zeros(0)
    d, h, offsets = 0.0, h0, []
    while d < span:
        h = min(h * growth, h_max)
        d += h
        offsets.append(d)
    out = np.asarray(offsets) * (span / offsets[-1])  # last node exactly at the edge
    if out.size > 1 and out[-1] - out[-2] < 0.5 * h0:
        out = np.delete(out, -2)
    return out


def _two_sided_fill(a: float, b: float, ha: float, hb: float, growth: float,
                    h_max: float) -> list[float]:
    """Nodes strictly between ``a`` and ``b``: cells growing from ``ha`` at a and ``hb``
    at b by ``growth`` (capped at ``h_max``) until they meet, rescaled to fit exactly."""
    ha, hb = min(ha, h_max), min(hb, h_max)
    left: list[float] = []
    right: list[float] = []
    rest = b - a
    while rest > 1.5 * min(ha * growth, hb * growth, h_max):
        if ha <= hb:
            ha = min(ha * growth, h_max)
            left.append(ha)
            rest -= ha
        else:
            hb = min(hb * growth, h_max)
            right.append(hb)
            rest -= hb
    middle = [min(ha * growth, hb * growth, h_max)] if rest > 0.5 * min(ha, hb) else []
    cells = np.array(left + middle + right[::-1])
    if cells.size == 0:
        return []
    cells *= (b - a) / cells.sum()
    return list(a + np.cumsum(cells)[:-1])


def banded_nodes(lo: float, hi: float, bands, growth: float = 1.2,
                 h_max: float | None = None, h_ends: tuple[float, float] | None = None
                 ) -> np.ndarray:
    """Nodes on ``[lo, hi]``: fixed fine lattices inside bands, graded cells between them.

    Every band ``(a, b, h, anchor)`` holds the lattice nodes ``anchor + k h`` (k integer)
    that lie in ``[a, b]``: a lattice does not depend on where the band ends, so two grids
    whose bands overlap share those nodes exactly (a moving zone keeps its fine nodes, and
    whatever is sampled on them). Between bands the cells grow by ``growth`` from each
    side's spacing up to ``h_max``; ``lo`` and ``hi`` are always nodes. Where lattices of
    different bands come closer than half a cell, the later node is dropped.

    Parameters
    ----------
    lo, hi : float
        The interval, m.
    bands : iterable of (float, float, float, float)
        ``(a, b, h, anchor)`` per band, m.
    growth : float
        Ratio of successive cells between bands.
    h_max : float, optional
        Largest cell (default ``(hi − lo) / 6``).
    h_ends : (float, float), optional
        The spacing wanted next to ``lo`` and ``hi`` (default ``h_max``).

    Returns
    -------
    ndarray
        Increasing nodes, first ``lo``, last ``hi``.
    """
    h_max = (hi - lo) / 6.0 if h_max is None else h_max
    h_lo, h_hi = (h_max, h_max) if h_ends is None else h_ends
    pts = [(lo, min(h_lo, h_max)), (hi, min(h_hi, h_max))]
    for a, b, h, anchor in bands:
        a, b = max(a, lo), min(b, hi)
        if b < a:
            continue
        k = np.arange(np.ceil((a - anchor) / h - 1e-9), np.floor((b - anchor) / h + 1e-9) + 1)
        pts += [(float(anchor + kk * h), h) for kk in k]
    pts.sort()
    kept: list[tuple[float, float]] = []
    for z, h in pts:
        if z < lo or z > hi:
            continue
        if kept and z - kept[-1][0] < 0.5 * min(h, kept[-1][1]):
            if z == hi:  # the end node wins
                kept[-1] = (z, min(h, kept[-1][1]))
            else:
                kept[-1] = (kept[-1][0], min(h, kept[-1][1]))
            continue
        kept.append((z, h))
    out = [kept[0][0]]
    for (za, ha), (zb, hb) in pairwise(kept):
        if zb - za > 1.5 * min(ha, hb):
            out += _two_sided_fill(za, zb, ha, hb, growth, h_max)
        out.append(zb)
    return np.asarray(out)


def zone_grid(length: float, h_fine: float, x_a: float, x_b: float, growth: float = 1.08,
              h_max: float | None = None) -> Grid1D:
    """A uniform fine zone ``[x_a, x_b]`` with cells growing by ``growth`` on both sides.

    Parameters
    ----------
    length : float
        Far edge, m (the start edge is at 0).
    h_fine : float
        Fine cell size, m.
    x_a, x_b : float
        The fine zone, clipped to ``[0, length]``; nodes sit at multiples of ``h_fine``
        from 0, so a larger ``x_b`` later keeps every fine node (regridding is exact there).
    growth : float
        Ratio of successive coarse cells (≤ 1.1 keeps the three-point formulas
        second-order accurate in practice).
    h_max : float, optional
        Largest coarse cell, m (default length / 100).
    """
    h_max = length / 100.0 if h_max is None else h_max
    i_a = max(int(np.floor(max(x_a, 0.0) / h_fine)), 0)
    i_b = int(np.ceil(min(x_b, length) / h_fine))
    if i_b * h_fine >= length - 0.5 * h_fine:
        i_b = int(np.floor(length / h_fine))
        if length - i_b * h_fine < 0.5 * h_fine:
            i_b -= 1
    fine = np.arange(i_a, i_b + 1) * h_fine
    left = fine[0] - graded_offsets(h_fine, fine[0], growth, h_max)[::-1]
    right = fine[-1] + graded_offsets(h_fine, length - fine[-1], growth, h_max)
    x = np.concatenate([left, fine, right])
    x[0] = 0.0
    return Grid1D(x, h_fine, float(fine[-1]), float(fine[0]))


def front_zone_grid(length: float, h_fine: float, x_fine: float, growth: float = 1.08,
                    h_max: float | None = None) -> Grid1D:
    """A uniform fine zone ``[0, x_fine]`` then growing cells up to ``length`` (waves)."""
    return zone_grid(length, h_fine, 0.0, x_fine, growth, h_max)


@dataclass(frozen=True)
class FineZonePolicy:
    """Where the fine zone of a time run lies, and when and where it moves.

    A ``moving`` zone travels with the front, from ``behind`` it to ``ahead`` of it (a
    flat, uniform beam: behind the front the plate lies bonded and flat, far ahead it is
    smooth). Otherwise the zone covers the whole path predicted for the run,
    ``1.3 v_scale t_end + 2 margin`` beyond the initial front, and is extended by
    ``extend · length`` whenever the front gets further.

    Parameters
    ----------
    length : float
        The beam, m.
    h_fine : float
        Fine cell size, m.
    margin : float
        A new zone is due when the front comes within this distance of the zone's end, m.
    moving : bool
        Whether the zone travels with the front.
    behind, ahead : float
        Moving zone: its extent behind and ahead of the front, m.
    v_scale, t_end : float
        Fixed zone: expected front speed, m/s, and duration of the run, s.
    extend : float
        Fixed zone: extension at each regrid, as a fraction of ``length``.
    """

    length: float
    h_fine: float
    margin: float
    moving: bool
    behind: float = 0.0
    ahead: float = 0.0
    v_scale: float = 0.0
    t_end: float = 0.0
    extend: float = 0.3

    def grid(self, x: float) -> Grid1D:
        """The grid of a moving zone around a front at ``x``, or of a zone ending at ``x``."""
        if self.moving:
            return zone_grid(self.length, self.h_fine, x - self.behind, x + self.ahead)
        return front_zone_grid(self.length, self.h_fine, x)

    def initial(self, x_front: float) -> Grid1D:
        """The first grid, for a front starting at ``x_front``."""
        if self.moving:
            return self.grid(x_front)
        return self.grid(x_front + 1.3 * self.v_scale * self.t_end + 2 * self.margin)

    def due(self, grid: Grid1D, x_front: float) -> bool:
        """True when the front at ``x_front`` is within ``margin`` of the zone's end."""
        return not grid.fully_fine and x_front > grid.x_fine - self.margin

    def next(self, grid: Grid1D, x_front: float) -> Grid1D:
        """The grid that replaces ``grid`` once :meth:`due`."""
        return self.grid(x_front if self.moving else grid.x_fine + self.extend * self.length)
