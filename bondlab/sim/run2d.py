"""Driver of the 2D bonding-wave model: finite beams, free long edges, cavities.

Half the beam is solved with a symmetry line on the centre when the scene is symmetric
(no cavities, or a cavity pattern symmetric about the centre line), the full width
otherwise. Across the beam the nodes are graded towards the free edges, where the air
escapes sideways and the front bends; along the beam the front zone is the 1D one. On a
patterned flat beam the fine zone travels with the front as well, and the nodes across
the beam are rebuilt with it, fine only where a cavity edge crosses the zone
(:mod:`bondlab.sim.pattern_grid`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from bondlab.errors import InputError, SolverError
from bondlab.masks import cavity_depth
from bondlab.params import Scene
from bondlab.sim.blade import blade_window, clamped_length, without_gravity
from bondlab.sim.driver import (
    Resolution,
    WaveRun,
    companion_error,
    fine_zone_policy,
    outcome,
    run_wave,
)
from bondlab.sim.energy import EnergyTracker
from bondlab.sim.grid import graded_offsets
from bondlab.sim.pair2d import BondingPair2D
from bondlab.sim.pattern_grid import (
    cavity_spacing_y,
    pattern_cross_nodes,
    pattern_zone,
    travels_over_patterns,
    x_invariant,
)
from bondlab.sim.problem import check_rigid_bottom
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.result import BladeResult, SimulationResult
from bondlab.sim.solvers import solve_static
from bondlab.sim.trackers import LinesTracker
from bondlab.steady import fit_steady_velocity

__all__ = ["Run2D", "blade_equilibrium_2d", "cavity_feature_y", "cross_nodes",
           "is_symmetric", "simulate_2d", "y_nodes"]


def is_symmetric(scene: Scene, samples: int = 801) -> bool:
    """True when the cavity pattern is symmetric about the centre line y = w/2."""
    if not scene.cavities:
        return True
    w = scene.plate.width
    x = np.linspace(0.0, scene.plate.length, samples)
    y = (np.arange(samples) + 0.5) * w / samples
    d = cavity_depth(scene, x, y)
    return bool(np.array_equal(d, d[::-1]))


def y_nodes(scene: Scene, h_edge: float, symmetric: bool, growth: float = 1.2,
            h_max: float | None = None) -> np.ndarray:
    """Nodes across the beam, graded from ``h_edge`` at each free edge (m, scene frame).

    Parameters
    ----------
    scene : Scene
    h_edge : float
        Node spacing at a free edge, m.
    symmetric : bool
        Half beam (centre line to the upper edge) or full width.
    growth : float
        Ratio of successive spacings away from the edge.
    h_max : float, optional
        Largest spacing (default: a sixth of the half width).
    """
    w = scene.plate.width
    half = 0.5 * w
    h_max = half / 6.0 if h_max is None else h_max
    if scene.edges.sides == "symmetry":
        n = max(int(np.ceil(half / h_max)), 2)
        return np.linspace(half, w, n + 1) if symmetric else np.linspace(0, w, 2 * n + 1)
    offsets = graded_offsets(h_edge, half, growth, h_max)  # from the edge inwards
    from_edge = np.concatenate([[0.0], offsets])
    upper = w - from_edge[::-1]  # centre ... edge
    if symmetric:
        return upper
    lower = from_edge[:-1]
    return np.concatenate([lower, upper])


def _line(lines: pd.DataFrame, y_m: float) -> pd.DataFrame:
    """The front table (t_s, x_front_m) of the row nearest ``y_m`` at every step of a
    lines table (the rows change when a moving zone rebuilds them)."""
    near = (lines["y_m"] - y_m).abs().groupby(lines["t_s"], sort=False).idxmin()
    sel = lines.loc[near.to_numpy()]
    return pd.DataFrame({"t_s": sel["t_s"].to_numpy(), "x_front_m": sel["x_front_m"].to_numpy()})


def reference_row(scene: Scene, symmetric: bool, samples: int = 2001) -> float:
    """The row whose front a 2D time run reports, m from the lower long edge.

    The centre line, unless a cavity lies on it somewhere along the beam: then the middle
    of the band of rows that no cavity crosses nearest the centre line (over a cavity the
    plate bridges at the bonding height and a row's "front" is not a bonding front: the
    triangle's centre line, a stripe on the centre). Where every row crosses a cavity
    (full-width trenches) the centre line again.
    """
    w = scene.plate.width
    centre = 0.5 * w
    if not scene.cavities:
        return centre
    y = (np.arange(samples) + 0.5) * w / samples
    x = np.linspace(0.0, scene.plate.length, samples)
    clear: np.ndarray = ~np.any(np.asarray(cavity_depth(scene, x, y)) > 0, axis=1)
    if symmetric:
        clear &= y >= centre
    k = int(np.argmin(np.abs(y - centre)))
    if clear[k] or not clear.any():
        return centre
    edges = np.flatnonzero(np.diff(np.concatenate([[0], clear.astype(int), [0]])))
    bands = edges.reshape(-1, 2)  # [first, past-the-last) of each clear band
    gap = np.where(bands[:, 1] <= k, k - bands[:, 1] + 1, bands[:, 0] - k)
    first, stop = bands[int(np.argmin(gap))]
    return float(0.5 * (y[first] + y[stop - 1]))


def _lines_table(tracker: LinesTracker) -> pd.DataFrame:
    """The rows of every step (they change when a moving zone rebuilds them)."""
    t = np.repeat(tracker.t, [r.size for r in tracker.rows])
    yy = np.concatenate(tracker.ys)
    x = np.concatenate(tracker.rows)
    return pd.DataFrame({"t_s": t, "y_m": yy, "x_front_m": x})


def cavity_feature_y(scene: Scene, samples: int = 4000) -> float:
    """Narrowest cavity or bonded strip across the beam, m (inf without cavities)."""
    if not scene.cavities:
        return np.inf
    w = scene.plate.width
    x = np.linspace(0.0, scene.plate.length, 201)
    y = (np.arange(samples) + 0.5) * w / samples
    d = cavity_depth(scene, x, y) > 0
    narrowest = np.inf
    for col in d.T:
        edges = np.nonzero(np.diff(col.astype(int)))[0]
        if edges.size:
            runs = np.diff(np.concatenate([[-1], edges, [samples - 1]]))
            narrowest = min(narrowest, runs.min() * w / samples)
    return narrowest


def cross_nodes(scene: Scene, h_fine: float, y_edge_cells: float = 2.0):
    """Nodes across the beam for a run with x cells ``h_fine``, and whether it is half.

    The spacing at a free edge is ``y_edge_cells`` × ``h_fine``; the largest spacing is a
    sixth of the half width, and a quarter of the narrowest cavity or bonded strip.

    Returns
    -------
    y : ndarray
    symmetric : bool
    """
    symmetric = is_symmetric(scene)
    half = 0.5 * scene.plate.width
    h_max = min(half / 6.0, cavity_feature_y(scene) / 4.0, max(half / 6.0, 4 * h_fine))
    return y_nodes(scene, min(y_edge_cells * h_fine, h_max), symmetric, h_max=h_max), symmetric


@dataclass
class Run2D:
    """A 2D time run: the driver's record, the front on every row, the rows.

    Attributes
    ----------
    run : WaveRun
    lines : DataFrame
        ``t_s``, ``y_m``, ``x_front_m``: the front on every row at every step.
    y : ndarray
        The rows across the beam, m.
    symmetric : bool
        Half beam (the first row is the centre line) or full width.
    energy_audit : dict or None
        The run's energy balance (:meth:`bondlab.sim.energy.EnergyAudit.to_dict`, J).
    """

    run: WaveRun
    lines: pd.DataFrame
    y: np.ndarray
    symmetric: bool
    energy_audit: dict | None = None

    @property
    def y_center(self) -> float:
        """The centre line's row, m."""
        return float(self.y[0] if self.symmetric else self.y[np.argmin(np.abs(
            self.y - 0.5 * (self.y[0] + self.y[-1])))])

    @property
    def center_front(self) -> pd.DataFrame:
        """The front table (t_s, x_front_m) of the centre line."""
        return _line(self.lines, self.y_center)

    def reference_front(self, scene: Scene) -> tuple[float, pd.DataFrame]:
        """The reported row (:func:`reference_row`) and its front table."""
        y_ref = reference_row(scene, self.symmetric)
        y_row = self.y_center if y_ref == 0.5 * scene.plate.width else y_ref
        return y_row, _line(self.lines, y_row)


def _make_problem(scene, res, zone="auto", y_edge_cells=2.0, cross="auto"):
    """The fine-zone policy and ``make_problem(grid)`` of a 2D time run.

    ``zone``: ``"auto"`` (the zone travels with the front on flat rigid beams, patterned
    or not; it covers the whole predicted path on shaped substrates), ``"moving"`` or
    ``"path"``. ``cross``: ``"auto"`` (with cavities that change along x, the y nodes of
    :func:`~bondlab.sim.pattern_grid.pattern_cross_nodes` for the zone, rebuilt with it;
    with stripes over the whole length those of the stripe wave,
    :func:`bondlab.sim.stripes.stripe_cross_nodes`, fine at and midway across every
    cavity edge; otherwise :func:`cross_nodes`) or ``"uniform"`` (:func:`cross_nodes`
    always: graded
    to a quarter of the narrowest cavity or strip everywhere, the grid of patterned runs
    before the zone travelled over them).

    Returns
    -------
    policy : FineZonePolicy
    make_problem : callable
        ``make_problem(grid) -> BondingProblem2D``.
    symmetric : bool
    """
    if zone not in ("auto", "moving", "path"):
        raise InputError("simulate_2d", "zone", '"auto", "moving" or "path"', zone)
    if cross not in ("auto", "uniform"):
        raise InputError("simulate_2d", "cross", '"auto" or "uniform"', cross)
    policy = fine_zone_policy(scene, res.h_fine, scene.run.t_end)
    kind = BondingPair2D if scene.substrate.deformable else BondingProblem2D  # two plates
    if zone == "auto" and travels_over_patterns(scene):
        policy = pattern_zone(policy)
    elif zone != "auto":
        policy = replace(policy, moving=zone == "moving")
    if scene.cavities and cross == "auto" and not x_invariant(scene):
        symmetric = is_symmetric(scene)
        h_cav = cavity_spacing_y(scene, res.h_fine, y_edge_cells)

        def make(g):
            y = pattern_cross_nodes(scene, res.h_fine, g.x_fine_start, g.x_fine, symmetric,
                                    y_edge_cells, h_cav)
            return kind(scene, g, y, symmetric)
        return policy, make, symmetric
    if scene.cavities and cross == "auto":  # stripes over the whole length: the wave's
        from bondlab.sim.stripes import stripe_cross_nodes  # y nodes, edges midway
        from bondlab.sim.wave2d import STRIPE_EDGE_CELLS

        y, symmetric = stripe_cross_nodes(scene, y_edge_cells * res.h_fine,
                                          STRIPE_EDGE_CELLS * res.h_fine)
    else:
        y, symmetric = cross_nodes(scene, res.h_fine, y_edge_cells)
    return policy, (lambda g: kind(scene, g, y, symmetric)), symmetric


def _run(scene, res, *, progress=False, snapshot_interval=None, solver_options=None,
         y_edge_cells=2.0, zone="auto", cross="auto") -> Run2D:
    policy, make, symmetric = _make_problem(scene, res, zone, y_edge_cells, cross)
    lines, energy = LinesTracker(), EnergyTracker()
    run = run_wave(scene, res, progress=progress, snapshot_interval=snapshot_interval,
                   t_end=scene.run.t_end, solver_options=solver_options,
                   make_problem=make, extra_trackers=(lines, energy), zone=policy)
    y = lines.ys[-1]
    run.diagnostics.update({"ny": int(y.size), "symmetric": symmetric,
                            "nodes_max": int(lines.nodes_max), "zone": zone, "cross": cross,
                            "moving_zone": policy.moving})
    return Run2D(run, _lines_table(lines), y, symmetric, energy.audit.to_dict())


def simulate_2d(scene: Scene, resolution: Resolution | None = None, *, window="auto",
                error_estimate: bool = True, progress: bool = False,
                snapshot_interval: float | None = None, solver_options: dict | None = None,
                y_edge_cells: float = 2.0, zone: str = "auto",
                cross: str = "auto") -> SimulationResult:
    """Front propagation on a beam of finite width (docs/physics.md §3, table II.1 edges).

    Parameters
    ----------
    scene : Scene
        A ``wave`` scene with a finite ``plate.width``.
    resolution : Resolution, optional
        Cells along x (default :meth:`Resolution.for_scene`); across the beam the spacing
        at a free edge is ``y_edge_cells`` times the x cell.
    window, error_estimate, progress, snapshot_interval, solver_options
        As in :func:`bondlab.sim.run.simulate_1d`.
    zone : {"auto", "moving", "path"}
        Where the fine x zone goes: with the front (``auto`` on flat rigid beams,
        patterned or not), or over the whole predicted path (``auto`` on shaped
        substrates).
    cross : {"auto", "uniform"}
        Nodes across the beam: with cavities ``auto`` refines only where a cavity edge
        crosses the fine zone (:mod:`bondlab.sim.pattern_grid`); ``uniform`` is
        :func:`cross_nodes` (``zone="path", cross="uniform"`` is the grid patterned runs
        had before the zone travelled over them).

    Returns
    -------
    SimulationResult
        ``front`` is the front of the reported row (:func:`reference_row`: the centre
        line, or the middle of the bonded band nearest it where a cavity lies on the
        centre line; ``extra["y_reference_m"]``); ``lines`` holds the front on every row
        (``t_s``, ``y_m``, ``x_front_m``); the velocities of that row and of the free
        edge are in ``velocity_m_s`` and ``extra["velocity_edge_m_s"]``.
    """
    if scene.scenario != "wave":
        raise InputError(scene.source, "scenario", '"wave" for a time run', scene.scenario)
    if scene.plate.is_1d:
        raise InputError(scene.source, "plate.width", "a finite width for the 2D model "
                         "(use the 1d model for width = inf)", scene.plate.width)
    res = resolution or Resolution.for_scene(scene)
    r = _run(scene, res, progress=progress, snapshot_interval=snapshot_interval,
             solver_options=solver_options, y_edge_cells=y_edge_cells, zone=zone,
             cross=cross)
    run, edge_y = r.run, float(r.y[-1])
    y_ref, centre = r.reference_front(scene)
    edge = _line(r.lines, edge_y)
    extra = {"front_center_m": float(r.center_front["x_front_m"].iloc[-1]),
             "front_edge_m": float(edge["x_front_m"].iloc[-1]),
             "front_reference_m": float(centre["x_front_m"].iloc[-1]),
             "y_center_m": r.y_center, "y_edge_m": edge_y, "y_reference_m": y_ref}
    out = outcome(centre, window, scene.plate.length, run.reason, run.diagnostics)
    if out.velocity_m_s is not None:
        t = edge["t_s"].to_numpy()
        tu = np.linspace(t[0], t[-1], 400)
        xe = np.interp(tu, t, edge["x_front_m"].to_numpy())
        efit = fit_steady_velocity(tu, xe, out.window_s, source="simulated edge front")
        extra["velocity_edge_m_s"] = efit.velocity_m_s
    result = SimulationResult(scene, "2d", out.status, out.velocity_m_s, out.velocity_u_m_s,
                              out.window_s, centre, run.profiles, run.wall_s,
                              run.diagnostics, stopped_at_m=out.stopped_at_m,
                              energy_audit=r.energy_audit)
    result.lines, result.extra = r.lines, extra
    result.fields = run.fields if len(run.fields) else None
    if error_estimate and out.velocity_m_s is not None:
        coarse = res.coarser()
        c = _run(scene, coarse, progress=progress, solver_options=solver_options,
                 y_edge_cells=y_edge_cells, zone=zone, cross=cross)
        companion_error(result, c.run, coarse, c.reference_front(scene)[1])
    return result


def blade_equilibrium_2d(scene: Scene, resolution: Resolution | None = None, *,
                         gravity: bool = True, y_edge_cells: float = 2.0) -> BladeResult:
    """Static equilibrium on a blade across a beam of finite width (chapter V.1).

    The contact line is not straight: near a free long edge the plate bends the other
    way (a Poisson effect of the free-edge moment condition), and the edge bonds further
    towards the blade than the centre line.

    Returns
    -------
    BladeResult
        ``unbonded_length_m`` is the cantilever-fit length on the centre line (the
        quantity of eq. II.12); the threshold-front lengths on the centre line and on the
        free edge are in ``diagnostics`` (``L_front_center_m``, ``L_front_edge_m``).
    """
    if scene.plate.is_1d:
        raise InputError(scene.source, "plate.width", "a finite width for the 2D model",
                         scene.plate.width)
    if not gravity:
        scene = without_gravity(scene)
    p, a = scene.plate, scene.adhesion
    check_rigid_bottom(scene, "2d model")
    res = resolution or Resolution.for_scene(scene)
    grid, L_law = blade_window(scene, res.h_fine)
    symmetric = is_symmetric(scene)
    y = y_nodes(scene, y_edge_cells * res.h_fine, symmetric)
    prob = BondingProblem2D(scene, grid, y, symmetric, static=True)
    sol, diag = solve_static(prob, prob.initial_state())
    gap = sol.reshape(-1, 3)[:, 0] - prob.s
    if np.min(gap) <= 0:
        raise SolverError("static solution has a negative gap", {"min_gap_m": float(gap.min())})
    rows = prob.row_fronts(gap)
    j_c = 0 if symmetric else y.size // 2
    centre_gap = gap.reshape(prob.ny, prob.nx)[j_c]
    L_fit = clamped_length(grid.x, centre_gap - a.z0, scene.blade.thickness, p.length,
                           rows[j_c])
    diag.update({"nodes": prob.n, "ny": int(y.size), "h_fine_m": res.h_fine,
                 "L_front_center_m": float(p.length - rows[j_c]),
                 "L_front_edge_m": float(p.length - rows[-1]),
                 "front_shape_m": {"y_m": y.tolist(), "x_front_m": rows.tolist()}})
    profile = pd.DataFrame({"x_m": grid.x, "gap_m": centre_gap})
    out = BladeResult(scene, L_fit, float(rows[j_c]), L_law, profile, diag["wall_s"], diag)
    return out
