"""The travelling wave on a beam of finite width (2D): the moving-frame solve in a window
around the front, cut ahead of it with gravity (:data:`SAG_FRACTION`), pinned on the
centre line or the bonded strip nearest it, reached by continuation in the width for
narrow beams and in the adhesion for hard cases (:func:`bondlab.sim.wave.travelling_wave`
calls :func:`_solve_2d_robust`; the stripe wave, :mod:`bondlab.sim.stripes`, calls
:func:`_solve_2d` for each beam of its continuation).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from bondlab.errors import InputError, SolverError
from bondlab.laws import velocity_infinite
from bondlab.params import Scene
from bondlab.sim.discrete import remap_state
from bondlab.sim.grid import adhesive_zone_length, zone_grid
from bondlab.sim.moving_frame import (
    _TOUCHDOWN_AHEAD_M,
    _relax,
    _WaveSystem,
    _x_derivative,
)
from bondlab.sim.problem import substrate_profile
from bondlab.sim.wave1d import (
    _adhesion_path,
    _continuation_failed,
    _solve_robust,
    _step_cells,
)


def _solve_2d_continued(scene: Scene, h_fine: float, x_front: float, ahead,
                        far_curvature: float, y_edge_cells: float, cushion: str, first=None):
    """The 2D wave of ``scene`` by continuation in the adhesion, as
    :func:`bondlab.sim.wave1d._solve_continued`: the thesis's adhesion by
    :func:`_solve_2d_path`, then each step of :func:`_adhesion_path` from the 2D wave
    before (in the window ahead of the front that ``scene`` itself has: ``ahead``, or the
    default cut of its 1D wave)."""
    p = scene.plate
    one = replace(scene, plate=replace(p, width=math.inf), source=scene.source)
    c1, _, _, y1, x1 = _solve_robust(one, h_fine, x_front, 0.0)
    guess = (c1, x1, y1.reshape(-1, 3)[:, 0])
    if ahead is None:
        ahead = _window_ahead(scene, x1, guess[2] - substrate_profile(scene, x1)[0],
                              x_front)
    path = _adhesion_path(scene) or [scene]
    try:
        out = _solve_2d_path(path[0], _step_cells(scene, path[0], h_fine), x_front, ahead,
                             far_curvature, y_edge_cells, cushion)
    except SolverError as exc:
        raise _continuation_failed(first or "travelling-wave solve", path[0], exc,
                                   len(path)) from None
    widths = out[2].get("continuation_widths_m")
    for step in path[1:]:
        h_step = _step_cells(scene, step, h_fine)
        try:
            out = _solve_2d(step, h_step, x_front, ahead,
                            far_curvature, y_edge_cells, guess, cushion,
                            start=_front_aligned(out, step, h_step))
        except SolverError as exc:
            raise _continuation_failed(first or "travelling-wave solve", step, exc,
                                       len(path)) from None
    out[2].update(continuation_adhesion_steps=len(path), continuation_widths_m=widths)
    return out


def _front_aligned(out, step: Scene, h_fine: float):
    """A 2D wave (:func:`_solve_2d`'s result) as the start of the solve of ``step`` on
    cells ``h_fine``: its window's x moved so that its pinned node lands on the node where
    :func:`_solve_2d` pins ``step``'s front (the windows reach 40 ℓ behind the front, ℓ
    the adhesive zone, which changes along the continuation): the pin holds at the start.
    """
    from types import SimpleNamespace

    c, (y, prob) = out[0], out[-1]
    a, D = step.adhesion, step.plate.D
    ell = adhesive_zone_length(D, a.beta, a.Ea)
    behind = max(40 * ell, 10e-3)
    lo = out[2]["window_m"][0]
    length = behind + out[2]["ahead_m"]  # the same window ahead of the front
    x_new = wave_grid(length, h_fine, behind, ell).x  # as _solve_2d's
    pin_new = x_new[int(np.argmin(np.abs(x_new - behind)))]
    x_old = prob.grid.x - (out[1] - lo) + pin_new  # the old pinned node onto the new one
    moved = SimpleNamespace(nx=prob.nx, ny=prob.ny, y=prob.y, s=prob.s, symmetric=prob.symmetric,
                            scene=prob.scene, grid=SimpleNamespace(x=x_old))
    return c, y, moved


def _solve_2d_robust(scene: Scene, h_fine: float, x_front: float, ahead,
                     far_curvature: float, y_edge_cells: float, cushion: str, guess=None):
    """:func:`_solve_2d_path`; when it fails, the same solve reached by continuation in
    the adhesion (:func:`_solve_2d_continued`)."""
    try:
        return _solve_2d_path(scene, h_fine, x_front, ahead, far_curvature, y_edge_cells,
                              cushion, guess)
    except SolverError as exc:
        if not _adhesion_path(scene):
            raise
        return _solve_2d_continued(scene, h_fine, x_front, ahead, far_curvature,
                                   y_edge_cells, cushion, first=exc)


#: With gravity, the 2D window ends where a free overhang of the plate, loaded by its own
#: weight only, would sag by this fraction of the opening there (see
#: :func:`travelling_wave`). Calibrated against 2D time runs of w = 1, 2 and 4 cm beams
#: (BENCHMARKS.md): a closure of the model, not a fit to the thesis.
SAG_FRACTION = 0.35


def _window_ahead(scene: Scene, x_lab: np.ndarray, gap: np.ndarray, x_front: float) -> float:
    """Length of plate ahead of the front that the 2D travelling wave keeps, m.

    On a beam of finite width the air under the free plate escapes sideways, and under
    its weight the outer plate sinks onto the substrate on its own time scale, not the
    front's: beyond some distance the plate no longer translates with the front, and the
    moving frame does not hold. The window ends where a free overhang of length A would
    sag, under its own weight q = ρ g tw, by ``SAG_FRACTION`` of the opening g(A) of the
    infinitely wide plate's wave: q A⁴ / (8 D) = f · g(A). Without gravity it is the
    whole remaining plate, as in 1D.
    """
    remaining = scene.plate.length - x_front
    q = -scene.G
    if q <= 0:
        return remaining
    ahead = x_lab - x_front
    sag = q * np.maximum(ahead, 0.0) ** 4 / (8.0 * scene.plate.D)
    cut = (ahead > 0) & (sag > SAG_FRACTION * gap)
    return float(min(ahead[cut][0], remaining)) if cut.any() else remaining


class Wave2DSolution(NamedTuple):
    """A moving-frame solve on a beam of finite width (:func:`_solve_2d`)."""

    velocity_m_s: float
    front_m: float
    diagnostics: dict
    shape: dict
    guess: tuple
    state: tuple


#: Stripes: y spacing at a cavity edge, in x cells (graded up to ``y_edge_cells`` x cells
#: away from it, :func:`bondlab.sim.stripes.stripe_nodes`). With the harmonic face
#: mobility across the edge (:data:`bondlab.sim.problem2d.HARMONIC_EDGES`) the velocity
#: no longer depends on it below one x cell (S8B6 zone 1, one period, ℓ/3: 66.30, 66.46,
#: 66.44, 66.46 mm/s at 1, ½, ¼, ⅛ x cells); an eighth was needed with the mean.
STRIPE_EDGE_CELLS = 0.5
#: Order of convergence the Richardson estimate assumes on stripes. In the x cells the
#: striped wave converges about first order (S8B6 zone 1, one period, edges at ½ x cell:
#: 58.65, 66.62, 66.46, 66.38 mm/s at ℓ/0.75, ℓ/1.5, ℓ/3, ℓ/6; the last two differences
#: fall by 0.47), not second as the flat beam: first order is the safe estimate.
STRIPE_ORDER = 1.0


#: The 2D window's fine x cells reach FINE_BEHIND_ELL adhesive zones behind the pinned
#: front and FINE_AHEAD_M ahead of it (the 1D wave's 10 ℓ + 2 mm and 12 mm before: the
#: same velocity to 7e-5 on the full width of S3B1 zone 1, its free edge 1.6 mm ahead of
#: the pin, with a third fewer nodes; BENCHMARKS.md, issue 12).
FINE_BEHIND_ELL, FINE_AHEAD_M = 10.0, 6e-3


#: ... and beyond it the cells grow (×1.08) up to the window's length / COARSE_CELLS (was
#: / 100, the time runs' value): the same waves to 2.5e-4 (S8B6 zone 3 full width 444.781
#: against 444.892 mm/s, S2B5 zone 1 36.295 both, the flat thesis_beam 14.104 both) with
#: a seventh fewer nodes, a quarter less CPU (69.3 -> 52.2 s, 51.4 -> 35.9 s, 6.0 -> 4.9 s).
COARSE_CELLS = 50


def wave_grid(length: float, h_fine: float, behind: float, ell: float):
    """The x nodes of the 2D moving-frame window (pinned front at ``behind``)."""
    return zone_grid(length, h_fine, behind - FINE_BEHIND_ELL * ell,
                     min(behind + FINE_AHEAD_M, length), h_max=length / COARSE_CELLS)


def _solve_2d(scene: Scene, h_fine: float, x_front: float, ahead: float,
              far_curvature: float, y_edge_cells: float, guess, cushion: str = "open",
              start=None, far: bool = False):
    """Moving-frame solve on a beam of finite width (window [x_f − behind, x_f + A]).

    ``guess`` is the infinitely wide plate's wave (c, x, u), the start when ``start`` (a
    solution on another beam: c, y, problem) is not given. ``far``: a callable start far
    from the solution (:func:`bondlab.sim.full_width.period_start`): short first
    pseudo-time steps, and a collapse of the speed ends the solve as a stall
    (:func:`bondlab.sim.moving_frame._relax`); else it starts with a long step.
    """
    from bondlab.sim.problem2d import BondingProblem2D
    from bondlab.sim.run2d import cross_nodes
    from bondlab.sim.stripes import stripe_cross_nodes, window_cavities

    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    c1, x1, u1 = guess
    gap1 = u1 - substrate_profile(scene, x1)[0]
    A, remaining = float(ahead), p.length - x_front
    if not 0 < A <= remaining + 1e-12:
        raise InputError(scene.source, "ahead", f"a window ahead of the front in (0, "
                         f"{remaining:.4g}] m", A)
    behind = max(40 * ell, 10e-3)
    x0 = x_front - behind
    length = behind + min(A, remaining)
    cut = A < remaining - 1e-9
    edges = replace(scene.edges, start="pivot", start_fluid="watertight")
    if cut:  # the plate goes on beyond the window: a free cut carrying the outer moment
        edges = replace(edges, far="free",
                        far_fluid="reservoir" if cushion == "open" else "watertight")
    # x-invariant stripes travel with the window (Matt = 0 and gap + depth inside)
    win = replace(scene, plate=replace(p, length=length), edges=edges,
                  cavities=window_cavities(scene, length), source=scene.source)
    grid = wave_grid(length, h_fine, behind, ell)
    if win.cavities:
        y_nodes, symmetric = stripe_cross_nodes(win, y_edge_cells * h_fine,
                                                STRIPE_EDGE_CELLS * h_fine)
    else:
        y_nodes, symmetric = cross_nodes(win, h_fine, y_edge_cells)
    prob = BondingProblem2D(win, grid, y_nodes, symmetric, far_curvature=far_curvature)
    x, nx, ny = grid.x, prob.nx, prob.ny
    j_c, i_pin = _pin_row(win, y_nodes, symmetric), int(np.argmin(np.abs(x - behind)))
    pin = j_c * nx + i_pin
    Dx = sp.kron(sp.identity(ny), _x_derivative(x), format="csr")
    system = _WaveSystem(prob, Dx, prob._reynolds_rows, pin)
    system.ahead = np.tile(x > behind + _TOUCHDOWN_AHEAD_M, ny)
    if callable(start):  # a start built on this problem's nodes (full_width.widened_start)
        c, Y = start(prob)
        Y = _repinned(Y, prob, j_c, i_pin)
    elif start is not None:
        c, Y = start[0], remap_state(start[1], start[2], prob)
    else:
        Y = np.zeros((prob.n, 3))
        Y[:, 0] = prob.s + np.tile(np.interp(x + x0, x1, gap1), ny)
        c = c1 * _start_speed_ratio(scene)
    y, c, diag = _relax(system, Y.ravel(), c, carry=callable(start),
                        far=far)
    gap = y.reshape(-1, 3)[:, 0] - prob.s
    if np.min(gap) <= 0:
        raise SolverError("travelling-wave solution has a negative gap",
                          {"min_gap_m": float(gap.min()), "velocity_m_s": c})
    rows = prob.row_fronts(gap) + x0
    diag.update({"ny": int(ny), "symmetric": symmetric, "ahead_m": float(min(A, remaining)),
                 "cut": bool(cut), "window_m": [float(x0), float(x0 + length)]})
    shape = {"y_m": y_nodes.tolist(), "x_front_m": rows.tolist()}
    return Wave2DSolution(c, float(x[i_pin] + x0), diag, shape, guess, (y, prob))


def _repinned(Y: np.ndarray, prob, j_c: int, i_pin: int) -> np.ndarray:
    """A start moved along x so that its front on row ``j_c`` sits on the pinned node.

    A start interpolated across rows (:func:`bondlab.sim.full_width.widened_start`) has its
    front a fraction of a cell off the pin; the pin equation then asks the first
    pseudo-time step, which can barely move the state, for a jump in c, and the
    relaxation fails (measured: the 16 → 20 mm step of the B1 zone-1 beam, pin residual
    0.38 z0). The gap on row ``j_c`` crosses z0 + tol at x_c; every row is moved by
    x_pin − x_c.
    """
    x = prob.grid.x
    Y = Y.reshape(prob.ny, prob.nx, 3)
    target = prob.z0 + prob.front_tol
    d = Y[j_c, :, 0] - prob.s[j_c * prob.nx: (j_c + 1) * prob.nx] - target
    cross = np.nonzero((d[:-1] <= 0) & (d[1:] > 0))[0]
    if cross.size == 0:
        return Y.ravel()
    k = int(cross[np.argmin(np.abs(cross - i_pin))])
    x_c = x[k] + (x[k + 1] - x[k]) * (-d[k]) / (d[k + 1] - d[k])
    out = np.empty_like(Y)
    for j in range(prob.ny):
        for m in range(3):
            out[j, :, m] = np.interp(x + (x_c - x[i_pin]), x, Y[j, :, m])
    return out.ravel()


def _pin_row(win: Scene, y_nodes: np.ndarray, symmetric: bool) -> int:
    """Row where the 2D front is pinned: the centre line, or on a striped beam the bonded
    row nearest it (the strip centre y = 0 of a one-period cell with symmetry sides)."""
    if win.edges.sides == "symmetry" and win.cavities:
        return 0
    j = 0 if symmetric else y_nodes.size // 2
    if not win.cavities:
        return j
    from bondlab.masks import cavity_depth

    bonded = cavity_depth(win, np.array([0.0]), y_nodes)[:, 0] == 0.0
    if not bonded.any():
        raise InputError(win.source, "cavity", "a bonded strip across the beam", "none")
    # the centre of the bonded strip nearest the centre line: beside a cavity edge the
    # front's gap is held by the edge, and the pin there loses the front (measured: the
    # 12 mm B1 beam, whose centre line is a cavity centre, did not converge)
    runs = np.split(np.nonzero(bonded)[0], np.nonzero(np.diff(np.nonzero(bonded)[0]) > 1)[0]
                    + 1)
    first = 0 if symmetric else -1  # the half beam's row 0 is the centre line, no edge
    interior = [r for r in runs if r[0] > first and r[-1] < y_nodes.size - 1] or runs

    def mid(r):  # a strip through the centre line of a half beam is centred on it
        return y_nodes[0] if symmetric and r[0] == 0 else 0.5 * (y_nodes[r[0]]
                                                                + y_nodes[r[-1]])
    run = interior[int(np.argmin([abs(mid(r) - y_nodes[j]) for r in interior]))]
    return int(run[np.argmin(np.abs(y_nodes[run] - mid(run)))])


def _start_speed_ratio(scene: Scene) -> float:
    """Start speed of the 2D solve over the infinitely wide plate's: the 2D law (eq. IV.6)
    at the beam width on a flat beam; 1 with stripes or symmetry sides. (The weighting
    rule, docs/physics.md §4, puts narrow strips far too fast, ×9 for 1 mm strips, and the
    relaxation then loses the front; from the wide plate's speed it finds it.)"""
    from bondlab.laws import velocity_2d

    p, a, eta = scene.plate, scene.adhesion, scene.fluid.eta
    if scene.cavities or scene.edges.sides == "symmetry":
        return 1.0
    return float(velocity_2d(a.Ea, a.z0, eta, p.D, p.width)
                 / velocity_infinite(a.Ea, a.z0, eta, p.D))


#: Beams narrower than this many reduction distances d (eq. IV.9) are reached by
#: continuation in the width from one that wide, in steps of ``_WIDTH_STEP``: the 1D start
#: is too far from a narrow beam's front for the relaxation to find it.
CONTINUATION_W_OVER_D = 5.0
_WIDTH_STEP = 0.7


def _solve_2d_path(scene: Scene, h_fine: float, x_front: float, ahead, far_curvature: float,
                   y_edge_cells: float, cushion: str, guess=None):
    """:func:`_solve_2d`, through a continuation in the width for narrow beams."""
    from bondlab.laws import reduction_distance

    p, a = scene.plate, scene.adhesion
    w_start = CONTINUATION_W_OVER_D * float(reduction_distance(a.Ea, a.z0, p.D))
    widths = [p.width]
    # no continuation in the width for symmetry sides (no free edge) or stripes (fixed in y)
    if p.width < w_start and scene.edges.sides == "free" and not scene.cavities:
        steps = math.ceil(math.log(w_start / p.width) / math.log(1.0 / _WIDTH_STEP))
        widths = list(np.geomspace(w_start, p.width, steps + 1))
    if guess is None:  # the infinitely wide plate's wave, on the same cells
        one = replace(scene, plate=replace(p, width=math.inf), source=scene.source)
        c1, _, _, y1, x1 = _solve_robust(one, h_fine, x_front, 0.0)
        guess = (c1, x1, y1.reshape(-1, 3)[:, 0])
    given = ahead is not None
    if not given:
        gap1 = guess[2] - substrate_profile(scene, guess[1])[0]
        ahead = _window_ahead(scene, guess[1], gap1, x_front)
    start, shortened = None, 0
    for w in widths:
        beam = replace(scene, plate=replace(p, width=float(w)), source=scene.source)
        while True:
            try:
                out = _solve_2d(beam, h_fine, x_front, ahead, far_curvature, y_edge_cells,
                                guess, cushion, start)
                break
            except SolverError:
                # no wave in this window (the plate reaches the substrate ahead of the
                # front): with the default cut, shorten it, three times at most
                if given or shortened >= 3:
                    raise
                ahead, shortened = 0.8 * ahead, shortened + 1
        y, prob = out.state
        diag, guess = out.diagnostics, out.guess
        ahead, start = diag["ahead_m"], (out.velocity_m_s, y, prob)
    diag["continuation_widths_m"] = [float(w) for w in widths]
    diag["cut_shortened"] = shortened
    return out
