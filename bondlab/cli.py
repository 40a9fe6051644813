"""The ``bondlab`` command line (Typer).

Every command takes ``--json`` (one JSON object on stdout, SI units, unit-suffixed keys)
and, where it writes files, ``--out DIR``. Bad input is one line on stderr and exit code 2;
a numerical failure of a model is one line on stderr and exit code 3.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import typer

from bondlab.errors import InputError, SolverError

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    help="bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator.",
)


@app.callback()
def _root() -> None:
    """bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator."""


def _jsonable(obj):
    """Convert numpy scalars/arrays and paths so ``json.dumps`` accepts them; refuse NaN."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and math.isnan(obj):
        raise ValueError("NaN in a result: refusing to print it")
    return obj


def emit(result: dict, as_json: bool) -> None:
    """Print a result: one JSON object (``--json``) or ``key: value`` lines."""
    clean = _jsonable(result)
    if as_json:
        typer.echo(json.dumps(clean, allow_nan=True))
        return
    for key, value in clean.items():
        if isinstance(value, (list, dict)):
            value = json.dumps(value)
        typer.echo(f"{key}: {value}")


def command(func):
    """Wrap a command: InputError → one line + exit 2, SolverError → one line + exit 3."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except SolverError as exc:
            typer.echo(f"solver error: {exc}", err=True)
            raise typer.Exit(code=3) from None

    return wrapper


# ---------------------------------------------------------------------------------------
# Commands. Each one is a thin layer: parse options, call one library function, emit().
# ---------------------------------------------------------------------------------------

SceneArg = typer.Argument(..., help="Scene TOML file, or a bundled scene name (thesis_beam).")
SetOpt = typer.Option(None, "--set", help="Override a scene key: section.key=value (repeatable).")
JsonOpt = typer.Option(False, "--json", help="Print one JSON object (SI units).")


@app.command()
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


def _parse_window(text: str):
    if text in ("auto", "thesis"):
        return text
    try:
        t0, t1 = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError("--window", "window", '"auto", "thesis" or "t0,t1" in seconds',
                         text) from None
    return (t0, t1)


@app.command()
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
    out: Path = typer.Option(None, "--out", help="Write tables (CSV, Parquet) and figures."),
    as_json: bool = JsonOpt,
):
    """Run a bonding-wave model of a scene (PHYSICS.md section 3)."""
    from bondlab.params import load_scene
    from bondlab.sim.models import AVAILABLE_MODELS, predict
    from bondlab.sim.run import Resolution, convergence_study_1d

    sc = load_scene(scene, set_ or ())
    if model not in ("auto", *AVAILABLE_MODELS):
        raise InputError("--model", "model", "auto, " + ", ".join(AVAILABLE_MODELS), model)
    notes = []
    if model == "auto":
        model, why = _auto_model(sc)
        notes.append(why)
    res = Resolution.for_scene(sc, cells_per_zone)
    out_dir = None
    if out is not None:
        from bondlab._files import ensure_out_dir

        out_dir = ensure_out_dir(out, (scene,))
    if convergence:
        if model != "1d":
            raise InputError("--convergence", "model", "the 1d model (use bench/sim2d.py "
                             "for the 2D study)", model)
        df = convergence_study_1d(sc, levels=levels,
                                  finest=Resolution(res.h_fine / 4, res.rtol / 64),
                                  window=_parse_window(window))
        if out_dir is not None:
            from bondlab._files import write_table

            write_table(df, out_dir, "convergence")
        if not as_json:
            typer.echo(df.to_string(index=False))
            return
        emit({"scene": sc.name, "model": "1d", "convergence": df.to_dict("records"),
              "velocity_extrapolated_m_s": float(df["velocity_extrapolated_m_s"].iloc[-1])},
             as_json)
        return
    options = {}
    if model in ("1d", "2d"):
        options = {"resolution": res}
        if not (model == "2d" and sc.scenario == "blade"):
            options["error_estimate"] = error_estimate
        if sc.scenario == "wave":
            options.update(window=_parse_window(window), progress=not as_json,
                           snapshot_interval=sc.run.t_end / 10 if out_dir else None)
    elif model == "wave":
        options = {"h_fine": res.h_fine, "error_estimate": error_estimate}
        if front_mm is not None:
            options["front_m"] = front_mm * 1e-3
    pred = predict(sc, model, **options)
    result = pred.details if model != "law" else {"scene": sc.name, **pred.to_dict()}
    if out_dir is not None:
        _write_prediction(pred, out_dir)
    if notes:
        result["notes"] = notes
    emit(result, as_json)


def _auto_model(sc):
    """The cheapest adequate model and why (the comparison layer's table, for one scene)."""
    try:
        from bondlab.compare.fidelity import choose_model
    except ImportError:  # pragma: no cover - the comparison layer ships with bondlab
        choose_model = None
    if choose_model is not None:
        choice = choose_model(sc)
        return choice.model, choice.reason
    return ("1d", "no fidelity table")  # pragma: no cover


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
        save_simulation_figure(raw, out_dir / "simulation.png")
    elif isinstance(raw, BladeResult):
        write_table(raw.profile, out_dir, "profile")


_TRACK_SEQ_ARG = typer.Argument(..., help="Sequence folder, multi-page TIFF or AVI.")
_TRACK_CALIB_OPT = typer.Option(None, "--calib", help="Calibration image of a disk.")
_TRACK_OUT_OPT = typer.Option(None, "--out", help="Write fronts (CSV, Parquet), "
                              "chronograph.png and velocity.png here.")


@app.command("track")
@command
def track(
    seq: Path = _TRACK_SEQ_ARG,
    px_mm: float | None = typer.Option(
        None, "--px-mm", help="Pixel size (mm per pixel), as for `bondlab lc`."),
    calib: Path | None = _TRACK_CALIB_OPT,
    diameter_mm: float | None = typer.Option(
        None, "--diameter-mm", help="Disk diameter (mm), with --calib."),
    direction: str = typer.Option("+x", "--direction", help="Front direction: +x, -x, +y, -y."),
    lines: int = typer.Option(3, "--lines", help="Measuring lines on a flat beam."),
    width_px: int | None = typer.Option(None, "--width-px", help="Rows averaged per line."),
    fps: float | None = typer.Option(None, "--fps", help="Frame rate without timestamps."),
    roi: str | None = typer.Option(None, "--roi", help="Region of interest x0,y0,x1,y1 (px)."),
    method: str = typer.Option("peak", "--method", help="Sub-pixel method: peak | erf."),
    strips: str = typer.Option("auto", "--strips", help="auto (one line per bonded strip "
                               "between cavities) | off."),
    window: str = typer.Option("auto", "--window", help='Steady window: auto, thesis or '
                               '"t0,t1" (s).'),
    out: Path | None = _TRACK_OUT_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Track the bonding front on a sequence and measure its velocity (PHYSICS.md §1)."""
    from bondlab.io.calibration import calibrate_disk_file, manual_calibration
    from bondlab.io.sequence import open_sequence
    from bondlab.vision.track import front_velocity, track_fronts

    if (px_mm is None) == (calib is None):
        raise InputError("--px-mm/--calib", "scale", "exactly one of --px-mm and --calib",
                         "both" if px_mm is not None else "neither")
    if calib is not None:
        if diameter_mm is None:
            raise InputError("--diameter-mm", "diameter_mm", "the disk diameter with --calib")
        cal = calibrate_disk_file(calib, diameter_mm)
    else:
        if not (math.isfinite(px_mm) and px_mm > 0):
            raise InputError("--px-mm", "px_mm", "a positive pixel size in mm", px_mm)
        cal = manual_calibration(1.0 / px_mm, source="--px-mm")
    roi_box = None
    if roi is not None:
        try:
            roi_box = tuple(int(v) for v in roi.split(","))
        except ValueError:
            raise InputError("--roi", "roi", "four integers x0,y0,x1,y1", roi) from None
    out_dir = None
    if out is not None:
        from bondlab._files import ensure_out_dir

        out_dir = ensure_out_dir(out, (seq,) + ((calib,) if calib is not None else ()))
    with open_sequence(seq, fps=fps, roi=roi_box, direction=direction, px_mm=cal) as sequence:
        tracked = track_fronts(sequence, lines=lines, width_px=width_px, strips=strips,
                               method=method, contour=out_dir is not None)
    result = front_velocity(tracked, window=_parse_window(window))
    summary = result.to_dict()
    summary["lines"] = [
        {key: ln[key] for key in ("line", "y_m", "status", "velocity_m_s", "velocity_u_m_s",
                                  "t_start_s", "t_end_s", "n_points", "frames_seen",
                                  "velocity_lower_bound_m_s", "stop_x_m", "stop_t_s")}
        for ln in summary["lines"]
    ]
    if out_dir is not None:
        from bondlab._files import write_table
        from bondlab.vision.chronograph import plot_chronograph, plot_velocity

        files = write_table(tracked.fronts, out_dir, "fronts")
        if tracked.contours is not None and len(tracked.contours):
            files += write_table(tracked.contours, out_dir, "contours")
        files.append(plot_chronograph(tracked, out_dir / "chronograph.png"))
        files.append(plot_velocity(tracked, result, out_dir / "velocity.png"))
        summary["files"] = [str(f) for f in files]
    emit(summary, as_json)


# -- commands end --


def main() -> None:
    """Console-script entry point."""
    app(prog_name="bondlab")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
