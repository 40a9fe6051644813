"""The result record of ``bondlab design``: JSON-ready, unit-suffixed, shared by both tiers.

Keys (SI units, suffix = unit):

* ``bonds_fully`` (bool), ``stop_x_m`` (null when it bonds fully), ``stop_cause`` (text,
  null when it bonds fully), ``stop_kind`` (``"energy"``: Eac < El; ``"trench"``: the plate
  does not come back into adhesion range), ``wc_at_stop_m``;
* ``verdict_robust`` (the verdict is the same with Eac scaled by 0.9 and by 1.1; Ch. V:
  Eac = Ea·wc/w holds within 10 %) and ``stop_x_band_m`` = [stop with 0.9 Eac, stop with
  1.1 Eac] (null entries: it bonds fully there);
* ``time_to_bond_s``: **null** from the screen: the static screen has no time. The dynamic
  tier fills it in (the time for the front to reach the far edge or its stop);
* ``zones[]``: the bonded stretches of the path between trenches (``x0_m``, ``x1_m``,
  ``wc_start_m``, ``wc_end_m`` — null on an infinitely wide plate, where only
  ``bonded_ratio_start``/``_end`` = wc/w mean something —, ``Eac_min_J_m2``,
  ``El_max_J_m2``, ``reached``) with
  ``velocity_m_s`` **null**: filled in by the dynamic tier;
* ``features[]``: every trench (``kind = "trench"``, ``x1_m``, ``x2_m``, ``width_m``, the
  static check ``substrate_drop_m``, ``gravity_sag_m``, ``gap_m``, ``range_m``,
  ``rebonds``, ``reached``) with ``crossing_time_s`` and ``stall_s`` **null**: filled in by
  the dynamic tier;
* ``margin`` (null unless asked; :func:`bondlab.design.margin.margin`), ``model_used``
  (``"screen"``), ``wall_s``, and what was screened: ``scene``, ``Ea_J_m2``, ``D_J``,
  ``substrate``.

A null value always means "not computed by this tier", never zero; no field is
estimated to fill a gap.
"""

from __future__ import annotations

from bondlab.design.screen import ScreenResult

__all__ = ["DYNAMIC_NOTE", "design_record"]

#: What the nulls of the screen's record mean.
DYNAMIC_NOTE = ("time_to_bond_s, zones[].velocity_m_s, features[].crossing_time_s and "
                "features[].stall_s are null: the static screen computes no times; the "
                "dynamic tier fills them in")


def _zones(res: ScreenResult) -> list[dict]:
    out = []
    stop = res.verdict.stop_x
    for z in res.path.zones():
        sel = (res.x >= z.x0) & (res.x < z.x1)
        El_max = float(res.El[sel].max()) if sel.any() else float(
            res.substrate.front_cost(z.x0, res.D, res.q_front, res.path.length))
        Eac_min = float(res.Eac[sel].min()) if sel.any() else float(
            res.path.apparent_energy(res.Ea, z.x0))
        w = res.path.width
        wc0, wc1 = (None, None) if res.path.one_d else (z.wc0, z.wc1)
        out.append({"x0_m": z.x0, "x1_m": z.x1, "wc_start_m": wc0, "wc_end_m": wc1,
                    "bonded_ratio_start": z.wc0 / w, "bonded_ratio_end": z.wc1 / w,
                    "Eac_min_J_m2": Eac_min, "El_max_J_m2": El_max,
                    "reached": stop is None or z.x0 <= stop, "velocity_m_s": None})
    return out


def _features(res: ScreenResult) -> list[dict]:
    stop = res.verdict.stop_x
    return [{"kind": "trench", "x1_m": t.x1, "x2_m": t.x2, "width_m": t.width,
             "substrate_drop_m": t.substrate_drop_m, "gravity_sag_m": t.gravity_sag_m,
             "gap_m": t.gap_m, "range_m": t.range_m, "rebonds": t.rebonds,
             "reached": stop is None or t.x1 <= stop,
             "crossing_time_s": None, "stall_s": None} for t in res.trenches]


def design_record(res: ScreenResult, scene_name: str, margin: dict | None = None,
                  wall_s: float | None = None) -> dict:
    """The JSON-ready record of one screen (module docstring lists the keys).

    Parameters
    ----------
    res : ScreenResult
    scene_name : str
    margin : dict, optional
        The margin, when asked for.
    wall_s : float, optional
        Wall time of the whole design call, s.
    """
    v = res.verdict
    return {
        "scene": scene_name,
        "model_used": "screen",
        "bonds_fully": v.bonds_fully,
        "stop_x_m": v.stop_x,
        "stop_cause": v.cause,
        "stop_kind": v.kind,
        "wc_at_stop_m": (None if v.stop_x is None or res.path.one_d
                         else float(res.path.bonded_width(v.stop_x))),
        "verdict_robust": res.robust,
        "stop_x_band_m": [res.low.stop_x, res.high.stop_x],
        "time_to_bond_s": None,
        "zones": _zones(res),
        "features": _features(res),
        "margin": margin,
        "Ea_J_m2": res.Ea,
        "D_J": res.D,
        "substrate": res.substrate.to_dict(),
        "notes": [DYNAMIC_NOTE],
        "wall_s": wall_s,
    }
