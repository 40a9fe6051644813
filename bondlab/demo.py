"""The ``bondlab demo`` pipeline: a synthetic campaign → batch → compare → HTML report.

:func:`run_demo` renders a campaign with known truth (:func:`bondlab.synth.campaign.
render_campaign`: five samples over widths and Ea, three cycles each, stopped fronts on a
blade at three times, a calibration disk and one deliberately corrupted experiment), runs
the batch on it, fits the Ea offset against the 2D law, runs the models over the widths
(the law, and the 1D simulator at w = ∞) and writes ``report.html``. A second run in the
same folder reuses the campaign and the batch results (resumable).

Layout of OUT::

    campaign/           the rendered experiments (+ truth.json)
    batch/              results, samples, budgets (CSV + Parquet), batch.json, experiments/
    EXPERIMENTS.toml    the comparison spec (results = batch/samples.csv, free Ea offset)
    comparison.json     the comparison and the fit
    sweep.csv           the models over the widths
    velocity_vs_width.png
    report.html         the self-contained report
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import pandas as pd

from bondlab._files import atomic_write, ensure_out_dir, json_text
from bondlab.batch import run_batch
from bondlab.compare.comparison import compare, load_comparison
from bondlab.compare.sweep import sweep
from bondlab.params import load_scene
from bondlab.report.figures import save_figure
from bondlab.report.html import build_report
from bondlab.report.plots import plot_velocity_vs_width
from bondlab.synth.campaign import render_campaign

__all__ = ["DEMO_EXPERIMENTS_TOML", "run_demo"]

#: The comparison spec the demo writes next to its batch.
DEMO_EXPERIMENTS_TOML = """\
# Comparison of the demo campaign with the models (bondlab compare EXPERIMENTS.toml).
scene = "thesis_beam"
model = "auto"
results = "batch/samples.csv"

[[free]]
key = "adhesion.Ea"
kind = "offset"
initial = 0.0
"""


def _write_text(path: Path, text: str) -> Path:
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))


def _finite_or_none(value):
    value = float(value)
    return value if math.isfinite(value) else None


def run_demo(out: str | Path = "bondlab-demo", *, workers: int | None = 1,
             progress: bool | None = False, seed: int = 2014) -> dict:
    """Run the whole pipeline on a synthetic campaign and write the report.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    workers : int, optional
        Batch and sweep workers (1: in this process; None: one per CPU).
    progress : bool or None
        Progress bar of the batch (None: when stderr is a terminal).
    seed : int
        Seed of the synthetic campaign.

    Returns
    -------
    dict
        ``report``, ``offset_J_m2`` ± ``offset_u_J_m2`` (truth ``offset_true_J_m2``),
        ``samples`` (one dict per sample: measured and law velocity, None where not
        applicable), ``failed``,
        ``wall_s`` and the paths written.
    """
    t0 = time.perf_counter()
    out = ensure_out_dir(out)
    campaign = out / "campaign"
    truth_file = campaign / "truth.json"
    if truth_file.is_file() and json.loads(truth_file.read_text()).get("seed") == seed:
        truth = json.loads(truth_file.read_text())
    else:
        truth = render_campaign(campaign, corrupted=True, seed=seed)
        truth["seed"] = seed
        _write_text(truth_file, json_text(truth, indent=1) + "\n")
    batch = run_batch(campaign, out / "batch", workers=workers, progress=progress)
    spec_path = _write_text(out / "EXPERIMENTS.toml", DEMO_EXPERIMENTS_TOML)
    comparison = compare(load_comparison(spec_path))
    fit = comparison.calibration
    assert fit is not None  # DEMO_EXPERIMENTS_TOML declares a free parameter
    offset = fit.values["adhesion.Ea_offset"]
    offset_u = fit.uncertainties["adhesion.Ea_offset"]
    _write_text(out / "comparison.json", json_text(comparison.to_dict(), indent=1) + "\n")
    base = load_scene("thesis_beam")
    fitted = base.with_overrides([f"adhesion.Ea={base.adhesion.Ea + offset!r}"])
    widths = sorted({float(w) for w in batch.samples["width_m"].dropna()})
    sw = sweep(fitted, "plate.width", widths, model="auto", workers=1,
               cache_dir=out / "cache")
    from bondlab.sim.run import Resolution

    wide = fitted.with_overrides(["run.t_end=2.0"])
    sim = sweep(wide, "plate.width", [math.inf], model="1d", workers=1,
                cache_dir=out / "cache",
                resolution=Resolution.for_scene(wide, 2.0), error_estimate=False)
    sweeps = pd.concat([sw, sim], ignore_index=True)
    atomic_write(out / "sweep.csv", lambda p: sweeps.to_csv(p, index=False))
    save_figure(plot_velocity_vs_width(batch.samples, base, offset_J_m2=offset,
                                       sweep=sweeps), out / "velocity_vs_width.png", dpi=80)
    report = build_report(batch, out / "report.html", comparison=comparison,
                          sweeps={"plate.width": sweeps}, base=base,
                          title="bondlab demo: synthetic campaign against the models")
    law = {k: v["velocity_law_m_s"] for k, v in truth["samples"].items()}
    rows = []
    for r in batch.samples.to_dict("records"):
        rows.append({"sample": r["sample"], "kind": r["kind"], "n_cycles": int(r["n_cycles"]),
                     **{k: _finite_or_none(v) for k, v in (
                         ("velocity_m_s", r["velocity_m_s"]),
                         ("velocity_u_m_s", r["velocity_u_m_s"]),
                         ("velocity_law_true_m_s", law.get(r["sample"], math.nan)),
                         ("energy_J_m2", r["energy_J_m2"]),
                         ("energy_u_J_m2", r["energy_u_J_m2"]))}})
    return {
        "report": report, "out_dir": out, "offset_J_m2": offset, "offset_u_J_m2": offset_u,
        "offset_true_J_m2": truth["offset_J_m2"], "chi2_red": fit.chi2_red,
        "models": sorted(set(comparison.table["model"])), "samples": rows,
        "failed": batch.failed, "experiments": batch.metadata["experiments"],
        "skipped": batch.skipped, "wall_s": time.perf_counter() - t0,
    }
