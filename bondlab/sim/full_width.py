"""The full width of a striped beam as a travelling wave (:func:`full_width_solver`).

The 2D moving-frame solve of the whole width, free long edges and outer strips included
(:func:`bondlab.sim.stripes.stripe_wave` with ``layout="full"``): the whole width starts
from the wave of its one period (:func:`bondlab.sim.stripes.period_scene`) laid across it
(:func:`period_start`), on the Richardson companion's cells × 2, and the requested cells
are solved once from that wave (:func:`remapped_start`). Where the period start fails,
the width is reached by continuation in it (:func:`width_steps`: a beam with two interior
periods and the scene's outer strips, periods added in the middle, :func:`narrower`,
:func:`widened_start`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from bondlab.params import Cavity, Scene
from bondlab.sim.stripes import period_scene, stripe_period, x_invariant_stripes

__all__ = ["FullWidthSolver", "full_width_solver", "period_coordinate", "period_start",
           "width_steps"]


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
        return c, _resampled(Yn, prob_n, prob.grid.x, y_old)
    return start


def _resampled(Y: np.ndarray, prob_src, x: np.ndarray, y_src: np.ndarray) -> np.ndarray:
    """A 2D state ``Y`` (ny, nx, 3) of ``prob_src`` on new nodes: along x at ``x``, and
    row ``j`` of the result taken at ``y_src[j]`` of the source (linear both ways)."""
    along = np.empty((prob_src.ny, x.size, 3))
    for j in range(prob_src.ny):
        for k in range(3):
            along[j, :, k] = np.interp(x, prob_src.grid.x, Y[j, :, k])
    out = np.empty((y_src.size, x.size, 3))
    for i in range(x.size):
        for k in range(3):
            out[:, i, k] = np.interp(y_src, prob_src.y, along[:, i, k])
    return out.ravel()


def period_coordinate(scene: Scene, y: np.ndarray) -> np.ndarray:
    """Where each row ``y`` of a striped beam sits in the one-period cell
    (:func:`bondlab.sim.stripes.period_scene`: 0 at a strip centre, P/2 at a cavity
    centre), by its distance e from the nearest cavity edge: (P − cavity width)/2 + e
    inside a cavity, (P − cavity width)/2 − e on a strip, clipped to the cell (the outer
    strips and a half cavity at a long edge included)."""
    from bondlab.masks import cavity_depth

    pitch, cw, _ = stripe_period(scene)
    stripes = x_invariant_stripes(scene)
    assert stripes is not None  # stripe_period: the scene's stripes repeat
    w = scene.plate.width
    edges = np.array(sorted({e for a, b, _ in stripes for e in (a, b) if 0.0 < e < w}))
    y = np.asarray(y, float)
    inside = cavity_depth(scene, np.array([0.0]), y)[:, 0] > 0.0
    e = np.min(np.abs(y[:, None] - edges[None, :]), axis=1)
    q0 = 0.5 * (pitch - cw)
    return np.where(inside, np.minimum(q0 + e, 0.5 * pitch), np.maximum(q0 - e, 0.0))


def period_start(scene: Scene, period_solution):
    """A start for the full width of ``scene`` from the wave of its one period
    (:func:`bondlab.sim.stripes.period_scene`, solved in the same window): every row
    takes the cell's row at its :func:`period_coordinate`, at the cell's speed. The
    stripes' structure is there from the start, the free edges develop in the
    pseudo-time steps (from the flat 1D wave instead, the first beam of the B6 zone-1
    layout stalled; BENCHMARKS.md): a far start (:func:`bondlab.sim.wave2d._solve_2d`'s
    ``far``)."""
    c, (y_p, prob_p) = period_solution.velocity_m_s, period_solution.state
    Yp = y_p.reshape(prob_p.ny, prob_p.nx, 3)

    def start(prob):
        return c, _resampled(Yp, prob_p, prob.grid.x, period_coordinate(scene, prob.y))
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


#: The full-width solver starts the whole width from its one period's wave
#: (:func:`period_start`) where the stripes repeat, and falls back on the continuation in
#: the width (:func:`width_steps`) when that fails. S3B1 z1 on cells 2ℓ/3: 36
#: factorisations and 13.6 s CPU, against 136 over four beams; the B6 zone-1 layout,
#: whose first beam stalls from the flat 1D wave, converges from it (BENCHMARKS.md).
FROM_PERIOD = True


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

    def from_period(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                    guess):
        """The whole width on cells ``h`` from its one period's wave (:func:`period_start`),
        or None when the stripes do not repeat or the solve fails."""
        from bondlab.errors import SolverError
        from bondlab.sim.wave2d import _solve_2d, _solve_2d_robust

        if not FROM_PERIOD or stripe_period(beam) is None:
            return None
        guess, ahead = _start_wave(beam, h, x_f, ahead, guess)
        try:
            cell = _solve_2d_robust(period_scene(beam), h, x_f, ahead, far_curvature,
                                    y_edge_cells, cushion, guess)
        except SolverError:
            return None
        out = None
        for far in (True, False):  # short first steps, else one long one (S3B6 zone 3:
            # its front stalls along the short steps, the long one goes through)
            try:
                out = _solve_2d(beam, h, x_f, ahead, far_curvature, y_edge_cells, guess,
                                cushion, start=period_start(beam, cell), far=far)
                break
            except SolverError:
                continue
        if out is None:
            return None
        work = [a + b for a, b in zip(_work(cell.diagnostics), _work(out.diagnostics),
                                      strict=True)]
        out.diagnostics.update(started_from="one period", continuation_widths_m=[
            beam.plate.width], continuation_retries=0, continuation_factorisations=work[0],
            continuation_newton_iterations=work[1],
            period_velocity_m_s=cell.velocity_m_s)
        self.solved[(beam.plate.width, h)] = out
        return out

    def continued(self, beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion, guess):
        """The whole width on cells ``h``: from its one period (:meth:`from_period`), else by
        continuation in the width (a failed step split in two)."""
        from bondlab.errors import SolverError
        from bondlab.sim.wave2d import _solve_2d, _solve_2d_robust

        out = self.from_period(beam, h, x_f, ahead, far_curvature, y_edge_cells, cushion,
                               guess)
        if out is not None:
            return out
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

        guess, ahead = _start_wave(beam, h, x_f, ahead, guess)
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


def _start_wave(beam: Scene, h: float, x_f: float, ahead, guess):
    """The infinitely wide plate's wave on cells ``h`` (the start of the 2D solves, as in
    :func:`bondlab.sim.wave2d._solve_2d_path`) and the window ahead of the front, each
    when not given."""
    from bondlab.sim.problem import substrate_profile
    from bondlab.sim.wave1d import _solve_robust
    from bondlab.sim.wave2d import _window_ahead

    if guess is None:
        one = replace(beam, plate=replace(beam.plate, width=math.inf), source=beam.source)
        c1, _, _, y1, x1 = _solve_robust(one, h, x_f, 0.0)
        guess = (c1, x1, y1.reshape(-1, 3)[:, 0])
    if ahead is None:
        ahead = _window_ahead(beam, guess[1], guess[2] - substrate_profile(beam, guess[1])[0],
                              x_f)
    return guess, ahead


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
