"""Two plates: the free pair's travelling wave against time stepping, and the chuck.

    python bench/two_plates.py [--skip-time-stepping]

1. The travelling wave of two identical free wafers (:mod:`bondlab.sim.pair_wave`, the gap
   as one plate of rigidity D/2) against two-plate 1D time stepping
   (:class:`bondlab.sim.pair.BondingPair1D`, 3 cells, ``run.t_end`` = 4 s), on the thesis
   beam with w = inf and gravity on, beside one plate on a rigid wafer; the 2D wave of the
   same pair on the 2 cm beam. Velocity, self-estimate, CPU (``time.process_time``).
2. The chuck (``substrate.support = "chuck"``): the front after 0.6 s on the flat thesis
   beam (1.5 cells) at contact stiffnesses 1e10 to 1e12 Pa/m, beside a rigid wafer and a
   free pair; and whether a 100 µm dome runs at each stiffness.

Single runs, one process.
"""

from __future__ import annotations

import argparse
import platform
import time

from bondlab.errors import SolverError
from bondlab.params import load_scene
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.models import predict
from bondlab.sim.pair import BondingPair1D

BASE = load_scene("thesis_beam_1d")
FREE = ["substrate.deformable=true", "substrate.support=free"]
STIFFNESSES = (1e10, 3e10, 1e11, 1e12)


def _timed(fn):
    c0 = time.process_time()
    out = fn()
    return out, time.process_time() - c0


def wave_table(time_stepping: bool) -> None:
    print("\n| model | v (mm/s) | self-estimate | CPU (s) |\n|---|---|---|---|")
    pair = BASE.with_overrides(FREE)
    rows = [("wave, two free plates (w = inf)", lambda: predict(pair, "wave")),
            ("wave, one plate on a rigid wafer (w = inf)", lambda: predict(BASE, "wave")),
            ("2D wave, two free plates (2 cm beam)",
             lambda: predict(load_scene("thesis_beam").with_overrides(FREE), "wave"))]
    if time_stepping:
        stepped = pair.with_overrides(["run.t_end=4"])
        rows.insert(1, ("1D time stepping, two free plates (3 cells)", lambda: predict(
            stepped, "1d", resolution=Resolution.for_scene(stepped, 3.0))))
    for label, fn in rows:
        p, cpu = _timed(fn)
        err = "—" if p.error_estimate_rel is None else f"{p.error_estimate_rel * 100:.2f} %"
        print(f"| {label} | {p.velocity_m_s * 1e3:.3f} | {err} | {cpu:.1f} |", flush=True)


def _front_on_chuck(overrides, k: float) -> str:
    scene = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck",
                                 *overrides])

    def make(grid):
        problem = BondingPair1D(scene, grid)
        problem.chuck_stiffness = k
        return problem

    try:
        run = run_wave(scene, Resolution.for_scene(scene, 1.5), t_end=0.6, make_problem=make)
    except SolverError as exc:
        return f"failed ({exc})"
    return f"{run.front['x_front_m'].iloc[-1] * 1e3:.2f} mm"


def chuck_table() -> None:
    res = Resolution.for_scene(BASE, 1.5)
    rigid = run_wave(BASE, res, t_end=0.6).front["x_front_m"].iloc[-1]
    free = run_wave(BASE.with_overrides(FREE), res, t_end=0.6).front["x_front_m"].iloc[-1]
    print(f"\nFront after 0.6 s (1.5 cells): rigid wafer {rigid * 1e3:.2f} mm, free pair "
          f"{free * 1e3:.2f} mm.\n")
    print("| chuck stiffness (Pa/m) | flat wafer on the chuck | 100 µm dome on the chuck |")
    print("|---|---|---|")
    for k in STIFFNESSES:
        flat = _front_on_chuck([], k)
        dome = _front_on_chuck(["substrate.shape=bow", "substrate.bow=100e-6"], k)
        print(f"| {k:.0e} | {flat} | {dome} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-time-stepping", action="store_true",
                    help="leave out the 2-minute two-plate time run")
    args = ap.parse_args()
    print(f"# bench/two_plates.py — {platform.machine()}, Python "
          f"{platform.python_version()}, single runs, one process")
    wave_table(not args.skip_time_stepping)
    chuck_table()


if __name__ == "__main__":
    main()
