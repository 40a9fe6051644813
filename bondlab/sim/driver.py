"""A bonding-wave time run, 1D or 2D: the fine-zone policy, the trackers, the outcome.

:func:`run_wave` builds the problem on the grid a :class:`~bondlab.sim.grid.FineZonePolicy`
chooses (``cells_per_zone`` cells in the adhesive zone ℓ = (D β²/(2 Ea))^(1/4) where the
front is, cells growing geometrically beyond), the BDF2 stepper and the trackers, and runs
them under a :class:`~bondlab.sim.controller.Controller`. On a flat, uniform beam the fine
zone travels with the front (from 10 ℓ + 2 mm behind it to max(50 ℓ, 15 mm) ahead, moved
whenever the front nears its end); on a shaped substrate or with cavities it covers the
whole predicted path (closed-form law), extended if the front gets further.
:func:`outcome` turns the front table into a status and a steady velocity, and
:func:`companion_error` adds the Richardson estimate of a companion run with twice the
cell size and eight times the step tolerance (both errors are second order: BDF2 in time,
three-point formulas in space, and the BDF2 step scales as tolerance^(1/3)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy

from bondlab import __version__
from bondlab.laws import velocity_infinite
from bondlab.params import Scene
from bondlab.sim.controller import Controller
from bondlab.sim.discrete import DiscreteProblem
from bondlab.sim.fronts import bonded_spans, gap_front
from bondlab.sim.grid import FineZonePolicy, Grid1D, adhesive_zone_length, front_zone_grid
from bondlab.sim.pair import BondingPair1D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.result import SimulationResult
from bondlab.sim.richardson import richardson
from bondlab.sim.solvers import BDF2Stepper, StepperOptions
from bondlab.sim.trackers import (
    FrontTracker,
    ProfileTracker,
    ProgressTracker,
    RegridTracker,
    StopTracker,
    Tracker,
    TrackerCollection,
)
from bondlab.steady import SteadyFit, fit_steady_velocity

__all__ = ["Outcome", "Resolution", "WaveRun", "companion_error", "fine_zone_policy",
           "fit_front", "outcome", "run_wave", "versions"]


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


def versions() -> dict:
    """Versions of bondlab, numpy and scipy, for a result's diagnostics."""
    return {"bondlab": __version__, "numpy": np.__version__, "scipy": scipy.__version__}


@dataclass
class WaveRun:
    """What a time run recorded.

    Attributes
    ----------
    front : DataFrame
        ``t_s``, ``x_front_m`` (the leading front) at every accepted step.
    profiles : DataFrame
        Snapshots (``t_s``, ``x_m``, ``gap_m``, ``pressure_Pa``); empty without them.
    reason : str or None
        Why the run stopped early (``"reached_end"``, ``"stopped"``), None at ``t_end``.
    wall_s : float
    diagnostics : dict
        Stepper statistics, grid, tolerances, regrids, versions.
    trackers : list of Tracker
        The extra trackers, after the run.
    fields : DataFrame
        2D: the whole snapshots (``t_s``, ``y_m``, ``x_m``, ``gap_m``, ``pressure_Pa``);
        empty in 1D or without snapshots.
    """

    front: pd.DataFrame
    profiles: pd.DataFrame
    reason: str | None
    wall_s: float
    diagnostics: dict
    trackers: list[Tracker] = field(default_factory=list)
    fields: pd.DataFrame = field(default_factory=pd.DataFrame)


def fine_zone_policy(scene: Scene, h_fine: float, t_end: float) -> FineZonePolicy:
    """Where the fine zone of a wave run on ``scene`` goes (see the module notes).

    Parameters
    ----------
    scene : Scene
    h_fine : float
        Fine cell size, m.
    t_end : float
        Duration of the run, s (sets the predicted path of a fixed zone).

    Returns
    -------
    FineZonePolicy
    """
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    margin = max(10 * ell, 2e-3)
    sub = scene.substrate
    moving = sub.shape == "flat" and not scene.cavities and not sub.deformable
    return FineZonePolicy(p.length, h_fine, margin, moving, behind=margin + 10 * ell,
                          ahead=max(50 * ell, 15e-3), v_scale=_law_speed(scene), t_end=t_end)


