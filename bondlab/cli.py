"""The ``bondlab`` command line (Typer).

Every command takes ``--json`` (one JSON object on stdout, SI units, unit-suffixed keys)
and, where it writes files, ``--out DIR``. Bad input is one line on stderr and exit code 2;
a numerical failure of a model is one line on stderr and exit code 3.
"""

from __future__ import annotations

import functools
import shlex
import sys
from pathlib import Path

import typer
import typer.core

from bondlab._validate import finite_number, flag_error
from bondlab.errors import BatchInterrupted, InputError, SolverError, Terminated


class _OneLineErrors(typer.core.TyperGroup):
    """Usage errors (a missing option, a value of the wrong type) as one stderr line too.

    Click prints a usage block or a framed panel; bondlab's contract is one line and exit
    code 2 for every bad input.
    """

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except typer.TyperException as exc:  # Click's usage errors derive from it
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `bondlab`: the help page
                return super().main(*args, standalone_mode=standalone_mode, **kwargs)
            ctx = getattr(exc, "ctx", None)
            where = ctx.command_path if ctx is not None else "bondlab"
            typer.echo(f"error: {where}: {_one_line(exc.format_message())} "
                       f"(see {where} --help)", err=True)
            rv = exc.exit_code
        except typer.Abort:
            typer.echo("interrupted", err=True)
            rv = 130
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=_OneLineErrors,
    no_args_is_help=True,
    add_completion=False,
    help="bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator.",
)


@app.callback()
def _root() -> None:
    """bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator."""


def emit(result: dict, as_json: bool) -> None:
    """Print a result: one strict JSON object (``--json``) or ``key: value`` lines.

    JSON goes through :func:`bondlab._files.json_text`: a non-finite number is ``null``
    (docs/formats.md, "JSON output"), never ``NaN`` or ``Infinity``. The lines show a
    number as it is (``w_over_d: inf``), lists and tables as that same strict JSON.
    """
    from bondlab._files import json_text

    if as_json:
        typer.echo(json_text(result))
        return
    for key, value in result.items():
        if hasattr(value, "tolist"):  # numpy scalar or array
            value = value.tolist()
        if isinstance(value, (list, tuple, dict)):
            value = json_text(value)
        typer.echo(f"{key}: {value}")


