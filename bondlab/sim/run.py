"""The 1D bonding-wave model's entry points: time runs and their convergence study.

The time loop, the fine-zone policy and the outcome of a run are
:mod:`bondlab.sim.driver`'s (shared with the 2D model); the static blade is
:mod:`bondlab.sim.blade`'s. Every run can report its own discretisation error by
Richardson extrapolation against a companion run with twice the cell size and eight times
the step tolerance (:func:`bondlab.sim.driver.companion_error`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError, SolverError
from bondlab.params import Scene
from bondlab.sim.blade import blade_equilibrium_1d
from bondlab.sim.driver import Resolution, companion_error, outcome, run_wave
from bondlab.sim.energy import EnergyTracker
from bondlab.sim.problem import check_1d
from bondlab.sim.result import SimulationResult
from bondlab.sim.richardson import richardson

__all__ = [
    "Resolution",
    "blade_equilibrium_1d",
    "convergence_study_1d",
    "simulate_1d",
]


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
        With its ``energy_audit`` (:class:`bondlab.sim.energy.EnergyTracker`).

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
    check_1d(scene)
    res = resolution or Resolution.for_scene(scene)
    t_end = scene.run.t_end
    energy = EnergyTracker()
    run = run_wave(scene, res, progress=progress, snapshot_interval=snapshot_interval,
                   t_end=t_end, solver_options=solver_options, extra_trackers=(energy,))
    out = outcome(run.front, window, scene.plate.length, run.reason, run.diagnostics)
    result = SimulationResult(scene, "1d", out.status, out.velocity_m_s, out.velocity_u_m_s,
                              out.window_s, run.front, run.profiles, run.wall_s,
                              run.diagnostics, stopped_at_m=out.stopped_at_m,
                              energy_audit=energy.audit.to_dict())
    if error_estimate and out.velocity_m_s is not None:
        coarse = res.coarser()
        companion = run_wave(scene, coarse, t_end=t_end, solver_options=solver_options)
        companion_error(result, companion, coarse)
    return result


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
        raise InputError(ARGUMENT, "levels", "at least 2", levels)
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
        ext[i] = richardson(v[i], v[i - 1], order=p).extrapolated
    df["observed_order"] = order
    df["velocity_extrapolated_m_s"] = ext
    df["error_rel"] = np.abs(v - ext[-1]) / abs(ext[-1])
    return df
