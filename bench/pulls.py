"""Pull benchmark: are the tracker's velocity (and the blade's L) uncertainties calibrated?

For every rendered recording (:mod:`bondlab.synth`, in memory) the front is tracked and
the pull ``(v − v_true) / u`` is formed with the quoted standard uncertainty ``u``
(k = 1). Calibrated uncertainties give pulls of mean ≈ 0, standard deviation ≈ 1 and
≈ 4.6 % beyond |2| in every condition. ``v_true`` is the true front's least-squares speed over
the frames the tracker fitted: the rendered velocity for a steady front; for a front still
relaxing from its initiation transient (``relax_rel``) the window's mean speed, which the
tracker must then flag as ``drifting`` (the table also gives the mean pull against the
steady speed the front tends to).

``--unbonded`` adds the same test for L (and Lc) measured by
:func:`bondlab.vision.measure_unbonded` on rendered stopped fronts
(:func:`bondlab.synth.blade.render_stopped_front`): pull ``(L − L_true) / L_u`` and the
DCB energy's ``(E − E_true) / E_u`` through :func:`bondlab.energy.energy_budget` (only L
uncertain, eq. I.3).

``--demo`` renders the demo campaign (:func:`bondlab.synth.campaign.render_campaign`,
seed 2014, as ``bondlab demo``) into a temporary folder, runs
:func:`bondlab.batch.run_batch` on it (one process) and prints the z-score of every
experiment against its truth: ``(v − v_true)/u`` of the wave experiments (their scale from
the campaign's calibration disk), ``(L − L_true)/u_L`` and ``(E − E_true)/u_E`` of the blade
ones, and the disk calibration's own error against its ``u``.

Everything is seeded: the same command prints the same table.

Run (one core)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/pulls.py \\
        [--quick] [--seeds 40] [--unbonded] [--demo] [--json bench/pulls.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from bondlab.synth import WaveSpec, front_positions_m, render_frames  # noqa: E402
from bondlab.vision import front_velocity, track_fronts  # noqa: E402

#: Every recording: 96 × 320 px at 10 px/mm (a 32 mm field), 2 s at 12 fps unless the
#: condition says otherwise; velocity and start drawn per seed.
BASE = {"shape": (96, 320), "n_frames": 24, "fps": 12.0, "px_per_mm_x": 10.0,
        "supersample": 2, "noise_rel": 0.01, "bit_depth": 16}

#: The conditions the tracker claims (README, docs/design.md "Tracking").
CONDITIONS = {
    "12 fps, noise 1 %, 16-bit": {},
    "5 fps (10 frames)": {"fps": 5.0, "n_frames": 10},
    "30 fps (60 frames)": {"fps": 30.0, "n_frames": 60},
    "noise 4 %, 16-bit": {"noise_rel": 0.04},
    "noise 4 %, 8-bit": {"noise_rel": 0.04, "bit_depth": 8},
    "8-bit, noise 1 %": {"bit_depth": 8},
    "15 % dropped frames": {"drop_fraction": 0.15},
    "timestamp jitter 3 ms": {"jitter_s": 3e-3},
    "strong fringes": {"ramp_m": 30e-3, "blur_px": 0.5, "coherence_gap_m": 60e-6},
    "weak fringes, noise 2 %": {"coherence_gap_m": 5e-6, "blur_px": 1.5, "noise_rel": 0.02},
    "12 particle bubbles": {"n_particles": 12},
    "tilt 3°, bow 0.5 mm": {"tilt_rad": math.radians(3.0), "bow_m": 0.5e-3},
    "3 cavity stripes (4 strips)": {
        "shape": (140, 320), "noise_rel": 0.02,
        "cavities": ((3.5e-3, 4.5e-3, 10e-6), (6.5e-3, 7.5e-3, 10e-6),
                     (9.5e-3, 10.5e-3, 10e-6))},
    "relaxing at the end (τ 1.5 s)": {"relax_rel": 0.06, "relax_tau_s": 1.5},
    "relaxing, leaves field early": {"relax_rel": 0.08, "relax_tau_s": 0.6,
                                     "velocity_range": (0.018, 0.026)},
}


ONLY: list[str] = []


def draw_spec(name: str, seed: int) -> WaveSpec:
    """The recording of one condition and seed (velocity 6–14 mm/s, start 2–5 mm)."""
    over = dict(CONDITIONS[name])
    lo, hi = over.pop("velocity_range", (0.006, 0.014))
    rng = np.random.default_rng([seed, sum(map(ord, name))])
    v = float(rng.uniform(lo, hi))
    x0 = float(rng.uniform(2e-3, 5e-3))
    return WaveSpec(**{**BASE, **over, "velocity_m_s": v, "x0_m": x0,
                       "seed": int(rng.integers(1 << 31))})


def window_truth(spec: WaveSpec, line) -> float:
    """The true front's least-squares speed over the frames a line fitted (true times)."""
    t = np.array([(f - 1) / spec.fps for f in line.frames_fitted])
    row = line.y_m * spec.px_per_m_y
    x = np.array([front_positions_m(spec, tt, [row])[0] for tt in t])
    return float(np.polyfit(t, x, 1)[0])


