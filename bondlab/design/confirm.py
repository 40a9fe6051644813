"""The margin confirmed by the simulation: one dynamic run on each side of the bisected value.

:func:`bondlab.design.margin.margin` bisects the screen for the critical value of a
parameter (bow, Ea, depth). :func:`confirm_margin` runs the dynamic tier
(:func:`bondlab.design.dynamic.run_dynamic`) once just inside ("safe": the screen says it
bonds fully) and once just outside ("fail": it stops), and says whether the simulation
agrees on both sides.

**How far from the critical value.** Right at it the front creeps with no driving energy
left, and the simulator's stop test (:class:`bondlab.sim.trackers.StopTracker`: moved less
than 1 % of the law speed over 0.5 s) cannot tell a creeping front from a stopped one.
With the law's v ∝ E^(5/4) (eq. IV.1), 1 % of the speed is a net driving energy of
1 %^(4/5) ≈ 2.5 % of Ea. So the safe side is taken where the screen's smallest net
driving energy along the path, min(Eac − El), is at least :data:`DECIDABLE_DRIVE` = 3 % of
the scene's Ea: the smallest relative offset δ of :data:`OFFSETS` that gives it, the same δ
on the fail side. A narrow bonded width (a triangle's base: Eac = 0.1 Ea) needs a larger δ
than a uniform beam.

**Depth.** The screen's depth margin is where the cavities' floors come within the
adhesion range (:mod:`bondlab.design.floor`); the simulator has no adhesion on a floor
(Matt = 0 in a cavity at any depth), so its safe-side run keeps the cavities and cannot
bond fully where the screen's does: the runs are made and reported, ``confirmed`` is
False and ``unconfirmed_cause`` says why (a limit of the model, never a hidden
disagreement).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from bondlab.design.dynamic import CELLS_PER_ZONE, run_dynamic
from bondlab.design.floor import FLOOR_NOTE, bonded_path, scaled_depths
from bondlab.design.path import BeamPath
from bondlab.design.screen import screen
from bondlab.design.substrate import Substrate
from bondlab.errors import SolverError
from bondlab.params import Scene

__all__ = ["DECIDABLE_DRIVE", "OFFSETS", "confirm_margin", "scene_with"]

#: Smallest net driving energy on the safe side, as a fraction of the scene's Ea.
DECIDABLE_DRIVE = 0.03
#: Relative offsets from the critical value tried, smallest first.
OFFSETS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5)


def scene_with(scene: Scene, substrate: Substrate) -> Scene:
    """The scene carrying ``substrate`` where the scene schema can express it."""
    sub = scene.substrate
    shape = substrate.shape
    sub = dataclasses.replace(sub, shape=shape, bow=substrate.bow,
                              amplitude=substrate.amplitude, periods=substrate.periods)
    if shape == "spacer":
        sub = dataclasses.replace(sub, spacer_length=substrate.Rb)
    if substrate.clamped is not None:
        sub = dataclasses.replace(sub, spacer_height=substrate.clamped.spacer_height)
    return dataclasses.replace(scene, substrate=sub)


def _at(kind: str, scene: Scene, substrate: Substrate, value: float):
    """(scene, substrate) with the parameter set to ``value``."""
    if kind == "bow":
        sub = substrate.with_deviation(value)
        return scene_with(scene, sub), sub
    if kind == "depth":
        deepest = max(c.depth for c in scene.cavities)
        return scaled_depths(scene, value / deepest), substrate
    adhesion = dataclasses.replace(scene.adhesion, Ea=float(value))
    return dataclasses.replace(scene, adhesion=adhesion), substrate


def _paths(kind: str, scene: Scene, substrate: Substrate, path: BeamPath | None):
    """(the screen's path, the simulator's path) at one value of the parameter."""
    if kind == "depth" or path is None:
        return bonded_path(scene, substrate), BeamPath(scene)
    return path, path


def _min_drive(scene: Scene, substrate: Substrate, path: BeamPath) -> float:
    """The screen's smallest Eac − El over the bonded path, J m⁻²."""
    res = screen(scene, substrate, path=path)
    bonded = res.wc > 0.0
    return float(np.min(res.Eac[bonded] - res.El[bonded]))


