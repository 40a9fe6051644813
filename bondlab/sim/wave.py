"""Travelling-wave (quasi-steady) solver: the front in the frame moving with it (1D, 2D).

For a uniform flat beam the front settles to a shape that translates at a constant speed
c. In the moving frame u_t = −c u_x, and the model of :mod:`bondlab.sim.problem` (or
:mod:`bondlab.sim.problem2d` for a beam of finite width) becomes a steady problem with one
more unknown, c, and one more equation that pins the front (|g − z0| = tol, docs/physics.md §3)
at a chosen position x_f on the centre line. A pseudo-transient continuation ending in
plain Newton gives the velocity; only its initial guess comes from a coarse, short 1D time
run (in 2D: the 1D wave on every row, and the 2D law's speed).

The window runs from 10 mm behind the front (bonded, u = z0) to the scene's far edge, whose
condition (free, or a given curvature) sets the outer plate shape: the answer depends
weakly on that outer geometry (the front position x_f, i.e. the length of plate still to
bond, and the far-field curvature), and :func:`outer_sensitivity` says how much. In 2D
with gravity the window is cut ahead of the front (:func:`travelling_wave`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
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
    WaveProgress,
    _relax,
    _WaveSystem,
    _x_derivative,
)
from bondlab.sim.problem import BondingProblem1D, substrate_profile
from bondlab.sim.richardson import richardson

__all__ = ["WaveResult", "outer_sensitivity", "predicted_wave_cost_s", "travelling_wave",
           "wave_nodes"]


@dataclass
class WaveResult:
    """A travelling-wave solution.

    Attributes
    ----------
    velocity_m_s : float
        The wave speed c.
    front_m : float
        Where the front was pinned (lab frame, from the start edge).
    wall_s : float
    error_estimate_rel : float or None
        Richardson estimate from a solve with cells × 2.
    diagnostics : dict
    extra : dict
        2D: ``front_edge_m`` (the front on the free edge) and ``velocity_edge_m_s``
        (every line of a travelling wave moves at c).
    """

    scene: Scene
    model: str
    velocity_m_s: float
    front_m: float
    wall_s: float
    error_estimate_rel: float | None = None
    velocity_extrapolated_m_s: float | None = None
    diagnostics: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {"scene": self.scene.name, "model": self.model, "status": "steady",
               "velocity_m_s": self.velocity_m_s, "front_center_m": self.front_m,
               **self.extra,
               "wall_s": self.wall_s, "error_estimate_rel": self.error_estimate_rel,
               "velocity_extrapolated_m_s": self.velocity_extrapolated_m_s,
               "diagnostics": self.diagnostics}
        return out


def _guess(scene: Scene, x_front: float, x_lab: np.ndarray):
    """Gap, pressure and speed of a coarse 1D time run when its front passed x_front.

    Only the Newton initial guess comes from time stepping (cells of 1.5 per adhesive
    zone, a fraction of a second of wall time); the answer is the steady solve's.
    """
    from bondlab.sim.driver import Resolution, run_wave

    p, a = scene.plate, scene.adhesion
    one = replace(scene, plate=replace(p, width=math.inf), cavities=(), source=scene.source)
    v_law = float(velocity_infinite(a.Ea, a.z0, scene.fluid.eta, p.D))
    t_end = 1.6 * x_front / v_law
    one = replace(one, run=replace(one.run, t_end=t_end))
    run = run_wave(one, Resolution.for_scene(one, 1.5), snapshot_interval=t_end / 80,
                   t_end=t_end)
    front, prof = run.front, run.profiles
    t_hit = float(np.interp(x_front, front["x_front_m"], front["t_s"]))
    times = prof["t_s"].unique()
    t_snap = times[np.argmin(np.abs(times - t_hit))]
    snap = prof[prof["t_s"] == t_snap]
    x_snap = float(np.interp(t_snap, front["t_s"], front["x_front_m"]))
    xs = snap["x_m"].to_numpy() - x_snap + x_front  # shift the snapshot's front onto x_front
    gap = np.interp(x_lab, xs, snap["gap_m"].to_numpy())
    pres = np.interp(x_lab, xs, snap["pressure_Pa"].to_numpy(), left=0.0, right=0.0)
    k = np.searchsorted(front["t_s"], t_snap)
    lo, hi = max(k - 20, 0), min(k + 20, len(front) - 1)
    c = float((front["x_front_m"].iloc[hi] - front["x_front_m"].iloc[lo])
              / (front["t_s"].iloc[hi] - front["t_s"].iloc[lo]))
    return np.maximum(gap, 0.5 * a.z0), pres, c


def _solve(scene: Scene, h_fine: float, x_front: float, far_curvature: float, start=None):
    """1D moving-frame solve; ``start`` (c, x_lab, y of a wave pinned at the same front,
    :func:`_start_1d`) replaces the time-run guess."""
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    behind = max(40 * ell, 10e-3)
    x0 = x_front - behind
    if x0 < 0:
        raise InputError(scene.source, "front", f"a front at least {behind:.3g} m from the "
                         "start edge", x_front)
    length = p.length - x0
    win = replace(scene, plate=replace(p, length=length),
                  edges=replace(scene.edges, start="pivot", start_fluid="watertight"),
                  cavities=(), source=scene.source)
    grid = zone_grid(length, h_fine, behind - 10 * ell - 2e-3, behind + 12e-3)
    prob = BondingProblem1D(win, grid)
    prob.far_curvature = far_curvature
    x = grid.x
    pin = int(np.argmin(np.abs(x - behind)))
    reynolds = np.zeros(x.size, bool)
    reynolds[1:-1] = True  # interior Reynolds rows
    system = _WaveSystem(prob, _x_derivative(x), reynolds, pin)
    system.ahead = x > behind + _TOUCHDOWN_AHEAD_M  # a second contact: no wave
    x_pin = float(x[pin])
    guess = _guess if start is None else _start_1d(start)
    gap0, v0, c = guess(scene, x_front, x + x0 - (x_pin + x0 - x_front))
    y = np.zeros((x.size, 3))
    y[:, 0] = prob.s[: x.size] + gap0
    y[:, 2] = v0
    y, c, diag = _relax(system, y.ravel(), c)
    return c, x_pin + x0, diag, y, x + x0


def _start_1d(start):
    """A guess like :func:`_guess`'s from another scene's converged 1D wave (c, x_lab, y,
    its front x_pin and z0), its front moved onto the new one: the opening u − z0 carried
    over, the new z0 under it."""
    c, x_old, y_old, pin_old, z0_old = start
    y_old = y_old.reshape(-1, 3)

    def guess(scene, x_front, x_lab):
        z0 = scene.adhesion.z0
        x_old_here = x_old - pin_old + x_front
        opening = np.interp(x_lab, x_old_here, y_old[:, 0] - z0_old)
        pres = np.interp(x_lab, x_old_here, y_old[:, 2], left=0.0, right=0.0)
        return np.maximum(opening, -0.5 * z0) + z0, pres, c
    return guess


#: Adhesion parameters the continuation of :func:`_adhesion_path` walks, from the
#: thesis's values (table II.2) to the scene's, at most this factor per step in each.
_CONTINUED = ("Ea", "z0", "beta")
_CONTINUATION_FACTOR = 1.6


def _adhesion_path(scene: Scene) -> list[Scene]:
    """Scenes from the thesis's adhesion (Ea, z0, β of table II.2) to the scene's, in
    geometric steps of at most :data:`_CONTINUATION_FACTOR` in each (the last is the scene
    itself); empty when the scene has the thesis's adhesion."""
    from bondlab.params import Adhesion

    base, a = Adhesion(), scene.adhesion
    if not all(math.isfinite(getattr(a, k)) and getattr(a, k) > 0 for k in _CONTINUED):
        return []
    logs = {k: math.log(getattr(a, k) / getattr(base, k)) for k in _CONTINUED}
    n = math.ceil(max(abs(v) for v in logs.values()) / math.log(_CONTINUATION_FACTOR) - 1e-9)
    return [replace(scene, adhesion=replace(a, **{k: getattr(base, k) * math.exp(v * i / n)
                                                  for k, v in logs.items()}),
                    source=scene.source) for i in range(n + 1)] if n else []


