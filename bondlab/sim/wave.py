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

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from bondlab.errors import InputError, SolverError
from bondlab.params import Scene
from bondlab.sim.grid import adhesive_zone_length, zone_grid
from bondlab.sim.moving_frame import (
    WaveProgress,
)
from bondlab.sim.richardson import richardson, richardson3
from bondlab.sim.wave1d import _solve_robust
from bondlab.sim.wave2d import STRIPE_EDGE_CELLS, STRIPE_ORDER, _solve_2d_robust, wave_grid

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
        Also solve with cells × 2 and report the Richardson estimate (stripes: with a
        third solve on cells × 1.5 when it exceeds :data:`THIRD_LEVEL_ABOVE_REL`).
    ahead_m : float, optional
        2D: plate kept ahead of the front, m (default from ``SAG_FRACTION``).
    cushion : {"open", "closed"}
        2D: the air at the cut is open to the room (p = 0) or sealed (no flux).
    y_edge_cells : float
        2D: node spacing at a free long edge, in x cells (as :func:`simulate_2d`).
    solver_2d : callable, optional
        2D: the moving-frame solve, called as :func:`_solve_2d_robust` (default); the
        full-width stripe wave passes one that starts from its one-period wave
        (:func:`bondlab.sim.full_width.full_width_solver`).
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
        companion = {"h_fine_m": 2 * h, "velocity_m_s": float(c2)}
        if scene.cavities and not p.is_1d and est.error_rel > THIRD_LEVEL_ABOVE_REL:
            bar.stage = f"wave, error estimate on cells {1.5 * h * 1e6:.0f} µm"
            try:
                c15 = solve2d(scene, 1.5 * h, x_f, diag["ahead_m"], far_curvature,
                              y_edge_cells, cushion, guess).velocity_m_s
            except SolverError as exc:  # the estimate from cells x 2 stands
                companion["mid"] = {"h_fine_m": 1.5 * h, "failed": str(exc)}
            else:
                est = richardson3(c, c15, c2, 1.5, 2.0, (STRIPE_ORDER, 2.0))
                companion["mid"] = {"h_fine_m": 1.5 * h, "velocity_m_s": float(c15)}
        res.error_estimate_rel = float(est.error_rel)
        res.velocity_extrapolated_m_s = float(est.extrapolated)
        res.diagnostics["companion"] = {**companion, "order": est.order}
        res.wall_s = time.perf_counter() - t0
    return res


#: Stripes: above this estimate from the companion on cells × 2 (first order), a third
#: solve on cells × 1.5 gives the order the three show (:func:`richardson3`, kept within
#: 1-2). The companion on 2ℓ/3 can be far from the asymptotic range: on S8B6 zone 3 the
#: full width runs at 435.005 / 444.781 / 445.415 mm/s on 2ℓ/3 / ℓ/3 / ℓ/6 (observed
#: order 3.95), so its estimate at ℓ/3 is 2.20 % for a difference of 0.14 % to ℓ/6
#: (``bench/patterns.py --convergence``, BENCHMARKS.md, issue 12).
THIRD_LEVEL_ABOVE_REL = 0.01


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
    rows: list[dict[str, Any]] = []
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
        variants: list[dict[str, Any]] = [{"ahead_m": float(ahead)} for ahead in aheads]
        if curvatures_m is None:  # a quarter of a free overhang's root curvature
            k = -scene.G * A**2 / (8.0 * p.D)
            curvatures_m = (-k, k) if k > 0 else ()
        variants += [{"ahead_m": A, "far_curvature": float(k)} for k in curvatures_m]
        if base.diagnostics["cut"]:
            variants.append({"ahead_m": A, "cushion": "closed"})
        for v in variants:
            row: dict[str, Any] = {"ahead_m": v["ahead_m"],
                                   "far_curvature_m-1": v.get("far_curvature", 0.0),
                                   "cushion": v.get("cushion", "open")}
            try:
                r = travelling_wave(scene, h_fine=h_fine, error_estimate=False, **v)
                row["velocity_m_s"] = r.velocity_m_s
            except SolverError as exc:  # e.g. a curvature that bends the plate down on
                row.update(velocity_m_s=None, error=str(exc))  # the substrate
            rows.append(row)
    vel = np.array([r["velocity_m_s"] for r in rows if r["velocity_m_s"] is not None])
    return {"rows": rows, "spread_rel": float((vel.max() - vel.min()) / vel.mean())}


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
#: (:func:`bondlab.sim.full_width.full_width_solver`: one period, the whole width from it on
#: cells × 2, the requested cells once from that): CPU ≈ FULL_WIDTH_COST_S ·
#: (n / 10⁴)^FULL_WIDTH_COST_EXPONENT, n the nodes of the requested cells. Least squares
#: of log CPU on log n over the 15 tournament zones (``bench/patterns.py --waves --layout
#: full``, BENCHMARKS.md, issue 12; 2-core VM, two processes at a time, CPU time):
#: 15 656-29 046 nodes, 14.3-47.6 s, every zone within 0.82-1.44× of it (the Newton steps
#: by GMRES, :data:`bondlab.sim.moving_frame.KRYLOV_MIN_UNKNOWNS`; 3.36 s · (n/10⁴)^2.59
#: with chord steps).
FULL_WIDTH_COST_S = 8.39
FULL_WIDTH_COST_EXPONENT = 1.35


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
    if p.is_1d:
        return int(zone_grid(length, h, behind - 10 * ell - 2e-3,
                             min(behind + 12e-3, length)).x.size)
    nx = wave_grid(length, h, behind, ell).x.size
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
    from bondlab.sim.stripes import auto_layout

    def cost(nodes):
        return WAVE_COST_S * (nodes / 1e4) ** WAVE_COST_EXPONENT

    if scene.cavities and not scene.plate.is_1d:
        if layout == "auto":
            layout = auto_layout(scene)
        if layout == "full":
            n = wave_nodes(scene, layout="full")
            return FULL_WIDTH_COST_S * (n / 1e4) ** FULL_WIDTH_COST_EXPONENT
        return cost(wave_nodes(scene, layout=layout))
    return cost(wave_nodes(scene))
