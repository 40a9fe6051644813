"""The result record of ``bondlab design``: JSON-ready, unit-suffixed, shared by both tiers.

Keys (SI units, suffix = unit):

* ``bonds_fully`` (bool), ``stop_x_m`` (null when it bonds fully), ``stop_cause`` (text,
  null when it bonds fully), ``stop_kind`` (``"energy"``: Eac < El; ``"trench"``: the plate
  does not come back into adhesion range; ``"simulated"``: only the dynamic run stops),
  ``wc_at_stop_m``. With the dynamic tier these are the simulation's verdict (the
  higher-fidelity model), the screen's own under ``screen``; an undecided run (the front
  neither reached the end nor stopped within its time) leaves the screen's verdict;
* ``verdict_robust`` (the screen's verdict is the same with Eac scaled by 0.9 and by 1.1;
  Ch. V: Eac = Ea·wc/w holds within 10 %) and ``stop_x_band_m`` = [stop with 0.9 Eac, stop
  with 1.1 Eac] (null entries: it bonds fully there);
* ``time_to_bond_s``: the time the simulated front takes to reach the far edge from the
  initial opening; null from the screen (it has no time) and when the front stops
  (``dynamic.t_final_s`` is then when the run saw it stop);
* ``zones[]``: the bonded stretches of the path between trenches (``x0_m``, ``x1_m``,
  ``wc_start_m``, ``wc_end_m`` — null on an infinitely wide plate, where only
  ``bonded_ratio_start``/``_end`` = wc/w mean something —, ``Eac_min_J_m2``,
  ``El_max_J_m2``, ``reached``) with ``velocity_m_s`` (dynamic tier: the mean velocity
  over the part crossed, :mod:`bondlab.design.front`);
* ``features[]``: every trench (``kind = "trench"``, ``x1_m``, ``x2_m``, ``width_m``, the
  static check ``substrate_drop_m``, ``gravity_sag_m``, ``gap_m``, ``range_m``,
  ``rebonds``, ``reached``) with ``arrival_s``, ``crossing_time_s`` and ``stall_s``
  (dynamic tier);
* ``floors[]``: every cavity shape's floor check (``kind`` trench or roof, ``x0_m``,
  ``x1_m``, ``depth_m``, ``sag_m``, ``reach_m``, ``bonded_shut``:
  :mod:`bondlab.design.floor`; null: not checked);
* ``margin`` (null unless asked; :func:`bondlab.design.margin.margin`, with its dynamic
  confirmation :func:`bondlab.design.confirm.confirm_margin`), ``model_used``
  (``"screen"``, or the dynamic model ``"1d"``/``"2d"``), ``wall_s``, and what was
  screened: ``scene``, ``Ea_J_m2``, ``D_J``, ``substrate``;
* with the dynamic tier: ``screen`` (the screen's verdict), ``dynamic`` (model, why,
  status, stop, times, cost, resolution), ``verdicts_agree`` and ``disagreement`` (null,
  or the two verdicts and the cause: never hidden).

A null value always means "not computed", never zero; no field is estimated to fill a
gap.
"""

from __future__ import annotations

from bondlab.design.floor import FLOOR_NOTE
from bondlab.design.screen import ScreenResult

__all__ = ["DYNAMIC_NOTE", "STOP_AGREE_M", "add_dynamic", "add_failed_dynamic",
           "design_record", "disagreement"]

#: Largest distance between the screen's and the simulation's stop that still agrees, m
#: (the simulated front creeps towards the static equilibrium; tests/design/
#: test_agreement.py finds them within it on every case of the matrix).
STOP_AGREE_M = 5e-3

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
    notes = [DYNAMIC_NOTE]
    if res.shut:
        notes.append(f"{len(res.shut)} cavity shape(s) bonded shut: the plate comes within "
                     "the adhesion range of their floor (depth <= n·beta + sag), so the "
                     "screen takes them as bondable surface; " + FLOOR_NOTE)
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
        "floors": None if res.floors is None else [c.to_dict() for c in res.floors],
        "margin": margin,
        "Ea_J_m2": res.Ea,
        "D_J": res.D,
        "substrate": res.substrate.to_dict(),
        "notes": notes,
        "wall_s": wall_s,
    }


