"""Cost of both tiers of ``bondlab design``, and the S17B3 prediction bands.

    python bench/design.py [--runs N] [--no-dynamic] [--s17b3-dynamic] [--pair-cost]
                           [--clamped-pair]

1. The screen on the triangle mask with a 400 µm bow (``bondlab design triangle --bow
   400e-6 --screen-only``, the issue's acceptance case): median wall and CPU (process)
   time of N runs of the whole call (load, path, screen with its ±10 % verdicts, record)
   without and with ``--margin bow`` and ``--margin depth`` (bisection), in one process
   after one warm-up call.
2. The dynamic tier (one run each, wall and CPU time): ``design triangle --bow 400e-6``
   (the fidelity table's 2D model is over the budget for the run's 120 s: the 1D model
   with Eac = Ea·wc/w), at the default 3 cells per adhesive zone and at the coarse 1.5;
   the same with ``--margin bow`` (its confirmation: one run on each side of the margin);
   the trench beam ``trench_S17B1_4cm`` (1D by the fidelity table).
3. The S17B3 spacer experiment (thesis V.5): for H = 200, 350, 400, 500 µm and b over
   [H/3, H], the screen's outcome (bonds fully / no start / stops before or after the
   spacer), the b range of each outcome, and the stop x and the bonded width wc there,
   for the scene files' geometry, for the Ch. V bench geometry and for a deformable
   bottom wafer clamped at both ends and lifted by b at the spacer
   (:mod:`bondlab.design.spacer`), beside the thesis's observation. With
   ``--s17b3-dynamic``: 1D runs (coarse) at b = H/3 and H for each H on the bench
   geometry, with the simulator's straight start and started on the substrate
   (``[initial] plate = "conformed"``).
4. ``--pair-cost``: the two-plate model's predicted CPU time
   (:func:`bondlab.sim.cost.predicted_pair_run_cost_s`, no companion) against the measured
   one (``time.process_time`` of :func:`bondlab.sim.driver.run_wave`) on the thesis beam
   with a deformable bottom wafer clamped at both ends: 1D at 1.5, 3 and 6 cells, 2D at
   1.5 cells, short runs.
5. ``--clamped-pair``: the screen's cost on a bottom wafer clamped at both ends
   (:mod:`bondlab.design.clamped`) against the 1D two-plate simulation, weightless
   thesis beam (w = inf, identical wafers, 1.5 cells): bows of 400 and 500 µm between
   clamps (straight start), spacer lifts of 140, 200 and 230 µm at x = 85 mm (started on
   the lifted wafer, ``[initial] plate = "conformed"``), with the rigid bottom's screen
   for comparison (about 20 min of CPU in all).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

from bondlab.design import design
from bondlab.design.command import design_scene, with_substrate
from bondlab.design.spacer import BENCH, PAIR, SCENE, spacer_bands, summarise_bands
from bondlab.params import load_scene

OBSERVED = {200e-6: "does not stop", 350e-6: "stops after the spacer",
            400e-6: "stops after the spacer", 500e-6: "stops before the spacer"}


def median_wall(runs: int, **kwargs) -> tuple[float, float]:
    """Median wall and CPU time of ``design("triangle", bow=400e-6, screen_only=True, ...)``."""
    design("triangle", bow=400e-6, screen_only=True, **kwargs)  # warm-up: imports, caches
    walls, cpus = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        design("triangle", bow=400e-6, screen_only=True, **kwargs)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus)


def dynamic_table() -> None:
    """One dynamic call per row: wall and CPU time, the model and the verdict."""
    print("\n| call | model | verdict (screen / simulation) | wall (s) | CPU (s) |")
    print("|---|---|---|---|---|")
    calls = [("design triangle --bow 400e-6", "triangle", {"bow": 400e-6}),
             ("design triangle --bow 400e-6 --cells 1.5", "triangle",
              {"bow": 400e-6, "cells_per_zone": 1.5}),
             ("design triangle --bow 400e-6 --margin bow --cells 1.5", "triangle",
              {"bow": 400e-6, "margin": "bow", "cells_per_zone": 1.5}),
             ("design trench_S17B1_4cm", "trench_S17B1_4cm", {})]
    for label, target, kw in calls:
        rec = design(target, **kw)
        scr, dyn = rec["screen"], rec["dynamic"]

        def say(bonds, x):
            return "bonds" if bonds else ("undecided" if bonds is None
                                          else f"stops {x * 1e3:.1f} mm")
        verdict = (f"{say(scr['bonds_fully'], scr['stop_x_m'])} / "
                   f"{say(dyn['bonds_fully'], dyn['stop_x_m'])}")
        conf = (rec["margin"] or {}).get("confirmation")
        if conf:
            verdict += (f"; margin {rec['margin']['critical'] * 1e6:.1f} µm confirmed "
                        f"{conf['confirmed']} at ±{conf['delta_rel']:.0%}")
        print(f"| {label} | {rec['model_used']} | {verdict} | {rec['wall_s']:.1f} | "
              f"{rec['cpu_s']:.1f} |")


def s17b3_dynamic() -> None:
    """1D runs on the bench geometry at b = H/3 and H, with both starts of the plate."""
    import dataclasses

    from bondlab.design.command import design_scene
    from bondlab.errors import SolverError

    print("\n| H (µm) | b (µm) | screen | simulation, straight start | simulation, conformed "
          "start | CPU (s) |")
    print("|---|---|---|---|---|---|")
    base = load_scene("S17B3_H200")
    for H in (200e-6, 350e-6, 400e-6, 500e-6):
        for b in (H / 3, H):
            geo = dataclasses.replace(BENCH, R=base.plate.R, bow=b)
            cells, cpu, scr = [], 0.0, None
            for plate in ("straight", "conformed"):
                sc = dataclasses.replace(base, initial=dataclasses.replace(base.initial,
                                                                           plate=plate))
                try:
                    rec = design_scene(sc, geo, dynamic="1d", cells_per_zone=1.5)
                except SolverError as exc:
                    cells.append(f"solver failed ({str(exc)[:40]})")
                    continue
                scr, dyn = rec["screen"], rec["dynamic"]
                cpu += dyn["cpu_s"]
                cells.append("bonds" if dyn["bonds_fully"] else "undecided"
                             if dyn["bonds_fully"] is None
                             else f"stops {dyn['stop_x_m'] * 1e3:.1f} mm")
            s = ("–" if scr is None else "bonds" if scr["bonds_fully"]
                 else f"stops {scr['stop_x_m'] * 1e3:.1f} mm")
            print(f"| {H * 1e6:.0f} | {b * 1e6:.0f} | {s} | {cells[0]} | {cells[1]} | "
                  f"{cpu:.1f} |")


PAIR_RUNS = (("thesis_beam_1d", 2.0, 1.5), ("thesis_beam_1d", 1.0, 3.0),
             ("thesis_beam_1d", 0.5, 6.0), ("thesis_beam", 0.3, 1.5))


def pair_cost() -> None:
    """Predicted against measured CPU time of two-plate runs (no companion)."""
    from bondlab.sim.cost import predicted_pair_run_cost_s
    from bondlab.sim.driver import Resolution, run_wave
    from bondlab.sim.pair2d import BondingPair2D
    from bondlab.sim.run2d import cross_nodes

    print("\n| scene | t_end (s) | cells | steps | predicted CPU (s) | measured CPU (s) | "
          "measured / predicted |")
    print("|---|---|---|---|---|---|---|")
    for name, t_end, cells in PAIR_RUNS:
        sc = load_scene(name).with_overrides([f"run.t_end={t_end}",
                                              "substrate.deformable=true",
                                              "substrate.support=clamped"])
        res = Resolution.for_scene(sc, cells)
        model = "1d" if sc.plate.is_1d else "2d"
        pred = predicted_pair_run_cost_s(sc, model, res, error_estimate=False)
        make = None
        if model == "2d":
            y, sym = cross_nodes(sc, res.h_fine)

            def make(g, sc=sc, y=y, sym=sym):
                return BondingPair2D(sc, g, y, sym)
        c0 = time.process_time()
        run = run_wave(sc, res, t_end=t_end, make_problem=make)
        cpu = time.process_time() - c0
        print(f"| {name} two plates | {t_end:g} | {cells:g} | {run.diagnostics.get('steps')} "
              f"| {pred:.2f} | {cpu:.2f} | {cpu / pred:.2f} |")


def _verdict(rec: dict) -> str:
    if rec["bonds_fully"]:
        return "bonds fully"
    return f"stops at {rec['stop_x_m'] * 1e3:.1f} mm"


def clamped_pair() -> None:
    """Screen (rigid bottom, clamped two plates) against the two-plate 1D simulation."""
    base = load_scene("thesis_beam_1d").with_overrides(
        ["gravity.g=0", "substrate.deformable=true"])
    rows = [("bow", 400e-6), ("bow", 500e-6), ("spacer", 140e-6), ("spacer", 200e-6),
            ("spacer", 230e-6)]
    print("\n| bottom wafer | screen, rigid bottom | screen, two plates | simulation, two "
          "plates | CPU (s) |")
    print("|---|---|---|---|---|")
    for kind, value in rows:
        if kind == "bow":
            sc = with_substrate(base.with_overrides(["substrate.support=clamped"]), value,
                                None, None)
            rigid = with_substrate(base.with_overrides(["substrate.deformable=false"]),
                                   value, None, None)
            label = f"bow {value * 1e6:.0f} µm, clamped at both ends"
        else:
            # started on the lifted wafer: a straight plate never starts over its
            # concave-up start edge (the record's known cause)
            sc = base.with_overrides(["substrate.support=spacer", "substrate.spacer_x=0.085",
                                      f"substrate.spacer_height={value}",
                                      "initial.plate=conformed"])
            rigid = None  # a rigid flat bottom: nothing to pay
            label = f"flat, lifted {value * 1e6:.0f} µm at 85 mm, clamped at both ends"
        rigid_says = "bonds fully (flat)" if rigid is None else _verdict(
            design_scene(rigid, screen_only=True))
        c0 = time.process_time()
        rec = design_scene(sc, cells_per_zone=1.5)
        dyn = rec["dynamic"]
        sim = ("bonds fully" if dyn["bonds_fully"] else
               f"stops at {dyn['stop_x_m'] * 1e3:.1f} mm" if dyn["bonds_fully"] is False
               else dyn["status"])
        print(f"| {label} | {rigid_says} | {_verdict(rec['screen'])} | {sim} | "
              f"{time.process_time() - c0:.0f} |", flush=True)


def _range_mm(lo: float, hi: float) -> str:
    """``lo–hi`` in mm, one value when equal, a dash when undefined (NaN: bonds fully)."""
    if lo != lo:
        return "–"
    return f"{lo * 1e3:.1f}" if abs(hi - lo) < 5e-5 else f"{lo * 1e3:.1f}–{hi * 1e3:.1f}"


def bands_table() -> None:
    scene = load_scene("S17B3_H200")
    for name, geo in (("scene files (clamp at x = 0, spacer at x = Rb = 90 mm, flat after)",
                       SCENE),
                      ("Ch. V bench (spacer at 85 mm, clamped at 85 ∓ 90 mm)", BENCH),
                      ("two plates (a deformable bottom wafer clamped at 0 and 200 mm, "
                       "lifted by b at 85 mm)", PAIR)):
        summary = summarise_bands(spacer_bands(scene, geo, samples=121))
        print(f"\n### S17B3, Ea = 30 mJ/m², geometry: {name}\n")
        print("| H (µm) | thesis | screen outcome | b (µm) | stop x (mm) | wc at stop (mm) |")
        print("|---|---|---|---|---|---|")
        for r in summary.itertuples():
            print(f"| {r.H_m * 1e6:.0f} | {OBSERVED[r.H_m]} | {r.outcome} | "
                  f"{r.b_min_m * 1e6:.0f}–{r.b_max_m * 1e6:.0f} | "
                  f"{_range_mm(r.stop_x_min_m, r.stop_x_max_m)} | "
                  f"{_range_mm(r.wc_min_m, r.wc_max_m)} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--no-dynamic", action="store_true", help="screen and bands only")
    ap.add_argument("--s17b3-dynamic", action="store_true", help="1D runs of S17B3 too")
    ap.add_argument("--pair-cost", action="store_true",
                    help="only the two-plate cost model against measured runs")
    ap.add_argument("--clamped-pair", action="store_true",
                    help="only the clamped two-plate screen against the simulation")
    args = ap.parse_args()
    if args.pair_cost:
        pair_cost()
        return
    if args.clamped_pair:
        clamped_pair()
        return
    print(f"# bench/design.py — {platform.machine()}, Python {platform.python_version()}, "
          f"one process, median of {args.runs} runs")
    print("| call | median wall (s) | median CPU (s) |")
    print("|---|---|---|")
    for label, kw in (("design triangle --bow 400e-6 --screen-only", {}),
                      ("design triangle --bow 400e-6 --screen-only --margin bow",
                       {"margin": "bow"}),
                      ("design triangle --bow 400e-6 --screen-only --margin depth",
                       {"margin": "depth"})):
        wall, cpu = median_wall(args.runs, **kw)
        print(f"| {label} | {wall:.4f} | {cpu:.4f} |")
    if not args.no_dynamic:
        dynamic_table()
    bands_table()
    if args.s17b3_dynamic:
        s17b3_dynamic()


if __name__ == "__main__":
    main()