def _solve_robust(scene: Scene, h_fine: float, x_front: float, far_curvature: float):
    """:func:`_solve`; when it fails, the same solve reached by continuation in the
    adhesion (:func:`_solve_continued`)."""
    try:
        return _solve(scene, h_fine, x_front, far_curvature)
    except SolverError as exc:
        if not _adhesion_path(scene):
            raise
        return _solve_continued(scene, h_fine, x_front, far_curvature, first=exc)


def _continuation_failed(first, step: Scene, exc: SolverError, steps: int) -> SolverError:
    a = step.adhesion
    return SolverError(f"{first}; continuation in the adhesion from the thesis's values "
                       f"failed at Ea = {a.Ea:.3g} J/m², z0 = {a.z0:.3g} m, β = "
                       f"{a.beta:.3g} m: {exc}",
                       {**exc.diagnostics, "continuation_steps": steps})


def _step_cells(scene: Scene, step: Scene, h_fine: float) -> float:
    """``h_fine`` on ``scene`` as the same cells per adhesive zone ℓ on ``step``."""
    p, a, b = scene.plate, scene.adhesion, step.adhesion
    return h_fine * (adhesive_zone_length(p.D, b.beta, b.Ea)
                     / adhesive_zone_length(p.D, a.beta, a.Ea))


