"""Campaigns: a folder of experiments → one results table (``bondlab batch ROOT --out DIR``).

Every folder under ROOT that holds an ``experiment.toml`` is one experiment: either a
**sequence folder** (the lab camera's frames + timestamp file, docs/design.md) of a bonding
wave, or a **stopped image** of a front on a blade (``image = ...``). Experiments run in
parallel over a ``concurrent.futures`` executor (:func:`bondlab.compare.executor.
open_executor`: a process pool by default, Dask with ``scheduler=``). A bad experiment is
listed as failed with its reason (the :class:`~bondlab.errors.InputError` message) and
never stops the batch. The batch is resumable: an experiment whose result is already in
DIR and whose inputs did not change (same ``experiment.toml`` bytes, same file names,
sizes and modification times) is not run again.

experiment.toml
---------------
Read by :func:`bondlab.experiment.read_experiment`; one experiment is run by
:func:`bondlab.experiment.process_experiment` (both re-exported here). All lengths in
metres unless the key says otherwise; paths relative to the experiment folder::

    sample = "B12"            # required: cycles of one sample are averaged together
    cycle = 1                 # bonding cycle (integer, default 1)
    kind = "wave"             # "wave" (a sequence in this folder) or "blade" (a stopped
                              # image); default: "blade" when image is given, else "wave"
    width_m = 0.02            # beam width w (sets plate.width of the scene)
    direction = "+x"          # direction of the front in the raw frames (wave)
    lines = 3                 # measuring lines across the beam
    image = "stopped.tif"     # blade: the stopped-front picture
    tb_m = 310e-6             # blade thickness tb (blade)
    tb_u_m = 5e-6
    b_m = 1.0e-3              # bevelled blade edge b, from microscopy (blade)
    b_u_m = 50e-6
    time_s = 600.0            # blade: time since bonding, for Ea(t) (optional)

    [wafers]
    material = "thesis"       # thesis | si100-110 | si-iso130 (bondlab.energy)
    thickness_m = 725e-6      # tw (sets plate.thickness of the scene)
    thickness_u_m = 5e-6

    [calibration]             # exactly one of:
    mm_per_px = 0.2           #   pixel size in mm per pixel (as ``bondlab track --mm-per-px``;
                              #   ``px_mm``, its name before, is read for one release)
    disk = "../disk.tif"      #   or a calibration disk image ...
    diameter_mm = 8.0         #   ... and its true diameter

    [scene]                   # the scene this experiment is compared with (optional)
    base = "thesis_beam"      # scene TOML (relative path) or bundled name
    set = ["adhesion.Ea=0.04"]

Outputs in DIR
--------------
``results.parquet``/``.csv``: one row per experiment and line (a failed experiment: one row,
``status = "failed"`` and ``error``), with the sample's cycle average repeated on every row
(``sample_velocity_m_s``, ``sample_velocity_std_m_s``, ``sample_velocity_u_m_s``,
``sample_n_cycles``); ``samples.*``: per sample, the velocity averaged over
cycles with its spread (``velocity_std_m_s``) and uncertainty, and the mean energy;
``budgets.*``: the energy budget of every blade experiment; ``batch.json``: the metadata
record (every setting, the failed experiments); ``experiments/<id>/``: the per-experiment
result record, fronts table, chronograph and x(t)/v(t) figures.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bondlab import __version__
from bondlab._files import atomic_write, ensure_out_dir, json_text, write_table
from bondlab._validate import ARGUMENT
from bondlab.compare.executor import open_executor
from bondlab.errors import BatchInterrupted, InputError
from bondlab.experiment import (
    EXPERIMENT_FILE,
    ExperimentConfig,
    _cached,
    find_experiments,
    process_experiment,
    read_experiment,
)

logger = logging.getLogger(__name__)

__all__ = [
    "EXPERIMENT_FILE",
    "BatchResult",
    "ExperimentConfig",
    "find_experiments",
    "process_experiment",
    "read_experiment",
    "run_batch",
    "summarise_samples",
]

def summarise_samples(results: pd.DataFrame) -> pd.DataFrame:
    """Per sample: velocity averaged over cycles with its spread, and the mean energy.

    ``velocity_m_s`` is the mean of the cycles' velocities and ``velocity_std_m_s`` their
    standard deviation. The cycle-to-cycle reproducibility is a property of the setup, so
    it is pooled over all wave samples of the campaign as a relative spread
    ``velocity_spread_rel_pooled`` = sqrt(Σ (v_ij/v̄_i − 1)² / Σ (n_i − 1)) (a 3-cycle
    standard deviation alone is too noisy to weight a fit with); ``velocity_u_m_s`` is
    the standard uncertainty of the mean, ``sqrt((s_pooled v̄)²/n + Σ u_i²/n²)`` (spread
    and tracking). A blade sample's ``energy_u_J_m2`` is that of the mean of its
    pictures, ``sqrt(Σ u_i²)/n`` (pictures at different times are not repeats: no
    spread term).

    Parameters
    ----------
    results : DataFrame
        The batch results table.

    Returns
    -------
    DataFrame
        ``sample``, ``kind``, ``n_cycles``, ``velocity_m_s``, ``velocity_std_m_s``,
        ``velocity_u_m_s``, ``energy_J_m2``, ``energy_u_J_m2``, ``width_m``,
        ``Ea_scene_J_m2``, ``scene_set``.
    """
    cols = ["sample", "kind", "n_cycles", "velocity_m_s", "velocity_std_m_s",
            "velocity_spread_rel_pooled", "velocity_u_m_s", "energy_J_m2", "energy_u_J_m2",
            "width_m", "Ea_scene_J_m2", "scene_set"]
    if "status" not in results.columns or results.empty:
        return pd.DataFrame(columns=cols)
    ok = results[results["status"] != "failed"]
    groups = list(ok.groupby(["sample", "kind"], sort=True))
    # cycle-to-cycle reproducibility, pooled over the campaign's wave samples
    num = den = 0.0
    for (_, kind), grp in groups:
        v = grp.drop_duplicates("experiment")["exp_velocity_m_s"].dropna().to_numpy(float)
        if kind == "wave" and v.size > 1:
            num += float(np.sum((v / v.mean() - 1.0) ** 2))
            den += v.size - 1
    pooled = math.sqrt(num / den) if den > 0 else math.nan
    out = []
    for (sample, kind), grp in groups:
        exp = grp.drop_duplicates("experiment")
        row = {"sample": sample, "kind": kind, "n_cycles": len(exp),
               "velocity_m_s": math.nan, "velocity_std_m_s": math.nan,
               "velocity_spread_rel_pooled": pooled,
               "velocity_u_m_s": math.nan, "energy_J_m2": math.nan,
               "energy_u_J_m2": math.nan, "width_m": exp["width_m"].iloc[0],
               "Ea_scene_J_m2": exp["Ea_scene_J_m2"].iloc[0],
               "scene_set": exp["scene_set"].iloc[0]}
        if kind == "wave":
            e = exp.dropna(subset=["exp_velocity_m_s"])
            v = e["exp_velocity_m_s"].to_numpy(float)
            u = e["exp_velocity_u_m_s"].to_numpy(float)
            if v.size:
                n = v.size
                vm = float(v.mean())
                s = float(np.std(v, ddof=1)) if n > 1 else math.nan
                spread = pooled * vm if math.isfinite(pooled) else 0.0
                row.update(n_cycles=n, velocity_m_s=vm, velocity_std_m_s=s,
                           velocity_u_m_s=math.sqrt(spread**2 / n
                                                    + float(np.sum(u**2)) / n**2))
        else:
            e = exp.dropna(subset=["energy_J_m2"])
            E = e["energy_J_m2"].to_numpy(float)
            uE = e["energy_u_J_m2"].to_numpy(float)
            if E.size:
                n = E.size
                row.update(energy_J_m2=float(E.mean()),
                           energy_u_J_m2=math.sqrt(float(np.sum(uE**2))) / n)
        out.append(row)
    return pd.DataFrame(out, columns=cols)


@dataclass
class BatchResult:
    """What :func:`run_batch` wrote and found.

    Attributes
    ----------
    results : DataFrame
        One row per experiment and line.
    samples : DataFrame
        :func:`summarise_samples`.
    budgets : DataFrame
        Energy budget rows of blade experiments.
    failed : list of dict
        ``experiment`` and ``error`` of every failed experiment.
    skipped : int
        Experiments taken from DIR (inputs unchanged).
    out_dir : Path
    files : list of Path
    metadata : dict
    """

    results: pd.DataFrame
    samples: pd.DataFrame
    budgets: pd.DataFrame
    failed: list
    skipped: int
    out_dir: Path
    files: list
    metadata: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-ready summary (the ``bondlab batch --json`` output)."""
        return {
            "out_dir": str(self.out_dir), "experiments": self.metadata["experiments"],
            "ran": self.metadata["ran"], "skipped": self.skipped,
            "failed": self.failed, "files": [str(f) for f in self.files],
            "samples": [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                         for k, v in r.items()} for r in self.samples.to_dict("records")],
            "wall_s": self.metadata["wall_s"],
        }


