"""Speed against error of the 1D bonding-wave simulator on the base case (table II.2).

Runs the thesis's infinite-width beam for 5 s of physical time at several resolutions
(cells × step tolerance refined together: h → h/2, rtol → rtol/8), takes the median wall
time of several runs, and measures each velocity's error against the Richardson value
extrapolated from the two finest levels (with the observed order). The baseline measured
in the same run normalises the machine: the same number of banded LU solves of the same
size, done by a bare scipy loop (the irreducible linear algebra of the run).

    python bench/sim1d.py [--runs 3] [--markdown]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np
from scipy.linalg import solve_banded

from bondlab.laws import velocity_infinite
from bondlab.params import load_scene
from bondlab.sim.run import Resolution, simulate_1d


def bare_lu_seconds(n_unknowns: int, solves: int) -> float:
    rng = np.random.default_rng(0)
    ab = rng.normal(size=(11, n_unknowns))
    ab[5] += 20.0
    b = rng.normal(size=n_unknowns)
    t0 = time.perf_counter()
    for _ in range(solves):
        solve_banded((5, 5), ab, b, check_finite=False)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    scene = load_scene("thesis_beam_1d", ["run.t_end=5.0"])
    default = Resolution.for_scene(scene)
    levels = [Resolution(default.h_fine * f, default.rtol * f**3) for f in (2, 1, 0.5, 0.25)]
    rows = []
    for res in levels:
        walls, out = [], None
        for _ in range(args.runs):
            out = simulate_1d(scene, res, error_estimate=False)
            walls.append(out.wall_s)
        d = out.diagnostics
        base = bare_lu_seconds(3 * d["nodes"], d["newton_iterations"])
        rows.append({"h_um": res.h_fine * 1e6, "rtol": res.rtol, "nodes": d["nodes"],
                     "steps": d["steps"], "newton": d["newton_iterations"],
                     "v": out.velocity_m_s, "wall": statistics.median(walls),
                     "baseline": base})
    v = np.array([r["v"] for r in rows])
    p = np.log2((v[-3] - v[-2]) / (v[-2] - v[-1]))
    v_ext = v[-1] + (v[-1] - v[-2]) / (2**p - 1)
    v_thesis = float(velocity_infinite(0.04, 50e-9, 1.85e-5, scene.plate.D))
    print(f"# bench/sim1d.py — {platform.processor() or platform.machine()}, "
          f"{platform.python_version()}, median of {args.runs} runs, one process")
    print(f"observed order {p:.2f}; extrapolated v = {v_ext * 1e3:.4f} mm/s; "
          f"thesis sqrt(2) v1D = {v_thesis * 1e3:.4f} mm/s "
          f"(difference {(v_ext / v_thesis - 1) * 100:+.2f} %)")
    print()
    print("| cells in zone | h (µm) | rtol | nodes | steps | Newton its | v (mm/s) | error vs "
          "extrapolated | wall (s) | bare LU loop (s) | wall / LU |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    ell = default.h_fine * 3
    for r in rows:
        err = abs(r["v"] - v_ext) / v_ext
        print(f"| {ell / (r['h_um'] * 1e-6):.1f} | {r['h_um']:.1f} | {r['rtol']:.2e} | "
              f"{r['nodes']} | {r['steps']} | {r['newton']} | {r['v'] * 1e3:.4f} | "
              f"{err * 100:.2f} % | {r['wall']:.2f} | {r['baseline']:.2f} | "
              f"{r['wall'] / r['baseline']:.1f} |")


if __name__ == "__main__":
    main()
