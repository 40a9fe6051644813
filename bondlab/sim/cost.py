"""What a time run will cost, predicted from the scene alone (no time step taken).

A 1D or 2D time run takes about one BDF2 step per fine cell the front crosses (the step
adapts to the front: BENCHMARKS.md, 363 / 712 / 1446 steps for 70 mm at 1.5 / 3 / 6
cells per adhesive zone), and each step costs a fixed part (residuals, trackers) plus a
sparse (2D) or banded (1D) factorisation that grows with the nodes. So, for each run (the
run itself, and its Richardson companion at twice the cells)::

    steps = distance / h_fine + STEPS_START
    CPU   = steps · (a + b · (nodes / 10⁴)^α)                 (a, b, α per model)

* ``distance``: how far the front goes, ``min(v · t_end, length − front₀)``, with v the
  flat beam's closed form at the scene's Ea (v∞ IV.2 in 1D, the 2D law IV.6 at the
  width in 2D). Patterns change the speed; the cost model does not guess by how much.
* ``nodes``: the grid the run builds (:func:`bondlab.sim.driver.fine_zone_policy`, and in
  2D :func:`bondlab.sim.run2d.cross_nodes` or, with cavities, the y nodes of
  :mod:`bondlab.sim.pattern_grid` for zones along the front's path, averaged).

The constants are fitted on CPU times (``time.process_time``) of the bench runs
(``bench/cost.py --fit``) on the project's 2-core machine.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from bondlab.laws import velocity_2d, velocity_infinite
from bondlab.params import Scene

__all__ = ["COST_CONSTANTS", "STEPS_START", "TimeRunCost", "predicted_time_run_cost_s",
           "time_run_cost"]

#: Steps to start a run (the first, small BDF2 steps before the front moves steadily).
STEPS_START = 40
#: (a s/step, b s/step, α) per model: CPU per step = a + b · (nodes / 10⁴)^α.
COST_CONSTANTS = {"1d": (1.08e-3, 0.125, 1.6), "2d": (1.42e-3, 0.181, 1.25)}


@dataclass(frozen=True)
class TimeRunCost:
    """The inputs and the answer of the time-run cost model (SI).

    Attributes
    ----------
    model : str
        ``"1d"`` or ``"2d"``.
    h_fine_m : float
        Fine cell of the run.
    nodes : float
        Nodes of the grid (2D: mean over the zones along the path).
    distance_m : float
        How far the front is expected to go.
    v_scale_m_s : float
        The closed-form speed used for it.
    steps : float
        Predicted steps.
    cpu_s : float
        Predicted CPU time of this run alone.
    """

    model: str
    h_fine_m: float
    nodes: float
    distance_m: float
    v_scale_m_s: float
    steps: float
    cpu_s: float

    def to_dict(self) -> dict:
        return asdict(self)


def _speed(scene: Scene, model: str) -> float:
    a, p, eta = scene.adhesion, scene.plate, scene.fluid.eta
    Ea = max(a.Ea, 1e-6)
    if model == "1d" or p.is_1d:
        return float(velocity_infinite(Ea, a.z0, eta, p.D))
    return float(velocity_2d(Ea, a.z0, eta, p.D, p.width))


def _nodes_2d(scene: Scene, res, policy, x0: float, distance: float) -> float:
    """Mean nodes of the 2D grids along the front's path (5 zones; the y nodes as
    :func:`bondlab.sim.run2d.simulate_2d` builds them)."""
    from bondlab.sim.pattern_grid import pattern_cross_nodes, x_invariant
    from bondlab.sim.run2d import cross_nodes, is_symmetric

    if policy.moving:
        fronts = x0 + np.linspace(0.0, 1.0, 5) * distance
        grids = [policy.grid(min(x, scene.plate.length)) for x in fronts]
    else:
        grids = [policy.initial(x0)]
    banded = bool(scene.cavities) and not x_invariant(scene)
    symmetric = is_symmetric(scene) if banded else False
    ny_flat = 0 if banded else cross_nodes(scene, res.h_fine)[0].size
    sizes = [g.n * (pattern_cross_nodes(scene, res.h_fine, g.x_fine_start, g.x_fine,
                                        symmetric).size if banded else ny_flat)
             for g in grids]
    return float(np.mean(sizes))


def time_run_cost(scene: Scene, model: str, res=None) -> TimeRunCost:
    """The cost model's inputs and prediction for one time run (no companion).

    Parameters
    ----------
    scene : Scene
        A ``wave`` scene.
    model : {"1d", "2d"}
    res : Resolution, optional
        Default :meth:`bondlab.sim.driver.Resolution.for_scene`.

    Returns
    -------
    TimeRunCost
    """
    from bondlab.sim.driver import Resolution, _initial_front, fine_zone_policy
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.pattern_grid import pattern_zone, travels_over_patterns

    if model not in COST_CONSTANTS:
        raise ValueError(f"no time-run cost model for {model!r}")
    res = res or Resolution.for_scene(scene)
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    t_end = scene.run.t_end
    policy = fine_zone_policy(scene, res.h_fine, t_end)
    if model == "2d" and travels_over_patterns(scene):
        policy = pattern_zone(policy)
    x0 = _initial_front(scene, res.h_fine)
    v = _speed(scene, model)
    distance = max(min(v * t_end, p.length - x0 - max(5 * ell, 1e-3)), 0.0)
    if model == "1d":
        nodes = float(policy.initial(x0).n)
    else:
        nodes = _nodes_2d(scene, res, policy, x0, distance)
    steps = distance / res.h_fine + STEPS_START
    ca, cb, alpha = COST_CONSTANTS[model]
    cpu = steps * (ca + cb * (nodes / 1e4) ** alpha)
    return TimeRunCost(model, res.h_fine, nodes, distance, v, steps, cpu)


def predicted_time_run_cost_s(scene: Scene, model: str, res=None,
                              error_estimate: bool = True) -> float:
    """Predicted CPU time of a 1D or 2D time run, with its Richardson companion, s.

    Parameters
    ----------
    scene : Scene
    model : {"1d", "2d"}
    res : Resolution, optional
    error_estimate : bool
        Add the companion run (cells × 2, as :func:`bondlab.sim.driver.companion_error`).
    """
    from bondlab.sim.driver import Resolution

    res = res or Resolution.for_scene(scene)
    total = time_run_cost(scene, model, res).cpu_s
    if error_estimate:
        total += time_run_cost(scene, model, res.coarser()).cpu_s
    return total


#: (a s/step, b s/step, α) of the two-plate 1D model (finite-difference Jacobian on a
#: coloured stencil and a sparse LU, :class:`bondlab.sim.pair.BondingPair1D`), against
#: the nodes of both plates; fitted on bench/design.py --pair-cost (2-core machine).
PAIR_1D_CONSTANTS = (0.0, 0.96, 1.0)
#: Measured over predicted CPU of the two-plate 2D runs with :data:`COST_CONSTANTS`
#: (bench/design.py --pair-cost: 3.07 and 2.47 at 0.3 and 0.6 s, 1.5 cells; the runs
#: take 1.4–1.8× the steps per fine cell and their fixed zone is extended early).
PAIR_2D_FACTOR = 2.8


def predicted_pair_run_cost_s(scene: Scene, model: str, res=None,
                              error_estimate: bool = True) -> float:
    """Predicted CPU time of a two-plate time run (``substrate.deformable``), s.

    The same count as :func:`time_run_cost` with what the two-plate model changes: the
    front runs at the law's speed with the pair's rigidity D_b D/(D + D_b) (the two plates
    share the bending; BENCHMARKS.md: 1.18–1.2× on flat for equal wafers, 2^(1/4)); the
    fine zone is fixed and grows as the front passes its end
    (:class:`bondlab.sim.grid.FineZonePolicy`), so the nodes are averaged over the grids
    the front goes through; both plates are unknowns (twice the nodes); in 2D a step
    costs what a 2D step of that size costs (:data:`COST_CONSTANTS`, one sparse LU of
    the coupled system, :class:`bondlab.sim.pair2d.BondingPair2D`) times the measured
    :data:`PAIR_2D_FACTOR`, in 1D :data:`PAIR_1D_CONSTANTS` (its Jacobian by finite
    differences, not banded). Checked against measured runs: 1D 1.07–1.68×, 2D
    0.88–1.10× (bench/design.py --pair-cost).

    Parameters
    ----------
    scene : Scene
        A ``wave`` scene with a deformable bottom wafer.
    model : {"1d", "2d"}
    res : Resolution, optional
    error_estimate : bool
        Add the companion run (cells × 2).

    Returns
    -------
    float
        CPU seconds.
    """
    import dataclasses

    from bondlab.sim.driver import Resolution, _initial_front, fine_zone_policy
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.run2d import cross_nodes

    if model not in COST_CONSTANTS:
        raise ValueError(f"no time-run cost model for {model!r}")
    res = res or Resolution.for_scene(scene)
    p, a, sub = scene.plate, scene.adhesion, scene.substrate
    D_b = sub.E / (1.0 - p.nu**2) * sub.thickness**3 / 12.0
    D_pair = p.D * D_b / (p.D + D_b)
    Ea, eta = max(a.Ea, 1e-6), scene.fluid.eta
    v = float(velocity_infinite(Ea, a.z0, eta, D_pair) if model == "1d" or p.is_1d
              else velocity_2d(Ea, a.z0, eta, D_pair, p.width))
    total = 0.0
    for r in (res, res.coarser()) if error_estimate else (res,):
        policy = dataclasses.replace(fine_zone_policy(scene, r.h_fine, scene.run.t_end),
                                     moving=False)
        x0 = _initial_front(scene, r.h_fine)
        ell = adhesive_zone_length(p.D, a.beta, a.Ea)
        distance = max(min(v * scene.run.t_end, p.length - x0 - max(5 * ell, 1e-3)), 0.0)
        grid, sizes = policy.initial(x0), []
        for x in x0 + np.linspace(0.0, 1.0, 9) * distance:
            while policy.due(grid, x):
                grid = policy.next(grid, x)
            sizes.append(grid.n)
        ny = 1 if model == "1d" else cross_nodes(scene, r.h_fine)[0].size
        nodes = 2.0 * float(np.mean(sizes)) * ny
        ca, cb, alpha = PAIR_1D_CONSTANTS if model == "1d" else COST_CONSTANTS["2d"]
        factor = 1.0 if model == "1d" else PAIR_2D_FACTOR
        total += factor * (distance / r.h_fine + STEPS_START) * (ca + cb * (nodes / 1e4)
                                                                  ** alpha)
    return total