def velocity_pull(spec: WaveSpec) -> dict:
    """Track one rendered recording; its pulls overall and per line.

    ``pull``: against the true speed over the frames fitted (the steady velocity for a
    steady front; the window's mean speed for one still relaxing); ``pull_steady``:
    against the steady velocity the front tends to.
    """
    seq, _truth = render_frames(spec)
    res = front_velocity(track_fronts(seq))
    v_steady = spec.velocity_m_s
    out = {"status": res.status, "v_true_m_s": v_steady, "v_m_s": res.velocity_m_s,
           "u_m_s": res.velocity_u_m_s, "pull": None, "pull_steady": None,
           "line_pulls": []}
    fitted = [ln for ln in res.lines if ln.velocity_m_s is not None and ln.velocity_u_m_s]
    for ln in fitted:
        out["line_pulls"].append((ln.velocity_m_s - window_truth(spec, ln))
                                 / ln.velocity_u_m_s)
    if res.velocity_m_s is not None and res.velocity_u_m_s:
        v_window = float(np.mean([window_truth(spec, ln) for ln in fitted]))
        out["v_window_true_m_s"] = v_window
        out["pull"] = (res.velocity_m_s - v_window) / res.velocity_u_m_s
        out["pull_steady"] = (res.velocity_m_s - v_steady) / res.velocity_u_m_s
    return out


def summarise(pulls, statuses) -> dict:
    """n, mean, std, fraction beyond |2| of the pulls; status counts."""
    p = np.array([x for x in pulls if x is not None], dtype=float)
    counts: dict = {}
    for s in statuses:
        counts[s] = counts.get(s, 0) + 1
    if p.size == 0:
        return {"n": 0, "mean": None, "std": None, "beyond_2": None, "statuses": counts}
    return {"n": int(p.size), "mean": float(p.mean()),
            "std": float(p.std(ddof=1)) if p.size > 1 else 0.0,
            "beyond_2": float(np.mean(np.abs(p) > 2.0)), "max_abs": float(np.abs(p).max()),
            "statuses": counts}


def _row(name, s) -> str:
    status = ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items()))
    if s["n"] == 0:
        return f"| {name} | 0 | – | – | – | – | {status} |"
    return (f"| {name} | {s['n']} | {s['mean']:+.2f} | {s['std']:.2f} | "
            f"{100 * s['beyond_2']:.1f} % | {s['max_abs']:.1f} | {status} |")


_HEADER = ["| condition | n | mean | std | beyond 2 | max |pull| | statuses |",
           "|---|---:|---:|---:|---:|---:|---|"]


def velocity_benchmark(seeds: int) -> tuple[list[str], dict]:
    """Pull table of the front velocity, per condition; and the raw records."""
    lines = ["## Front velocity: pull (v − v_true)/u per condition", "",
             "v_true: the true front's speed over the frames fitted (the steady velocity "
             "for steady fronts). Last column: mean pull against the steady velocity the "
             "front tends to (differs only for fronts still relaxing).", "",
             _HEADER[0] + " mean pull vs steady v |", _HEADER[1] + "---:|"]
    line_rows = ["", "### Per measuring line", "", *_HEADER]
    records = {}
    all_pulls, all_line, all_status = [], [], []
    for name in CONDITIONS:
        if ONLY and not any(o in name for o in ONLY):
            continue
        recs = [velocity_pull(draw_spec(name, seed)) for seed in range(seeds)]
        records[name] = recs
        st = [r["status"] for r in recs]
        s = summarise([r["pull"] for r in recs], st)
        ss = summarise([r["pull_steady"] for r in recs], st)
        lp = [p for r in recs for p in r["line_pulls"]]
        lines.append(_row(name, s) + (f" {ss['mean']:+.2f} |" if ss["n"] else " – |"))
        line_rows.append(_row(name, summarise(lp, st)))
        all_pulls += [r["pull"] for r in recs]
        all_line += lp
        all_status += st
        print(lines[-1], flush=True)
    lines.append(_row("**all**", summarise(all_pulls, all_status)) + " |")
    line_rows.append(_row("**all**", summarise(all_line, all_status)))
    return lines + line_rows, records


