"""Drivers of the 1D bonding-wave model: time runs, static blade, convergence study.

The grid puts ``cells_per_zone`` cells in the adhesive zone ℓ = (D β²/(2 Ea))^(1/4) where
the front is, and grows geometrically beyond: on a flat, uniform beam the fine zone
travels with the front (from 10 ℓ + 2 mm behind it to max(50 ℓ, 15 mm) ahead, moved
whenever the front nears its end); on a shaped substrate or with cavities it covers the
whole predicted path (closed-form law), extended automatically if the front gets further.
Every run can report its own discretisation error by Richardson extrapolation against a
companion run with twice the cell size and eight times the step tolerance (both errors
are second order: BDF2 in time, three-point formulas in space, and the BDF2 step scales
as tolerance^(1/3)).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
import scipy
from scipy.optimize import minimize_scalar

from bondlab import __version__
from bondlab.errors import InputError, SolverError
from bondlab.laws import (
    bow_elastic_energy,
    spacer_elastic_energy,
    static_unbonded_length,
    velocity_infinite,
)
from bondlab.masks import cavity_shapes
from bondlab.params import Scene
from bondlab.sim.fronts import front_position
from bondlab.sim.grid import Grid1D, adhesive_zone_length, front_zone_grid, zone_grid
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.result import BladeResult, SimulationResult
from bondlab.sim.solvers import BDF2Stepper, StepperOptions, solve_static
from bondlab.sim.trackers import (
    FrontTracker,
    ProfileTracker,
    ProgressTracker,
    RegridTracker,
    SimState,
    StopTracker,
)
from bondlab.steady import fit_steady_velocity

__all__ = [
    "Resolution",
    "blade_equilibrium_1d",
    "convergence_study_1d",
    "simulate_1d",
]


@dataclass(frozen=True)
class Resolution:
    """Discretisation of a run: fine cell size and the step tolerance.

    Parameters
    ----------
    h_fine : float
        Cell size in the front zone, m.
    rtol : float
        Relative step tolerance of BDF2 (the absolute tolerance is 40 z0 · rtol).
    """

    h_fine: float
    rtol: float = 3e-5

    @classmethod
    def for_scene(cls, scene: Scene, cells_per_zone: float = 3.0, rtol: float | None = None):
        """``cells_per_zone`` cells across the adhesive zone ℓ = (D β²/(2 Ea))^(1/4).

        The step tolerance follows the cells (3e-5 at 3 cells, × (3/cells)³), as in
        :meth:`coarser`, so that time and space errors stay in the same ratio.
        """
        a, p = scene.adhesion, scene.plate
        ell = adhesive_zone_length(p.D, a.beta, a.Ea)
        if rtol is None:
            rtol = 3e-5 * (3.0 / cells_per_zone) ** 3
        return cls(ell / cells_per_zone, rtol)

    def coarser(self, factor: float = 2.0) -> Resolution:
        """Cells × factor and tolerance × factor³ (same ratio of time to space error)."""
        return Resolution(self.h_fine * factor, self.rtol * factor**3)


def _effective_energy(scene: Scene) -> float:
    sub, p = scene.substrate, scene.plate
    if sub.shape == "bow":
        return scene.adhesion.Ea - float(bow_elastic_energy(sub.bow, p.R, p.D))
    if sub.shape == "spacer":
        return scene.adhesion.Ea - float(spacer_elastic_energy(0.0, sub.bow, sub.spacer_length,
                                                               p.D))
    return scene.adhesion.Ea


def _versions() -> dict:
    return {"bondlab": __version__, "numpy": np.__version__, "scipy": scipy.__version__}


def _remap(old: Grid1D, new: Grid1D):
    def mapping(y):
        Y = y.reshape(old.n, 3)
        return np.column_stack([np.interp(new.x, old.x, Y[:, k]) for k in range(3)]).ravel()
    return mapping


def _check_1d(scene: Scene) -> None:
    """The 1D model holds full-width trenches only; refuse stripes and polygons."""
    for i, cav in enumerate(scene.cavities):
        rects, polys = cavity_shapes(cav)
        if polys or any(not (np.isinf(y0) and np.isinf(y1)) for _, _, y0, y1 in rects):
            raise InputError(scene.source, f"cavity[{i}]", "only full-width trenches "
                             "(y0 = -inf, y1 = inf) in the 1D model; use the 2d model for "
                             "other cavities")


def _run_wave(scene: Scene, res: Resolution, *, progress: bool, snapshot_interval: float | None,
              t_end: float, solver_options: dict | None = None, make_problem=None,
              remap=None, extra_trackers=()):
    """Time-integrate a wave scene; returns the trackers' data and the stepper stats.

    ``make_problem(grid)`` builds the discrete problem on an x-grid (default: 1D) and
    ``remap(old_problem, new_problem)`` maps a state when the front zone moves or is
    extended.
    """
    make_problem = make_problem or (lambda g: BondingProblem1D(scene, g))
    remap = remap or (lambda old, new: _remap(old.grid, new.grid))
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    v_law = float(velocity_infinite(max(a.Ea, 1e-6), a.z0, scene.fluid.eta, p.D))
    # initial front, then the predicted path with a generous margin
    probe = BondingProblem1D(scene, front_zone_grid(p.length, res.h_fine, p.length))
    x0 = front_position(probe.grid.x, probe.initial_state().reshape(-1, 3)[:, 0] - probe.s,
                        a.z0, probe.front_tol)
    margin = max(10 * ell, 2e-3)
    # A flat, uniform beam gets a fine zone that travels with the front (behind it the
    # plate lies bonded and flat, far ahead it is smooth); a shaped substrate or cavities
    # keep the fine zone over the whole predicted path, extended if the front gets further.
    moving = scene.substrate.shape == "flat" and not scene.cavities
    behind, ahead = margin + 10 * ell, max(50 * ell, 15e-3)

    def zone(x_front):
        if moving:
            return zone_grid(p.length, res.h_fine, x_front - behind, x_front + ahead)
        return front_zone_grid(p.length, res.h_fine, x_front)

    grid = zone(x0 if moving else x0 + 1.3 * v_law * t_end + 2 * margin)
    problem = make_problem(grid)
    opts = StepperOptions(rtol=res.rtol, atol=40.0 * a.z0 * res.rtol, **(solver_options or {}))
    stepper = BDF2Stepper(problem, problem.initial_state(), opts)
    front = FrontTracker()
    stop = StopTracker(p.length, margin=max(5 * ell, 1e-3), v_scale=v_law,
                       window=min(0.5, t_end / 5))
    regrid = RegridTracker(margin)
    trackers = [front, stop, regrid, ProgressTracker(t_end, enabled=progress),
                *extra_trackers]
    profiles = ProfileTracker(snapshot_interval) if snapshot_interval else None
    if profiles:
        trackers.append(profiles)
    state = SimState(0.0, stepper.y, problem)
    for tr in trackers:
        tr.initialize(state)
    reason, regrids = None, 0
    t_start = time.perf_counter()
    try:
        while stepper.t < t_end - 1e-12:
            stepper.step(t_end)
            state = SimState(stepper.t, stepper.y, problem)
            for tr in trackers:
                if tr.due(state.t):
                    r = tr.handle(state)
                    reason = reason or r
            if reason == "regrid":
                grid = zone(state.front if moving else grid.x_fine + 0.3 * p.length)
                new = make_problem(grid)
                stepper.remap(remap(problem, new))
                problem = stepper.problem = new
                regrids += 1
                reason = None
            elif reason is not None:
                break
    finally:
        for tr in trackers:
            tr.finalize(SimState(stepper.t, stepper.y, problem))
    wall = time.perf_counter() - t_start
    diag = {**stepper.stats.as_dict(), "nodes": problem.n, "h_fine_m": res.h_fine,
            "rtol": res.rtol, "atol_m": opts.atol, "regrids": regrids,
            "moving_zone": moving,
            "adhesive_zone_m": ell, "versions": _versions()}
    return front.data, (profiles.data if profiles else pd.DataFrame()), reason, wall, diag


def _fit(front: pd.DataFrame, window, length: float, reason: str | None):
    t = front["t_s"].to_numpy()
    x = front["x_front_m"].to_numpy()
    if reason == "reached_end":  # the free-edge snap-through is not the steady wave
        keep = x < 0.9 * length
        t, x = t[keep], x[keep]
    tu = np.linspace(t[0], t[-1], 400)
    xu = np.interp(tu, t, x)
    return fit_steady_velocity(tu, xu, window, source="simulated front")


def simulate_1d(scene: Scene, resolution: Resolution | None = None, *, window="auto",
                error_estimate: bool = True, progress: bool = False,
                snapshot_interval: float | None = None,
                solver_options: dict | None = None) -> SimulationResult:
    """Front propagation on an infinitely wide plate (the scene's width is ignored).

    Parameters
    ----------
    scene : Scene
        A ``wave`` scene; ``run.t_end`` sets the simulated time.
    resolution : Resolution, optional
        Default :meth:`Resolution.for_scene`.
    window : "auto", "thesis" or (t0, t1)
        Velocity fit window (see :func:`bondlab.steady.fit_steady_velocity`).
    error_estimate : bool
        Also run the coarser companion and report ``error_estimate_rel`` (Richardson).
    progress : bool
        Show a progress bar.
    snapshot_interval : float, optional
        Keep gap/pressure profiles every this many simulated seconds.
    solver_options : dict, optional
        Overrides of :class:`bondlab.sim.solvers.StepperOptions` fields (``max_newton``,
        ``dt_max``, ``dt_min``, ...).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SolverError
        If the time stepping fails (no Newton convergence down to the smallest step,
        negative gap); the error carries the solver diagnostics.

    Examples
    --------
    >>> from bondlab.params import load_scene
    >>> scene = load_scene("thesis_beam_1d", ["run.t_end=1.0"])
    >>> res = simulate_1d(scene, error_estimate=False)
    >>> res.status
    'steady'
    """
    if scene.scenario != "wave":
        raise InputError(scene.source, "scenario", '"wave" for a time run (use '
                         "blade_equilibrium_1d for a blade scene)", scene.scenario)
    _check_1d(scene)
    res = resolution or Resolution.for_scene(scene)
    t_end = scene.run.t_end
    front, profiles, reason, wall, diag = _run_wave(
        scene, res, progress=progress, snapshot_interval=snapshot_interval, t_end=t_end,
        solver_options=solver_options)
    length = scene.plate.length
    status, v, u, win, stopped_at = _outcome(front, window, length, reason, diag)
    result = SimulationResult(scene, "1d", status, v, u, win, front, profiles, wall, diag,
                              stopped_at_m=stopped_at)
    if error_estimate and v is not None:
        coarse = res.coarser()
        c_front, _, c_reason, c_wall, _ = _run_wave(scene, coarse, progress=False,
                                                    snapshot_interval=None, t_end=t_end,
                                                    solver_options=solver_options)
        _richardson(result, c_front, c_reason, c_wall, coarse)
    return result


def _outcome(front: pd.DataFrame, window, length: float, reason: str | None, diag: dict):
    """Status, velocity, its uncertainty, fit window and stop position of a run."""
    if reason == "stopped":
        t_last = float(front["t_s"].iloc[-1])
        return "stopped", None, None, (t_last, t_last), float(front["x_front_m"].iloc[-1])
    fit = _fit(front, window, length, reason)
    diag["drift_rel"] = fit.drift_rel
    status = "steady"
    if reason == "reached_end":
        status = "reached_end"
    elif fit.drift_rel > 0.1:
        status = "unsteady"
    return status, fit.velocity_m_s, fit.velocity_u_m_s, (fit.t_start_s, fit.t_end_s), None


def _richardson(result: SimulationResult, c_front: pd.DataFrame, c_reason, c_wall: float,
                coarse: Resolution) -> None:
    """Error estimate from the companion run (cells × 2, tolerance × 8; order 2)."""
    if c_reason == "stopped":
        return
    v = result.velocity_m_s
    v_c = _fit(c_front, result.window_s, result.scene.plate.length, c_reason).velocity_m_s
    result.error_estimate_rel = abs(v - v_c) / 3.0 / abs(v)
    result.velocity_extrapolated_m_s = v + (v - v_c) / 3.0
    result.diagnostics["companion"] = {"h_fine_m": coarse.h_fine, "rtol": coarse.rtol,
                                       "velocity_m_s": v_c, "wall_s": c_wall}


def blade_equilibrium_1d(scene: Scene, resolution: Resolution | None = None, *,
                         error_estimate: bool = True, gravity: bool = True) -> BladeResult:
    """Static equilibrium of the plate on a blade at the far edge (chapter V.1), by Newton.

    The far edge pivots at z0 + tb, the start edge keeps the scene's condition, v = 0.
    The unbonded length L is that of the clamped cantilever (eq. II.9) fitted to the
    computed opening: the quantity eq. II.12 predicts. The threshold front (last point with
    |g − z0| < 15 nm) sits ≈ 0.5 mm further from the start edge, where the opening
    reaches the threshold; it is reported as ``L_front_m``.

    Parameters
    ----------
    scene : Scene
    resolution : Resolution, optional
    error_estimate : bool
        Also solve with cells × 2 and report ``error_estimate_rel`` (Richardson, order 2).
    gravity : bool
        False drops G (eq. II.12 has no gravity); the default keeps the scene's gravity.

    Returns
    -------
    BladeResult
    """
    _check_1d(scene)
    if not gravity:
        scene = replace(scene, gravity=replace(scene.gravity, g=0.0))
    res = resolution or Resolution.for_scene(scene)
    L, x_front, profile, wall, diag = _solve_blade(scene, res.h_fine)
    law = float(static_unbonded_length(scene.blade.thickness, scene.plate.D, scene.adhesion.Ea))
    out = BladeResult(scene, L, x_front, law, profile, wall, diag)
    if error_estimate:
        L_c = _solve_blade(scene, 2 * res.h_fine)[0]
        out.error_estimate_rel = abs(L - L_c) / 3.0 / L
        diag["companion"] = {"h_fine_m": 2 * res.h_fine, "L_m": L_c}
    return out


def _solve_blade(scene: Scene, h_fine: float):
    p, a = scene.plate, scene.adhesion
    if a.Ea <= 0:
        raise InputError(scene.source, "adhesion.Ea", "> 0 for a blade equilibrium", a.Ea)
    L_law = float(static_unbonded_length(scene.blade.thickness, p.D, a.Ea))
    if L_law >= p.length:
        raise InputError(scene.source, "blade.thickness", "a blade whose unbonded length "
                         f"(II.12: {L_law:.4g} m) fits on the plate", scene.blade.thickness)
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    x_c = p.length - L_law
    grid = zone_grid(p.length, h_fine, x_c - 0.15 * L_law - 20 * ell, x_c + 0.15 * L_law)
    problem = BondingProblem1D(scene, grid, static=True)
    t0 = time.perf_counter()
    y, diag = solve_static(problem, problem.initial_state())
    wall = time.perf_counter() - t0
    gap = y.reshape(-1, 3)[:, 0] - problem.s
    if np.min(gap) <= 0:
        raise SolverError("static solution has a negative gap", {"min_gap_m": float(gap.min())})
    x_front = front_position(grid.x, gap, a.z0, problem.front_tol)
    if not grid.x_fine_start < x_front < grid.x_fine:
        raise SolverError("static contact point left the refined zone",
                          {"front_m": x_front, "zone_m": (grid.x_fine_start, grid.x_fine)})
    profile = pd.DataFrame({"x_m": grid.x, "gap_m": gap})
    L_beam = _clamped_length(grid.x, gap - a.z0, scene.blade.thickness,
                             p.length, x_front)
    diag.update({"nodes": grid.n, "h_fine_m": h_fine, "L_front_m": p.length - x_front,
                 "versions": _versions()})
    return L_beam, x_front, profile, wall, diag


def _clamped_length(x, opening, tb, length, x_guess):
    """Length of the clamped cantilever (II.9) that best fits the unbonded span.

    The opening ``tb/2 (3r² − r³)``, r = (x − x_c)/(length − x_c), is fitted over the
    span where the opening exceeds 5 % of tb; the clamp point x_c is where eq. II.12's
    beam starts, so ``length − x_c`` is the unbonded length it predicts.
    """
    sel = (opening > 0.05 * tb) & (x < length)

    def misfit(xc):
        r = (x[sel] - xc) / (length - xc)
        return float(np.sum((0.5 * tb * (3 * r**2 - r**3) - opening[sel]) ** 2))

    span = length - x_guess
    best = minimize_scalar(misfit, bounds=(x_guess - 0.2 * span, x_guess + 0.1 * span),
                           method="bounded", options={"xatol": 1e-9})
    return float(length - best.x)


def convergence_study_1d(scene: Scene, levels: int = 4, finest: Resolution | None = None,
                         window="auto") -> pd.DataFrame:
    """Velocity against resolution: cells × time tolerance → v, wall time, observed order.

    Parameters
    ----------
    scene : Scene
    levels : int
        Number of resolutions, each coarser by 2 in cells and 8 in tolerance.
    finest : Resolution, optional
        Finest level (default: :meth:`Resolution.for_scene` refined twice).
    window
        Fit window, as in :func:`simulate_1d`.

    Returns
    -------
    DataFrame
        One row per level, coarsest first: ``h_fine_m``, ``rtol``, ``velocity_m_s``,
        ``wall_s``, ``steps``, ``newton_iterations``, ``observed_order`` (from three
        consecutive levels), ``velocity_extrapolated_m_s`` (Richardson with the observed
        order when it is sane, else 2) and ``error_rel`` (against the finest extrapolation).
    """
    if levels < 2:
        raise InputError("--levels", "levels", "at least 2", levels)
    finest = finest or Resolution(Resolution.for_scene(scene).h_fine / 4.0, 3e-5 / 64)
    res_list = [finest.coarser(2.0**k) for k in range(levels - 1, -1, -1)]
    rows = []
    for r in res_list:
        out = simulate_1d(scene, r, window=window, error_estimate=False)
        if out.velocity_m_s is None:
            raise SolverError("front stopped during the convergence study", out.diagnostics)
        rows.append({"h_fine_m": r.h_fine, "rtol": r.rtol, "velocity_m_s": out.velocity_m_s,
                     "wall_s": out.wall_s, "steps": out.diagnostics["steps"],
                     "newton_iterations": out.diagnostics["newton_iterations"],
                     "nodes": out.diagnostics["nodes"]})
    df = pd.DataFrame(rows)
    v = df["velocity_m_s"].to_numpy()
    order = np.full(len(v), np.nan)
    ext = np.full(len(v), np.nan)
    for i in range(1, len(v)):
        p = 2.0
        if i >= 2:
            d1, d2 = v[i - 1] - v[i - 2], v[i] - v[i - 1]
            if d1 != 0 and d2 != 0 and d1 / d2 > 0:
                order[i] = np.log2(d1 / d2)
                if 0.5 < order[i] < 4.0:
                    p = order[i]
        ext[i] = v[i] + (v[i] - v[i - 1]) / (2.0**p - 1.0)
    df["observed_order"] = order
    df["velocity_extrapolated_m_s"] = ext
    df["error_rel"] = np.abs(v - ext[-1]) / abs(ext[-1])
    return df
