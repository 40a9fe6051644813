"""Wall time of the static screen of ``bondlab design``, and the S17B3 prediction bands.

    python bench/design.py [--runs N]

1. The screen on the triangle mask with a 400 µm bow (``bondlab design triangle --bow
   400e-6``, the issue's acceptance case): median wall time of N runs of the whole call
   (load, path, screen with its ±10 % verdicts, record) without and with ``--margin bow``
   (bisection), in one process after one warm-up call.
2. The S17B3 spacer experiment (thesis V.5): for H = 200, 350, 400, 500 µm and b over
   [H/3, H], the screen's outcome (bonds fully / no start / stops before or after the
   spacer), the b range of each outcome, and the stop x and the bonded width wc there,
   for the scene files' geometry and for the Ch. V bench geometry
   (:mod:`bondlab.design.spacer`), beside the thesis's observation.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

from bondlab.design import design
from bondlab.design.spacer import BENCH, SCENE, spacer_bands, summarise_bands
from bondlab.params import load_scene

OBSERVED = {200e-6: "does not stop", 350e-6: "stops after the spacer",
            400e-6: "stops after the spacer", 500e-6: "stops before the spacer"}


def median_wall(runs: int, **kwargs) -> float:
    """Median wall time of ``design("triangle", bow=400e-6, **kwargs)``, s."""
    design("triangle", bow=400e-6, **kwargs)  # warm-up: imports, mask parsing caches
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        design("triangle", bow=400e-6, **kwargs)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _range_mm(lo: float, hi: float) -> str:
    """``lo–hi`` in mm, one value when equal, a dash when undefined (NaN: bonds fully)."""
    if lo != lo:
        return "–"
    return f"{lo * 1e3:.1f}" if abs(hi - lo) < 5e-5 else f"{lo * 1e3:.1f}–{hi * 1e3:.1f}"


def bands_table() -> None:
    scene = load_scene("S17B3_H200")
    for name, geo in (("scene files (clamp at x = 0, spacer at x = Rb = 90 mm, flat after)",
                       SCENE),
                      ("Ch. V bench (spacer at 85 mm, clamped at 85 ∓ 90 mm)", BENCH)):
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
    args = ap.parse_args()
    print(f"# bench/design.py — {platform.machine()}, Python {platform.python_version()}, "
          f"one process, median of {args.runs} runs")
    print("| call | median wall (s) |")
    print("|---|---|")
    print(f"| design triangle --bow 400e-6 | {median_wall(args.runs):.4f} |")
    print(f"| design triangle --bow 400e-6 --margin bow | "
          f"{median_wall(args.runs, margin='bow'):.4f} |")
    bands_table()


if __name__ == "__main__":
    main()