#: Stopped-front conditions: (noise_rel, coherence_gap_m, px_mm).
UNBONDED = {
    "noise 1 %, 0.05 mm px": {},
    "noise 4 %, 0.05 mm px": {"noise_rel": 0.04},
    "noise 8 %, 0.05 mm px": {"noise_rel": 0.08},
    "low fringe contrast (g_c 8 µm)": {"coherence_gap_m": 8e-6, "noise_rel": 0.02},
    "high fringe contrast (g_c 60 µm)": {"coherence_gap_m": 60e-6},
    "coarse px 0.1 mm": {"px_mm": 0.1},
    "fine px 0.025 mm": {"px_mm": 0.025},
    "bowed front (sag 0.3 mm)": {"front_sag_m": 0.3e-3},
    "8-bit, noise 2 %": {"bit_depth": 8, "noise_rel": 0.02},
}


def band_truth(per_row: np.ndarray, rows: int, lines: int = 3) -> float:
    """Truth for what measure_unbonded measures: the mean over its bands of rows.

    Each of its ``lines`` lines reads the profile averaged over the rows
    ``yc − h … yc + h`` (``h = rows // (4 lines)``, its default ``band_px``); on a bowed
    front those rows differ, so the truth is their mean, not the centre row's value.
    """
    half = max(1, rows // (4 * lines))
    bands = []
    for i in range(lines):
        yc = round((i + 1) * rows / (lines + 1))
        bands.append(float(np.mean(per_row[max(0, yc - half):min(rows, yc + half + 1)])))
    return float(np.mean(bands))


def unbonded_pull(name: str, seed: int) -> dict:
    """Measure L on one rendered stopped front; pulls of L, Lc and the DCB energy."""
    from bondlab.energy import adhesion_energy, energy_budget
    from bondlab.errors import InputError
    from bondlab.synth.blade import render_stopped_front
    from bondlab.vision import measure_unbonded

    rng = np.random.default_rng([seed, sum(map(ord, name)), 7])
    over = dict(UNBONDED[name])
    px_mm = over.pop("px_mm", 0.05)
    L = float(rng.uniform(0.02, 0.05))
    tb, b, tw = 310e-6, 1e-3, 725e-6
    sf = render_stopped_front(L, tb_m=tb, b_m=b, mm_per_px=px_mm, rows=60, supersample=2,
                              rng=int(rng.integers(1 << 31)), **over)
    rows = sf.image.shape[0]
    c = rows // 2
    try:
        res = measure_unbonded(sf.image, mm_per_px=px_mm, tb=tb, b=b, b_u=0.0)
    except InputError as exc:  # refused (e.g. fringes not resolved): no pull, counted
        return {"status": "refused", "reason": str(exc), "L_true_m": float(sf.L_m[c]),
                "pull_L": None, "pull_Lc": None, "pull_E": None}
    L_true, Lc_true = band_truth(sf.L_m, rows), band_truth(sf.Lc_m, rows)
    out = {"status": "ok", "L_true_m": L_true, "L_m": res.L, "L_u_m": res.L_u,
           "pull_L": (res.L - L_true) / res.L_u if res.L_u > 0 else None,
           "pull_Lc": (res.Lc - Lc_true) / res.Lc_u if res.Lc_u > 0 else None,
           "centre_L_m": float(sf.L_m[c]), "Lc_true_m": Lc_true, "Lc_m": res.Lc,
           "Lc_u_m": res.Lc_u}
    # the energy's budget with only the measured length uncertain (eq. I.3)
    e = energy_budget("rss", L=res.L, L_u=res.L_u, tb=tb, tb_u=0.0, tw=tw, tw_u=0.0,
                      Ee_u_rel=0.0)
    e_true = adhesion_energy(L_true, tb, tw)
    out["pull_E"] = (e.energy - e_true) / e.u if e.u > 0 else None
    return out


def unbonded_benchmark(seeds: int) -> tuple[list[str], dict]:
    """Pull tables of L, Lc and E on rendered stopped fronts."""
    head = ["| condition | n | L: mean | std | beyond 2 | Lc: mean | std | beyond 2 | "
            "E: std | refused |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    lines = ["", "## Stopped fronts: pulls of L, Lc (and E = E(L)) per condition", "", *head]
    records = {}
    for name in UNBONDED:
        if ONLY and not any(o in name for o in ONLY):
            continue
        recs = [unbonded_pull(name, seed) for seed in range(seeds)]
        records[name] = recs
        sl = summarise([r["pull_L"] for r in recs], [r["status"] for r in recs])
        sc = summarise([r["pull_Lc"] for r in recs], [])
        se = summarise([r["pull_E"] for r in recs], [])
        lines.append(f"| {name} | {sl['n']} | {sl['mean']:+.2f} | {sl['std']:.2f} | "
                     f"{100 * sl['beyond_2']:.1f} % | {sc['mean']:+.2f} | {sc['std']:.2f} | "
                     f"{100 * sc['beyond_2']:.1f} % | {se['std']:.2f} | "
                     f"{sl['statuses'].get('refused', 0)} |")
        print(lines[-1], flush=True)
    return lines, records


def demo_benchmark(seed: int = 2014) -> tuple[list[str], dict]:
    """z-scores of the demo campaign's experiments against their truth."""
    import tempfile
    from pathlib import Path

    from bondlab.batch import run_batch
    from bondlab.io import calibrate_disk_file
    from bondlab.synth.campaign import render_campaign

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "campaign"
        truth = render_campaign(root, corrupted=True, seed=seed)
        cal = calibrate_disk_file(root / "calibration" / "disk.tif",
                                  truth["disk_diameter_mm"])
        res = run_batch(root, Path(tmp) / "out", workers=1, progress=False)
    exp = res.results.drop_duplicates("experiment").set_index("experiment")
    px = truth["px_per_mm"]
    lines = ["", f"## Demo campaign (seed {seed}): z-scores against the truth", "",
             f"Disk calibration: px_mm {cal.px_per_mm_x:.4f} (true {px}), error "
             f"{100 * (cal.px_per_mm_x / px - 1):+.3f} %, "
             f"u {100 * cal.u_x / cal.px_per_mm_x:.3f} %,"
             f" z {(cal.px_per_mm_x - px) / cal.u_x:+.2f}", "",
             "| experiment | quantity | measured | true | u | z | status |",
             "|---|---|---:|---:|---:|---:|---|"]
    zs = {"velocity": [], "L": [], "E": []}
    for name, t in truth["experiments"].items():
        if t.get("corrupted") or name not in exp.index:
            continue
        row = exp.loc[name]
        if t["kind"] == "wave":
            items = [("velocity", row["exp_velocity_m_s"], t["velocity_m_s"],
                      row["exp_velocity_u_m_s"], 1e3, "mm/s")]
        else:
            items = [("L", row["L_m"], t["L_m"], row["L_u_m"], 1e3, "mm"),
                     ("E", row["energy_J_m2"], t["energy_J_m2"], row["energy_u_J_m2"], 1e3,
                      "mJ/m²")]
        for q, m, tv, u, k, unit in items:
            z = (m - tv) / u
            zs[q].append(z)
            lines.append(f"| {name} | {q} ({unit}) | {k * m:.4f} | {k * tv:.4f} | "
                         f"{k * u:.4f} | {z:+.2f} | {row.get('exp_status', '')} |")
    lines.append("")
    for q, z in zs.items():
        if z:
            z = np.array(z)
            lines.append(f"{q}: n {z.size}, mean z {z.mean():+.2f}, std "
                         f"{z.std(ddof=1) if z.size > 1 else 0.0:.2f}, max |z| "
                         f"{np.abs(z).max():.2f}")
    print("\n".join(lines), flush=True)
    return lines, {"disk_px_mm": cal.px_per_mm_x, "disk_u": cal.u_x,
                   "z": {q: [float(v) for v in z] for q, z in zs.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=40, help="recordings per condition")
    parser.add_argument("--quick", action="store_true", help="4 recordings per condition")
    parser.add_argument("--unbonded", action="store_true", help="also the stopped fronts")
    parser.add_argument("--no-velocity", action="store_true", help="skip the velocity part")
    parser.add_argument("--demo", action="store_true",
                        help="also the demo campaign's z-scores (render_campaign + run_batch)")
    parser.add_argument("--json", help="write the raw records here")
    parser.add_argument("--only", action="append", default=[],
                        help="run only the conditions whose name contains this (repeatable)")
    args = parser.parse_args()
    ONLY.extend(args.only)
    seeds = 4 if args.quick else args.seeds
    t0 = time.perf_counter()
    out, records = [], {}
    if not args.no_velocity:
        table, records["velocity"] = velocity_benchmark(seeds)
        out += table
    if args.unbonded:
        table, records["unbonded"] = unbonded_benchmark(seeds)
        out += table
    if args.demo:
        table, records["demo"] = demo_benchmark()
        out += table
    wall = time.perf_counter() - t0
    out += ["", f"{seeds} recordings per condition, wall time {wall:.0f} s (one process)."]
    print("\n".join(out))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"seeds": seeds, "wall_s": wall, "records": records}, fh, indent=1,
                      allow_nan=False)


if __name__ == "__main__":
    main()
