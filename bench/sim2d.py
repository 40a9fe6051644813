"""2D bonding-wave simulator: speed against error on the base beam, and v(w).

    python bench/sim2d.py convergence [--levels 1.5 3 6]
    python bench/sim2d.py width [--widths 5 10 20 40 60] [--cells 1.5]
    python bench/sim2d.py cavities [--cases flat:0 tournament_B1:1e-6 ...]
    python bench/sim2d.py wave [--levels 1.5 3 6] [--runs 3]
    python bench/sim2d.py wave-vs-time [--widths 10 20 40] [--rtol 3e-6]

``convergence``: the thesis beam (table II.2, w = 2 cm, 5 s of physical time) at several
resolutions (cells per adhesive zone; the step tolerance scales with the cube of the cell
size, as in 1D); error against the Richardson value from the two finest levels (observed
order from three). Baseline in the same run: the 1D model at the same resolution (the cost
of the width).

``width``: the steady centre-line velocity for several widths, fitted by
v0 + v1/w + v2/w², prefactors compared with eq. IV.6 (0.08, 0.4, 2 in units of
Ea^(5/4) z0^(1/2)/(η D^(1/4)), Ea z0/η and Ea^(3/4) z0^(3/2) D^(1/4)/η).

``wave``: the 2D travelling wave on the thesis beam at several resolutions (median wall
time of ``--runs``), error against the Richardson value of the two finest levels; baseline
in the same run: the 2D time run (5 s simulated) at the coarsest level.

``wave-vs-time``: the travelling wave against the centre front of 2D time runs (tight
steps, same cells) as it passes 50 mm, for several widths, with and without gravity.
"""

from __future__ import annotations

import argparse
import platform

import numpy as np

from bondlab.laws import velocity_2d
from bondlab.params import load_scene
from bondlab.sim.run import Resolution, simulate_1d
from bondlab.sim.run2d import simulate_2d
from bondlab.sim.wave import travelling_wave


def _extrapolate(v):
    """Observed order (from the last three levels, halving cells), the order used (2 when
    the observed one is out of 0.5…4) and the Richardson value of the last two."""
    v = np.asarray(v, dtype=float)
    p = float(np.log2((v[-3] - v[-2]) / (v[-2] - v[-1]))) if v.size >= 3 else 2.0
    p_used = p if 0.5 < p < 4 else 2.0
    return p, p_used, v[-1] + (v[-1] - v[-2]) / (2**p_used - 1)