def _solve_continued(scene: Scene, h_fine: float, x_front: float, far_curvature: float,
                     first=None):
    """The 1D wave of ``scene`` by continuation in the adhesion (:func:`_adhesion_path`):
    the first step from the thesis's adhesion (whose time-run guess the wave finds), each
    next one from the wave before, all with the same cells per adhesive zone ℓ."""
    path, start = _adhesion_path(scene) or [scene], None
    for step in path:
        try:
            out = _solve(step, _step_cells(scene, step, h_fine), x_front, far_curvature,
                         start)
        except SolverError as exc:
            raise _continuation_failed(first or "travelling-wave solve", step, exc,
                                       len(path)) from None
        c, x_pin, _, y, x_lab = out
        start = (c, x_lab, y, x_pin, step.adhesion.z0)
    out[2]["continuation_adhesion_steps"] = len(path)
    return out


def _solve_2d_continued(scene: Scene, h_fine: float, x_front: float, ahead,
                        far_curvature: float, y_edge_cells: float, cushion: str, first=None):
    """The 2D wave of ``scene`` by continuation in the adhesion, as
    :func:`_solve_continued`: the thesis's adhesion by :func:`_solve_2d_path`, then each
    step of :func:`_adhesion_path` from the 2D wave before (in the window ahead of the
    front that ``scene`` itself has: ``ahead``, or the default cut of its 1D wave)."""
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
    x_new = zone_grid(length, h_fine, behind - 10 * ell - 2e-3,
                      min(behind + 12e-3, length)).x  # as _solve_2d's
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


#: Furthest the default front may sit from the start edge, as a fraction of the plate
#: length (the plate ahead of it is the outer geometry the wave translates).
_FRONT_MAX_FRACTION = 0.6


def _front_position(scene: Scene, front_m: float | None) -> float:
    """Where the wave is pinned: ``front_m``, or a quarter of the plate, moved further
    when the window behind the front (40 ℓ, ℓ the adhesive zone) needs it.

    Raises
    ------
    InputError
        ``front_m`` given and closer to the start edge than the window behind it.
    SolverError
        The default front cannot fit that window on the plate: a long adhesive zone
        (weak adhesion or a wide well) is out of this model's reach.
    """
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    behind = max(40 * ell, 10e-3)
    if front_m is not None:
        if front_m < behind:
            raise InputError("front_m", "front_m", f"a front at least {behind:.3g} m "
                             f"(40 adhesive zones ℓ = {ell:.3g} m) from the start edge",
                             front_m)
        return float(front_m)
    x_f = max(0.25 * p.length, 1.05 * behind)
    if x_f > _FRONT_MAX_FRACTION * p.length:
        raise SolverError(
            f"the travelling-wave window (40 adhesive zones ℓ = {ell:.3g} m behind the front) "
            f"does not fit on the {p.length:.3g} m plate: this scene is out of the wave "
            "model's reach (use the time-stepping models)",
            {"adhesive_zone_m": ell, "window_behind_m": behind, "length_m": p.length})
    return x_f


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
#: away from it, :func:`bondlab.sim.stripes.stripe_nodes`). The velocity converges in y
#: slowly at the edges (see :data:`STRIPE_ORDER`); fine edges and coarse strips keep the
#: rows few.
STRIPE_EDGE_CELLS = 0.125
#: Order of convergence the Richardson estimate assumes on stripes: the cavity edges make
#: the velocity converge about first order in the edge spacing (S8B6 zone 1: 75.47,
#: 70.60, 68.63, 67.50 mm/s at edge spacings 2, 1, 1/2, 1/4 x cells, differences falling
#: by 0.40 and 0.57 per halving), not second as the flat beam.
STRIPE_ORDER = 1.0