def confirm_margin(kind: str, scene: Scene, substrate: Substrate, marg: dict, *,
                   model: str = "auto", cells_per_zone: float = CELLS_PER_ZONE,
                   path: BeamPath | None = None) -> dict | None:
    """One dynamic run on each side of a bisected margin (module docstring).

    Parameters
    ----------
    kind : str
        ``bow``, ``Ea`` or ``depth``.
    scene : Scene
    substrate : Substrate
    marg : dict
        From :func:`bondlab.design.margin.margin`.
    model, cells_per_zone
        As in :func:`bondlab.design.dynamic.run_dynamic`.
    path : BeamPath, optional

    Returns
    -------
    dict or None
        ``delta_rel``, ``safe`` and ``fail`` (``value``, ``screen_bonds_fully``,
        ``dynamic_bonds_fully``, ``status``, ``stop_x_m``, ``x_final_m``, ``model``,
        ``wall_s``, ``cpu_s``) and ``confirmed`` (the simulation bonds fully on the safe
        side and stops on the fail side), with ``unconfirmed_cause`` when not; None when
        there is no critical value.
    """
    crit = marg.get("critical")
    if kind not in ("bow", "Ea", "depth") or crit is None or crit <= 0:
        return None
    sign = 1.0 if kind == "Ea" else -1.0  # the safe side: less bow, more Ea, shallower
    delta = OFFSETS[-1]
    for d in OFFSETS:
        sc, sub = _at(kind, scene, substrate, crit * (1.0 + sign * d))
        if _min_drive(sc, sub, _paths(kind, sc, sub, path)[0]) >= \
                DECIDABLE_DRIVE * scene.adhesion.Ea:
            delta = d
            break
    out: dict = {"delta_rel": delta, "decidable_drive_rel": DECIDABLE_DRIVE}
    for side, s in (("safe", sign), ("fail", -sign)):
        value = crit * (1.0 + s * delta)
        sc, sub = _at(kind, scene, substrate, value)
        p_screen, p_model = _paths(kind, sc, sub, path)
        res = screen(sc, sub, path=p_screen)
        out[side] = {"value": value, "screen_bonds_fully": res.verdict.bonds_fully,
                     "screen_cavities_shut": len(res.shut)}
        try:
            dyn = run_dynamic(sc, sub, model=model, cells_per_zone=cells_per_zone,
                              path=p_model)
        except SolverError as exc:  # a numerical failure: reported, no verdict
            out[side] |= {"dynamic_bonds_fully": None, "status": "failed", "error": str(exc),
                          "stop_x_m": None, "x_final_m": None, "model": model}
            continue
        out[side] |= {"dynamic_bonds_fully": dyn.bonds_fully, "status": dyn.status,
                      "stop_x_m": dyn.stop_x, "x_final_m": dyn.x_final, "model": dyn.model,
                      "wall_s": dyn.wall_s, "cpu_s": dyn.cpu_s}
    out["confirmed"] = (out["safe"]["dynamic_bonds_fully"] is True
                        and out["fail"]["dynamic_bonds_fully"] is False)
    out["unconfirmed_cause"] = None if out["confirmed"] else _cause(out)
    return out


def _says(side: dict) -> str:
    if side["status"] == "failed":
        return f"failed numerically ({side['error']})"
    if side["dynamic_bonds_fully"] is None:
        return "is undecided"
    return "bonds fully" if side["dynamic_bonds_fully"] else "stops"


def _cause(out: dict) -> str:
    """Why a margin is not confirmed (the sides that disagree and the reason)."""
    bad = [s for s, want in (("safe", True), ("fail", False))
           if out[s]["dynamic_bonds_fully"] is not want]
    words = "; ".join(f"{s} side: the simulation {_says(out[s])}" for s in bad)
    if out["safe"]["screen_cavities_shut"] and "safe" in bad:
        return f"{words}: {FLOOR_NOTE}"
    return f"{words}: see the record's disagreement for this scene"
