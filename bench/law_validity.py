"""Where the closed forms hold: the law against the 1D travelling wave, one parameter at a time.

Each parameter of the base infinitely wide scene (``thesis_beam_1d``) is swept from a
decade below to a decade above its thesis value (table II.2), the others held; for each
value the steady velocity of the 1D travelling wave (:func:`bondlab.sim.wave.travelling_wave`,
cells ℓ/3, Richardson-extrapolated; where it finds no wave, the 1D time stepper at its
default cells, Richardson-extrapolated, over ~35 mm of travel) is set against the law
v∞ = √2 v1D (IV.2). The rows
where |law / wave − 1| ≤ the law's tolerance bound the validated ranges of
:data:`bondlab.laws.LAW_VALIDITY`. The blade thickness tb only shapes the start: it is swept
with the 1D time stepper (3 s, 3 cells per zone). ``--blade`` sets the static length
II.12 against the 1D blade equilibrium on ``thesis_blade`` (the table's "mm/s" columns are
then L in mm).

Usage::

    .venv/bin/python bench/law_validity.py [--factors 0.1,0.2,0.5,1,2,5,10] [--keys ...]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bondlab.errors import SolverError
from bondlab.laws import velocity_infinite
from bondlab.params import load_scene
from bondlab.sim.run import Resolution, blade_equilibrium_1d, simulate_1d
from bondlab.sim.wave import travelling_wave

BASE = {"adhesion.Ea": 0.04, "adhesion.z0": 50e-9, "adhesion.beta": 10e-9,
        "fluid.eta": 1.85e-5, "plate.E": 160e9, "blade.thickness": 150e-6,
        "gravity.g": 9.81}


def _law(scene) -> float:
    a = scene.adhesion
    return float(velocity_infinite(a.Ea, a.z0, scene.fluid.eta, scene.plate.D))


def measure(key: str, value: float, blade: bool = False) -> dict:
    scene = load_scene("thesis_blade" if blade else "thesis_beam_1d", [f"{key}={value:.6g}"])
    t0 = time.perf_counter()
    row = {"key": key, "value": value, "law_m_s": _law(scene)}
    try:
        if blade:  # II.12 against the 1D equilibrium (L of the fitted cantilever)
            b = blade_equilibrium_1d(scene)
            row.update(law_m_s=b.law_L_m, model="1d blade", status="equilibrium",
                       model_m_s=b.unbonded_length_m)
        elif key == "blade.thickness":
            s = scene.with_overrides(["run.t_end=3.0"])
            r = simulate_1d(s, Resolution.for_scene(s, 3.0), error_estimate=False)
            row.update(model="1d", status=r.status, model_m_s=r.velocity_m_s)
        else:
            try:
                w = travelling_wave(scene)
                row.update(model="wave", status="steady",
                           model_m_s=w.velocity_extrapolated_m_s, error_rel=w.error_estimate_rel)
            except SolverError:  # no travelling wave: the 1D time stepper over ~35 mm
                s = scene.with_overrides([f"run.t_end={3.0 * 11.45e-3 / row['law_m_s']:.4g}"])
                r = simulate_1d(s)
                row.update(model="1d (no wave)", status=r.status,
                           model_m_s=r.velocity_extrapolated_m_s or r.velocity_m_s)
    except SolverError as exc:
        row.update(model="-", status=f"SolverError: {exc}", model_m_s=None)
    row["wall_s"] = time.perf_counter() - t0
    v = row["model_m_s"]
    row["law_over_model"] = row["law_m_s"] / v if v else None
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factors", default="0.1,0.2,0.5,1,2,5,10")
    ap.add_argument("--keys", default=",".join(BASE))
    ap.add_argument("--blade", action="store_true",
                    help="II.12 (L, in mm in the table) on thesis_blade instead of IV.2")
    args = ap.parse_args()
    factors = [float(f) for f in args.factors.split(",")]
    print("| parameter | value | model | law mm/s | model mm/s | law/model | wall s |")
    print("|---|---|---|---|---|---|---|")
    for key in args.keys.split(","):
        for f in factors:
            r = measure(key, BASE[key] * f, args.blade)
            v = r["model_m_s"]
            ratio = f"{r['law_over_model']:.3f}" if v else r["status"][:60]
            vs = f"{v * 1e3:.4g}" if v else "-"
            print(f"| {key} | {r['value']:.3g} | {r['model']} | {r['law_m_s'] * 1e3:.4g} | "
                  f"{vs} | {ratio} | {r['wall_s']:.1f} |", flush=True)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