def _solve_2d(scene: Scene, h_fine: float, x_front: float, ahead: float,
              far_curvature: float, y_edge_cells: float, guess, cushion: str = "open",
              start=None):
    """Moving-frame solve on a beam of finite width (window [x_f − behind, x_f + A]).

    ``guess`` is the infinitely wide plate's wave (c, x, u), the start when ``start`` (a
    solution on another beam: c, y, problem) is not given.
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
    grid = zone_grid(length, h_fine, behind - 10 * ell - 2e-3, min(behind + 12e-3, length))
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
    if callable(start):  # a start built on this problem's nodes (stripes.widened_start)
        c, Y = start(prob)
        Y = _repinned(Y, prob, j_c, i_pin)
    elif start is not None:
        c, Y = start[0], remap_state(start[1], start[2], prob)
    else:
        Y = np.zeros((prob.n, 3))
        Y[:, 0] = prob.s + np.tile(np.interp(x + x0, x1, gap1), ny)
        c = c1 * _start_speed_ratio(scene)
    y, c, diag = _relax(system, Y.ravel(), c, carry=callable(start))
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

    A start interpolated across rows (:func:`bondlab.sim.stripes.widened_start`) has its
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


def travelling_wave(scene: Scene, *, front_m: float | None = None,
                    far_curvature: float = 0.0, h_fine: float | None = None,
                    error_estimate: bool = True, ahead_m: float | None = None,
                    cushion: str = "open", y_edge_cells: float = 2.0,
                    solver_2d=None, progress: bool | None = None) -> WaveResult:
    """Velocity of the steady travelling front on a flat uniform plate, 1D or 2D.

    In the frame moving with the front, u_t = −c u_x and the model becomes one steady
    problem in (state, c), pinned at the front (docs/physics.md §3). An infinitely wide plate
    (``plate.width = inf``) is solved in 1D over the whole remaining plate; a beam of
    finite width in 2D (half the beam with the symmetry line, free long edges with ν).

    In 2D with gravity the window ends A ahead of the front (``ahead_m``; default: where a
    free overhang would sag by ``SAG_FRACTION`` of the opening under its own weight, see
    :data:`SAG_FRACTION`): the air under a finite beam escapes sideways and the outer plate
    sinks on its own time scale, so far ahead of the front it does not translate with it.
    The cut is a free edge carrying the outer plate's moment (``far_curvature``) with the
    air open to the room; :func:`outer_sensitivity` says how much the answer depends on A,
    the far-field curvature and a closed air cushion.

    Parameters
    ----------
    scene : Scene
        A flat scene without cavities.
    front_m : float, optional
        Where the front is (lab frame), m: sets the length of plate still to bond, the
        outer geometry (1D; in 2D only through the default cut). Default: a quarter of
        the beam length, or further when the window behind the front (40 adhesive zones)
        needs it (:func:`_front_position`).
    far_curvature : float
        Curvature imposed at the far edge or cut (0 = moment free), m⁻¹.
    h_fine : float, optional
        Cell size in the front zone (default ℓ/3, as the time stepper).
    error_estimate : bool
        Also solve with cells × 2 and report the Richardson estimate.
    ahead_m : float, optional
        2D: plate kept ahead of the front, m (default from ``SAG_FRACTION``).
    cushion : {"open", "closed"}
        2D: the air at the cut is open to the room (p = 0) or sealed (no flux).
    y_edge_cells : float
        2D: node spacing at a free long edge, in x cells (as :func:`simulate_2d`).
    solver_2d : callable, optional
        2D: the moving-frame solve, called as :func:`_solve_2d_robust` (default); the
        full-width stripe wave passes one that starts from its one-period wave
        (:func:`bondlab.sim.stripes.full_width_solver`).
    progress : bool, optional
        Show the pseudo-time steps on the terminal (:class:`WaveProgress`; default: when
        stderr is a terminal; the CLI passes False under ``--json``).

    Returns
    -------
    WaveResult
        In 2D, ``diagnostics`` also holds the front shape (``front_shape_m``), the window
        and the cut; ``front_edge_m`` is the front on the free edge.

    Raises
    ------
    SolverError
        No travelling wave found (the front stalls, the plate touches down ahead of it,
        no convergence even by continuation in the adhesion from the thesis's values, or
        the window does not fit on the plate).

    Notes
    -----
    A solve that fails from the time-run guess is retried by continuation in the adhesion
    (Ea, z0, β) from the thesis's values (:func:`_adhesion_path`), each converged wave
    the start of the next; the diagnostics then count the steps.
    """
    from bondlab.sim.stripes import x_invariant_stripes

    if scene.substrate.shape != "flat" or (scene.cavities and
                                           x_invariant_stripes(scene) is None):
        raise InputError(scene.source, "substrate/cavity", "a flat beam without cavities, "
                         "or with cavity stripes over the whole length, for the "
                         "travelling-wave model (use the time-stepping models)")
    if cushion not in ("open", "closed"):
        raise InputError(scene.source, "cushion", '"open" or "closed"', cushion)
    a, p = scene.adhesion, scene.plate
    h = h_fine or adhesive_zone_length(p.D, a.beta, a.Ea) / 3.0
    x_f = _front_position(scene, front_m)
    with WaveProgress(progress) as bar:
        return _travelling_wave(scene, h, x_f, far_curvature, error_estimate, ahead_m,
                                cushion, y_edge_cells, solver_2d, bar)


def _travelling_wave(scene, h, x_f, far_curvature, error_estimate, ahead_m, cushion,
                     y_edge_cells, solver_2d, bar) -> WaveResult:
    """:func:`travelling_wave` once its arguments are checked, under its progress ``bar``."""
    p = scene.plate
    t0 = time.perf_counter()
    bar.stage = f"wave, cells {h * 1e6:.0f} µm"
    if p.is_1d:
        c, x_pin, diag, _, _ = _solve_robust(scene, h, x_f, far_curvature)
        extra = {}
    else:
        solve2d = solver_2d or _solve_2d_robust
        sol = solve2d(scene, h, x_f, ahead_m, far_curvature, y_edge_cells, cushion)
        c, x_pin, diag, shape, guess = (sol.velocity_m_s, sol.front_m, sol.diagnostics,
                                        sol.shape, sol.guess)
        # every line of a travelling wave moves at c; the free edge leads the centre line
        extra = {"front_edge_m": shape["x_front_m"][-1], "velocity_edge_m_s": c}
        diag["front_shape_m"] = shape
    wall = time.perf_counter() - t0
    res = WaveResult(scene, "wave", c, x_pin, wall,
                     diagnostics={**diag, "h_fine_m": h, "far_curvature_m-1": far_curvature},
                     extra=extra)
    if error_estimate:
        bar.stage = f"wave, error estimate on cells {2 * h * 1e6:.0f} µm"
        if p.is_1d:
            c2 = _solve_robust(scene, 2 * h, x_f, far_curvature)[0]
        else:
            c2 = solve2d(scene, 2 * h, x_f, diag["ahead_m"], far_curvature,
                         y_edge_cells, cushion, guess).velocity_m_s
        est = richardson(c, c2, order=STRIPE_ORDER if scene.cavities else 2.0)
        res.error_estimate_rel = float(est.error_rel)
        res.velocity_extrapolated_m_s = float(est.extrapolated)
        res.diagnostics["companion"] = {"h_fine_m": 2 * h, "velocity_m_s": float(c2)}
        res.wall_s = time.perf_counter() - t0
    return res


def outer_sensitivity(scene: Scene, fronts_m=None, h_fine=None, aheads_m=None,
                      curvatures_m=None) -> dict:
    """How much the wave speed depends on the outer geometry.

    1D: the front position (the length of plate still to bond). 2D: the plate kept ahead
    of the front (``aheads_m``, default ½, ¾ and 1 × the default cut), the far-field
    curvature at the cut (``curvatures_m``, m⁻¹; default ± q A²/(8 D), a quarter of the
    root curvature of a free overhang of length A under its own weight q = ρ g tw) and a
    closed air cushion (the cut watertight instead of open).

    Returns
    -------
    dict
        ``rows`` (one per variant: its parameters and ``velocity_m_s``) and
        ``spread_rel``, the relative spread of the velocities. A variant with no travelling
        wave (the plate reaches the substrate ahead of the front) has ``velocity_m_s``
        None and its ``error``.
    """
    p = scene.plate
    rows = []
    if p.is_1d:
        fronts = (fronts_m if fronts_m is not None
                  else np.array([0.15, 0.25, 0.4, 0.55]) * p.length)
        for xf in fronts:
            r = travelling_wave(scene, front_m=float(xf), h_fine=h_fine, error_estimate=False)
            rows.append({"front_m": float(xf), "velocity_m_s": r.velocity_m_s})
    else:
        base = travelling_wave(scene, h_fine=h_fine, error_estimate=False)
        A = base.diagnostics["ahead_m"]
        rows.append({"ahead_m": A, "far_curvature_m-1": 0.0, "cushion": "open",
                     "velocity_m_s": base.velocity_m_s})
        aheads = aheads_m if aheads_m is not None else (0.5 * A, 0.75 * A)
        variants = [{"ahead_m": float(ahead)} for ahead in aheads]
        if curvatures_m is None:  # a quarter of a free overhang's root curvature
            k = -scene.G * A**2 / (8.0 * p.D)
            curvatures_m = (-k, k) if k > 0 else ()
        variants += [{"ahead_m": A, "far_curvature": float(k)} for k in curvatures_m]
        if base.diagnostics["cut"]:
            variants.append({"ahead_m": A, "cushion": "closed"})
        for v in variants:
            row = {"ahead_m": v["ahead_m"], "far_curvature_m-1": v.get("far_curvature", 0.0),
                   "cushion": v.get("cushion", "open")}
            try:
                r = travelling_wave(scene, h_fine=h_fine, error_estimate=False, **v)
                row["velocity_m_s"] = r.velocity_m_s
            except SolverError as exc:  # e.g. a curvature that bends the plate down on
                row.update(velocity_m_s=None, error=str(exc))  # the substrate
            rows.append(row)
    v = np.array([r["velocity_m_s"] for r in rows if r["velocity_m_s"] is not None])
    return {"rows": rows, "spread_rel": float((v.max() - v.min()) / v.mean())}


#: Cost model of one wave prediction (the solve, its Richardson companion on cells × 2 and
#: the 1D start): CPU ≈ WAVE_COST_S · (nodes / 10⁴)^WAVE_COST_EXPONENT, nodes those of the
#: main solve (:func:`wave_nodes`). Least squares of log CPU time on log nodes over 17 runs
#: of ``bench/patterns.py --waves --layout period`` (2-core VM, one process, loaded by
#: other jobs: CPU time, ``time.process_time``): the 15 one-period tournament zones (3936-
#: 10824 nodes, 5.2-15.4 s) and the flat 1D and 2D waves (1.4 and 7.7 s); every one within
#: 0.75-1.37× of it. The full width has its own model (:data:`FULL_WIDTH_COST_S`).
WAVE_COST_S = 10.7
WAVE_COST_EXPONENT = 0.622


#: Cost of the full-width stripe wave with its companion
#: (:func:`bondlab.sim.stripes.full_width_solver`): CPU ≈ FULL_WIDTH_FIRST_COST_S ·
#: (n₀ / 10⁴)^e + FULL_WIDTH_COST_S · [Σ over the other beams of the continuation in the
#: width of (nodes on cells × 2 / 10⁴)^e + (nodes of the scene / 10⁴)^e], e =
#: FULL_WIDTH_COST_EXPONENT, n₀ the first beam's nodes on cells × 2: the continuation
#: runs on the companion's cells, the requested cells once from its wave. The first beam
#: starts from the flat 1D wave (often by continuation in the adhesion too), the others
#: from a converged wave: per node it costs an order of magnitude more. The exponent is
#: the growth of the sparse factorisations, which dominate (80 % of S3B1 z1's CPU time);
#: the two constants are fitted (least squares of the relative error) on the four zones
#: measured with ``bench/patterns.py --waves --layout full`` (BENCHMARKS.md, issue 12;
#: 2-core VM loaded by other jobs, one process, CPU time): S3B1 z1, z2, z3 and S2B5 z1
#: (one width), 80.1, 174.6, 415.4 and 479.7 s, predicted 1.39, 0.86, 0.68 and 0.72 × that.
FULL_WIDTH_FIRST_COST_S = 90.9
FULL_WIDTH_COST_S = 6.2
FULL_WIDTH_COST_EXPONENT = 1.4


def wave_nodes(scene: Scene, h_fine: float | None = None, layout: str = "auto") -> int:
    """Nodes of the travelling-wave solve of a scene, from its geometry alone (no solve).

    The window runs from 40 adhesive zones behind the default front to the far edge (the
    gravity cut is not known before the 1D solve: the whole remaining plate is counted);
    across, the nodes of :func:`bondlab.sim.run2d.cross_nodes` (flat) or of
    :func:`bondlab.sim.stripes.stripe_cross_nodes` (stripes, one period when they repeat).
    """
    from bondlab.sim.run2d import cross_nodes
    from bondlab.sim.stripes import (
        auto_layout,
        period_scene,
        stripe_cross_nodes,
        window_cavities,
    )

    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    h = h_fine or ell / 3.0
    behind = max(40 * ell, 10e-3)
    x_f = _front_position(scene, None)
    length = behind + p.length - x_f
    nx = zone_grid(length, h, behind - 10 * ell - 2e-3, min(behind + 12e-3, length)).x.size
    if p.is_1d:
        return int(nx)
    if scene.cavities:
        if layout == "auto":
            layout = auto_layout(scene)
        solved = period_scene(scene) if layout == "period" else scene
        win = replace(solved, cavities=window_cavities(solved, solved.plate.length),
                      source=scene.source)
        ny = stripe_cross_nodes(win, 2.0 * h, STRIPE_EDGE_CELLS * h)[0].size
    else:
        ny = cross_nodes(scene, h)[0].size
    return int(nx * ny)


def predicted_wave_cost_s(scene: Scene, layout: str = "auto") -> float:
    """Predicted CPU time of one wave prediction with its error estimate, s
    (:data:`WAVE_COST_S`); stripes in ``layout`` (:func:`bondlab.sim.stripes.stripe_wave`;
    the full width: :data:`FULL_WIDTH_COST_S`)."""
    from bondlab.sim.stripes import auto_layout, width_steps

    def cost(nodes):
        return WAVE_COST_S * (nodes / 1e4) ** WAVE_COST_EXPONENT

    if scene.cavities and not scene.plate.is_1d:
        if layout == "auto":
            layout = auto_layout(scene)
        if layout == "full":  # the continuation on cells x 2, then the scene's cells once
            p, a = scene.plate, scene.adhesion
            h = adhesive_zone_length(p.D, a.beta, a.Ea) / 3.0
            n = [wave_nodes(beam, 2.0 * h, "full") for beam in width_steps(scene)]
            n.append(wave_nodes(scene, layout="full"))
            t = [(k / 1e4) ** FULL_WIDTH_COST_EXPONENT for k in n]
            return FULL_WIDTH_FIRST_COST_S * t[0] + FULL_WIDTH_COST_S * sum(t[1:])
        return cost(wave_nodes(scene, layout=layout))
    return cost(wave_nodes(scene))
