"""Predicted against measured cost of every bundled scene (issue 12, "an honest cost").

    python bench/cost.py                      # every scene of model/scenes, auto model
    python bench/cost.py --only triangle_S13B6 trench_S17B1_4cm
    python bench/cost.py --cpu-limit 300      # CPU seconds allowed to one scene
    python bench/cost.py --fit                # the calibration runs of the time-run model

For every scene the fidelity table's choice (``--model auto``) gives the predicted cost
(:func:`bondlab.compare.fidelity.choose_model`: the time-run model of
:mod:`bondlab.sim.cost` for 1D and 2D time stepping, :func:`bondlab.sim.wave.
predicted_wave_cost_s` for the travelling wave, the rule's figure for the closed forms),
and the scene is then run as ``bondlab simulate`` runs it
(:func:`bondlab.compare.fidelity.predict_scene`, default resolution, error estimate on)
in a child process, one at a time, whose CPU time (``time.process_time``) is the
measured cost (a closed form: the mean of 200 calls after the first); a scene that
passes ``--cpu-limit`` is stopped and its row says so (the ratio is then a lower bound).
A fallback (the chosen model failed, the next one answered) is marked.

``--fit`` runs the calibration set of the time-run cost model (short runs of the flat
beam in 1D and 2D at several cells, a patterned 2D run), prints the CPU per step against
the predicted nodes, the measured against the predicted steps, and the least-squares
constants (a, b, α) of ``CPU/step = a + b (nodes/10⁴)^α``. The calibration runs are not
scenes of the table.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def child(name: str) -> None:
    """Run one scene (auto) and print a JSON line: model, status, CPU and wall time."""
    from bondlab.compare.fidelity import choose_model, predict_scene
    from bondlab.params import load_scene

    scene = load_scene(name)
    choice = choose_model(scene)
    c0, t0 = time.process_time(), time.perf_counter()
    used, pred = predict_scene(scene)
    cpu, wall, reps = time.process_time() - c0, time.perf_counter() - t0, 1
    if wall < 0.1:  # a closed form: after the first call (imports), the mean of many
        reps = 200
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(reps):
            predict_scene(scene)
        cpu, wall = (time.process_time() - c0) / reps, (time.perf_counter() - t0) / reps
    out = {"scene": name, "model": choice.model, "predicted_s": choice.predicted_cost_s,
           "used": used.model, "fallback": used.fallback, "status": pred.status,
           "cpu_s": cpu, "wall_s": wall, "repeats": reps}
    print("RESULT " + json.dumps(out), flush=True)


def _limit(seconds: float):
    def apply():
        resource.setrlimit(resource.RLIMIT_CPU, (int(seconds), int(seconds) + 5))
    return apply


def table(names: list[str], cpu_limit: float) -> None:
    from bondlab.compare.fidelity import choose_model
    from bondlab.params import load_scene

    print("| scene | model (auto) | predicted (s) | measured CPU (s) | wall (s) | "
          "measured / predicted | within 3× |")
    print("|---|---|---|---|---|---|---|")
    for name in names:
        choice = choose_model(load_scene(name))
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, __file__, "--child", name],
                              capture_output=True, text=True, preexec_fn=_limit(cpu_limit),
                              cwd=ROOT)
        wall = time.perf_counter() - t0
        lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
        pred = choice.predicted_cost_s
        if lines:
            r = json.loads(lines[-1][7:])
            model = r["model"] + (f" → {r['used']} (fallback)" if r["fallback"] else "")
            ratio = r["cpu_s"] / pred
            ok = "yes" if 1 / 3 <= ratio <= 3 else "**no**"
            print(f"| {name} | {model} | {pred:.3g} | {r['cpu_s']:.3g} | {r['wall_s']:.3g} | "
                  f"{ratio:.2f} | {ok} |", flush=True)
        else:
            why = "CPU limit" if proc.returncode in (-24, -9, 152, 137) else \
                (proc.stderr.strip().splitlines() or ["?"])[-1][:60]
            print(f"| {name} | {choice.model} | {pred:.3g} | > {cpu_limit:.0f} ({why}) | "
                  f"{wall:.0f} | > {cpu_limit / pred:.2f} | **no** |", flush=True)


def _calibration():
    """(label, scene, model, resolution) of the calibration runs."""
    from bondlab.params import Scene, load_scene
    from bondlab.sim.driver import Resolution

    b1 = load_scene("thesis_beam_1d")
    b2 = load_scene("thesis_beam", ["run.t_end=1.5"])
    d = load_scene("thesis_beam", ["plate.width=0.008", "plate.length=0.08",
                                   "adhesion.Ea=0.059", "run.t_end=0.6"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.015, "x1": 0.08, "y0": y0, "y1": y0 + 1e-3,
                    "depth": 5e-6} for y0 in (1.5e-3, 5.5e-3)]
    seq = Scene.from_dict(d, name="zone_sequence")
    tri = load_scene("triangle_S13B6", ["run.t_end=1.5"])
    runs = [(f"1d flat, {c} cells", b1, "1d", Resolution.for_scene(b1, c)) for c in (1.5, 3, 6)]
    runs += [(f"2d flat, {c} cells", b2, "2d", Resolution.for_scene(b2, c)) for c in (1.5, 3)]
    runs += [("2d zone sequence, 3 cells", seq, "2d", Resolution.for_scene(seq, 3)),
             ("2d triangle 1.5 s, 1.5 cells", tri, "2d", Resolution.for_scene(tri, 1.5))]
    return runs


def fit() -> None:
    from bondlab.sim.cost import STEPS_START, time_run_cost
    from bondlab.sim.run import simulate_1d
    from bondlab.sim.run2d import simulate_2d

    print("| run | nodes (pred.) | steps | steps (pred.) | CPU (s) | CPU/step (ms) |")
    print("|---|---|---|---|---|---|")
    rows = {"1d": [], "2d": []}
    for label, scene, model, res in _calibration():
        fn = simulate_1d if model == "1d" else simulate_2d
        c0 = time.process_time()
        r = fn(scene, res, error_estimate=False)
        cpu = time.process_time() - c0
        pc = time_run_cost(scene, model, res)
        steps = r.diagnostics["steps"]
        rows[model].append((pc.nodes, cpu / steps))
        print(f"| {label} | {pc.nodes:.0f} | {steps} | {pc.steps:.0f} | {cpu:.2f} | "
              f"{cpu / steps * 1e3:.2f} |", flush=True)
    print(f"\nSTEPS_START = {STEPS_START}")
    for model, pts in rows.items():
        n, c = map(np.asarray, zip(*pts, strict=True))
        best = None
        for alpha in np.arange(0.8, 1.61, 0.05):
            A = np.column_stack([np.ones_like(n), (n / 1e4) ** alpha])
            coef, *_ = np.linalg.lstsq(A / c[:, None], np.ones_like(c), rcond=None)
            err = np.sum((A @ coef / c - 1) ** 2)
            if coef.min() > 0 and (best is None or err < best[0]):
                best = (err, coef, alpha)
        if best is None:
            print(f"{model}: no positive fit")
            continue
        _, (a, b), alpha = best
        print(f"{model}: a = {a:.3g} s/step, b = {b:.3g} s/step, alpha = {alpha:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="scene names (default: every bundled scene)")
    ap.add_argument("--cpu-limit", type=float, default=900.0)
    ap.add_argument("--fit", action="store_true")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.child)
        return
    print(f"<!-- {platform.platform()}, {platform.python_version()} -->")
    if args.fit:
        fit()
        return
    names = args.only or sorted(p.stem for p in (ROOT / "model" / "scenes").glob("*.toml"))
    table(names, args.cpu_limit)


if __name__ == "__main__":
    main()