def _progress_bar(enabled: bool, total: int):
    if not enabled:
        return None
    from rich.progress import Progress

    bar = Progress(transient=True)
    bar.start()
    bar.add_task("experiments", total=total)
    return bar


def run_batch(root: str | Path, out: str | Path, *, workers: int | None = None,
              scheduler=None, progress: bool | None = None) -> BatchResult:
    """Run every experiment of a campaign and write the results tables.

    Parameters
    ----------
    root : str or Path
        Campaign folder (searched recursively for experiment.toml).
    out : str or Path
        Output folder (created; must not be ROOT).
    workers : int, optional
        Local processes (default: CPU count; 1: in this process).
    scheduler : str or distributed.Client, optional
        Dask scheduler address or client (``bondlab[dask]``).
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).

    Returns
    -------
    BatchResult
    """
    t0 = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InputError(ARGUMENT, "workers", "an integer >= 1", workers)
    root = Path(root)
    folders = find_experiments(root)
    if not folders:
        raise InputError(str(root), EXPERIMENT_FILE, "at least one experiment folder (holding "
                         "an experiment.toml) under ROOT")
    out_dir = ensure_out_dir(out, (root,))
    if progress is None:
        progress = sys.stderr.isatty()
    records: dict[str, dict] = {}
    todo = []
    for f in folders:
        rec = _cached(f, root, out_dir)
        if rec is not None:
            records[rec["experiment"]] = rec
        else:
            todo.append(f)
    skipped = len(records)
    logger.info("%s: %d experiment(s), %d to run, %d unchanged since the last run", root,
                len(folders), len(todo), skipped)
    bar = _progress_bar(bool(progress) and bool(todo), len(todo))
    interrupted = False
    try:
        if todo:
            interrupted = _run_all(todo, root, out_dir, records, workers, scheduler, bar)
    finally:
        if bar is not None:
            bar.stop()
    ordered = [records[k] for k in sorted(records)]
    results, samples = _results_table(ordered)
    budgets = pd.DataFrame([b for rec in ordered for b in rec["budget"]])
    files = write_table(results, out_dir, "results") + write_table(samples, out_dir, "samples")
    if len(budgets):
        files += write_table(budgets, out_dir, "budgets")
    failed = [{"experiment": r["experiment"], "error": r["error"]} for r in ordered
              if r["status"] == "failed"]
    meta = {"root": str(root.resolve()), "out_dir": str(out_dir), "workers": workers,
            "scheduler": None if scheduler is None else str(scheduler),
            "experiments": len(folders), "ran": len(records) - skipped, "skipped": skipped,
            "interrupted": interrupted,
            "failed": failed, "bondlab": __version__, "wall_s": time.perf_counter() - t0,
            "files": {r["experiment"]: r.get("files", {}) for r in ordered}}
    text = json_text(meta, indent=1)
    files.append(atomic_write(out_dir / "batch.json",
                              lambda p: p.write_text(text, encoding="utf-8")))
    result = BatchResult(results, samples, budgets, failed, skipped, out_dir, files, meta)
    if interrupted:
        done = len(records) - skipped
        raise BatchInterrupted(result, f"{done} of {len(todo)} experiments to run finished "
                               f"and are saved in {out_dir}, {len(todo) - done} not run")
    return result


