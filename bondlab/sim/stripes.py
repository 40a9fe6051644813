"""Cavity stripes parallel to the propagation: the x-invariant patterns of the wave model.

Stripes that run over the whole beam length (the tournament zones, docs/physics.md §6)
leave the scene uniform along x, so the front settles to a travelling wave
(:func:`bondlab.sim.wave.travelling_wave`) with the cavities carried into the moving
window: inside a cavity the attraction Matt is 0 and the air gap is u − s + depth, as in
the time stepper (:mod:`bondlab.sim.problem2d`). Across the beam the nodes are fine only
at the cavity edges (:func:`stripe_nodes`, half an x cell there, every edge midway between
two nodes, graded up to two x cells), where the face mobility is the harmonic mean of the
two half cells' (:data:`bondlab.sim.problem2d.HARMONIC_EDGES`); the velocity converges
about first order in the x cells (:data:`bondlab.sim.wave2d.STRIPE_ORDER`).

Where the stripes repeat at pitch P, the interior of a wide beam is one period repeated:
:func:`period_scene` is the cell of width P/2 from the centre of a bonded strip (a
symmetry line) to the centre of a cavity (another), and :func:`stripe_wave` solves it
with ``layout="period"``: the front of an infinitely wide striped plate, seconds per
zone. It leaves out the two outer strips at the free long edges, and in a travelling
wave every line moves at one speed c, so the free edges drag (speed up) the whole front:
the one period is not the beam (:data:`PERIOD_ERROR_REL`, measured against the full
width and against 2D time stepping of the whole beam). ``layout="full"`` solves the whole
width (:func:`bondlab.sim.full_width.full_width_solver`) on the companion's cells × 2
from the wave of its one period laid across it
(:func:`bondlab.sim.full_width.period_start`), by continuation in the width when that
fails (two interior periods with the scene's outer strips, then × 1.5 the interior
periods a step), and the requested cells once from that wave: the 2 cm S3B1 zone-1 beam
runs at 54.30 mm/s at ℓ/3 (± 0.8 % against its companion on 2ℓ/3; 16 s CPU for both),
1.5× its one period.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from bondlab.errors import InputError
from bondlab.params import Cavity, Scene

__all__ = ["PERIOD_ERROR_REL", "period_scene", "stripe_nodes", "stripe_period",
           "stripe_wave", "x_invariant_stripes"]

#: Relative distance of the one-period wave from the whole 2 cm beam, |period − full| /
#: full, ℓ/1.5 cells: the full-width wave of tournament S3B1 zone 1 runs at 55.42 mm/s,
#: its one period at 36.57 (34 % slower); 2D time stepping of 2 cm beams with the older B1
#: zone-1 layout (1 mm cavities, 2.5 mm strips, Ea = 0.04; BENCHMARKS.md, issue 12
#: record) ran at 26.06 / 45.84 mm/s (1 / 10 µm deep) against one period's 16.84 / 33.34
#: (35 % and 27 % slower). Narrower beams are further off (8 mm, two stripes: 53-55 %;
#: the width continuation of S3B1 zone 1 at 8 / 12 / 16 mm: 54 / 45 / 39 %). The one
#: period is the interior of an infinitely wide striped plate, not a 2 cm beam.
PERIOD_ERROR_REL = 0.35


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


#: Growth of the y spacing away from a cavity edge (per node spacing, as a geometric
#: grading: spacing ≈ h_edge + (growth − 1) · distance, capped at the coarse spacing).
Y_GROWTH = 1.5


def _graded(a: float, b: float, fine_a: bool, fine_b: bool, h_edge: float,
            h: float) -> np.ndarray:
    """Nodes on [a, b] (both nodes): spacing ``h_edge`` at a fine end, growing by
    :data:`Y_GROWTH` away from it up to ``h`` (equal increments of ∫ dy / spacing)."""
    t = np.linspace(a, b, 401)
    dist = np.full(t.size, np.inf)
    if fine_a:
        dist = np.minimum(dist, t - a)
    if fine_b:
        dist = np.minimum(dist, b - t)
    spacing = np.minimum(h, h_edge + (Y_GROWTH - 1.0) * dist)
    inv = 1.0 / spacing
    F = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(t))])
    n = max(math.ceil(F[-1] - 1e-9), 1)
    return np.interp(np.linspace(0.0, F[-1], n + 1), F, t)


def stripe_nodes(interfaces, lo: float, hi: float, h: float,
                 h_edge: float | None = None) -> np.ndarray:
    """Nodes on [lo, hi] with every interface (a cavity edge) midway between two nodes.

    The finite-volume dual cells end midway between nodes, so a cavity edge there
    separates bonded cells from cavity cells exactly. Each segment between interfaces gets
    spacing at most ``h`` (and at least two intervals); with ``h_edge`` < ``h`` the
    spacing is ``h_edge`` at the interfaces and grows away from them
    (:data:`Y_GROWTH`) up to ``h``: fine only where a cavity edge is. ``lo`` and ``hi``
    are nodes.
    """
    bounds = np.concatenate([[lo], np.sort(np.asarray(interfaces, float)), [hi]])
    seg = np.diff(bounds)
    if np.any(seg <= 0):
        raise InputError("cavity", "cavity edges", "distinct stripe edges inside the beam",
                         list(bounds))
    h_seg = np.minimum(h, seg / 2.0)
    he = np.minimum(h_seg, h if h_edge is None else h_edge)  # spacing at the interfaces
    delta = 0.5 * np.minimum(he[:-1], he[1:])  # half offset at each interface
    nodes = []
    for k in range(seg.size):
        first, last = k == 0, k == seg.size - 1
        a = bounds[k] + (0.0 if first else delta[k - 1])
        b = bounds[k + 1] - (0.0 if last else delta[k])
        nodes.append(_graded(a, b, not first, not last, he[k], h_seg[k]))
    return np.concatenate(nodes)


def stripe_cross_nodes(scene: Scene, h_y: float, h_edge: float | None = None):
    """Nodes across a striped window and whether it is the upper half (centre line y[0]).

    Spacing ``h_y``, graded down to ``h_edge`` at every stripe edge, with every stripe
    edge midway between two nodes (:func:`stripe_nodes`); a pattern symmetric about w/2
    on a beam with free sides is solved on the upper half.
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
            return stripe_nodes([e for e in edges if e > half], half, w, h_y,
                                h_edge), True
    return stripe_nodes(edges, 0.0, w, h_y, h_edge), False


