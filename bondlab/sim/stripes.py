"""Cavity stripes parallel to the propagation: the x-invariant patterns of the wave model.

Stripes that run over the whole beam length (the tournament zones, docs/physics.md §6)
leave the scene uniform along x, so the front settles to a travelling wave
(:func:`bondlab.sim.wave.travelling_wave`) with the cavities carried into the moving
window: inside a cavity the attraction Matt is 0 and the air gap is u − s + depth, as in
the time stepper (:mod:`bondlab.sim.problem2d`).

Where the stripes repeat at pitch P, the interior of a wide beam is one period repeated:
:func:`period_scene` is the cell of width P/2 from the centre of a bonded strip (a
symmetry line) to the centre of a cavity (another), and :func:`stripe_wave` solves it
with ``layout="period"``: the front of an infinitely wide striped plate, one node row in
four to eight of the full width's, seconds per zone. It leaves out the two outer strips
at the free long edges, and in a travelling wave every line moves at one speed c, so the
full-width velocity is not assembled from strips: the free edges drag (speed up) the
whole front. Measured (coarse cells ℓ/1.5, B1 zone-1 layout, Ea = 0.059 J/m², 4.8 µm):
on an 8 mm beam with two stripes the full width runs at 86.0 mm/s, the one period at
38.6 mm/s (:data:`PERIOD_ERROR_REL`); the one period agrees with 2D time stepping of the
same cell to 0.03 % (tests/sim/test_patterns.py). The full width of a 2 cm tournament beam
did not finish within 5 CPU minutes at coarse cells on the shared machine, so the
distance there is not measured: ``layout="auto"`` (:data:`AUTO_LAYOUT`) solves the full
width, the beam as it is, and the one period is an explicit choice.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from bondlab.errors import InputError
from bondlab.params import Cavity, Scene

__all__ = ["PERIOD_ERROR_REL", "period_scene", "stripe_nodes", "stripe_period",
           "stripe_wave", "x_invariant_stripes"]

#: Relative distance of the one-period wave from the full-width wave, measured on an 8 mm
#: beam with two B1 zone-1 stripes (38.6 against 86.0 mm/s, coarse cells): the one period
#: is the interior of an infinitely wide striped plate, not a narrow beam.
PERIOD_ERROR_REL = 0.55


def x_invariant_stripes(scene: Scene) -> tuple[tuple[float, float, float], ...] | None:
    """The scene's cavities as stripes ``(y0, y1, depth)`` when they are x-invariant.

    Every cavity must be a rectangle over the whole plate length (x0 ≤ 0, x1 ≥ length)
    that does not span the whole width; stripes are clipped to the beam and sorted.

    Returns
    -------
    tuple or None
        None when the scene has no cavities or one that varies along x (or a trench).
    """
    p = scene.plate
    if not scene.cavities or p.is_1d:
        return None
    out = []
    for c in scene.cavities:
        if c.kind != "rect" or c.x0 > 0.0 or c.x1 < p.length:
            return None
        y0, y1 = max(c.y0, 0.0), min(c.y1, p.width)
        if y0 <= 0.0 and y1 >= p.width:
            return None  # a full-width cavity: no bonding at all
        if y1 > y0:
            out.append((float(y0), float(y1), float(c.depth)))
    return tuple(sorted(out)) or None


def stripe_period(scene: Scene, rel_tol: float = 1e-6):
    """Pitch, cavity width and depth when the stripes repeat, else None.

    The stripes repeat when there are at least two interior ones (not touching a long
    edge), all of the same width and depth, evenly spaced.

    Returns
    -------
    (pitch_m, cavity_width_m, depth_m) or None
    """
    stripes = x_invariant_stripes(scene)
    if stripes is None:
        return None
    w = scene.plate.width
    inner = [s for s in stripes if s[0] > 0.0 and s[1] < w]
    if len(inner) < 2:
        return None
    widths = np.array([b - a for a, b, _ in inner])
    depths = np.array([d for _, _, d in inner])
    centres = np.array([0.5 * (a + b) for a, b, _ in inner])
    pitch = np.diff(centres)
    tol = rel_tol * w
    if np.ptp(widths) > tol or np.ptp(depths) > rel_tol * depths.max() or \
            np.ptp(pitch) > tol:
        return None
    return float(pitch.mean()), float(widths.mean()), float(depths.mean())


def period_scene(scene: Scene) -> Scene:
    """The cell of one period: width P/2, from a strip centre (y = 0) to a cavity centre.

    Both long sides are symmetry lines (``edges.sides = "symmetry"``: no shear, no air
    flux); the cavity fills (P − cavity width)/2 ≤ y ≤ P/2.

    Raises
    ------
    InputError
        The stripes do not repeat (:func:`stripe_period`).
    """
    period = stripe_period(scene)
    if period is None:
        raise InputError(scene.source, "cavity", "evenly spaced cavity stripes of one "
                         "width and depth over the whole length for the one-period wave")
    pitch, cw, depth = period
    cell = Cavity("rect", 0.0, scene.plate.length, 0.5 * (pitch - cw), math.inf, depth)
    return replace(scene, plate=replace(scene.plate, width=0.5 * pitch),
                   edges=replace(scene.edges, sides="symmetry"), cavities=(cell,),
                   source=scene.source)


def window_cavities(scene: Scene, length: float) -> tuple[Cavity, ...]:
    """The stripes as the cavities of a window of ``length`` along x (x-invariant).

    A cavity covers x0 ≤ x < x1 (:func:`bondlab.masks.cavity_depth`), so the window's far
    node, at x = length, is bonded-able as on the scene's own far edge: the gap there is
    far larger than the depth and z0, so neither the mobility nor Matt notices.
    """
    stripes = x_invariant_stripes(scene) or ()
    return tuple(Cavity("rect", 0.0, float(length), y0, y1 if y1 < scene.plate.width
                        else math.inf, d) for y0, y1, d in stripes)


def stripe_nodes(interfaces, lo: float, hi: float, h: float) -> np.ndarray:
    """Nodes on [lo, hi] with every interface (a cavity edge) midway between two nodes.

    The finite-volume dual cells end midway between nodes, so a cavity edge there
    separates bonded cells from cavity cells exactly. Each segment between interfaces gets
    spacing at most ``h`` (and at least two intervals); ``lo`` and ``hi`` are nodes.
    """
    bounds = np.concatenate([[lo], np.sort(np.asarray(interfaces, float)), [hi]])
    seg = np.diff(bounds)
    if np.any(seg <= 0):
        raise InputError("cavity", "cavity edges", "distinct stripe edges inside the beam",
                         list(bounds))
    h_seg = np.minimum(h, seg / 2.0)
    delta = 0.5 * np.minimum(h_seg[:-1], h_seg[1:])  # half offset at each interface
    nodes = []
    for k in range(seg.size):
        a = bounds[k] + (delta[k - 1] if k > 0 else 0.0)
        b = bounds[k + 1] - (delta[k] if k < seg.size - 1 else 0.0)
        n = max(math.ceil((b - a) / h_seg[k] - 1e-9), 1)
        nodes.append(np.linspace(a, b, n + 1))
    return np.concatenate(nodes)


def stripe_cross_nodes(scene: Scene, h_y: float):
    """Nodes across a striped window and whether it is the upper half (centre line y[0]).

    Uniform spacing ``h_y`` with every stripe edge midway between two nodes
    (:func:`stripe_nodes`); a pattern symmetric about w/2 on a beam with free sides is
    solved on the upper half.
    """
    from bondlab.sim.run2d import is_symmetric

    w = scene.plate.width
    edges = sorted({e for c in scene.cavities for e in (c.y0, c.y1) if 0.0 < e < w})
    symmetric = scene.edges.sides == "free" and is_symmetric(scene)
    if symmetric:
        half = 0.5 * w
        if any(abs(e - half) < 1e-12 for e in edges):  # an edge on the centre line
            symmetric = False
        else:
            return stripe_nodes([e for e in edges if e > half], half, w, h_y), True
    return stripe_nodes(edges, 0.0, w, h_y), False


#: The layout ``stripe_wave(layout="auto")`` solves (see the module docstring): the full
#: width until the one period's distance from it is measured small on the 2 cm beams.
AUTO_LAYOUT = "full"


def auto_layout(scene: Scene) -> str:
    """``"period"`` when the stripes repeat and :data:`AUTO_LAYOUT` says so, else
    ``"full"``."""
    return "period" if AUTO_LAYOUT == "period" and stripe_period(scene) is not None \
        else "full"


def stripe_wave(scene: Scene, layout: str = "auto", **options):
    """The travelling wave of an x-invariant striped scene.

    Parameters
    ----------
    scene : Scene
        Stripes over the whole length (:func:`x_invariant_stripes`).
    layout : {"auto", "period", "full"}
        ``full``: the whole width with its free long edges; ``period``: one period
        (:func:`period_scene`), the interior of a wide striped beam; ``auto``: the period
        when the stripes repeat, else the full width.
    **options
        Passed to :func:`bondlab.sim.wave.travelling_wave`.

    Returns
    -------
    WaveResult
        Its ``scene`` is the given one; ``diagnostics["stripes"]`` says which layout ran.
    """
    from bondlab.sim.wave import travelling_wave

    if layout not in ("auto", "period", "full"):
        raise InputError(scene.source, "layout", '"auto", "period" or "full"', layout)
    if x_invariant_stripes(scene) is None:
        raise InputError(scene.source, "cavity", "cavity stripes over the whole length")
    if layout == "auto":
        layout = auto_layout(scene)
    solved = period_scene(scene) if layout == "period" else scene
    res = travelling_wave(solved, **options)
    res.scene = scene
    res.diagnostics["stripes"] = {"layout": layout,
                                  "width_solved_m": solved.plate.width,
                                  "period": stripe_period(scene)}
    return res
