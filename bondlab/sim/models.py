"""One entry point for every bonding-wave model: ``predict(scene, model)``.

Models, cheapest first:

* ``law`` — closed forms: the 2D law (IV.6) for a flat beam of finite width, v∞ = √2·v1D
  (IV.2) for an infinitely wide one, the static length II.12 for a blade scene;
* ``wave`` — the travelling-wave solver (:func:`bondlab.sim.wave.travelling_wave`): one
  steady solve in the frame moving with the front, flat uniform beams, 1D on an
  infinitely wide plate and 2D on a beam of finite width, and beams with cavity stripes
  over the whole length (:func:`bondlab.sim.stripes.stripe_wave`: one period, or the full
  width);
* ``1d`` — the finite-difference simulator on an infinitely wide plate
  (:func:`bondlab.sim.run.simulate_1d`, :func:`bondlab.sim.run.blade_equilibrium_1d`);
* ``2d`` — time stepping on a beam of finite width (:func:`bondlab.sim.run2d.simulate_2d`):
  free long edges, cavities, bow, trenches.

Each :class:`Prediction` carries the answer, its cost (``wall_s``) and its error estimate,
so the comparison layer can report them side by side. A model never returns an answer that
is not physical (a non-finite or non-positive velocity for a moving front, a front that
goes backwards, a non-finite or non-positive unbonded length): that is a
:class:`~bondlab.errors.SolverError` (exit 3), a limit of the model on that scene.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError, SolverError
from bondlab.laws import scene_laws
from bondlab.params import Scene

__all__ = ["AVAILABLE_MODELS", "Prediction", "predict"]

#: Models this version can run, cheapest first.
AVAILABLE_MODELS = ("law", "wave", "1d", "2d")


@dataclass
class Prediction:
    """A model's answer for a scene, with its cost and error.

    Attributes
    ----------
    model : str
    status : str
        ``steady``, ``stopped``, ``reached_end``, ``unsteady`` or ``equilibrium``.
    velocity_m_s : float or None
        Front velocity (None when stopped or for a blade scene).
    L_m : float or None
        Unbonded length (blade scenes).
    wall_s : float
        Cost of this prediction.
    error_estimate_rel : float or None
        Relative error estimate (Richardson for simulators; the law's documented accuracy
        against the converged simulators is not a discretisation error and is None here).
    front : DataFrame or None
        ``t_s``, ``x_front_m`` for simulated fronts.
    details : dict
        The model's full output (JSON-ready).
    raw : object
        The model's own result object (SimulationResult, BladeResult, WaveResult, ...).
    fallback : dict or None
        Set by :func:`bondlab.compare.fidelity.predict_scene` when the automatic choice's
        first model failed on the scene: ``failed`` (one ``{"model", "error"}`` per model
        tried), ``model`` (the one that answered) and ``reason``. Also in ``details``.
    """

    model: str
    status: str
    velocity_m_s: float | None
    wall_s: float
    error_estimate_rel: float | None = None
    L_m: float | None = None
    front: pd.DataFrame | None = None
    details: dict = field(default_factory=dict)
    raw: object = field(default=None, repr=False)
    fallback: dict | None = None

    def to_dict(self) -> dict:
        out = {"model": self.model, "status": self.status, "velocity_m_s": self.velocity_m_s,
               "L_m": self.L_m, "wall_s": self.wall_s,
               "error_estimate_rel": self.error_estimate_rel, "details": self.details}
        if self.fallback is not None:
            out["fallback"] = self.fallback
        return out


#: Statuses of a front that moves: their velocity must be finite and positive.
_MOVING = ("steady", "reached_end", "unsteady")
#: A front that ends further back than this behind its furthest position goes backwards, m.
_RECESSION_M = 1e-4


def _check_physical(pred: Prediction) -> Prediction:
    """The prediction itself, or a SolverError when its answer is not physical.

    A moving front (status steady, reached_end or unsteady) needs a finite, positive
    velocity and must not end behind its furthest position over the second half of the
    record; an equilibrium needs a finite, positive unbonded length. Anything else is a
    model's failure on the scene (exit 3), never an answer.
    """
    where = f"model {pred.model} ({pred.status})"
    if pred.status in _MOVING:
        v = pred.velocity_m_s
        if v is None or not math.isfinite(v) or v <= 0:
            raise SolverError(f"{where} gave a velocity that is not physical ({v} m/s): the "
                              "model cannot answer this scene",
                              {"model": pred.model, "status": pred.status, "velocity_m_s": v})
        if pred.front is not None and len(pred.front) > 2:
            x = pred.front["x_front_m"].to_numpy(dtype=float)
            late = x[len(x) // 2:]
            if not np.all(np.isfinite(late)) or late.max() - late[-1] > _RECESSION_M:
                raise SolverError(f"{where}: the front goes backwards (from "
                                  f"{late.max():.4g} m to {late[-1]:.4g} m): the model "
                                  "cannot answer this scene", {"model": pred.model})
    if pred.status == "equilibrium":
        L = pred.L_m
        if L is None or not math.isfinite(L) or L <= 0:
            raise SolverError(f"{where} gave an unbonded length that is not physical ({L} m)",
                              {"model": pred.model, "L_m": L})
    return pred


def _law(scene: Scene) -> Prediction:
    t0 = time.perf_counter()
    laws = scene_laws(scene)
    if scene.scenario == "blade":
        return Prediction("law", "equilibrium", None, time.perf_counter() - t0,
                          L_m=laws["static_L_m"], details=laws)
    shaped = scene.substrate.shape != "flat"
    if scene.plate.is_1d:
        v = laws["v_inf_bow_m_s"] if shaped else laws["v_inf_m_s"]
    else:
        v = laws["v2D_bow_m_s"] if shaped else laws["v2D_m_s"]
    status = "stopped" if v <= 0 else "steady"
    return Prediction("law", status, v if v > 0 else None, time.perf_counter() - t0,
                      details=laws)


def predict(scene: Scene, model: str = "1d", **options) -> Prediction:
    """Run one model on a scene.

    Parameters
    ----------
    scene : Scene
    model : str
        One of :data:`AVAILABLE_MODELS`.
    **options
        Passed to the simulator (``resolution``, ``error_estimate``, ``window``, ...).

    Returns
    -------
    Prediction

    Raises
    ------
    SolverError
        The model failed on the scene, or its answer is not physical
        (:func:`_check_physical`).

    Examples
    --------
    >>> from bondlab.params import load_scene
    >>> p = predict(load_scene("thesis_beam"), "law")
    >>> round(p.velocity_m_s * 1e3, 2)
    13.85
    """
    return _check_physical(_predict(scene, model, **options))


#: z0 range (m) where the 2D travelling wave was checked against 2D time stepping: at
#: z0 = 5 nm on the 2 cm beam it converges to 5.45 mm/s where time stepping gives
#: 4.34 mm/s (+26 %), and without gravity it does not converge (tests/sim/test_wave_2d.py,
#: BENCHMARKS.md "Travelling wave on the hard cases").
WAVE_2D_Z0_RANGE_M = (2.5e-8, 1e-7)


def _check_wave_range(scene: Scene) -> None:
    """Refuse the 2D travelling wave where it is known to give a wrong answer."""
    lo, hi = WAVE_2D_Z0_RANGE_M
    z0 = scene.adhesion.z0
    if not scene.plate.is_1d and not lo <= z0 <= hi:
        raise SolverError(f"the 2D travelling wave is not validated at z0 = {z0:g} m (checked "
                          f"against 2D time stepping for z0 in [{lo:g}, {hi:g}] m; at 5 nm it "
                          f"is 26 % off): use the model 2d or auto",
                          {"z0_m": z0})


#: Options that only the travelling-wave model takes (dropped for the time steppers).
_WAVE_OPTIONS = ("front_m", "h_fine", "error_estimate", "ahead_m", "cushion",
                 "far_curvature", "stripes", "progress")


def _predict(scene: Scene, model: str, **options) -> Prediction:
    if model == "law":
        return _law(scene)
    if model not in AVAILABLE_MODELS:
        raise InputError(ARGUMENT, "model", "one of " + ", ".join(AVAILABLE_MODELS), model)
    if model == "wave":
        from bondlab.sim.wave import travelling_wave

        if scene.scenario != "wave":
            raise InputError(scene.source, "scenario", '"wave" for the travelling-wave model',
                             scene.scenario)
        if scene.substrate.deformable:  # two free plates: the gap as one plate
            from bondlab.sim.pair_wave import equivalent_plate

            scene = equivalent_plate(scene)
        opts = {k: v for k, v in options.items() if k in _WAVE_OPTIONS}
        layout = opts.pop("stripes", "auto")  # stripes: one period or the full width
        if "h_fine" not in opts and options.get("resolution") is not None:
            opts["h_fine"] = options["resolution"].h_fine  # the time steppers' cells
        if scene.cavities:  # x-invariant stripes (travelling_wave says if not)
            from bondlab.sim.stripes import stripe_wave, x_invariant_stripes

            if x_invariant_stripes(scene) is not None:
                w = stripe_wave(scene, layout, **opts)
                return Prediction("wave", "steady", w.velocity_m_s, w.wall_s,
                                  w.error_estimate_rel, details=w.to_dict(), raw=w)
        _check_wave_range(scene)
        w = travelling_wave(scene, **opts)
        return Prediction("wave", "steady", w.velocity_m_s, w.wall_s, w.error_estimate_rel,
                          details=w.to_dict(), raw=w)
    options = {k: v for k, v in options.items()
               if k not in _WAVE_OPTIONS or k in ("error_estimate", "progress")}
    if model == "2d":
        from bondlab.sim.run2d import blade_equilibrium_2d, simulate_2d

        if scene.scenario == "blade":
            opts = {k: v for k, v in options.items() if k in ("resolution", "gravity")}
            b = blade_equilibrium_2d(scene, **opts)
            return Prediction("2d", "equilibrium", None, b.wall_s, None,
                              L_m=b.unbonded_length_m, details=b.to_dict(), raw=b)
        r = simulate_2d(scene, **options)
        return Prediction("2d", r.status, r.velocity_m_s, r.wall_s, r.error_estimate_rel,
                          front=r.front, details=r.to_dict(), raw=r)
    from bondlab.sim.run import blade_equilibrium_1d, simulate_1d

    if scene.scenario == "blade":
        opts = {k: v for k, v in options.items() if k in ("resolution", "error_estimate",
                                                           "gravity")}
        b = blade_equilibrium_1d(scene, **opts)
        return Prediction("1d", "equilibrium", None, b.wall_s, b.error_estimate_rel,
                          L_m=b.unbonded_length_m, details=b.to_dict(), raw=b)
    r = simulate_1d(scene, **options)
    return Prediction("1d", r.status, r.velocity_m_s, r.wall_s, r.error_estimate_rel,
                      front=r.front, details=r.to_dict(), raw=r)
