"""Patterns that change along x, in time stepping: the triangle, the trenches, and the
fine zone that travels with the front over patterns (issue 12).

    python bench/pattern_runs.py triangle   # S13B6: v against the bonded width wc
    python bench/pattern_runs.py trench     # the 4 cm trench beam: crossing of each trench
    python bench/pattern_runs.py compare    # travelling zone against the whole-path grid
    python bench/pattern_runs.py wave-vs-time [--cases beam8 period]
                                            # the stripe wave against 2D time stepping

One process, ``OMP_NUM_THREADS=1``; every figure is given as CPU time
(``time.process_time``) beside the wall time, since the 2-core machine is shared.

* ``triangle``: ``model/scenes/triangle_S13B6.toml`` by 2D time stepping (what the fidelity
  table picks), default cells (ℓ/3) and the Richardson companion (2ℓ/3, tolerance × 8),
  both on the grid of :mod:`bondlab.sim.pattern_grid`. The velocity of the reported row
  (:func:`bondlab.sim.run2d.reference_row`: the middle of the band y = 19 … 20 mm that the
  cavity never crosses; the centre line is in the cavity from the vertex on) is fitted
  over ±2.5 mm around the position of each bonded width wc(x) = w − 18 mm ·
  (x − 30 mm) / 140 mm, wc = 18 … 9 mm; its error is the Richardson estimate of the two
  runs at that wc. Beside it the median and the range over the rows of the bonded strip
  at that x (|y − w/2| ≥ (w − wc)/2), and the 2D law (IV.6) at Eac = Ea · wc / w
  (docs/physics.md §6).
* ``triangle-flat``: the same beam without its cavity (t_end 2.5 s, default cells): the
  flat front's velocity at the x of wc = 18 and 17 mm.
* ``trench``: ``model/scenes/trench_S17B1_4cm.toml`` by the model the fidelity table picks
  (1D: full-width trenches are a 1D pattern), default resolution, and the same beam
  without trenches as the reference: entry (front at the trench's start) and exit (front
  past its end) times, the crossing time, and a stall when the crossing takes more than
  twice the flat beam's over the same distance.
* ``compare``: a zone in sequence (an 8 mm beam, two 1 mm stripes 5 µm deep from
  x = 15 mm on) run twice with its Richardson companion, on the travelling zone with
  cavity-edge y nodes (``zone="auto"``) and on the grid patterned runs had before (the
  whole predicted path fine, the y nodes of :func:`bondlab.sim.run2d.cross_nodes`,
  ``zone="path", cross="uniform"``).
* ``wave-vs-time``: the stripe wave (:func:`bondlab.sim.stripes.stripe_wave`) against 2D
  time stepping of the same beam, both at 1.5 cells per adhesive zone with y spacing one
  x cell (the time stepper's class of y nodes, :func:`bondlab.sim.run2d.cross_nodes`), no
  Richardson companion: ``beam8``, an 8 mm beam with two B1 zone-1 stripes (1 mm
  cavities at pitch 4 mm, 1.5 mm outer strips, 4.8 µm deep, Ea = 0.059 J/m², t_end
  0.5 s), full width; ``period``, one period of tournament S3B1 zone 1 between symmetry
  lines (t_end 1.5 s). The time run's speed is fitted on every bonded row over the last
  60 % of its path (the median of the rows, and their range).
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from bondlab.laws import velocity_2d
from bondlab.params import Scene, load_scene
from bondlab.sim.driver import Resolution
from bondlab.sim.richardson import richardson
from bondlab.sim.run2d import simulate_2d

VERTEX_M, HEIGHT_M, BASE_M = 0.03, 0.14, 0.018  # model/masks/triangle.toml


def _timed(fn, *args, **kw):
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn(*args, **kw)
    return out, time.process_time() - c0, time.perf_counter() - t0


def _slope(front, x_mid: float, half: float = 2.5e-3) -> float:
    """dx/dt of a front table fitted over x_mid ± half (nan if not reached)."""
    t, x = front["t_s"].to_numpy(), front["x_front_m"].to_numpy()
    m = (x > x_mid - half) & (x < x_mid + half)
    if m.sum() < 5 or x.max() < x_mid + half:
        return float("nan")
    return float(np.polyfit(t[m], x[m], 1)[0])


def triangle() -> None:
    scene = load_scene("triangle_S13B6")
    p, a = scene.plate, scene.adhesion
    res = Resolution.for_scene(scene)
    fine, cpu_f, wall_f = _timed(simulate_2d, scene, res, error_estimate=False)
    print(f"fine run: CPU {cpu_f:.0f} s (wall {wall_f:.0f} s), status {fine.status}",
          flush=True)
    coarse, cpu_c, wall_c = _timed(simulate_2d, scene, res.coarser(), error_estimate=False)
    d = fine.diagnostics
    print(f"triangle_S13B6: 2D time stepping, {d['nodes_max']} nodes at most, "
          f"{d['regrids']} zone moves, {d['steps']} steps; status {fine.status}; "
          f"CPU {cpu_f:.0f} s + companion {cpu_c:.0f} s = {cpu_f + cpu_c:.0f} s "
          f"(wall {wall_f + wall_c:.0f} s)\n")
    print(f"reported row y = {fine.extra['y_reference_m'] * 1e3:.2f} mm\n")
    print("| wc (mm) | x (mm) | v, reported row (mm/s) | error est. | v, bonded strip rows: "
          "median (range) (mm/s) | 2D law at Eac = Ea·wc/w (mm/s) |")
    print("|---|---|---|---|---|---|")
    for wc in np.arange(18e-3, 8.9e-3, -1e-3):
        x = VERTEX_M + (p.width - wc) * HEIGHT_M / BASE_M
        v_f, v_c = _slope(fine.front, x), _slope(coarse.front, x)
        err = richardson(v_f, v_c).error_rel if np.isfinite(v_f + v_c) else float("nan")
        strip = _strip_velocities(fine.lines, x, p.width, wc)
        law = float(velocity_2d(a.Ea * wc / p.width, a.z0, scene.fluid.eta, p.D, p.width))
        print(f"| {wc * 1e3:.0f} | {x * 1e3:.1f} | {v_f * 1e3:.2f} | {err * 100:.2f} % | "
              f"{np.median(strip) * 1e3:.2f} ({strip.min() * 1e3:.2f} … "
              f"{strip.max() * 1e3:.2f}) | {law * 1e3:.2f} |")


def triangle_flat() -> None:
    """The triangle's beam without its cavity (t_end 2.5 s), default cells: the flat
    front's velocity at the x of wc = 18 and 17 mm, beside the triangle's."""
    d = load_scene("triangle_S13B6", ["run.t_end=2.5"]).to_dict()
    d.pop("cavity", None)
    scene = Scene.from_dict(d, name="triangle_S13B6_without_cavity")
    flat, cpu, wall = _timed(simulate_2d, scene, error_estimate=False)
    print(f"triangle_S13B6 without its cavity: status {flat.status}; CPU {cpu:.0f} s "
          f"(wall {wall:.0f} s)")
    for wc in (18e-3, 17e-3):
        x = VERTEX_M + (scene.plate.width - wc) * HEIGHT_M / BASE_M
        print(f"x = {x * 1e3:.1f} mm: v = {_slope(flat.front, x) * 1e3:.2f} mm/s")


def _strip_velocities(lines, x: float, width: float, wc: float) -> np.ndarray:
    """Velocities of the rows of the bonded strip at x (outside the triangle), m/s."""
    out = []
    for y, row in lines.groupby(lines["y_m"].round(9)):
        if abs(y - 0.5 * width) >= 0.5 * (width - wc):
            out.append(_slope(row, x))
    v = np.array(out)
    return v[np.isfinite(v)] if np.isfinite(v).any() else np.array([np.nan])


def _crossing(front, x0: float, x1: float) -> tuple[float, float]:
    """(entry, exit): first times the front reaches x0 and passes x1, s."""
    t, x = front["t_s"].to_numpy(), np.maximum.accumulate(front["x_front_m"].to_numpy())
    if x[-1] <= x1:
        return float(np.interp(x0, x, t)) if x[-1] > x0 else float("nan"), float("nan")
    return float(np.interp(x0, x, t)), float(np.interp(x1, x, t))


def trench() -> None:
    from bondlab.compare.fidelity import choose_model
    from bondlab.sim.models import predict

    scene = load_scene("trench_S17B1_4cm")
    flat = Scene.from_dict({**scene.to_dict(), "cavity": []}, name="flat")
    choice = choose_model(scene)
    pred, cpu, wall = _timed(predict, scene, choice.model)
    ref, cpu_r, _ = _timed(predict, flat, choice.model)
    print(f"trench_S17B1_4cm: model {choice.model} ({choice.features['cavities']}), status "
          f"{pred.status}; CPU {cpu:.1f} s (wall {wall:.1f} s); the flat beam's "
          f"{cpu_r:.1f} s\n")
    print("| trench | width (µm) | entry (s) | exit (s) | crossing (s) | flat beam (s) | stall |")
    print("|---|---|---|---|---|---|---|")
    for i, cav in enumerate(scene.cavities, start=1):
        t_in, t_out = _crossing(pred.front, cav.x0, cav.x1)
        f_in, f_out = _crossing(ref.front, cav.x0, cav.x1)
        cross, cross_f = t_out - t_in, f_out - f_in
        stall = "yes" if not np.isfinite(cross) or cross > 2 * cross_f else "no"
        print(f"| {i} | {(cav.x1 - cav.x0) * 1e6:.0f} | {t_in:.4f} | {t_out:.4f} | "
              f"{cross:.4f} | {cross_f:.4f} | {stall} |")


def sequence_scene() -> Scene:
    """An 8 mm beam, 80 mm long, two 1 mm stripes 5 µm deep from x = 15 mm on."""
    d = load_scene("thesis_beam", ["plate.width=0.008", "plate.length=0.08",
                                   "adhesion.Ea=0.059", "run.t_end=0.6"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.015, "x1": 0.08, "y0": y0, "y1": y0 + 1e-3,
                    "depth": 5e-6} for y0 in (1.5e-3, 5.5e-3)]
    return Scene.from_dict(d, name="zone_sequence")


def compare() -> None:
    scene = sequence_scene()
    print("| grid | nodes (max) | y nodes | v centre (mm/s) | error est. | CPU (s) | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    for label, zone, cross in (("travelling zone, cavity-edge y nodes", "auto", "auto"),
                               ("whole path, uniform y nodes (before)", "path", "uniform")):
        r, cpu, wall = _timed(simulate_2d, scene, zone=zone, cross=cross)
        d = r.diagnostics
        print(f"| {label} | {d['nodes_max']} | {d['ny']} | {r.velocity_m_s * 1e3:.3f} | "
              f"{r.error_estimate_rel * 100:.2f} % | {cpu:.1f} | {wall:.1f} |", flush=True)


def beam8_scene() -> Scene:
    """8 mm beam, two B1 zone-1 stripes (1 mm at pitch 4 mm), 4.8 µm, Ea = 0.059 J/m²."""
    d = load_scene("thesis_beam", ["plate.width=0.008", "adhesion.Ea=0.059",
                                   "run.t_end=0.5"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": d["plate"]["length"], "y0": y0,
                    "y1": y0 + 1e-3, "depth": 4.8e-6} for y0 in (1.5e-3, 5.5e-3)]
    return Scene.from_dict(d, name="beam8_two_stripes")


def _row_speeds(run, scene: Scene) -> np.ndarray:
    """dx/dt over the last 60 % of the path of every row that ends bonded."""
    from bondlab.masks import cavity_depth

    out = []
    for y, grp in run.lines.groupby("y_m"):
        if cavity_depth(scene, np.array([0.0]), np.array([y]))[0, 0] > 0.0:
            continue
        t, x = grp["t_s"].to_numpy(), grp["x_front_m"].to_numpy()
        ok = np.isfinite(x)
        t, x = t[ok], x[ok]
        sel = x >= x[0] + 0.4 * (x[-1] - x[0])
        if sel.sum() >= 3:
            out.append(np.polyfit(t[sel], x[sel], 1)[0])
    return np.array(out)


def wave_vs_time(cases) -> None:
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.stripes import period_scene, stripe_wave

    print("| case | nodes (wave) | wave (mm/s) | CPU (s) | 2D time stepping, median of "
          "bonded rows (mm/s) | rows' range (mm/s) | CPU (s) | wave / time |")
    print("|---|---|---|---|---|---|---|---|")
    for case in cases:
        if case == "beam8":
            scene, layout = beam8_scene(), "full"
        else:
            zone = load_scene("tournament_S3B1_z1", ["run.t_end=1.5"])
            scene, layout = period_scene(zone), "period"
        p, a = scene.plate, scene.adhesion
        ell = adhesive_zone_length(p.D, a.beta, a.Ea)
        w, cpu_w, _ = _timed(stripe_wave, scene if case == "beam8" else zone, layout,
                             h_fine=ell / 1.5, y_edge_cells=1.0, error_estimate=False,
                             progress=False)
        run, cpu_t, _ = _timed(simulate_2d, scene, Resolution.for_scene(scene, 1.5),
                               y_edge_cells=1.0, error_estimate=False)
        v = _row_speeds(run, scene)
        print(f"| {case} | {w.diagnostics['nodes']} | {w.velocity_m_s * 1e3:.3f} | "
              f"{cpu_w:.1f} | {np.median(v) * 1e3:.3f} | {v.min() * 1e3:.3f} – "
              f"{v.max() * 1e3:.3f} | {cpu_t:.1f} | "
              f"{w.velocity_m_s / np.median(v):.4f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("triangle", "triangle-flat", "trench", "compare",
                                     "wave-vs-time"))
    ap.add_argument("--cases", nargs="+", default=["beam8", "period"],
                    choices=("beam8", "period"), help="wave-vs-time: which cases")
    args = ap.parse_args()
    print(f"<!-- {platform.platform()}, {platform.python_version()} -->")
    if args.what == "wave-vs-time":
        wave_vs_time(args.cases)
        return
    {"triangle": triangle, "triangle-flat": triangle_flat, "trench": trench,
     "compare": compare}[args.what]()


if __name__ == "__main__":
    main()