def _mm(x: float | None) -> str:
    return "–" if x is None else f"{x * 1e3:.1f} mm"


def disagreement(res: ScreenResult, dyn, pattern_1d: bool) -> str | None:
    """Why the screen and the simulation disagree (None when they agree).

    Parameters
    ----------
    res : ScreenResult
    dyn : bondlab.design.dynamic.DynamicResult
    pattern_1d : bool
        The 1D model saw a cavity pattern through Eac = Ea·wc/w only.
    """
    v = res.verdict
    if dyn.bonds_fully is not None and dyn.bonds_fully == v.bonds_fully:
        if v.bonds_fully or abs(dyn.stop_x - v.stop_x) <= STOP_AGREE_M:
            return None
        return _stops_apart(res, dyn)
    screen_says = "bonds fully" if v.bonds_fully else f"stops at x = {_mm(v.stop_x)}"
    if dyn.status == "island":
        spans = ", ".join(f"{_mm(a)}–{_mm(b)}" for a, b in dyn.islands)
        return (f"undecided: the simulated plate ({dyn.model}) touched down ahead of the "
                f"front and bonded there ({spans}), the bonded stretch reaching the far "
                f"edge while the wave from the start edge was at x = {_mm(dyn.x_final)}: "
                f"the run ended on an island, not on the wave (the plate started "
                f"{dyn.start_plate!r} springs back where it is free and lands ahead); the "
                f"screen says it {screen_says}, unconfirmed")
    if dyn.bonds_fully is None:
        return (f"undecided: the simulated front ({dyn.model}) neither reached the far edge "
                f"nor stopped within {dyn.t_end_s:.3g} s (at x = {_mm(dyn.x_final)}); the "
                f"screen says it {screen_says}, unconfirmed")
    sim_says = ("bonds fully" if dyn.bonds_fully else
                f"stops at x = {_mm(dyn.stop_x)}")
    head = f"the screen says it {screen_says}, the simulation ({dyn.model}) that it {sim_says}"
    if res.shut:
        return (f"{head}: the screen bonds {len(res.shut)} cavity shape(s) shut (their "
                f"floor within the adhesion range); {FLOOR_NOTE} — a limit of the model, "
                "not a numerical one")
    x0 = float(dyn.front["x_front_m"].iloc[0])
    if dyn.bonds_fully is False and dyn.x_final - x0 < 1e-3 and (v.stop_x or 1.0) > 0.0:
        return (f"{head}: the simulated front never left its start ({_mm(x0)}) — the "
                f"initial plate ([initial] plate = {dyn.start_plate!r}) does not come "
                "into adhesion range at the start edge (a "
                "straight plate above a concave-up substrate: a valley, the spacer's clamp "
                "side), where the screen assumes a front pressed on at the start; try "
                "[initial] plate = 'conformed'")
    if not res.robust:
        return (f"{head}: near the margin, the screen's verdict flips within Eac ± 10 % "
                "(Ch. V); the simulation resolves it")
    if pattern_1d:
        return (f"{head}: the 1D model sees the cavity pattern through Eac = Ea·wc/w only; "
                "run --dynamic 2d to resolve the front's shape")
    return (f"{head}: outside the screen's Eac ± 10 % band — the static criteria (Eac, El "
            "with the weight's relief, the trench range n·β) miss what the simulation "
            "resolves (the air, a stall the stop test takes for a stop): investigate")


