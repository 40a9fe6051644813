"""``bondlab laws`` and ``bondlab simulate``: the closed forms and the models of a scene."""

from __future__ import annotations

from pathlib import Path

import typer

from bondlab.cli._app import JsonOpt, SceneArg, SetOpt, command, emit, parse_window
from bondlab.errors import InputError


@command
def laws(
    scene: str = SceneArg,
    set_: list[str] = SetOpt,
    as_json: bool = JsonOpt,
):
    """Closed-form predictions for a scene (IV.1, IV.2, IV.6, IV.9, II.12, IV.16)."""
    from bondlab.laws import scene_laws
    from bondlab.params import load_scene

    emit(scene_laws(load_scene(scene, set_ or ())), as_json)



@command
def simulate(
    scene: str = SceneArg,
    model: str = typer.Option("auto", help="auto | law | wave | 1d | 2d"),
    set_: list[str] = SetOpt,
    convergence: bool = typer.Option(False, help="Run the 1D convergence study (cells x "
                                     "time tolerance) instead of one run."),
    levels: int = typer.Option(4, help="Resolutions in the convergence study."),
    window: str = typer.Option("auto", help='Velocity fit window: auto, thesis or "t0,t1".'),
    cells_per_zone: float = typer.Option(3.0, help="Cells across the adhesive zone."),
    error_estimate: bool = typer.Option(True, help="Richardson error from a coarser run."),
    front_mm: float = typer.Option(None, help="wave model: front position (outer geometry)."),
    out: Path = typer.Option(None, "--out", help="Write tables (CSV, Parquet), figures and, "
                             "with bondlab[xarray], the fields (simulation.nc)."),
    as_json: bool = JsonOpt,
):
    """Run a bonding-wave model of a scene (docs/physics.md section 3)."""
    from bondlab.params import load_scene
    from bondlab.sim.models import AVAILABLE_MODELS, predict
    from bondlab.sim.run import Resolution

    sc = load_scene(scene, set_ or ())
    if model not in ("auto", *AVAILABLE_MODELS):
        raise InputError("--model", "model", "auto, " + ", ".join(AVAILABLE_MODELS), model)
    notes = []
    auto = model == "auto" and not convergence
    if model == "auto" and convergence:
        model = "1d"  # the convergence study is the 1D simulator's
    res = Resolution.for_scene(sc, cells_per_zone)
    out_dir = None
    if out is not None:
        from bondlab._files import ensure_out_dir

        out_dir = ensure_out_dir(out, (scene,))
    if convergence:
        if model != "1d":
            raise InputError("--convergence", "model", "the 1d model (use bench/sim2d.py "
                             "for the 2D study)", model)
        _simulate_convergence(sc, levels, res, window, out_dir, as_json)
        return
    options = {}
    if auto:  # the library chooses, runs, and falls back when a model fails
        from bondlab.compare.fidelity import predict_scene

        options = {"resolution": res, "error_estimate": error_estimate}
        if sc.scenario == "wave":
            options.update(window=parse_window(window), progress=not as_json,
                           snapshot_interval=sc.run.t_end / 10 if out_dir else None)
        if front_mm is not None:
            options["front_m"] = front_mm * 1e-3
        choice, pred = predict_scene(sc, **options)
        model = pred.model
        notes.append(choice.reason)
    elif model in ("1d", "2d"):
        options = {"resolution": res}
        if not (model == "2d" and sc.scenario == "blade"):
            options["error_estimate"] = error_estimate
        if sc.scenario == "wave":
            options.update(window=parse_window(window), progress=not as_json,
                           snapshot_interval=sc.run.t_end / 10 if out_dir else None)
    elif model == "wave":
        options = {"h_fine": res.h_fine, "error_estimate": error_estimate,
                   "progress": not as_json}
        if front_mm is not None:
            options["front_m"] = front_mm * 1e-3
    if not auto:
        pred = predict(sc, model, **options)
    result = pred.details if model != "law" else {"scene": sc.name, **pred.to_dict()}
    if out_dir is not None:
        _write_prediction(pred, out_dir)
    if notes:
        result["notes"] = notes
    emit(result, as_json)


def _simulate_convergence(sc, levels: int, res, window: str, out_dir, as_json: bool) -> None:
    """``simulate --convergence``: the 1D study, printed or as JSON (+ its table in --out)."""
    from bondlab.sim.run import Resolution, convergence_study_1d

    df = convergence_study_1d(sc, levels=levels,
                              finest=Resolution(res.h_fine / 4, res.rtol / 64),
                              window=parse_window(window))
    if out_dir is not None:
        from bondlab._files import write_table

        write_table(df, out_dir, "convergence")
    if not as_json:
        typer.echo(df.to_string(index=False))
        return
    records = df.astype(object).where(df.notna(), None).to_dict("records")  # NaN: none
    emit({"scene": sc.name, "model": "1d", "convergence": records,
          "velocity_extrapolated_m_s": float(df["velocity_extrapolated_m_s"].iloc[-1])},
         as_json)


def _write_prediction(pred, out_dir):
    """Tables and the figure of a model run under --out."""
    from bondlab._files import write_table
    from bondlab.report.figures import save_simulation_figure
    from bondlab.sim.result import BladeResult, SimulationResult

    raw = pred.raw
    if isinstance(raw, SimulationResult):
        write_table(raw.front, out_dir, "front")
        if len(raw.profiles):
            write_table(raw.profiles, out_dir, "profiles")
        if raw.lines is not None:
            write_table(raw.lines, out_dir, "lines")
        if raw.fields is not None:
            write_table(raw.fields, out_dir, "fields")
        from bondlab.io.fields import write_netcdf

        write_netcdf(raw, out_dir / "simulation.nc")  # with the xarray extra
        save_simulation_figure(raw, out_dir / "simulation.png")
    elif isinstance(raw, BladeResult):
        write_table(raw.profile, out_dir, "profile")
    elif raw is not None and "front_shape_m" in getattr(raw, "diagnostics", {}):
        import pandas as pd  # the 2D travelling wave: the front across the beam

        write_table(pd.DataFrame(raw.diagnostics["front_shape_m"]), out_dir, "front_shape")