def convergence(levels):
    scene = load_scene("thesis_beam", ["run.t_end=5.0"])
    base = Resolution.for_scene(scene, 3.0)
    rows = []
    for cpz in levels:
        f = 3.0 / cpz
        res = Resolution(base.h_fine * f, base.rtol * f**3)
        r = simulate_2d(scene, res, error_estimate=False)
        one = simulate_1d(scene.with_overrides(["plate.width=inf"]), res, error_estimate=False)
        rows.append((cpz, res, r, one))
        print(f"  cpz {cpz}: v = {r.velocity_m_s * 1e3:.4f} mm/s, wall {r.wall_s:.1f} s",
              flush=True)
    p, p_used, v_ext = _extrapolate([r.velocity_m_s for _, _, r, _ in rows])
    law = float(velocity_2d(0.04, 50e-9, 1.85e-5, scene.plate.D, 0.02))
    print(f"\nobserved order {p:.2f} (used {p_used:.2f}); extrapolated v = {v_ext * 1e3:.4f} "
          f"mm/s; 2D law {law * 1e3:.2f} mm/s ({(v_ext / law - 1) * 100:+.2f} %); "
          f"COMSOL 13.8 mm/s ({(v_ext / 13.8e-3 - 1) * 100:+.2f} %)\n")
    print("| cells in zone | h (µm) | nodes | y nodes | steps | Newton its | v (mm/s) | "
          "v edge (mm/s) | error vs extrapolated | wall (s) | 1D wall (s) | 2D / 1D |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for cpz, res, r, one in rows:
        d = r.diagnostics
        err = abs(r.velocity_m_s - v_ext) / v_ext
        print(f"| {cpz} | {res.h_fine * 1e6:.1f} | {d['nodes']} | {d['ny']} | {d['steps']} | "
              f"{d['newton_iterations']} | {r.velocity_m_s * 1e3:.4f} | "
              f"{r.extra['velocity_edge_m_s'] * 1e3:.4f} | {err * 100:.2f} % | "
              f"{r.wall_s:.1f} | {one.wall_s:.2f} | {r.wall_s / one.wall_s:.0f} |")


def width(widths_mm, cells):
    Ea, z0, eta = 0.04, 50e-9, 1.85e-5
    rows = []
    for w_mm in widths_mm:
        scene = load_scene("thesis_beam", [f"plate.width={w_mm * 1e-3}", "run.t_end=5.0"])
        r = simulate_2d(scene, Resolution.for_scene(scene, cells, rtol=3e-5),
                        error_estimate=False)
        rows.append((w_mm * 1e-3, r.velocity_m_s, r.wall_s, r.status))
        print(f"  w = {w_mm} mm: v = {r.velocity_m_s * 1e3:.4f} mm/s ({r.status}), "
              f"wall {r.wall_s:.1f} s", flush=True)
    D = load_scene("thesis_beam").plate.D
    w = np.array([r[0] for r in rows])
    v = np.array([r[1] for r in rows])
    A = np.column_stack([np.ones_like(w), 1 / w, 1 / w**2])
    c0, c1, c2 = np.linalg.lstsq(A, v, rcond=None)[0]
    k0 = Ea**1.25 * np.sqrt(z0) / (eta * D**0.25)
    k1 = Ea * z0 / eta
    k2 = Ea**0.75 * z0**1.5 * D**0.25 / eta
    print(f"\nfit v = v0 + v1/w + v2/w^2 over w = {widths_mm} mm at {cells} cells per zone:")
    print(f"prefactors {c0 / k0:.4f}, {c1 / k1:.3f}, {c2 / k2:.3f} (IV.6: 0.08, 0.4, 2)\n")
    print("| w (mm) | v 2D (mm/s) | 2D law IV.6 (mm/s) | difference | fit (mm/s) | wall (s) |")
    print("|---|---|---|---|---|---|")
    for (wi, vi, wall, _), fi in zip(rows, A @ [c0, c1, c2], strict=True):
        law = float(velocity_2d(Ea, z0, eta, D, wi))
        print(f"| {wi * 1e3:.0f} | {vi * 1e3:.3f} | {law * 1e3:.3f} | "
              f"{(vi / law - 1) * 100:+.1f} % | {fi * 1e3:.3f} | {wall:.0f} |")


def cavities(cases, cells):
    """Zone 1 of the tournament masks (cavity stripes parallel to the front's path)."""
    from bondlab.masks import cavity_depth, load_mask
    from bondlab.params import Scene

    print("| mask (zone 1) | depth (µm) | y nodes | bonded-strip v (mm/s) | min … max | "
          "× flat | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    flat = None
    for case in cases:
        mask, depth = case.split(":")
        d = load_scene("thesis_beam").to_dict()
        d["run"]["t_end"] = 4.5
        if mask != "flat":
            d["cavity"] = [{"kind": "rect", "x0": a, "x1": b, "y0": c, "y1": e,
                            "depth": float(depth)}
                           for a, b, c, e in load_mask(mask).rects if a == 0.02]
        scene = Scene.from_dict(d, name=case)
        r = simulate_2d(scene, Resolution.for_scene(scene, cells), error_estimate=False)
        ys = np.sort(r.lines["y_m"].unique())
        bonded = cavity_depth(scene, np.array([0.04]), ys)[:, 0] == 0
        v = []
        for y in ys[bonded]:
            sel = r.lines[np.isclose(r.lines["y_m"], y)]
            m = (sel["x_front_m"] > 0.025) & (sel["x_front_m"] < 0.055)
            v.append(np.polyfit(sel["t_s"][m], sel["x_front_m"][m], 1)[0])
        v = np.array(v)
        flat = flat or v.mean()
        print(f"| {mask} | {float(depth) * 1e6:g} | {r.diagnostics['ny']} | "
              f"{v.mean() * 1e3:.2f} | {v.min() * 1e3:.2f} … {v.max() * 1e3:.2f} | "
              f"{v.mean() / flat:.2f} | {r.wall_s:.0f} |", flush=True)


def wave(levels, runs):
    scene = load_scene("thesis_beam")
    base = Resolution.for_scene(scene, 3.0)
    rows = []
    for cpz in levels:
        h = base.h_fine * 3.0 / cpz
        walls, r = [], None
        for _ in range(runs):
            r = travelling_wave(scene, h_fine=h, error_estimate=False)
            walls.append(r.wall_s)
        rows.append((cpz, h, r, float(np.median(walls))))
        print(f"  cpz {cpz}: c = {r.velocity_m_s * 1e3:.4f} mm/s, wall {rows[-1][3]:.1f} s",
              flush=True)
    coarse = Resolution.for_scene(scene, levels[0])
    t_run = simulate_2d(scene, coarse, error_estimate=False)
    p, p_used, v_ext = _extrapolate([r.velocity_m_s for _, _, r, _ in rows])
    print(f"\nobserved order {p:.2f} (used {p_used:.2f}); extrapolated c = "
          f"{v_ext * 1e3:.4f} mm/s; window ahead of the front "
          f"{rows[-1][2].diagnostics['ahead_m'] * 1e3:.1f} mm; baseline: 2D time run at "
          f"{levels[0]} cells, {t_run.wall_s:.1f} s for 5 s simulated\n")
    print("| cells in zone | h (µm) | nodes | pseudo steps | Newton its | c (mm/s) | "
          "error vs extrapolated | wall (s, median) | / 2D time run |")
    print("|---|---|---|---|---|---|---|---|---|")
    for cpz, h, r, wall in rows:
        d = r.diagnostics
        err = abs(r.velocity_m_s - v_ext) / v_ext
        print(f"| {cpz} | {h * 1e6:.1f} | {d['nodes']} | {d['pseudo_steps']} | "
              f"{d['newton_iterations']} | {r.velocity_m_s * 1e3:.4f} | {err * 100:.2f} % | "
              f"{wall:.1f} | {wall / t_run.wall_s:.2f} |")


def wave_vs_time(widths_mm, cells, rtol, at_m=0.05):
    print("| w (mm) | gravity | time run v at 50 mm (mm/s) | wave c (mm/s) | difference | "
          "window ahead (mm) | time run wall (s) | wave wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    cases = [(w, g) for w in widths_mm for g in (9.81,)] + [(20, 0.0)]
    for w_mm, g in cases:
        scene = load_scene("thesis_beam", [f"plate.width={w_mm * 1e-3}", f"gravity.g={g}",
                                           "run.t_end=4.0"])
        res = Resolution.for_scene(scene, cells, rtol=rtol)
        r = simulate_2d(scene, res, error_estimate=False)
        t, x = r.front["t_s"].to_numpy(), r.front["x_front_m"].to_numpy()
        sel = np.abs(x - at_m) < 3e-3
        v_time = float(np.polyfit(t[sel], x[sel], 1)[0])
        wv = travelling_wave(scene, front_m=at_m, h_fine=res.h_fine, error_estimate=False)
        print(f"| {w_mm:g} | {g:g} | {v_time * 1e3:.3f} | {wv.velocity_m_s * 1e3:.3f} | "
              f"{(wv.velocity_m_s / v_time - 1) * 100:+.2f} % | "
              f"{wv.diagnostics['ahead_m'] * 1e3:.0f} | {r.wall_s:.0f} | {wv.wall_s:.1f} |",
              flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("convergence")
    c.add_argument("--levels", type=float, nargs="+", default=[1.5, 3.0, 6.0])
    w = sub.add_parser("width")
    w.add_argument("--widths", type=float, nargs="+", default=[5, 10, 20, 40, 60])
    w.add_argument("--cells", type=float, default=1.5)
    c = sub.add_parser("cavities")
    c.add_argument("--cases", nargs="+", default=["flat:0", "tournament_B1:1e-6",
                                                  "tournament_B1:10e-6", "tournament_B1:40e-6",
                                                  "tournament_B5:10e-6"])
    c.add_argument("--cells", type=float, default=1.5)
    c = sub.add_parser("wave")
    c.add_argument("--levels", type=float, nargs="+", default=[1.5, 3.0, 6.0])
    c.add_argument("--runs", type=int, default=3)
    c = sub.add_parser("wave-vs-time")
    c.add_argument("--widths", type=float, nargs="+", default=[10, 20, 40])
    c.add_argument("--cells", type=float, default=1.5)
    c.add_argument("--rtol", type=float, default=3e-6)
    args = ap.parse_args()
    print(f"# bench/sim2d.py {args.what} — {platform.machine()}, Python "
          f"{platform.python_version()}, one process, one run per level")
    if args.what == "convergence":
        convergence(args.levels)
    elif args.what == "width":
        width(args.widths, args.cells)
    elif args.what == "wave":
        wave(args.levels, args.runs)
    elif args.what == "wave-vs-time":
        wave_vs_time(args.widths, args.cells, args.rtol)
    else:
        cavities(args.cases, args.cells)


if __name__ == "__main__":
    main()
