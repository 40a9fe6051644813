"""Non-uniform 1D grids that put the resolution where the bonding front is.

The adhesive zone at the front is only ``ℓ = (D β² / (2 Ea))^(1/4)`` long (≈ 0.29 mm for
table II.2) and cells must be well below it there, or the front pins on the grid
(PHYSICS.md §5). Elsewhere the plate is smooth and cells can be millimetres long. A
:class:`Grid1D` is a uniform fine zone ``[0, x_fine]`` followed by a geometrically growing
coarse zone up to the far edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Grid1D", "adhesive_zone_length", "front_zone_grid"]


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
    """

    x: np.ndarray
    h_fine: float
    x_fine: float

    @property
    def n(self) -> int:
        return self.x.size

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


def front_zone_grid(length: float, h_fine: float, x_fine: float, growth: float = 1.08,
                    h_max: float | None = None) -> Grid1D:
    """A uniform fine zone ``[0, x_fine]`` then cells growing by ``growth`` up to ``length``.

    Parameters
    ----------
    length : float
        Far edge, m.
    h_fine : float
        Fine cell size, m.
    x_fine : float
        End of the fine zone, m (clipped to the length).
    growth : float
        Ratio of successive coarse cells (≤ 1.1 keeps the three-point formulas
        second-order accurate in practice).
    h_max : float, optional
        Largest coarse cell, m (default length / 100).
    """
    h_max = length / 100.0 if h_max is None else h_max
    n_fine = int(np.ceil(min(x_fine, length) / h_fine))
    xs = list(np.arange(n_fine + 1) * h_fine)
    if xs[-1] >= length - 0.5 * h_fine:
        xs = list(np.linspace(0.0, length, max(int(round(length / h_fine)), 2) + 1))
        return Grid1D(np.asarray(xs), h_fine, length)
    h = h_fine
    while xs[-1] < length:
        h = min(h * growth, h_max)
        xs.append(xs[-1] + h)
    x = np.asarray(xs)
    # Put the last node on the far edge: stretch the coarse zone to fit.
    x_end = n_fine * h_fine
    coarse = x[n_fine:]
    coarse = x_end + (coarse - x_end) * (length - x_end) / (coarse[-1] - x_end)
    if coarse.size > 2 and coarse[-1] - coarse[-2] < 0.5 * (coarse[-2] - coarse[-3]):
        coarse = np.delete(coarse, -2)
    x = np.concatenate([x[:n_fine], coarse])
    return Grid1D(x, h_fine, x_end)
