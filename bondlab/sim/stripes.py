"""Cavity stripes parallel to the propagation: the x-invariant patterns of the wave model.

Stripes that run over the whole beam length (the tournament zones, docs/physics.md §6)
leave the scene uniform along x, so the front settles to a travelling wave
(:func:`bondlab.sim.wave.travelling_wave`) with the cavities carried into the moving
window: inside a cavity the attraction Matt is 0 and the air gap is u − s + depth, as in
the time stepper (:mod:`bondlab.sim.problem2d`). Across the beam the nodes are fine only
at the cavity edges (:func:`stripe_nodes`, an eighth of an x cell there, graded up to two x
cells): the velocity converges about first order in the edge spacing there
(:data:`bondlab.sim.wave2d.STRIPE_ORDER`).

Where the stripes repeat at pitch P, the interior of a wide beam is one period repeated:
:func:`period_scene` is the cell of width P/2 from the centre of a bonded strip (a
symmetry line) to the centre of a cavity (another), and :func:`stripe_wave` solves it
with ``layout="period"``: the front of an infinitely wide striped plate, seconds per
zone. It leaves out the two outer strips at the free long edges, and in a travelling
wave every line moves at one speed c, so the free edges drag (speed up) the whole front:
the one period is not the beam (:data:`PERIOD_ERROR_REL`, measured against the full
width and against 2D time stepping of the whole beam). ``layout="full"`` solves the whole
width by continuation in it (:func:`full_width_solver`: two interior periods with the
scene's outer strips, then × 1.5 the interior periods a step, on the companion's cells
× 2; the requested cells once from that wave): the 2 cm S3B1 zone-1 beam runs at
54.61 mm/s at ℓ/3 (55.42 at ℓ/1.5: ± 1.5 %; 48 s CPU for both, 374 + 105 s with full
Newton and the continuation on both cells) against one period's 36.24.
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


def narrower(scene: Scene, drop: int) -> Scene:
    """The same beam with ``drop`` periods taken out of its middle: the outer strips and
    the stripes nearest each free edge kept where they are (from their own edge)."""
    pitch, _, _ = stripe_period(scene)
    w = scene.plate.width
    w_new = w - drop * pitch
    stripes = x_invariant_stripes(scene)
    assert stripes is not None  # stripe_period: the scene's stripes repeat
    n_low = math.ceil((len(stripes) - drop) / 2)  # kept at the lower edge, the rest moved
    keep = [*stripes[:n_low], *[(y0 - drop * pitch, y1 - drop * pitch, d)
                                for y0, y1, d in stripes[n_low + drop:]]]
    cav = tuple(Cavity("rect", 0.0, scene.plate.length, y0, y1, d) for y0, y1, d in keep)
    return replace(scene, plate=replace(scene.plate, width=w_new), cavities=cav,
                   source=scene.source)


def widened_start(scene: Scene, narrow_solution, w_narrow: float):
    """A start for ``scene`` from the wave of a beam ``narrower`` by whole periods: a row
    at distance e from its nearer free edge takes the narrow beam's row at the same
    distance from the same edge, moved by whole periods into the narrow beam's middle
    where e is beyond it (:func:`narrower` keeps the layout at each edge)."""
    pitch, _, _ = stripe_period(scene)
    w = scene.plate.width
    c, (y_n, prob_n) = narrow_solution.velocity_m_s, narrow_solution.state
    Yn = y_n.reshape(prob_n.ny, prob_n.nx, 3)

    def start(prob):
        y = prob.y
        e = np.minimum(y, w - y)
        half = 0.5 * w_narrow
        e_old = np.where(e <= half, e, e - pitch * np.ceil((e - half) / pitch - 1e-12))
        y_old = np.where(y <= 0.5 * w, e_old, w_narrow - e_old)
        if prob_n.symmetric:  # the narrow beam solved on its upper half
            y_old = 0.5 * w_narrow + np.abs(y_old - 0.5 * w_narrow)
        along = np.empty((prob_n.ny, prob.nx, 3))
        for j in range(prob_n.ny):
            for k in range(3):
                along[j, :, k] = np.interp(prob.grid.x, prob_n.grid.x, Yn[j, :, k])
        out = np.empty((prob.ny, prob.nx, 3))
        for i in range(prob.nx):
            for k in range(3):
                out[:, i, k] = np.interp(y_old, prob_n.y, along[:, i, k])
        return c, out.ravel()
    return start


#: Width continuation of the full-width stripe wave: it starts on the beam with
#: WIDEN_FROM interior periods (the outer strips kept) and multiplies the interior periods
#: by at most WIDEN_FACTOR a step (the start of each from the one before,
#: :func:`widened_start`); a step that does not converge is split in two (half the
#: periods first). 2 did not converge on S3B1 z1 (8 -> 16 mm, 34 000 nodes, after 6 min
#: CPU); 1.5 is the +1 period path there (8, 12, 16, 20 mm) and 8 widths for the z3 zones.
WIDEN_FROM, WIDEN_FACTOR = 2, 1.5
#: ... and is at least this wide: the 2 mm first beam of the 1 mm-pitch z3 zones (two
#: interior stripes) touches down ahead of the front on both cells (S3B1 z3).
WIDEN_FROM_M = 4e-3


def width_steps(scene: Scene) -> list[Scene]:
    """The beams of the continuation in the width (:func:`full_width_solver`), narrowest
    first, the scene last; just the scene when its stripes do not repeat."""
    if stripe_period(scene) is None:
        return [scene]
    stripes, period = x_invariant_stripes(scene), stripe_period(scene)
    assert stripes is not None and period is not None  # the stripes repeat (above)
    n_inner = len([s for s in stripes if 0.0 < s[0] and s[1] < scene.plate.width])
    pitch = period[0]
    wide_enough = math.ceil(n_inner - (scene.plate.width - WIDEN_FROM_M) / pitch - 1e-9)
    counts = [min(max(WIDEN_FROM, wide_enough), n_inner)]
    while counts[-1] < n_inner:
        counts.append(min(max(math.floor(counts[-1] * WIDEN_FACTOR), counts[-1] + 1),
                          n_inner))
    return [narrower(scene, n_inner - k) for k in counts]


#: The full-width solver reaches the width on cells × 2 first (the Richardson
#: companion's cells, a third of the nodes), then solves the requested cells once from
#: that wave remapped (:func:`remapped_start`); the companion is then that first wave.
COARSE_FIRST = True


def full_width_solver(scene: Scene):
    """The 2D moving-frame solve of the full width, by continuation in the width.

    Called as :func:`bondlab.sim.wave2d._solve_2d_robust` (``solver_2d`` of
    :func:`bondlab.sim.wave.travelling_wave`): the beam with :data:`WIDEN_FROM` interior
    stripes (its outer strips those of the scene; :func:`narrower`) from the flat 1D wave,
    then periods added in the middle (:func:`widened_start`) up to the scene's width, on
    the same cells and window (:func:`width_steps`; a step that fails is split in two,
    :func:`_between`). With :data:`COARSE_FIRST` the continuation runs on cells × 2 (the
    cells of :func:`bondlab.sim.wave.travelling_wave`'s Richardson companion, with the
    same start wave and window, so that solve is the companion, returned again when it
    is asked for) and the requested cells start from its wave remapped onto their nodes
    (:func:`remapped_start`), by the continuation on them when that or the continuation on
    cells × 2 fails (S3B1 z3: its 2 mm first beam touches down ahead of the front on
    cells × 2). Without it
    the companion starts from the full-width wave remapped.
    """
    return FullWidthSolver()


class FullWidthSolver:
    """The solver :func:`full_width_solver` returns: it keeps the full-width waves it has
    solved, by (beam width, cells), for the Richardson companion."""

    def __init__(self):
        self.solved: dict = {}

    def continued(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion, guess):
        """The continuation in the width on cells ``h`` (a failed step split in two)."""
        from bondlab.errors import SolverError
        from bondlab.sim.wave2d import _solve_2d, _solve_2d_robust

        first, *rest = width_steps(beam)
        out = _solve_2d_robust(first, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                               guess)
        widths, work, retries = [first.plate.width], _work(out.diagnostics), 0
        pending = list(rest)
        while pending:
            step = pending[0]
            try:
                wider = _solve_2d(step, h, x_f, out.diagnostics["ahead_m"], far_curvature,
                                  y_edge_cells, out.guess, cushion,
                                  start=widened_start(step, out, widths[-1]))
            except SolverError:  # too wide a step: half as many periods added first
                mid = _between(beam, widths[-1], step.plate.width)
                if mid is None:
                    raise
                pending.insert(0, mid)
                retries += 1
                continue
            out = wider
            pending.pop(0)
            widths.append(step.plate.width)
            work = [a + b for a, b in zip(work, _work(out.diagnostics), strict=True)]
        out.diagnostics.update(continuation_widths_m=widths,
                               continuation_retries=retries,
                               continuation_factorisations=work[0],
                               continuation_newton_iterations=work[1])
        self.solved[(beam.plate.width, h)] = out
        return out

    def remapped(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion, known,
                 note):
        """The beam on cells ``h`` from a wave of it on other cells, or None if it fails."""
        from bondlab.errors import SolverError
        from bondlab.sim.wave2d import _solve_2d

        try:
            out = _solve_2d(beam, h, x_f, ahead, far_curvature, y_edge_cells, known.guess,
                            cushion, start=remapped_start(known))
        except SolverError:
            return None
        out.diagnostics.update(continuation_widths_m=[beam.plate.width], started_from=note)
        self.solved[(beam.plate.width, h)] = out
        return out

    def coarse_first(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                     guess):
        """:data:`COARSE_FIRST`: the continuation on cells × 2, then cells ``h`` once from
        its wave (None when either fails), and the start wave and window it used."""
        from bondlab.errors import SolverError
        from bondlab.sim.problem import substrate_profile
        from bondlab.sim.wave1d import _solve_robust
        from bondlab.sim.wave2d import _window_ahead

        if guess is None:  # as _solve_2d_path: the infinitely wide plate's wave
            one = replace(beam, plate=replace(beam.plate, width=math.inf),
                          source=beam.source)
            c1, _, _, y1, x1 = _solve_robust(one, h, x_f, 0.0)
            guess = (c1, x1, y1.reshape(-1, 3)[:, 0])
        if ahead is None:
            ahead = _window_ahead(beam, guess[1],
                                  guess[2] - substrate_profile(beam, guess[1])[0], x_f)
        try:
            coarse = self.continued(beam, 2.0 * h, x_f, ahead, far_curvature, y_edge_cells,
                                    cushion, guess)
        except SolverError:  # the continuation on the requested cells instead
            return None, guess, ahead
        out = self.remapped(beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                            coarse, "full width, cells x 2")
        if out is not None:
            out.diagnostics.update(
                {k: coarse.diagnostics[k] for k in coarse.diagnostics
                 if k.startswith("continuation_")},
                continuation_cells_m=2.0 * h)
        return out, guess, ahead

    def __call__(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                 guess=None):
        w = beam.plate.width
        same = self.solved.get((w, h))
        if same is not None and ahead is not None and \
                abs(same.diagnostics["ahead_m"] - ahead) < 1e-12:
            return same  # solved on the way (COARSE_FIRST): the companion
        other = [v for (ww, hh), v in self.solved.items() if ww == w and hh != h]
        out = None
        if other:  # the same beam on other cells (the Richardson companion)
            out = self.remapped(beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                                other[-1], "full width, other cells")
        elif COARSE_FIRST:
            out, guess, ahead = self.coarse_first(beam, h, x_f, ahead, far_curvature,
                                                  y_edge_cells, cushion, guess)
        if out is not None:
            return out
        return self.continued(beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                              guess)


def _between(scene: Scene, w_lo: float, w_hi: float) -> Scene | None:
    """The beam of :func:`narrower` halfway (in whole periods) between widths ``w_lo``
    and ``w_hi`` of ``scene``'s continuation; None when they are one period apart."""
    pitch, _, _ = stripe_period(scene)
    periods = round((w_hi - w_lo) / pitch)
    if periods <= 1:
        return None
    return narrower(scene, round((scene.plate.width - w_lo) / pitch) - periods // 2)


def _work(diag: dict) -> list[int]:
    """Factorisations and Newton iterations of one solve."""
    return [int(diag.get("factorisations", 0)), int(diag.get("newton_iterations", 0))]


def remapped_start(known):
    """A start from a wave of the same beam on other cells (:func:`_solve_2d`'s result),
    interpolated onto the new nodes (:func:`bondlab.sim.discrete.remap_state`)."""
    from bondlab.sim.discrete import remap_state

    c, (y, prob) = known.velocity_m_s, known.state

    def start(new):
        return c, remap_state(y, prob, new)
    return start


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
        ``full``: the whole width with its free long edges (repeating stripes by
        continuation in the width, :func:`full_width_solver`); ``period``: one period
        (:func:`period_scene`), the interior of an infinitely wide striped plate, up to
        :data:`PERIOD_ERROR_REL` off a 2 cm beam; ``auto``: :data:`AUTO_LAYOUT` (the
        full width).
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
    if layout == "full":  # (one width when the stripes do not repeat: cells x 2 first)
        options.setdefault("solver_2d", full_width_solver(scene))
    res = travelling_wave(solved, **options)
    res.scene = scene
    res.diagnostics["stripes"] = {"layout": layout,
                                  "width_solved_m": solved.plate.width,
                                  "period": stripe_period(scene)}
    return res
