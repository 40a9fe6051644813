"""The 15 tournament zones the thesis simulated: the 2D law and the stripe wave.

    python bench/patterns.py                 # the law table (closed forms only)
    python bench/patterns.py --waves         # + the wave of every zone, predicted cost
    python bench/patterns.py --compare S...  # one period against the full width
    python bench/patterns.py --edges SCENE   # one period against the cavity-edge spacing
    python bench/patterns.py --convergence S... [--cells 3 6 12]  # full width on ℓ/1.5 ... ℓ/6

One row per bundled scene ``tournament_<sample>_z<zone>`` (docs/physics.md §6): the zone's
layout (model/masks/tournament_B*.toml, stripes at pitch w/n), the thesis's weighting-rule
inputs of the 2D law (docs/physics.md §4: the widest bonded strip wi and Eac = Ea · wc / w,
:func:`bondlab.masks.weighting_rule`) and the 2D law velocity (eq. IV.6) at (Eac, wi),
beside the flat beam's 2D law at (Ea, w) for scale.

``--waves`` adds the travelling wave of each zone (:func:`bondlab.sim.stripes.stripe_wave`,
one period in y, default cells ℓ/3 with the Richardson companion on 2ℓ/3): velocity,
self-estimated error, measured wall time beside the fidelity table's predicted cost
(:func:`bondlab.sim.wave.predicted_wave_cost_s`), and a least-squares fit of
log(wall) on log(nodes) over the runs (the cost model's constants). ``--compare`` solves
the named zones one period and full width at coarse cells (ℓ/1.5, y spacing one x cell).
``--edges`` solves one period of a zone at default cells (ℓ/3, no companion) with
the y spacing at the cavity edges 2, 1, ½, ¼ and ⅛ x cells, the face mobility across an
edge the harmonic mean of its half cells' (the scheme) and their plain mean (before),
then at edges ½ x cell on cells ℓ/0.75, ℓ/1.5, ℓ/3 and ℓ/6. ``--convergence`` solves the
full width of the named zones at the default cells ℓ/3 (companion 2ℓ/3) and at ℓ/6 (or
``--cells``): the order each three cell sizes show and the difference of the default run
to the finest beside its self-estimate from 2ℓ/3 (first order, as ``STRIPE_ORDER``).
Measure on an otherwise idle machine: one process, OMP_NUM_THREADS=1.
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from bondlab.errors import SolverError
from bondlab.laws import velocity_2d
from bondlab.masks import (
    TOURNAMENT_SAMPLES,
    load_mask,
    tournament_scene_name,
    weighting_rule,
    zone_law_velocity,
)
from bondlab.params import load_scene


def rows() -> list[dict]:
    """One dict per tournament run: geometry, weighting-rule inputs, law velocities (SI)."""
    out = []
    for sample, mask_name, depth in TOURNAMENT_SAMPLES:
        mask = load_mask(mask_name)
        for zone in mask.zones:
            name = tournament_scene_name(sample, zone.zone)
            scene = load_scene(name)
            a, p = scene.adhesion, scene.plate
            rule = weighting_rule(zone, a.Ea)
            out.append({
                "scene": name, "sample": sample, "beam": mask_name.split("_")[-1],
                "zone": zone.zone, "depth_m": depth, "count": zone.count,
                "cavity_width_m": zone.cavity_width, "pitch_m": zone.pitch,
                "cavity_ratio": zone.cavity_ratio, "wi_m": rule.wi_m, "wc_m": rule.wc_m,
                "Ea_J_m2": a.Ea, "Eac_J_m2": rule.Eac_J_m2,
                "v_law_m_s": zone_law_velocity(zone, scene),
                "v_flat_m_s": float(velocity_2d(a.Ea, a.z0, scene.fluid.eta, p.D, p.width)),
            })
    return out


#: Flat scenes of the wave model, in the cost fit beside the stripes.
FLAT_WAVES = ("thesis_beam", "thesis_beam_1d")


def wave_rows(names=None, layout: str = "auto") -> list[dict]:
    """The stripe wave of every tournament zone (or of ``names``), timed; ``layout`` as
    :func:`bondlab.sim.stripes.stripe_wave` (flat scenes ignore it)."""
    from bondlab.compare.fidelity import choose_model
    from bondlab.sim.models import predict
    from bondlab.sim.wave import predicted_wave_cost_s, wave_nodes

    out = []
    for name in names or [r["scene"] for r in rows()]:
        scene = load_scene(name)
        predicted = predicted_wave_cost_s(scene, layout)  # the wave rule's cost model
        t0, c0 = time.perf_counter(), time.process_time()
        opts = {"stripes": layout, "progress": False} if scene.cavities else {}
        try:
            res = predict(scene, "wave", **opts).raw
        except SolverError as exc:  # a failed solve is a row of the table, not a crash
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            print(f"  {name}: failed after {cpu:.1f} s CPU: {exc}", flush=True)
            continue
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        used = res.diagnostics.get("stripes", {"layout": "flat"})["layout"]
        out.append({"scene": name, "model": choose_model(scene).model,
                    "velocity_m_s": res.velocity_m_s,
                    "error_estimate_rel": res.error_estimate_rel, "wall_s": wall,
                    "cpu_s": cpu,
                    "predicted_cost_s": predicted,
                    "nodes": wave_nodes(scene, layout=layout), "layout": used})
        print(f"  {name}: {res.velocity_m_s * 1e3:.3f} mm/s, ± "
              f"{res.error_estimate_rel * 100:.2f} %, {wall:.1f} s wall, {cpu:.1f} s CPU",
              flush=True)
    return out


def cost_fit(runs: list[dict]) -> tuple[float, float]:
    """(WAVE_COST_S, WAVE_COST_EXPONENT): least squares of log CPU time on log(nodes / 1e4).

    The process's CPU time is its wall time on an idle machine (one process, one thread);
    on a shared machine the wall time also counts the other processes' turns.
    """
    n = np.log([r["nodes"] / 1e4 for r in runs])
    w = np.log([r["cpu_s"] for r in runs])
    b, a = np.polyfit(n, w, 1)
    return float(math.exp(a)), float(b)


def compare(names) -> None:
    """One period against the full width, coarse cells (ℓ/1.5, y spacing one x cell)."""
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.stripes import stripe_wave

    print("| scene | one period (mm/s) | wall (s) | full width (mm/s) | wall (s) | "
          "period − full |")
    print("|---|---|---|---|---|---|")
    for name in names:
        scene = load_scene(name)
        p, a = scene.plate, scene.adhesion
        h = adhesive_zone_length(p.D, a.beta, a.Ea) / 1.5
        v, t = {}, {}
        for layout in ("period", "full"):
            t0 = time.perf_counter()
            v[layout] = stripe_wave(scene, layout, h_fine=h, y_edge_cells=1.0,
                                    error_estimate=False).velocity_m_s
            t[layout] = time.perf_counter() - t0
        print(f"| {name} | {v['period'] * 1e3:.3f} | {t['period']:.1f} | "
              f"{v['full'] * 1e3:.3f} | {t['full']:.1f} | "
              f"{(v['period'] / v['full'] - 1) * 100:+.2f} % |", flush=True)


def edges(name: str) -> None:
    """One period against the edge spacing and the cells (:data:`STRIPE_EDGE_CELLS`)."""
    import bondlab.sim.problem2d as problem2d
    import bondlab.sim.wave2d as wave2d
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.stripes import stripe_wave

    scene = load_scene(name)
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    saved = problem2d.HARMONIC_EDGES, wave2d.STRIPE_EDGE_CELLS

    def one(harmonic, edge, cells):
        problem2d.HARMONIC_EDGES, wave2d.STRIPE_EDGE_CELLS = harmonic, edge
        c0 = time.process_time()
        r = stripe_wave(scene, "period", h_fine=ell / cells, error_estimate=False,
                        progress=False)
        return r.velocity_m_s, r.diagnostics["nodes"], time.process_time() - c0

    try:
        print("| face mobility at an edge | cells per ℓ | edge spacing (x cells) | nodes | "
              "one period (mm/s) | CPU (s) |")
        print("|---|---|---|---|---|---|")
        runs = [(h, e, 3.0) for h in (True, False) for e in (2.0, 1.0, 0.5, 0.25, 0.125)]
        runs += [(True, 0.5, c) for c in (0.75, 1.5, 6.0)]
        for harmonic, edge, cells in runs:
            v, n, cpu = one(harmonic, edge, cells)
            print(f"| {'harmonic' if harmonic else 'mean'} | {cells:g} | {edge:g} | {n} | "
                  f"{v * 1e3:.3f} | {cpu:.1f} |", flush=True)
    finally:
        problem2d.HARMONIC_EDGES, wave2d.STRIPE_EDGE_CELLS = saved


def convergence(names, cells=(3.0, 6.0)) -> None:
    """The full width on ℓ/k for each k of ``cells`` (each with its companion on 2ℓ/k):
    the velocities, the order each three consecutive cell sizes show, the estimate of the
    coarsest from its companion at first order (``STRIPE_ORDER``) and the one it reports
    (with a third resolution above ``THIRD_LEVEL_ABOVE_REL``), its difference to the
    finest."""
    from bondlab.sim.grid import adhesive_zone_length
    from bondlab.sim.models import predict
    from bondlab.sim.richardson import observed_order, richardson

    ks = sorted(cells)
    heads = [f"ℓ/{ks[0] / 2:g}", *(f"ℓ/{k:g}" for k in ks)]
    print(f"| scene | {' | '.join(f'v {h} (mm/s)' for h in heads)} | observed order | "
          f"first-order est. of ℓ/{ks[0]:g} from ℓ/{ks[0] / 2:g} | its estimate (bondlab) | "
          f"ℓ/{ks[0]:g} against ℓ/{ks[-1]:g} | CPU (s) |")
    print("|---|" + "---|" * (len(heads) + 5))
    for name in names:
        scene = load_scene(name)
        a, p = scene.adhesion, scene.plate
        ell = adhesive_zone_length(p.D, a.beta, a.Ea)
        v, cpu, est = [], [], None
        for k in ks:
            c0 = time.process_time()
            r = predict(scene, "wave", stripes="full", progress=False,
                        h_fine=ell / k).raw
            cpu.append(time.process_time() - c0)
            if est is None:  # the coarsest: its companion and own estimate
                v.append(r.diagnostics["companion"]["velocity_m_s"])
                est = r.error_estimate_rel
            v.append(r.velocity_m_s)
        h = [2.0 / ks[0], *(1.0 / k for k in ks)]  # cells, in ℓ
        orders = []
        for i in range(len(v) - 2):  # coarse, mid, fine = v[i], v[i + 1], v[i + 2]
            q = observed_order(v[i + 2], v[i + 1], v[i], h[i + 1] / h[i + 2],
                               h[i] / h[i + 2])
            orders.append("not monotone" if q is None else f"{q:.2f}")
        first = richardson(v[1], v[0], order=1.0).error_rel
        print(f"| {name} | {' | '.join(f'{x * 1e3:.3f}' for x in v)} | "
              f"{', '.join(orders)} | {first * 100:.2f} % | {est * 100:.2f} % | "
              f"{abs(v[1] / v[-1] - 1) * 100:.2f} % | "
              f"{', '.join(f'{t:.1f}' for t in cpu)} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--waves", action="store_true", help="run the wave of every zone")
    ap.add_argument("--layout", default="auto", choices=("auto", "period", "full"),
                    help="stripe layout of --waves (default: what auto solves)")
    ap.add_argument("--scenes", nargs="+", metavar="SCENE", help="--waves on these only")
    ap.add_argument("--compare", nargs="+", metavar="SCENE",
                    help="one period against the full width on these zones")
    ap.add_argument("--edges", metavar="SCENE",
                    help="one period against the cavity-edge spacing and the cells")
    ap.add_argument("--convergence", nargs="+", metavar="SCENE",
                    help="full width on ℓ/3 and ℓ/6 on these zones: observed order")
    ap.add_argument("--no-third-level", action="store_true",
                    help="--waves: stripes estimated from cells x 2 alone (the baseline of "
                    "THIRD_LEVEL_ABOVE_REL)")
    ap.add_argument("--cells", nargs="+", type=float, default=[3.0, 6.0],
                    help="--convergence: cells per adhesive zone (default 3 6)")
    args = ap.parse_args()
    if args.no_third_level:
        import bondlab.sim.wave

        bondlab.sim.wave.THIRD_LEVEL_ABOVE_REL = math.inf
    if args.convergence:
        convergence(args.convergence, args.cells)
        return
    if args.edges:
        edges(args.edges)
        return
    if args.compare:
        compare(args.compare)
        return
    print(f"# bench/patterns.py — {platform.machine()}, Python {platform.python_version()}, "
          "closed forms only")
    print("| scene | depth (µm) | cavities | pitch (mm) | ratio | wi (mm) | wc (mm) | "
          "Eac (mJ/m²) | 2D law at (Eac, wi) (mm/s) | flat beam (Ea, w) (mm/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows():
        print(f"| {r['scene']} | {r['depth_m'] * 1e6:g} | {r['count']:g} × "
              f"{r['cavity_width_m'] * 1e3:g} mm | {r['pitch_m'] * 1e3:.4g} | "
              f"{r['cavity_ratio'] * 100:.0f} % | {r['wi_m'] * 1e3:.4g} | "
              f"{r['wc_m'] * 1e3:.4g} | {r['Eac_J_m2'] * 1e3:.2f} | "
              f"{r['v_law_m_s'] * 1e3:.2f} | {r['v_flat_m_s'] * 1e3:.2f} |")
    if not args.waves:
        return
    law = {r["scene"]: r["v_law_m_s"] for r in rows()}
    runs = wave_rows(args.scenes or [*law, *FLAT_WAVES], args.layout)
    print("\n| scene | model | layout | nodes | wave (mm/s) | error est. | 2D law (mm/s) | "
          "wall (s) | CPU (s) | predicted (s) | CPU / predicted |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        print(f"| {r['scene']} | {r['model']} | {r['layout']} | {r['nodes']} | "
              f"{r['velocity_m_s'] * 1e3:.3f} | {r['error_estimate_rel'] * 100:.2f} % | "
              f"{law.get(r['scene'], math.nan) * 1e3:.2f} | {r['wall_s']:.1f} | "
              f"{r['cpu_s']:.1f} | {r['predicted_cost_s']:.1f} | "
              f"{r['cpu_s'] / r['predicted_cost_s']:.2f} |")
    a, b = cost_fit(runs)
    print(f"\ncost fit over these runs: CPU = {a:.3g} s · (nodes / 1e4)^{b:.3f}")


if __name__ == "__main__":
    main()