#: The layout ``stripe_wave(layout="auto")`` solves (see the module docstring): the full
#: width, the beam as it is; the one period is 27-35 % off it on the 2 cm beams
#: (:data:`PERIOD_ERROR_REL`).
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
        ``full``: the whole width with its free long edges (repeating stripes from
        their one period, :func:`bondlab.sim.full_width.full_width_solver`);
        ``period``: one period (:func:`period_scene`), the interior of an infinitely
        wide striped plate, up to :data:`PERIOD_ERROR_REL` off a 2 cm beam; ``auto``:
        :data:`AUTO_LAYOUT` (the full width).
    **options
        Passed to :func:`bondlab.sim.wave.travelling_wave`.

    Returns
    -------
    WaveResult
        Its ``scene`` is the given one; ``diagnostics["stripes"]`` says which layout ran.
    """
    from bondlab.sim.full_width import full_width_solver
    from bondlab.sim.wave import travelling_wave

    if layout not in ("auto", "period", "full"):
        raise InputError(scene.source, "layout", '"auto", "period" or "full"', layout)
    if x_invariant_stripes(scene) is None:
        raise InputError(scene.source, "cavity", "cavity stripes over the whole length")
    if layout == "auto":
        layout = auto_layout(scene)
    solved = period_scene(scene) if layout == "period" else scene
    if layout == "full":  # (one width when the stripes do not repeat: cells x 2 first)
        options.setdefault("solver_2d", full_width_solver(scene))
    res = travelling_wave(solved, **options)
    res.scene = scene
    res.diagnostics["stripes"] = {"layout": layout,
                                  "width_solved_m": solved.plate.width,
                                  "period": stripe_period(scene)}
    return res
