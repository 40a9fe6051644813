"""``bondlab track`` (offline and ``--watch``) and ``bondlab info``: image sequences."""

from __future__ import annotations

from pathlib import Path

import typer

from bondlab._validate import finite_number
from bondlab.cli._app import command, emit, parse_window, renamed_option
from bondlab.errors import InputError

_TRACK_SEQ_ARG = typer.Argument(..., help="Sequence folder, multi-page TIFF or AVI.")
_TRACK_CALIB_OPT = typer.Option(None, "--calib", help="Calibration image of a disk.")
_TRACK_OUT_OPT = typer.Option(None, "--out", help="Write fronts (CSV, Parquet), "
                              "chronograph.png and velocity.png here.")


#: ``track``'s own fields → flags (bondlab.vision.track names the argument; ``method`` is
#: ``--budget`` in ``energy``).
_TRACK_FLAGS = {"method": "--method", "width_px": "--width-px", "direction": "--direction",
                "roi": "--roi", "window": "--window"}


@command(flags=_TRACK_FLAGS)
def track(
    seq: Path = _TRACK_SEQ_ARG,
    mm_per_px: float | None = typer.Option(
        None, "--mm-per-px", help="Pixel size (mm per pixel), as for `bondlab lc`."),
    px_mm: float | None = typer.Option(
        None, "--px-mm", hidden=True, help="Deprecated spelling of --mm-per-px."),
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

    mm_per_px, scale_flag = renamed_option("--mm-per-px", mm_per_px, "--px-mm", px_mm,
                                           "mm_per_px")
    if (mm_per_px is None) == (calib is None):
        raise InputError(f"{scale_flag}/--calib", "scale", f"exactly one of {scale_flag} and "
                         "--calib", "both" if mm_per_px is not None else "neither")
    if calib is not None:
        if diameter_mm is None:
            raise InputError("--diameter-mm", "diameter_mm", "the disk diameter with --calib")
        cal = calibrate_disk_file(calib, diameter_mm)
    else:
        mm_per_px = finite_number(mm_per_px, scale_flag, "mm_per_px", positive=True,
                                  expected="a positive pixel size in mm per pixel")
        cal = manual_calibration(mm_per_px_x=mm_per_px, source=scale_flag)
    velocity_window = parse_window(window)  # refused before any tracking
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
    with open_sequence(seq, fps=fps, roi=roi_box, direction=direction,
                       px_per_mm=cal) as sequence:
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

