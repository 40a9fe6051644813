"""The 2D time run's grid on a patterned beam: a fine zone that travels with the front,
fine y nodes only where a cavity edge crosses it.

On a flat beam the fine x zone travels with the front (:mod:`bondlab.sim.driver`). With
cavities it now does too (flat, rigid substrate): the grid is rebuilt around the front
whenever it nears the zone's end, and the nodes across the beam are rebuilt with it.
Across the beam (docs/physics.md §5):

* at a free long edge the spacing is ``y_edge_cells`` x cells, growing by 1.2 inwards;
* at a cavity edge that crosses the fine x zone, a fine band ``h_cav`` wide lattice: a
  straight edge (parallel to x: stripes, zones) has its nodes at ``y_e ± (k + ½) h_cav``,
  so the edge lies on a face of the finite-volume cells and the point-sampled cavity of
  :class:`~bondlab.sim.problem2d.BondingProblem2D` is exactly the cavity; an oblique edge
  (a triangle's side) gets a band over the y it spans in the zone, on a lattice anchored at
  the centre line;
* elsewhere cells grow to a sixth of the half width.

Stripes over the whole length (:func:`x_invariant`) take the y nodes of the stripe wave
(:func:`bondlab.sim.stripes.stripe_cross_nodes`: every edge midway between two nodes,
fine there): their edges cross every zone, and the fidelity table sends them to the wave.

The lattices depend only on the scene (the edge, ``h_cav``), never on where the zone is,
so two successive grids share their fine nodes where their bands overlap: what a cavity
covers there does not change when the zone moves. ``h_cav`` is ``y_edge_cells`` x cells,
or a quarter of the narrowest straight-edged cavity or bonded strip of the scene when
that is smaller (not below a quarter of an x cell); oblique edges do not set it (their features
shrink to nothing at a vertex).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from bondlab.masks import cavity_shapes
from bondlab.params import Scene
from bondlab.sim.grid import FineZonePolicy, Grid1D, banded_nodes

__all__ = ["cavity_edges_y", "cavity_spacing_y", "pattern_cross_nodes", "pattern_zone",
           "travels_over_patterns", "x_invariant"]


def _segments(scene: Scene):
    """Straight y-edges ``(x0, x1, y)`` of rectangles and polygon sides ``(xa, ya, xb, yb)``."""
    straight, sides = [], []
    for cav in scene.cavities:
        rects, polys = cavity_shapes(cav)
        for x0, x1, y0, y1 in rects:
            straight += [(x0, x1, y) for y in (y0, y1) if math.isfinite(y)]
        for xs, ys in polys:
            n = len(xs)
            sides += [(xs[i], ys[i], xs[(i + 1) % n], ys[(i + 1) % n]) for i in range(n)]
    return straight, sides


def cavity_edges_y(scene: Scene, x_a: float, x_b: float) -> tuple[list, list]:
    """The cavity edges that cross the x-window ``[x_a, x_b]``, as y positions.

    Parameters
    ----------
    scene : Scene
    x_a, x_b : float
        The window along the beam, m.

    Returns
    -------
    straight : list of float
        Edges parallel to x (rectangles' long sides, polygon sides along x), m.
    oblique : list of (float, float)
        The y range ``(y_lo, y_hi)`` an oblique polygon side spans inside the window, m.
        Sides across the beam (constant x) are edges in x only and are left out.
    """
    w = scene.plate.width
    straight_segs, sides = _segments(scene)
    straight = sorted({y for x0, x1, y in straight_segs
                       if x0 < x_b and x1 > x_a and 0.0 < y < w})
    oblique = []
    for xa, ya, xb, yb in sides:
        if xa == xb:
            continue
        if ya == yb:
            if min(xa, xb) < x_b and max(xa, xb) > x_a and 0.0 < ya < w:
                straight.append(ya)
            continue
        t0 = np.clip((np.array([x_a, x_b]) - xa) / (xb - xa), 0.0, 1.0)
        if t0[0] == t0[1]:
            continue
        yy = ya + t0 * (yb - ya)
        oblique.append((float(yy.min()), float(yy.max())))
    return sorted(set(straight)), oblique


def _narrowest_straight(scene: Scene, samples: int = 4000) -> float:
    """Narrowest cavity or bonded strip across the beam between straight edges, m."""
    w = scene.plate.width
    rects = [r for cav in scene.cavities for r in cavity_shapes(cav)[0]]
    if not rects:
        return math.inf
    y = (np.arange(samples) + 0.5) * w / samples
    narrowest = math.inf
    for x in np.linspace(0.0, scene.plate.length, 201):
        col = np.zeros(samples, bool)
        for x0, x1, y0, y1 in rects:
            if x0 <= x < x1:
                col |= (y >= y0) & (y < y1)
        edges = np.nonzero(np.diff(col.astype(int)))[0]
        if edges.size:
            runs = np.diff(np.concatenate([[-1], edges, [samples - 1]]))
            narrowest = min(narrowest, runs.min() * w / samples)
    return narrowest


def cavity_spacing_y(scene: Scene, h_fine: float, y_edge_cells: float = 2.0) -> float:
    """Node spacing at a cavity edge, ``h_cav`` (module notes), m."""
    h = y_edge_cells * h_fine
    return float(max(min(h, _narrowest_straight(scene) / 4.0), 0.25 * h_fine))


def pattern_cross_nodes(scene: Scene, h_fine: float, x_a: float, x_b: float,
                        symmetric: bool, y_edge_cells: float = 2.0,
                        h_cav: float | None = None) -> np.ndarray:
    """Nodes across a patterned beam for a fine x zone ``[x_a, x_b]`` (module notes).

    Parameters
    ----------
    scene : Scene
    h_fine : float
        The x cell of the fine zone, m.
    x_a, x_b : float
        The fine x zone, m.
    symmetric : bool
        Half beam (centre line w/2 to the upper edge w) or the full width.
    y_edge_cells : float
        Spacing at a free edge, in x cells.
    h_cav : float, optional
        Spacing at a cavity edge (default :func:`cavity_spacing_y`).

    Returns
    -------
    ndarray
        Increasing nodes, m; the centre line w/2 and the long edges are always nodes.
    """
    w = scene.plate.width
    half = 0.5 * w
    h_max = half / 6.0
    h_cav = cavity_spacing_y(scene, h_fine, y_edge_cells) if h_cav is None else h_cav
    pad = 2.0 * h_cav
    straight, oblique = cavity_edges_y(scene, x_a, x_b)
    bands = [(y - pad, y + pad, h_cav, y + 0.5 * h_cav) for y in straight]
    bands += [(lo - pad, hi + pad, h_cav, half) for lo, hi in oblique]
    free = scene.edges.sides == "free"
    h_edge = min(y_edge_cells * h_fine, h_max) if free else h_max
    if symmetric:
        return banded_nodes(half, w, bands, h_max=h_max, h_ends=(h_max, h_edge))
    bands.append((half, half, h_cav, half))  # the centre line is a row, graded like an edge
    return banded_nodes(0.0, w, bands, h_max=h_max, h_ends=(h_edge, h_edge))


def x_invariant(scene: Scene) -> bool:
    """True when every cavity is a rectangle over the whole length (stripes along x): the
    y nodes are then the stripe wave's (:func:`bondlab.sim.stripes.stripe_cross_nodes`)."""
    L = scene.plate.length
    return bool(scene.cavities) and all(
        c.kind == "rect" and c.x0 <= 0.0 and c.x1 >= L for c in scene.cavities)


def travels_over_patterns(scene: Scene) -> bool:
    """Whether a 2D time run's fine zone travels with the front on this patterned scene:
    cavities on a flat, rigid substrate."""
    sub = scene.substrate
    return bool(scene.cavities) and sub.shape == "flat" and not sub.deformable


def pattern_zone(policy: FineZonePolicy) -> FineZonePolicy:
    """The moving version of a fine-zone policy (same extents behind and ahead)."""
    return replace(policy, moving=True)


def zone_window(grid: Grid1D) -> tuple[float, float]:
    """The fine x zone of a grid, m."""
    return grid.x_fine_start, grid.x_fine