def _results_table(ordered: list[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The results table (one row per experiment and line, the sample's cycle average
    repeated on every row) and the samples table, from the experiment records."""
    results = pd.DataFrame([row for rec in ordered for row in rec["rows"]])
    lead = ["experiment", "sample", "cycle", "kind", "line", "status", "velocity_m_s",
            "velocity_u_m_s", "exp_velocity_m_s", "exp_velocity_u_m_s", "energy_J_m2",
            "energy_u_J_m2", "error"]
    for col in lead:
        if col not in results.columns:
            results[col] = None
    results = results[lead + [c for c in results.columns if c not in lead]]
    samples = summarise_samples(results)
    per_sample = samples.set_index("sample")
    for col in ("n_cycles", "velocity_m_s", "velocity_std_m_s", "velocity_u_m_s"):
        results[f"sample_{col}"] = results["sample"].map(per_sample[col]) if len(
            per_sample) else math.nan
    return results, samples


def _run_all(todo: list[Path], root: Path, out_dir: Path, records: dict, workers, scheduler,
             bar) -> bool:
    """Run the experiments of ``todo`` into ``records``; True when Ctrl-C stopped it.

    Experiments are submitted as workers free up (no more in flight than local workers),
    so that on Ctrl-C (SIGINT) nothing more is started: the experiments in flight finish
    (pool workers ignore SIGINT; in this process, with ``workers=1``, the running
    experiment stops and is not saved), the rest are not run, and every experiment that
    finished is kept in ``records``.
    """
    n = 1 if len(todo) == 1 else workers
    in_flight = len(todo) if scheduler is not None else (n or os.cpu_count() or 1)
    queue = iter(todo)
    submitted: list = []
    running: set = set()
    interrupted = False

    def record(fut) -> None:
        rec = fut.result()
        if rec["experiment"] not in records:
            records[rec["experiment"]] = rec
            if rec["status"] == "failed":
                logger.warning("%s: failed: %s", rec["experiment"], rec["error"])
            else:
                logger.info("%s: done in %.1f s", rec["experiment"], rec["wall_s"])
            if bar is not None:
                bar.advance(bar.task_ids[0])

    with open_executor(n, scheduler) as ex:
        try:
            while True:
                while len(running) < in_flight:
                    folder = next(queue, None)
                    if folder is None:
                        break
                    fut = ex.submit(process_experiment, str(folder), str(root), str(out_dir))
                    submitted.append(fut)
                    running.add(fut)
                if not running:
                    break
                done, running = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    record(fut)
        except KeyboardInterrupt:
            interrupted = True
            logger.warning("interrupted: %d experiment(s) running finish, the rest are not "
                           "started", len(running))
            for fut in running:
                fut.cancel()  # not started yet; the running ones finish as the pool closes
    if interrupted:  # also what finished while the pool closed
        for fut in submitted:
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                record(fut)
    return interrupted
