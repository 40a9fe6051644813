"""The plate on a blade at the far edge (chapter V.1): static equilibrium by Newton, 1D.

The pieces :func:`blade_window` (the checks and the grid around the predicted contact
point) and :func:`clamped_length` (the cantilever fit) serve the 2D blade of
:mod:`bondlab.sim.run2d` as well.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from bondlab.errors import InputError, SolverError
from bondlab.laws import static_unbonded_length
from bondlab.params import Scene
from bondlab.sim.driver import Resolution, versions
from bondlab.sim.fronts import gap_front
from bondlab.sim.grid import Grid1D, adhesive_zone_length, zone_grid
from bondlab.sim.problem import BondingProblem1D, check_1d, check_rigid_bottom
from bondlab.sim.result import BladeResult
from bondlab.sim.richardson import richardson
from bondlab.sim.solvers import solve_static

__all__ = ["blade_equilibrium_1d", "blade_window", "clamped_length", "without_gravity"]


def without_gravity(scene: Scene) -> Scene:
    """The scene with G = 0 (eq. II.12 has no gravity)."""
    return replace(scene, gravity=replace(scene.gravity, g=0.0))


def blade_window(scene: Scene, h_fine: float) -> tuple[Grid1D, float]:
    """The x-grid of a blade equilibrium and the unbonded length eq. II.12 predicts.

    The fine zone runs from 15 % of that length plus 20 ℓ before the predicted contact
    point to 15 % after it.

    Returns
    -------
    grid : Grid1D
    L_law : float
        Eq. II.12, m.

    Raises
    ------
    InputError
        Without adhesion, or when the predicted unbonded length does not fit on the plate.
    """
    p, a = scene.plate, scene.adhesion
    if a.Ea <= 0:
        raise InputError(scene.source, "adhesion.Ea", "> 0 for a blade equilibrium", a.Ea)
    L_law = float(static_unbonded_length(scene.blade.thickness, p.D, a.Ea))
    if L_law >= p.length:
        raise InputError(scene.source, "blade.thickness", "a blade whose unbonded length "
                         f"(II.12: {L_law:.4g} m) fits on the plate", scene.blade.thickness)
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    x_c = p.length - L_law
    return zone_grid(p.length, h_fine, x_c - 0.15 * L_law - 20 * ell, x_c + 0.15 * L_law), L_law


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
    check_1d(scene)
    check_rigid_bottom(scene, "static blade")
    if not gravity:
        scene = without_gravity(scene)
    res = resolution or Resolution.for_scene(scene)
    L, x_front, profile, wall, diag = _solve_blade(scene, res.h_fine)
    law = float(static_unbonded_length(scene.blade.thickness, scene.plate.D, scene.adhesion.Ea))
    out = BladeResult(scene, L, x_front, law, profile, wall, diag)
    if error_estimate:
        L_c = _solve_blade(scene, 2 * res.h_fine)[0]
        out.error_estimate_rel = richardson(L, L_c).error_rel
        diag["companion"] = {"h_fine_m": 2 * res.h_fine, "L_m": L_c}
    return out


def _solve_blade(scene: Scene, h_fine: float):
    p, a = scene.plate, scene.adhesion
    grid, _ = blade_window(scene, h_fine)
    problem = BondingProblem1D(scene, grid, static=True)
    t0 = time.perf_counter()
    y, diag = solve_static(problem, problem.initial_state())
    wall = time.perf_counter() - t0
    gap = y.reshape(-1, 3)[:, 0] - problem.s
    if np.min(gap) <= 0:
        raise SolverError("static solution has a negative gap", {"min_gap_m": float(gap.min())})
    x_front = gap_front(grid.x, gap, a.z0, problem.front_tol)
    if not grid.x_fine_start < x_front < grid.x_fine:
        raise SolverError("static contact point left the refined zone",
                          {"front_m": x_front, "zone_m": (grid.x_fine_start, grid.x_fine)})
    profile = pd.DataFrame({"x_m": grid.x, "gap_m": gap})
    L_beam = clamped_length(grid.x, gap - a.z0, scene.blade.thickness, p.length, x_front)
    diag.update({"nodes": grid.n, "h_fine_m": h_fine, "L_front_m": p.length - x_front,
                 "versions": versions()})
    return L_beam, x_front, profile, wall, diag


def clamped_length(x: np.ndarray, opening: np.ndarray, tb: float, length: float,
                   x_guess: float) -> float:
    """Length of the clamped cantilever (II.9) that best fits the unbonded span.

    The opening ``tb/2 (3r² − r³)``, r = (x − x_c)/(length − x_c), is fitted over the
    span where the opening exceeds 5 % of tb; the clamp point x_c is where eq. II.12's
    beam starts, so ``length − x_c`` is the unbonded length it predicts.

    Parameters
    ----------
    x : ndarray
        Nodes, m.
    opening : ndarray
        Gap minus z0 at the nodes, m.
    tb : float
        Blade thickness, m.
    length : float
        The beam (the blade's position), m.
    x_guess : float
        A first contact point (the threshold front), m.

    Returns
    -------
    float
        The unbonded length, m.
    """
    sel = (opening > 0.05 * tb) & (x < length)

    def misfit(xc):
        r = (x[sel] - xc) / (length - xc)
        return float(np.sum((0.5 * tb * (3 * r**2 - r**3) - opening[sel]) ** 2))

    span = length - x_guess
    best = minimize_scalar(misfit, bounds=(x_guess - 0.2 * span, x_guess + 0.1 * span),
                           method="bounded", options={"xatol": 1e-9})
    return float(length - best.x)
