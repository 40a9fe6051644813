"""``bondlab batch``, ``bondlab compare`` and ``bondlab demo``: campaigns of experiments."""

from __future__ import annotations

import shlex
from pathlib import Path

import typer

from bondlab.cli._app import command, emit
from bondlab.errors import BatchInterrupted, InputError, SolverError

_BATCH_ROOT_ARG = typer.Argument(..., help="Campaign folder: experiment folders, each with "
                                 "an experiment.toml (docs/formats.md).")
_BATCH_OUT_OPT = typer.Option(..., "--out", help="Output folder (results, samples, budgets, "
                              "batch.json, experiments/).")
_WORKERS_OPT = typer.Option(None, "--workers", help="Local worker processes (default: one "
                            "per CPU; 1: in this process).")
_SCHEDULER_OPT = typer.Option(None, "--scheduler", help="Dask scheduler address "
                              "(tcp://host:8786; needs bondlab[dask]).")


@command(keep_written=True)
def batch(
    root: Path = _BATCH_ROOT_ARG,
    out: Path = _BATCH_OUT_OPT,
    workers: int | None = _WORKERS_OPT,
    scheduler: str | None = _SCHEDULER_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Measure every experiment of a campaign: velocities over cycles, energies, budgets."""
    from bondlab.batch import run_batch

    try:
        res = run_batch(root, out, workers=workers, scheduler=scheduler,
                        progress=False if as_json else None)
    except BatchInterrupted as exc:
        again = ["bondlab", "batch", str(root), "--out", str(out)]
        again += [] if workers is None else ["--workers", str(workers)]
        again += [] if scheduler is None else ["--scheduler", str(scheduler)]
        raise BatchInterrupted(exc.result, exc.message,
                               f"resume with: {shlex.join(again)}") from None
    summary = res.summary()
    if as_json:
        emit(summary, True)
        return
    cols = ["sample", "kind", "n_cycles", "velocity_m_s", "velocity_u_m_s", "energy_J_m2",
            "energy_u_J_m2"]
    typer.echo(res.samples[cols].to_string(index=False))
    for f in res.failed:
        typer.echo(f"failed: {f['experiment']}: {f['error']}")
    typer.echo(f"{summary['experiments']} experiments ({summary['skipped']} unchanged, "
               f"{len(res.failed)} failed); results in {res.out_dir}")


_COMPARE_ARG = typer.Argument(..., help="EXPERIMENTS.toml (docs/formats.md).")
_COMPARE_MODEL_OPT = typer.Option(None, "--model", help="auto or a model to force "
                                  "(overrides the file's model).")
_COMPARE_OUT_OPT = typer.Option(None, "--out", help="Write comparison.csv/.parquet.")
_DEMO_OUT_ARG = typer.Argument(Path("bondlab-demo"), help="Output folder.")
_DEMO_WORKERS_OPT = typer.Option(1, "--workers", help="Batch workers (1: in this process).")


@command
def compare_cmd(
    experiments: Path = _COMPARE_ARG,
    model: str | None = _COMPARE_MODEL_OPT,
    out: Path | None = _COMPARE_OUT_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Hold measured velocities against the cheapest adequate model; fit free parameters."""
    from bondlab._files import ensure_out_dir, write_table
    from bondlab.compare.comparison import compare, load_comparison

    spec = load_comparison(experiments, model=model)
    out_dir = None if out is None else ensure_out_dir(out, (experiments,))
    comp = compare(spec)
    if comp.calibration is not None and not comp.calibration.success:
        free = ", ".join(comp.calibration.values)
        raise SolverError(f"{experiments}: fit of {free} failed: {comp.calibration.message}")
    result = comp.to_dict()
    if out_dir is not None:
        result["files"] = [str(p) for p in write_table(comp.table, out_dir, "comparison")]
    if as_json:
        emit(result, True)
        return
    cols = ["experiment", "model", "velocity_m_s", "velocity_u_m_s", "velocity_model_m_s"]
    cols += [c for c in ("velocity_fit_m_s", "residual_norm") if c in comp.table.columns]
    typer.echo(comp.table[cols].to_string(index=False))
    if comp.calibration is not None:
        fit = comp.calibration
        for name, value in fit.values.items():
            typer.echo(f"{name}: {value:.6g} ± {fit.uncertainties[name]:.2g} "
                       f"(chi2/dof {fit.chi2_red:.3g})")
    for reason in dict.fromkeys(comp.table["reason"]):
        typer.echo(f"model: {reason}")


@command(keep_written=True)
def demo(
    out: Path = _DEMO_OUT_ARG,
    workers: int | None = _DEMO_WORKERS_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Whole pipeline on a synthetic campaign: render, batch, compare, report."""
    from bondlab._files import ensure_out_dir
    from bondlab.demo import run_demo

    if workers is not None and workers < 1:
        raise InputError("--workers", "workers", "an integer >= 1", workers)
    ensure_out_dir(out, option="OUT")  # refused before any rendering
    try:
        res = run_demo(out, workers=workers, progress=False if as_json else None)
    except BatchInterrupted as exc:
        again = shlex.join(["bondlab", "demo", str(out)]
                           + ([] if workers is None else ["--workers", str(workers)]))
        raise BatchInterrupted(exc.result, exc.message, f"resume with: {again}") from None
    if as_json:
        emit(res, True)
        return
    typer.echo(f"{'sample':<10} {'kind':<6} {'cycles':>6} {'v (mm/s)':>14} "
               f"{'law, truth':>10} {'E (mJ/m²)':>14}")
    for r in res["samples"]:
        v = (f"{r['velocity_m_s'] * 1e3:6.2f} ± {r['velocity_u_m_s'] * 1e3:4.2f}"
             if r["velocity_m_s"] is not None else "")
        law = (f"{r['velocity_law_true_m_s'] * 1e3:6.2f}"
               if r["velocity_law_true_m_s"] is not None else "")
        e = (f"{r['energy_J_m2'] * 1e3:6.1f} ± {r['energy_u_J_m2'] * 1e3:3.1f}"
             if r["energy_J_m2"] is not None else "")
        typer.echo(f"{r['sample']:<10} {r['kind']:<6} {r['n_cycles']:>6} {v:>14} {law:>10} "
                   f"{e:>14}")
    for f in res["failed"]:
        typer.echo(f"failed (deliberately corrupted): {f['experiment']}: {f['error']}")
    typer.echo(f"Ea offset: {res['offset_J_m2'] * 1e3:.2f} ± {res['offset_u_J_m2'] * 1e3:.2f}"
               f" mJ/m² (truth {res['offset_true_J_m2'] * 1e3:.1f}); models: "
               f"{', '.join(res['models'])}; {res['wall_s']:.1f} s")
    typer.echo(f"report: {res['report']}")