def _law_speed(scene: Scene) -> float:
    a = scene.adhesion
    return float(velocity_infinite(max(a.Ea, 1e-6), a.z0, scene.fluid.eta, scene.plate.D))


def _initial_front(scene: Scene, h_fine: float) -> float:
    """The front of the initial plate, on a grid fine everywhere."""
    probe = BondingProblem1D(scene, front_zone_grid(scene.plate.length, h_fine,
                                                    scene.plate.length))
    gap = probe.initial_state().reshape(-1, 3)[:, 0] - probe.s
    return gap_front(probe.grid.x, gap, scene.adhesion.z0, probe.front_tol)


def run_wave(scene: Scene, res: Resolution, *, t_end: float, progress: bool = False,
             snapshot_interval: float | None = None, solver_options: dict | None = None,
             make_problem: Callable[[Grid1D], DiscreteProblem] | None = None,
             extra_trackers=(), zone: FineZonePolicy | None = None) -> WaveRun:
    """Time-integrate a wave scene from its initial plate.

    Parameters
    ----------
    scene : Scene
    res : Resolution
    t_end : float
        End time, s (the run stops earlier when the front reaches the far edge or stops).
    progress : bool
        Show a progress bar.
    snapshot_interval : float, optional
        Keep gap/pressure profiles every this many simulated seconds.
    solver_options : dict, optional
        Overrides of :class:`~bondlab.sim.solvers.StepperOptions` fields.
    make_problem : callable, optional
        ``make_problem(grid)`` builds the discrete problem on an x-grid (default: 1D).
    extra_trackers : iterable of Tracker
        Called after the driver's own trackers; returned in :attr:`WaveRun.trackers`.
    zone : FineZonePolicy, optional
        Where the fine zone goes (default :func:`fine_zone_policy`).

    Returns
    -------
    WaveRun
    """
    if make_problem is None:
        kind = BondingPair1D if scene.substrate.deformable else BondingProblem1D

        def make_problem(g):
            return kind(scene, g)
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    zone = zone or fine_zone_policy(scene, res.h_fine, t_end)
    problem = make_problem(zone.initial(_initial_front(scene, res.h_fine)))
    opts = StepperOptions(rtol=res.rtol, atol=40.0 * a.z0 * res.rtol, **(solver_options or {}))
    stepper = BDF2Stepper(problem, problem.initial_state(), opts)
    front = FrontTracker()
    stop = StopTracker(p.length, margin=max(5 * ell, 1e-3), v_scale=zone.v_scale,
                       window=min(0.5, t_end / 5))
    trackers = TrackerCollection([front, stop, RegridTracker(zone),
                                  ProgressTracker(t_end, enabled=progress), *extra_trackers])
    profiles = ProfileTracker(snapshot_interval) if snapshot_interval else None
    if profiles:
        trackers.append(profiles)
    run = Controller(stepper, trackers,
                     regrid=lambda old, ev: make_problem(zone.next(old.grid, ev.front_m))
                     ).run(t_end)
    diag = {**stepper.stats.as_dict(), "nodes": run.problem.n, "h_fine_m": res.h_fine,
            "rtol": res.rtol, "atol_m": opts.atol, "regrids": run.regrids,
            "moving_zone": zone.moving, "adhesive_zone_m": ell, "versions": versions()}
    x_c, gap_c, _ = run.problem.profile(run.y)  # islands bonded ahead of the front
    adh = np.reshape(run.problem.adhesive, (-1, x_c.size))
    symmetric = getattr(run.problem, "symmetric", True)  # a 1D problem has one row
    adh = adh[adh.shape[0] // 2 if adh.shape[0] > 1 and not symmetric else 0]
    diag["bonded_spans_m"] = bonded_spans(x_c, gap_c, a.z0, problem.front_tol, adh)
    return WaveRun(front.data, profiles.data if profiles else pd.DataFrame(), run.reason,
                   run.wall_s, diag, list(extra_trackers),
                   profiles.fields if profiles else pd.DataFrame())


def fit_front(front: pd.DataFrame, window, length: float, reason: str | None) -> SteadyFit:
    """Steady velocity of a front table (without the free-edge snap-through at the end).

    Parameters
    ----------
    front : DataFrame
        ``t_s``, ``x_front_m``.
    window : "auto", "thesis" or (t0, t1)
        As in :func:`bondlab.steady.fit_steady_velocity`.
    length : float
        The beam, m.
    reason : str or None
        The run's stop reason; after ``"reached_end"`` the last 10 % of the beam is left
        out.

    Returns
    -------
    SteadyFit
    """
    t = front["t_s"].to_numpy()
    x = front["x_front_m"].to_numpy()
    if reason == "reached_end":  # the free-edge snap-through is not the steady wave
        keep = x < 0.9 * length
        t, x = t[keep], x[keep]
    tu = np.linspace(t[0], t[-1], 400)
    xu = np.interp(tu, t, x)
    return fit_steady_velocity(tu, xu, window, source="simulated front")


@dataclass(frozen=True)
class Outcome:
    """Status, velocity, its uncertainty, fit window and stop position of a run."""

    status: str
    velocity_m_s: float | None
    velocity_u_m_s: float | None
    window_s: tuple[float, float]
    stopped_at_m: float | None


def outcome(front: pd.DataFrame, window, length: float, reason: str | None,
            diag: dict) -> Outcome:
    """Classify a run (steady, stopped, reached_end, unsteady) and fit its velocity.

    Parameters
    ----------
    front : DataFrame
    window
        The fit window, as in :func:`fit_front`.
    length : float
        The beam, m.
    reason : str or None
        The run's stop reason.
    diag : dict
        The run's diagnostics; ``drift_rel`` of the fit is added.

    Returns
    -------
    Outcome
    """
    if reason == "stopped":
        t_last = float(front["t_s"].iloc[-1])
        x_stop = float(front["x_front_m"].iloc[-1])
        spans = diag.get("bonded_spans_m") or []
        if len(spans) > 1 and spans[0][0] <= float(front["x_front_m"].iloc[0]):
            x_stop = spans[0][1]  # the wave from the start edge, not an island ahead
            diag["islands_m"] = spans[1:]
        return Outcome("stopped", None, None, (t_last, t_last), x_stop)
    fit = fit_front(front, window, length, reason)
    diag["drift_rel"] = fit.drift_rel
    status = "steady"
    if reason == "reached_end":
        status = "reached_end"
    elif fit.drift_rel > 0.1:
        status = "unsteady"
    return Outcome(status, fit.velocity_m_s, fit.velocity_u_m_s,
                   (fit.t_start_s, fit.t_end_s), None)


def companion_error(result: SimulationResult, companion: WaveRun, coarse: Resolution,
                    companion_front: pd.DataFrame | None = None) -> None:
    """Add the Richardson estimate of a companion run to ``result`` (in place).

    Parameters
    ----------
    result : SimulationResult
        The fine run, with a velocity.
    companion : WaveRun
        The same scene at ``coarse`` (cells × 2, tolerance × 8; order 2).
    coarse : Resolution
    companion_front : DataFrame, optional
        The companion's front to fit (default its leading front; 2D: the centre line).
    """
    if companion.reason == "stopped" or result.velocity_m_s is None:
        return
    front = companion.front if companion_front is None else companion_front
    v_c = fit_front(front, result.window_s, result.scene.plate.length,
                    companion.reason).velocity_m_s
    est = richardson(result.velocity_m_s, v_c)
    result.error_estimate_rel = est.error_rel
    result.velocity_extrapolated_m_s = est.extrapolated
    result.diagnostics["companion"] = {"h_fine_m": coarse.h_fine, "rtol": coarse.rtol,
                                       "velocity_m_s": v_c, "wall_s": companion.wall_s}
