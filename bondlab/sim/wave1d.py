"""The travelling wave on an infinitely wide plate (1D): the moving-frame solve, its start
from a short coarse time run, and the continuation in the adhesion (Ea, z0, β) from the
thesis's values that reaches the hard cases (:func:`bondlab.sim.wave.travelling_wave`
calls these; :mod:`bondlab.sim.wave2d` starts every 2D solve from this wave)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from bondlab.errors import InputError, SolverError
from bondlab.laws import velocity_infinite
from bondlab.params import Scene
from bondlab.sim.grid import adhesive_zone_length, zone_grid
from bondlab.sim.moving_frame import (
    _TOUCHDOWN_AHEAD_M,
    _relax,
    _WaveSystem,
    _x_derivative,
)
from bondlab.sim.problem import BondingProblem1D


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