def _stops_apart(res: ScreenResult, dyn) -> str:
    """Both stop, more than :data:`STOP_AGREE_M` apart: the two stops and the cause."""
    v = res.verdict
    head = (f"both stop, more than {STOP_AGREE_M * 1e3:g} mm apart: the screen at x = "
            f"{_mm(v.stop_x)}, the simulation ({dyn.model}) at x = {_mm(dyn.stop_x)}")
    if dyn.start_plate == "conformed":
        return (f"{head}: the plate was started on the substrate ([initial] plate = "
                "'conformed'), bent to its shape at t = 0, so the front does not pay the "
                "bending El the screen charges it as it advances, and the free plate "
                "springs back: not the screen's premise, so no confirmation of its stop")
    if not res.robust:
        return (f"{head}: near the margin, the screen's stop moves within Eac ± 10 % "
                f"(Ch. V: {_mm(res.low.stop_x)} … {_mm(res.high.stop_x)})")
    return (f"{head}: outside the screen's Eac ± 10 % band — the static criteria miss what "
            "the simulation resolves: investigate")


def add_dynamic(record: dict, res: ScreenResult, dyn, pattern_1d: bool) -> dict:
    """Put a dynamic run into a screen record (in place; module docstring).

    Parameters
    ----------
    record : dict
        From :func:`design_record`.
    res : ScreenResult
    dyn : bondlab.design.dynamic.DynamicResult
    pattern_1d : bool
        See :func:`disagreement`.
    """
    from bondlab.design.front import front_times

    times = front_times(dyn.front, record["zones"], record["features"], dyn.status)
    v = res.verdict
    record["screen"] = {k: record[k] for k in ("bonds_fully", "stop_x_m", "stop_cause",
                                               "stop_kind", "wc_at_stop_m")}
    d = dyn.diagnostics
    record["dynamic"] = {
        "model": dyn.model, "reason": dyn.reason, "status": dyn.status,
        "bonds_fully": dyn.bonds_fully, "stop_x_m": dyn.stop_x, **times,
        "t_end_s": dyn.t_end_s, "wall_s": dyn.wall_s, "cpu_s": dyn.cpu_s,
        "h_fine_m": dyn.resolution.h_fine, "rtol": dyn.resolution.rtol,
        "nodes": d.get("nodes"), "steps": d.get("steps")}
    record["model_used"] = dyn.model
    record["time_to_bond_s"] = times["time_to_bond_s"]
    why = disagreement(res, dyn, pattern_1d)
    record["verdicts_agree"] = why is None
    record["disagreement"] = why
    record["notes"] = [n for n in record["notes"] if n != DYNAMIC_NOTE]
    if dyn.bonds_fully is None:
        return record  # undecided: the screen's verdict stands, the disagreement says so
    record["bonds_fully"] = dyn.bonds_fully
    if dyn.bonds_fully:
        record.update(stop_x_m=None, stop_cause=None, stop_kind=None, wc_at_stop_m=None)
        return record
    x = dyn.stop_x
    sim = f"the simulated front ({dyn.model}) stops at x = {_mm(x)}"
    cause = f"{v.cause}; {sim}" if not v.bonds_fully else f"{sim}; the screen finds no stop"
    record.update(stop_x_m=x, stop_cause=cause,
                  stop_kind=v.kind if not v.bonds_fully else "simulated",
                  wc_at_stop_m=None if res.path.one_d else float(res.path.bonded_width(x)))
    return record


def add_failed_dynamic(record: dict, res: ScreenResult, error: Exception, model: str) -> dict:
    """Record a dynamic run that failed numerically (in place): no simulated verdict.

    The screen's verdict stands, unconfirmed; ``dynamic.status`` is ``"failed"`` with the
    solver's message, and ``disagreement`` says so. Nothing of the failed run is returned
    as a result.
    """
    v = res.verdict
    record["screen"] = {k: record[k] for k in ("bonds_fully", "stop_x_m", "stop_cause",
                                               "stop_kind", "wc_at_stop_m")}
    diag = getattr(error, "diagnostics", None) or {}
    record["dynamic"] = {"model": model, "status": "failed", "bonds_fully": None,
                         "stop_x_m": None, "error": str(error),
                         "failed_at_t_s": diag.get("t")}
    screen_says = "bonds fully" if v.bonds_fully else f"stops at x = {_mm(v.stop_x)}"
    record["verdicts_agree"] = False
    record["disagreement"] = (f"unconfirmed: the simulation ({model}) failed numerically "
                              f"({error}); the screen says it {screen_says}")
    return record