#: Library argument → the option that sets it: an InputError of a library function names
#: the argument (source :data:`bondlab._validate.ARGUMENT`); the CLI reports the flag.
_FLAGS = {
    "workers": "--workers", "scheduler": "--scheduler", "margin": "--margin",
    "idle_s": "--idle", "fps": "--fps", "tb": "--tb", "model": "--model", "kind": "--kind",
    "level": "--level", "draws": "--draws", "levels": "--levels", "every": "--every",
    "question": "--question", "lines": "--lines", "strips": "--strips",
    "blade_side": "--blade-side", "band_px": "--band-px", "Ee_u_rel": "--Ee-u-rel",
}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def command(func=None, *, keep_written: bool = False):
    """Wrap a command: one stderr line and an exit code for every way it can stop.

    InputError → exit 2, SolverError → exit 3, Ctrl-C → exit 130, SIGTERM/SIGHUP →
    128 + the signal. A command that fails leaves no output behind: the files it wrote
    and the folders it created are removed (:func:`bondlab._files.output_session`;
    ``keep_written``: a batch keeps its per-experiment results, they are what a resumed
    batch starts from).
    """
    if func is None:
        return functools.partial(command, keep_written=keep_written)
    kept = ("the results saved so far are kept; run the same command again to resume"
            if keep_written else "the outputs of this run were removed")

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from bondlab._files import output_session, signals_raise

        try:
            with signals_raise(), output_session(keep_written=keep_written):
                return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {_one_line(flag_error(exc, _FLAGS))}", err=True)
            raise typer.Exit(code=2) from None
        except SolverError as exc:
            typer.echo(f"solver error: {_one_line(exc)}", err=True)
            raise typer.Exit(code=3) from None
        except BatchInterrupted as exc:
            typer.echo(f"interrupted: {_one_line(exc)}", err=True)
            raise typer.Exit(code=130) from None
        except KeyboardInterrupt:
            typer.echo(f"interrupted: {kept}", err=True)
            raise typer.Exit(code=130) from None
        except Terminated as exc:
            typer.echo(f"terminated by signal {exc.signum}: {kept}", err=True)
            raise typer.Exit(code=128 + exc.signum) from None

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
            options.update(window=_parse_window(window), progress=not as_json,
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
            options.update(window=_parse_window(window), progress=not as_json,
                           snapshot_interval=sc.run.t_end / 10 if out_dir else None)
    elif model == "wave":
        options = {"h_fine": res.h_fine, "error_estimate": error_estimate}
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
                              window=_parse_window(window))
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
        from bondlab.io.fields import write_netcdf

        write_netcdf(raw, out_dir / "simulation.nc")  # with the xarray extra
        save_simulation_figure(raw, out_dir / "simulation.png")
    elif isinstance(raw, BladeResult):
        write_table(raw.profile, out_dir, "profile")
    elif raw is not None and "front_shape_m" in getattr(raw, "diagnostics", {}):
        import pandas as pd  # the 2D travelling wave: the front across the beam

        write_table(pd.DataFrame(raw.diagnostics["front_shape_m"]), out_dir, "front_shape")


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
    watch: bool = typer.Option(False, "--watch", help="Follow the folder while the camera "
                               "writes it; then write the offline results."),
    idle: float = typer.Option(5.0, "--idle", help="--watch: stop when no frame arrived "
                               "for this many seconds."),
    every: int = typer.Option(25, "--every", help="--watch: refresh the velocity and the "
                              "--out fronts table and chronograph every N frames."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Track the bonding front on a sequence and measure its velocity (docs/physics.md §1)."""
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
        finite_number(px_mm, "--px-mm", "px_mm", positive=True,
                      expected="a positive pixel size in mm")
        cal = manual_calibration(1.0 / px_mm, source="--px-mm")
    velocity_window = _parse_window(window)  # refused before any tracking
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
    if watch:
        _track_live(seq, cal, fps=fps, roi=roi_box, direction=direction, lines=lines,
                    width_px=width_px, method=method, window=velocity_window,
                    out_dir=out_dir, idle=idle, every=every, quiet=as_json)
    with open_sequence(seq, fps=fps, roi=roi_box, direction=direction, px_mm=cal) as sequence:
        tracked = track_fronts(sequence, lines=lines, width_px=width_px, strips=strips,
                               method=method, contour=out_dir is not None)
    result = front_velocity(tracked, window=velocity_window)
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


def _track_live(seq: Path, cal, *, fps, roi, direction, lines, width_px, method, window,
                out_dir, idle, every, quiet) -> None:
    """``track --watch``: follow the folder until idle or Ctrl-C (bondlab.live); the
    command then goes on with the offline pipeline on the completed folder."""
    from bondlab.live import LiveTracker, follow, terminal_line

    if seq.exists() and not seq.is_dir():
        raise InputError(str(seq), "SEQ", "a folder the camera writes frames into (--watch)")
    finite_number(idle, "--idle", "idle", positive=True, expected="a positive time in seconds")
    tracker = LiveTracker(cal, roi=roi, direction=direction, lines=lines, width_px=width_px,
                          method=method, window=window)
    shown = []

    def show(text: str) -> None:
        shown.append(True)
        terminal_line(text)

    try:
        run = follow(seq, tracker, fps=fps, out_dir=out_dir, idle_s=idle, every=every,
                     show=None if quiet else show)
    finally:
        if shown:  # end the live line before any other line
            typer.echo("", err=True)
    if not quiet:
        for event in run.events:
            typer.echo(f"live: {event.message}", err=True)
        how = "Ctrl-C" if run.stopped_by == "interrupt" else f"no frame for {idle:g} s"
        typer.echo(f"live: {run.frames} frames tracked; stopped ({how}); final results "
                   f"from the completed folder:", err=True)


@app.command("energy")
@command
def energy(
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    L: float | None = typer.Option(None, "--L", help="Unbonded length L (m)."),
    Lc: float | None = typer.Option(
        None, "--Lc", help="Visible blade edge → first dark fringe (m); L = Lc + a + b."),
    a: float | None = typer.Option(
        None, "--a", help="First fringe → contact point (m); default: from the opening profile."),
    b: float = typer.Option(1e-3, "--b", help="Bevelled blade edge length (m)."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option(
        "thesis", "--material", help="thesis | si100-110 | si-iso130 | custom (--E, --nu)."),
    E_custom: float | None = typer.Option(None, "--E", help="Custom material: E (Pa)."),
    nu_custom: float | None = typer.Option(None, "--nu", help="Custom material: ν."),
    correction: bool = typer.Option(
        False, "--correction/--no-correction",
        help="Orthotropic crack-length correction L → L + χ tw (Williams/Hashemi form)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    kind: str = typer.Option("Ea", "--kind", help="Ea (closing) or Ec (opening): a label."),
    budget: str = typer.Option("linear", "--budget", help="linear | rss | mc."),
    tb_u: float = typer.Option(5e-6, "--tb-u", help="Uncertainty of tb (m)."),
    tw_u: float = typer.Option(5e-6, "--tw-u", help="Uncertainty of tw (m)."),
    L_u: float = typer.Option(0.7e-3, "--L-u", help="Uncertainty of L (m), with --L."),
    Lc_u: float = typer.Option(0.5e-3, "--Lc-u", help="Uncertainty of Lc (m)."),
    a_u: float | None = typer.Option(None, "--a-u", help="Uncertainty of a (m); default 10 %."),
    b_u: float = typer.Option(0.05e-3, "--b-u", help="Uncertainty of b (m)."),
    Ee_u_rel: float = typer.Option(0.01, "--Ee-u-rel", help="Relative uncertainty of Ee."),
    draws: int = typer.Option(200_000, "--draws", help="Monte Carlo draws."),
    seed: int = typer.Option(0, "--seed", help="Monte Carlo seed."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """DCB (blade) adhesion energy with its error budget (I.3, II.11, III.3.2)."""
    from bondlab.energy import Material, energy_budget, energy_from_fringes

    if (L is None) == (Lc is None):
        raise InputError("--L/--Lc", "L", "exactly one of --L and --Lc",
                         "both" if L is not None else "neither")
    finite_number(wavelength, "--wavelength", "wavelength", positive=True,
                  expected="a positive wavelength in m")
    if material == "custom":
        if E_custom is None or nu_custom is None:
            raise InputError("--material", "custom", "--E and --nu with --material custom")
        mat = Material("custom", E=E_custom, nu=nu_custom)
    elif E_custom is not None or nu_custom is not None:
        raise InputError("--E/--nu", "material", "--E and --nu only with --material custom",
                         material)
    else:
        mat = material
    res = energy_from_fringes(tb, L=L, Lc=Lc, a=a, b=b, tw=tw, material=mat,
                              wavelength=wavelength, correction=correction, kind=kind)
    if L is not None:
        bud = energy_budget(budget, tb=tb, tb_u=tb_u, tw=tw, tw_u=tw_u, L=res.L, L_u=L_u,
                            Ee_u_rel=Ee_u_rel, material=res.material, correction=correction,
                            draws=draws, seed=seed)
    else:
        bud = energy_budget(budget, tb=tb, tb_u=tb_u, tw=tw, tw_u=tw_u, Lc=res.Lc, Lc_u=Lc_u,
                            a=res.a, a_u=0.1 * res.a if a_u is None else a_u, b=res.b,
                            b_u=b_u, Ee_u_rel=Ee_u_rel, material=res.material,
                            correction=correction, draws=draws, seed=seed)
    out = res.as_dict()
    out.update({
        "energy_J_m2": bud.energy,
        "energy_u_J_m2": bud.u,
        "energy_u_rel": bud.u_rel,
        "energy_interval_J_m2": list(bud.interval),
        "budget_method": bud.method,
        "budget": bud.rows(),
    })
    emit(out, as_json)


@app.command()
@command
def info(
    seq: Path = typer.Argument(..., help="Sequence folder, multi-page TIFF or AVI."),
    fps: float = typer.Option(None, "--fps", help="Frame rate when there is no timestamp file."),
    as_json: bool = typer.Option(False, "--json", help="One JSON object on stdout."),
) -> None:
    """Frames, dropped frames, fps, duration, shape and dtype of a sequence."""
    from bondlab.io.sequence import open_sequence

    with open_sequence(seq, fps=fps) as sequence:
        emit(sequence.info(), as_json)


_LC_IMAGE_ARG = typer.Argument(..., help="Stopped-front IR picture (tif, png, bmp, jpg).")
_LC_OUT_OPT = typer.Option(None, "--out", help="Folder for the annotated PNG and CSV.")


@app.command("lc")
@command
def lc(
    image: Path = _LC_IMAGE_ARG,
    px_mm: float = typer.Option(..., "--px-mm", help="Pixel size (mm)."),
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    b_mm: float = typer.Option(1.0, "--b-mm", help="Bevelled blade edge length b (mm)."),
    b_u_mm: float = typer.Option(0.05, "--b-u-mm", help="Uncertainty of b (mm)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    lines: int = typer.Option(3, "--lines", help="Measurement lines across the beam."),
    blade_side: str = typer.Option("auto", "--blade-side", help="auto | right | left."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option("thesis", "--material", help="thesis | si100-110 | si-iso130."),
    out: Path | None = _LC_OUT_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Unbonded length L = Lc + a + b of a stopped front, and its DCB energy (III.3)."""
    from bondlab._files import atomic_write, ensure_out_dir
    from bondlab.energy import energy_budget
    from bondlab.vision.unbonded import annotate_unbonded, measure_unbonded, read_image

    out_dir = None
    if out is not None:
        out_dir = ensure_out_dir(out, (image,))
        png = out_dir / f"{Path(image).stem}_lc.png"
        csv = out_dir / f"{Path(image).stem}_lc_lines.csv"
        if Path(image).resolve() in (png, csv):
            raise InputError("--out", "DIR", "a folder that does not overwrite the input",
                             str(out))
    img = read_image(image)
    res = measure_unbonded(img, px_mm=px_mm, tb=tb, b_mm=b_mm, b_u_mm=b_u_mm,
                           wavelength=wavelength, lines=lines, blade_side=blade_side,
                           source=str(image))
    bud = energy_budget("rss", tb=tb, tw=tw, L=res.L, L_u=res.L_u, material=material)
    result = res.as_dict()
    result.update({"energy_J_m2": bud.energy, "energy_u_J_m2": bud.u,
                   "energy_u_rel": bud.u_rel, "material": bud.diagnostics["material"]})
    if out_dir is not None:
        annotate_unbonded(img, res, png)
        atomic_write(csv, lambda p: res.lines.to_csv(p, index=False))
        result["files"] = [str(png), str(csv)]
    emit(result, as_json)


_BATCH_ROOT_ARG = typer.Argument(..., help="Campaign folder: experiment folders, each with "
                                 "an experiment.toml (docs/formats.md).")
_BATCH_OUT_OPT = typer.Option(..., "--out", help="Output folder (results, samples, budgets, "
                              "batch.json, experiments/).")
_WORKERS_OPT = typer.Option(None, "--workers", help="Local worker processes (default: one "
                            "per CPU; 1: in this process).")
_SCHEDULER_OPT = typer.Option(None, "--scheduler", help="Dask scheduler address "
                              "(tcp://host:8786; needs bondlab[dask]).")


@app.command("batch")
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


@app.command("compare")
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


@app.command("demo")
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


@app.command("design")
@command
def design(
    target: str = typer.Argument(..., help="Scene or mask TOML file, or a bundled name."),
    bow: float = typer.Option(None, "--bow", help="Bow height b, m (eq. II.17)."),
    waviness: str = typer.Option(None, "--waviness", help='Sinusoid "A,N": m, half periods '
                                 "(eq. II.18)."),
    Ea: float = typer.Option(None, "--Ea", help="Adhesion energy, J/m² (default: scene's)."),
    margin: str = typer.Option(None, "--margin", help="Bisect a margin: bow, Ea or depth."),
    out: Path = typer.Option(None, "--out", help="Write design.png and the tables (CSV, "
                             "Parquet) here."),
    as_json: bool = JsonOpt,
    screen_only: bool = typer.Option(False, "--screen-only", help="Skip the simulation."),
    dynamic: str = typer.Option("auto", help="Simulation model: auto (fidelity), 1d, 2d."),
    cells: float = typer.Option(3.0, help="Cells per adhesive zone in the simulation."),
):
    """Will this pattern bond? Static screen: Eac = Ea·wc/w against El (IV.15, IV.16)."""
    from bondlab.design.command import design as design_screen

    emit(design_screen(target, bow, waviness, Ea, margin, as_json, out, None, screen_only=
                       screen_only, dynamic=dynamic, cells_per_zone=cells), as_json)


# -- commands end --


def main() -> None:
    """Console-script entry point."""
    app(prog_name="bondlab")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
