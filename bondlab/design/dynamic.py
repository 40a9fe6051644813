"""The dynamic tier of ``bondlab design``: one time run of the bonding wave on the scene.

The screen (:mod:`bondlab.design.screen`) says whether the front sweeps the path; this
tier runs the simulator to say *when*: the time to bond, the velocity per zone, the
crossing time and stall of every trench and the stop point of the simulated front
(:mod:`bondlab.design.front` reads them off the front table).

**Which model.** ``model="auto"`` asks the fidelity table
(:func:`bondlab.compare.fidelity.choose_model`, question ``transient``, among the time
steppers ``1d`` and ``2d``) — the same choice ``bondlab simulate --model auto`` makes:
full-width trenches and wide plates go to the 1D model (the width does not matter),
cavity patterns on a beam of finite width and narrow bowed beams to 2D time stepping.
The run itself goes through the simulator's shared time loop
(:func:`bondlab.sim.driver.run_wave`: fine-zone policy, BDF2 stepper, stop and regrid
trackers); nothing of the model is re-implemented here.

``auto`` keeps the 2D model only when the fidelity table's predicted cost of the scene run
to the run's simulated time (:mod:`bondlab.sim.cost`: the grid the run builds, moving or
covering the whole path, its pattern and t_end; with a deformable bottom wafer the
two-plate run's, :func:`bondlab.sim.cost.predicted_pair_run_cost_s`: both plates'
unknowns, the pair's faster front) is within :data:`DYNAMIC_BUDGET_S`; otherwise it runs
the 1D model and says so. A deformable bottom wafer runs the two-plate model in either
(:class:`bondlab.sim.pair.BondingPair1D`, :class:`bondlab.sim.pair2d.BondingPair2D`).
``model="1d"`` forces the 1D model on any scene, which is what the agreement test and the
margin confirmations use when the width does not decide the verdict:

* full-width trenches are the 1D model's own cavities;
* a cavity pattern that does not span the width (a triangle, stripes) enters through the
  apparent adhesion energy, the well's depth scaled by wc(x)/w (Eac = Ea·wc/w, Ch. V:
  within 10 %) — the 1D run then resolves the plate, the air and the bending onto the
  substrate, but not the front's shape across the beam;
* the substrate is the design's :class:`~bondlab.design.substrate.Substrate` itself (so
  the Ch. V bench's spacer beam clamped at both ends, which no scene expresses, runs too).

The 2D model takes the scene's own substrate only.

**Bounded cost.** The simulated time is :func:`sensible_t_end`: 1.5 times the time the
front takes to sweep the path at the 1D law speed (eq. IV.2) with the net driving energy
max(Eac − El, 5 % Ea) at every x, plus 1 s per trench, between 1 s and :data:`T_END_MAX`.
The run stops earlier when the front reaches the far edge or stops
(:class:`bondlab.sim.trackers.StopTracker`). A front that neither reaches the end nor
stops within that time gives the verdict ``None`` (undecided), never a guess.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bondlab.design.path import BeamPath
from bondlab.design.substrate import Substrate, substrate_of
from bondlab.errors import InputError
from bondlab.laws import velocity_infinite
from bondlab.params import Cavity, Scene
from bondlab.sim.driver import Resolution, run_wave

__all__ = ["DYNAMIC_BUDGET_S", "DYNAMIC_MODELS", "T_END_MAX", "DynamicResult",
           "choose_dynamic", "has_pattern", "run_dynamic", "scene_1d",
           "sensible_t_end"]

#: The models the dynamic tier can run (``auto``: the fidelity table's choice).
DYNAMIC_MODELS = ("auto", "1d", "2d")
#: Longest simulated time of a dynamic run, s (bounds the cost).
T_END_MAX = 120.0
#: Floor of the net driving energy in :func:`sensible_t_end`, as a fraction of Ea.
_DRIVE_FLOOR = 0.05
#: Default cells across the adhesive zone (the simulator's default is 3).
CELLS_PER_ZONE = 3.0
#: Largest predicted wall time of the fidelity table's 2D model that ``auto`` accepts, s
#: (the fidelity table's cost, measured on the 2-core machine, scaled by the run's time).
DYNAMIC_BUDGET_S = 300.0


@dataclass
class DynamicResult:
    """One dynamic run of the design tier.

    Attributes
    ----------
    model : str
        ``"1d"`` or ``"2d"``.
    reason : str
        Why this model (the fidelity table's sentence, or what the forced 1D model
        represents of the scene).
    status : str
        ``reached_end``, ``stopped``, ``t_end`` (neither within the simulated time) or
        ``island`` (the run ended on a stretch of plate bonded ahead of the front, which
        reached the far edge while the wave from the start edge had not: undecided).
    front : DataFrame
        ``t_s``, ``x_front_m``: the leading front at every accepted step.
    lines : DataFrame or None
        2D: ``t_s``, ``y_m``, ``x_front_m``, the front on every row.
    t_end_s : float
        The simulated time asked for.
    wall_s, cpu_s : float
        Wall and CPU (process) time of the run.
    diagnostics : dict
        The driver's (steps, nodes, cells, tolerances).
    start_plate : str
        The scene's ``[initial] plate`` (``straight`` or ``conformed``).
    """

    model: str
    reason: str
    status: str
    front: pd.DataFrame
    t_end_s: float
    wall_s: float
    cpu_s: float
    resolution: Resolution
    lines: pd.DataFrame | None = None
    diagnostics: dict = field(default_factory=dict)
    start_plate: str = "straight"

    @property
    def bonds_fully(self) -> bool | None:
        """True: reached the far edge; False: stopped; None: undecided at ``t_end``."""
        return {"reached_end": True, "stopped": False}.get(self.status)

    @property
    def islands(self) -> list:
        """Stretches bonded ahead of the wave from the start edge at the end, m."""
        spans = self.diagnostics.get("bonded_spans_m") or []
        x0 = float(self.front["x_front_m"].iloc[0])
        return [list(s) for s in spans[1:]] if spans and spans[0][0] <= x0 else []

    @property
    def x_final(self) -> float:
        """Where the wave from the start edge is at the end of the run, m (the leading
        front, unless islands bonded ahead of it: then the end of its own stretch)."""
        spans = self.diagnostics.get("bonded_spans_m") or []
        if self.islands:
            return float(spans[0][1])
        return float(self.front["x_front_m"].iloc[-1])

    @property
    def stop_x(self) -> float | None:
        """Where the front stopped, m (None unless ``status == "stopped"``)."""
        return self.x_final if self.status == "stopped" else None


def has_pattern(path: BeamPath) -> bool:
    """True when cavities narrow the bonded width without spanning it (a 2D pattern)."""
    if path.one_d:
        return False
    w = path.width * (1.0 - 1e-9)
    return any(min(s.wc0, s.wc1) < w for s in path.segments if not s.is_trench)


def choose_dynamic(scene: Scene, model: str = "auto", path: BeamPath | None = None,
                   expressible: bool = True, t_end: float | None = None) -> tuple[str, str]:
    """The model of the dynamic tier and why (module docstring).

    Parameters
    ----------
    scene : Scene
    model : str
        ``auto``, ``1d`` or ``2d``.
    path : BeamPath, optional
    expressible : bool
        Whether the scene expresses the design's substrate (else ``auto`` cannot take
        the 2D model).
    t_end : float, optional
        The run's simulated time, s (the fidelity table's predicted cost is that of the
        scene run to it; default the scene's ``run.t_end``).

    Returns
    -------
    (str, str)
        ``"1d"`` or ``"2d"``, and the reason.
    """
    if model not in DYNAMIC_MODELS:
        raise InputError("--dynamic", "model", ", ".join(DYNAMIC_MODELS), model)
    path = BeamPath(scene) if path is None else path
    why_1d = "the infinitely wide plate (the width does not change the energy balance)"
    if has_pattern(path):
        why_1d += ("; the cavities that do not span the width enter as Eac = Ea·wc(x)/w "
                   "(Ch. V, within 10 %), the front's shape across the beam is not resolved")
    if model == "auto":
        from bondlab.compare.fidelity import choose_model

        run = scene if t_end is None else scene.with_overrides([f"run.t_end={t_end!r}"])
        c = choose_model(run, question="transient", available=("1d", "2d"))
        if c.model == "2d" and not expressible:
            return "1d", (f"fidelity table: {c.reason}; but the 2D model has the scene's "
                          f"own substrate only, which cannot express this one: 1d, {why_1d}")
        cost = c.predicted_cost_s  # from the scene: its grid, pattern and t_end (sim.cost)
        if scene.substrate.deformable and c.model == "2d":  # two plates: both unknowns
            from bondlab.sim.cost import predicted_pair_run_cost_s

            cost = predicted_pair_run_cost_s(run, "2d")
        if c.model == "2d" and cost > DYNAMIC_BUDGET_S:
            pair = " (two plates)" if scene.substrate.deformable else ""
            return "1d", (f"fidelity table: {c.reason}; its predicted cost for this run"
                          f"{pair}, {cost:.0f} s, is over the {DYNAMIC_BUDGET_S:.0f} s budget "
                          f"(--dynamic 2d forces it): 1d, {why_1d}")
        return c.model, f"fidelity table: {c.reason}"
    if model == "2d":
        return "2d", "2d forced: 2D time stepping on the beam of finite width"
    return "1d", f"1d forced: {why_1d}"


def scene_1d(scene: Scene, path: BeamPath, t_end: float) -> Scene:
    """The scene on the infinitely wide plate, its trenches as full-width cavities."""
    cavities = []
    y_mid = np.array([0.5 * path.width]) if not path.one_d else None
    for x1, x2 in path.trenches():
        xm = np.array([0.5 * (x1 + x2)])
        p = cavity_depth_at(scene, xm, y_mid)
        cavities.append(Cavity(kind="rect", x0=x1, x1=x2, depth=p))
    plate = dataclasses.replace(scene.plate, width=math.inf)
    run = dataclasses.replace(scene.run, t_end=float(t_end))
    return dataclasses.replace(scene, plate=plate, cavities=tuple(cavities), run=run)


def cavity_depth_at(scene: Scene, x: np.ndarray, y: np.ndarray | None) -> float:
    """Cavity depth at one point, m (the scene's rasterisation)."""
    from bondlab.masks import cavity_depth

    d = cavity_depth(scene, x, y)
    return float(np.max(d))


def sensible_t_end(scene: Scene, substrate: Substrate, path: BeamPath) -> float:
    """Simulated time that lets the front sweep the path (module docstring), s."""
    a, p = scene.adhesion, scene.plate
    x = np.linspace(0.0, path.length, 801)
    mid = 0.5 * (x[1:] + x[:-1])
    q = -scene.G if scene.edges.far == "free" else 0.0
    drive = path.apparent_energy(a.Ea, mid) - substrate.front_cost(mid, p.D, q, path.length)
    drive = np.maximum(drive, _DRIVE_FLOOR * a.Ea)
    v = velocity_infinite(drive, a.z0, scene.fluid.eta, p.D)
    sweep = float(np.sum(np.diff(x) / v))
    t = 1.5 * sweep + 1.0 * len(path.trenches())
    return float(min(max(t, 1.0), T_END_MAX))


def _leading(lines: pd.DataFrame) -> pd.DataFrame:
    """The leading front (furthest row) at every time of a lines table."""
    lead = lines.groupby("t_s", sort=True)["x_front_m"].max()
    return pd.DataFrame({"t_s": lead.index.to_numpy(), "x_front_m": lead.to_numpy()})


def _run_1d(scene: Scene, substrate: Substrate, path: BeamPath, res: Resolution,
            t_end: float):
    from bondlab.sim.pair import BondingPair1D
    from bondlab.sim.problem import BondingProblem1D

    sc = scene_1d(scene, path, t_end)
    deformable = sc.substrate.deformable
    kind = BondingPair1D if deformable else BondingProblem1D

    def make_problem(grid):
        prob = kind(sc, grid)
        prob.adhesive = prob.adhesive * path.bonded_width(grid.x) / path.width
        if not deformable:  # the design's substrate, which the scene may not express
            prob.s = np.asarray(substrate.height(grid.x), dtype=float)
            prob.s_x = np.asarray(substrate.slope(grid.x), dtype=float)
        return prob

    run = run_wave(sc, res, t_end=t_end, make_problem=make_problem)
    return run, run.front, None


def _run_2d(scene: Scene, substrate: Substrate, res: Resolution, t_end: float):
    from bondlab.sim.pair2d import BondingPair2D
    from bondlab.sim.problem2d import BondingProblem2D
    from bondlab.sim.run2d import cross_nodes
    from bondlab.sim.trackers import LinesTracker

    if substrate != substrate_of(scene):
        raise InputError("--dynamic", "2d", "a substrate the scene expresses (the 2D model "
                         "has the scene's own; use --dynamic 1d for this one)",
                         substrate.to_dict())
    sc = dataclasses.replace(scene, run=dataclasses.replace(scene.run, t_end=float(t_end)))
    y, symmetric = cross_nodes(sc, res.h_fine)
    tracker = LinesTracker()
    kind = BondingPair2D if sc.substrate.deformable else BondingProblem2D  # two plates
    run = run_wave(sc, res, t_end=t_end, extra_trackers=(tracker,),
                   make_problem=lambda g: kind(sc, g, y, symmetric))
    lines = pd.DataFrame({"t_s": np.repeat(tracker.t, y.size),
                          "y_m": np.tile(y, len(tracker.t)),
                          "x_front_m": np.concatenate(tracker.rows)})
    run.diagnostics.update({"ny": int(y.size), "symmetric": symmetric})
    return run, _leading(lines), lines


def run_dynamic(scene: Scene, substrate: Substrate | None = None, *, model: str = "auto",
                cells_per_zone: float = CELLS_PER_ZONE, t_end: float | None = None,
                path: BeamPath | None = None) -> DynamicResult:
    """Run the dynamic tier on a scene (module docstring).

    Parameters
    ----------
    scene : Scene
        A ``wave`` scene (its ``run.t_end`` is replaced by ``t_end``).
    substrate : Substrate, optional
        Default: the scene's.
    model : str
        ``auto`` (the fidelity table), ``1d`` or ``2d``.
    cells_per_zone : float
        Cells across the adhesive zone (:meth:`Resolution.for_scene`): 3 is the
        simulator's default; 1.5 a coarse, cheaper run.
    t_end : float, optional
        Simulated time, s (default :func:`sensible_t_end`).
    path : BeamPath, optional

    Returns
    -------
    DynamicResult

    Raises
    ------
    SolverError
        The time stepping failed (no Newton convergence, negative gap).
    """
    if scene.scenario != "wave":
        raise InputError(scene.source, "scenario", '"wave" for the dynamic tier',
                         scene.scenario)
    path = BeamPath(scene) if path is None else path
    substrate = substrate_of(scene) if substrate is None else substrate
    t_end = sensible_t_end(scene, substrate, path) if t_end is None else float(t_end)
    name, reason = choose_dynamic(scene, model, path, substrate == substrate_of(scene), t_end)
    res = Resolution.for_scene(scene, cells_per_zone)
    w0, c0 = time.perf_counter(), time.process_time()
    if name == "1d":
        run, front, lines = _run_1d(scene, substrate, path, res, t_end)
    else:
        run, front, lines = _run_2d(scene, substrate, res, t_end)
    status = run.reason if run.reason in ("reached_end", "stopped") else "t_end"
    out = DynamicResult(name, reason, status, front, t_end, time.perf_counter() - w0,
                        time.process_time() - c0, res, lines, run.diagnostics,
                        scene.initial.plate)
    if status == "reached_end" and out.islands and out.x_final < out.islands[-1][0]:
        out.status = "island"  # an island touched the far edge, not the wave
    return out
