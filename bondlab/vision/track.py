"""Bonding-front tracking on an IR sequence: the frame loop (docs/physics.md §1).

The tracker is four stages, like trackpy's locate → link → analyse, each a module of
plain functions: :mod:`~bondlab.vision.geometry` (beam edges, bonded strips, measuring
lines, found once per sequence), :mod:`~bondlab.vision.locate` (one frame → its fronts),
this module (the frame loop) and :mod:`~bondlab.vision.velocity` (steady window, line
velocity, uncertainty). Every public name of those stages stays importable from here.

:func:`track_fronts` — sequence → :class:`FrontTrack`: a tidy table with one row per
frame and measuring line (``frame``, ``t_s``, ``line``, ``y_m``, ``x_m``, ``quality``),
the optional whole-front contour, and a metadata record of every parameter used. The
beam's long edges are found on the frames; measuring lines lie at ``(i+1)/(n+1)`` of the
width (w/4, w/2, 3w/4 for three lines); on a beam with cavity stripes parallel to the
propagation, one line is put on every bonded strip. Each line is followed with a
temporal prior: the next position is searched between the last one and its
extrapolation at the recent velocity (using timestamps), so bubbles left behind the
front and fringes ahead of it are not taken for it. The velocity statuses
(:data:`STATUSES`) are described in :mod:`bondlab.vision.velocity`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bondlab.errors import InputError
from bondlab.steady import fit_steady_velocity  # noqa: F401  (the old home's names)
from bondlab.vision.front import FRONT_METHODS, LocatorSettings, line_profile
from bondlab.vision.geometry import (
    _beam_edge_variance,
    beam_edges,
    bonded_strips,
    measuring_lines,
    shading_profile,
)
from bondlab.vision.locate import (  # noqa: F401  (_consensus_fix, _LineFollower: live)
    LineSet,
    _consensus_fix,
    _LineFollower,
    front_contour,
)
from bondlab.vision.velocity import (
    DRIFT_Z,  # noqa: F401  (importable from its old home)
    STATUSES,
    LineVelocity,
    VelocityResult,
    front_velocity,
)

__all__ = [
    "STATUSES",
    "FrontTrack",
    "LineVelocity",
    "VelocityResult",
    "beam_edges",
    "bonded_strips",
    "front_velocity",
    "measuring_lines",
    "shading_profile",
    "track_fronts",
]

_FRONT_COLUMNS = ["frame", "t_s", "line", "y_m", "x_m", "quality"]


@dataclass
class FrontTrack:
    """Front positions on every frame and line of a sequence (output of
    :func:`track_fronts`).

    Attributes
    ----------
    fronts : DataFrame
        ``frame`` (camera number), ``t_s`` (timestamp), ``line``, ``y_m``, ``x_m`` (NaN
        where no front), ``quality`` (edge contrast, 0 where none).
    lines : DataFrame
        ``line``, ``strip``, ``row``, ``width_px``, ``y_m``.
    contours : DataFrame or None
        Whole front per frame: ``frame``, ``t_s``, ``y_m``, ``x_m``.
    frame_numbers, times_s : ndarray
        Frames tracked and their timestamps.
    dropped_frames : list of int
        Camera frames missing from the sequence.
    frame_interval_s : float or None
        Median interval between consecutive frames.
    field_m : (float, float)
        x of the first and last pixel column (m): the field of view along the beam.
    px_per_m : (float, float)
        Scale along x and y.
    scale_u_rel : float
        Relative standard uncertainty of the x scale.
    reference_frame : ndarray
        The first frame (oriented), for the chronograph.
    metadata : dict
        Every parameter used, the calibration, beam edges and strips.
    bonded_fraction : ndarray or None
        (frames, lines): fraction of each line brighter than 75 % of the bonded level of
        the last frame — how much of the field is bonded, even when no front is seen.
    """

    fronts: pd.DataFrame
    lines: pd.DataFrame
    contours: pd.DataFrame | None
    frame_numbers: np.ndarray
    times_s: np.ndarray
    dropped_frames: list
    frame_interval_s: float | None
    field_m: tuple[float, float]
    px_per_m: tuple[float, float]
    scale_u_rel: float
    reference_frame: np.ndarray = field(repr=False)
    metadata: dict = field(default_factory=dict)
    bonded_fraction: np.ndarray | None = field(default=None, repr=False)


def _scale(sequence, calibration) -> tuple[float, float, float, dict | None]:
    """Pixels per metre (x, y), relative scale uncertainty, calibration record."""
    record = None
    u_rel = 0.0
    if calibration is None:
        px_x, px_y = getattr(sequence, "px_mm_x", None), getattr(sequence, "px_mm_y", None)
        cal = getattr(sequence, "calibration", None)
        if cal is not None:
            record = cal.to_dict()
            along_y = getattr(sequence, "direction", "+x") in ("+y", "-y")
            px, u = (cal.px_mm_y, cal.u_y) if along_y else (cal.px_mm_x, cal.u_x)
            u_rel = u / px if px else 0.0
    elif hasattr(calibration, "px_mm_x"):
        px_x, px_y = calibration.px_mm_x, calibration.px_mm_y
        u_x = calibration.u_x
        if getattr(sequence, "direction", "+x") in ("+y", "-y"):
            px_x, px_y, u_x = px_y, px_x, calibration.u_y
        record = calibration.to_dict()
        u_rel = u_x / px_x if px_x else 0.0
    else:
        px_x = px_y = float(calibration)
    if px_x is None or not (math.isfinite(px_x) and px_x > 0):
        raise InputError(getattr(sequence, "source", "sequence"), "px_mm",
                         "a pixel scale (--px-mm or --calib IMG --diameter-mm D)", got=px_x)
    px_y = px_x if px_y is None else px_y
    if record is None:
        record = {"px_mm_x": float(px_x), "px_mm_y": float(px_y), "u_x": 0.0, "u_y": 0.0,
                  "method": "manual", "source": "px_mm"}
    return float(px_x) * 1e3, float(px_y) * 1e3, float(u_rel), record


@dataclass
class _SetUp:
    """What :func:`track_fronts` finds once per sequence (first and last frames)."""

    edges: tuple[int, int]
    strip_rows: list
    bonded_ref: float
    geometry: pd.DataFrame
    lineset: LineSet


def _set_up(first, last, *, strips, lines, width_px, px_y, settings) -> _SetUp:
    """Beam edges, strips, measuring lines, their illumination and the blur variance."""
    edges = beam_edges(0.5 * (first.astype(np.float64) + last))
    strip_rows = bonded_strips(last, edges) if strips == "auto" else [edges]
    bonded_ref = 0.75 * float(np.percentile(last[edges[0]:edges[1]], 99))
    geometry = measuring_lines(strip_rows, lines, width_px)
    geometry["y_m"] = geometry["row"] / px_y
    shading = [shading_profile(line_profile(last, line.row, line.width_px), bonded_ref)
               for line in geometry.itertuples(index=False)]
    # the blur acts on illumination × transmission: dividing by the illumination leaves
    # an edge shift −σ² (ln I)′ (σ²: blur + pixel variance, from the beam's long edges)
    spread2 = _beam_edge_variance(first, edges)
    lineset = LineSet(geometry, first.shape, settings, shading=np.stack(shading),
                      spread2=spread2)
    return _SetUp(edges, strip_rows, bonded_ref, geometry, lineset)


def _contour_part(frame, found, setup: _SetUp, in_strip, settings, number, t_s, px):
    """The whole front of one frame, searched near the lines' fronts, as table rows."""
    spread = max(found) - min(found)
    margin = max(20.0, spread)
    x_rows = front_contour(frame, sigma_px=settings.sigma_px, rows=setup.edges,
                           min_snr=settings.min_snr,
                           search_px=(min(found) - margin, max(found) + margin))
    x_rows[~in_strip] = np.nan
    beam_rows = np.arange(setup.edges[0], setup.edges[1])
    return pd.DataFrame({"frame": number, "t_s": t_s, "y_m": beam_rows / px[1],
                         "x_m": x_rows / px[0]})


def _frame_loop(sequence, first, last, setup: _SetUp, settings, px, contour, progress):
    """Locate every frame: the fronts rows, the bonded fractions, the contour parts."""
    n = len(sequence)
    times = np.asarray(sequence.times_s, dtype=np.float64)
    numbers = np.asarray(sequence.frame_numbers, dtype=np.int64)
    lines = [(int(ln), float(y)) for ln, y in zip(setup.geometry["line"],
                                                  setup.geometry["y_m"], strict=True)]
    beam_rows = np.arange(setup.edges[0], setup.edges[1])
    in_strip = np.zeros(beam_rows.size, dtype=bool)
    for r0, r1 in setup.strip_rows:
        in_strip[(beam_rows >= r0) & (beam_rows < r1)] = True
    rows_out, fractions, parts = [], [], []
    nan = float("nan")
    for k in range(n):
        frame = first if k == 0 else (last if k == n - 1 else np.asarray(sequence[k]))
        t, number = float(times[k]), int(numbers[k])
        points, raw = setup.lineset.locate(frame, t)
        fractions.append((raw > setup.bonded_ref).mean(axis=1).tolist())
        found = []
        for (line, y_m), point in zip(lines, points, strict=True):
            if point.found:
                found.append(point.x_px)
                rows_out.append((number, t, line, y_m, point.x_px / px[0], point.quality))
            else:
                rows_out.append((number, t, line, y_m, nan, 0.0))
        if contour and found:
            parts.append(_contour_part(frame, found, setup, in_strip, settings, number, t,
                                       px))
        if progress is not None:
            progress(k + 1)
    return rows_out, fractions, parts, times, numbers


def _metadata(sequence, first, setup: _SetUp, cal_record, px, settings, options) -> dict:
    """The record of every parameter a tracking used."""
    return {
        "source": str(getattr(sequence, "source", "")),
        "frames": len(sequence),
        "shape": list(first.shape),
        "dtype": str(first.dtype),
        "direction": getattr(sequence, "direction", "+x"),
        "roi": None if getattr(sequence, "roi", None) is None else list(sequence.roi),
        "calibration": cal_record,
        "px_per_m_x": px[0],
        "px_per_m_y": px[1],
        "beam_edges_px": list(setup.edges),
        "strips_px": [list(s) for s in setup.strip_rows],
        "lines": setup.geometry[["line", "strip", "row", "width_px", "y_m"]].to_dict(
            "records"),
        "n_lines": int(options["lines"]),
        "width_px": options["width_px"],
        "strips": options["strips"],
        "sigma_px": settings.sigma_px,
        "method": settings.method,
        "min_snr": settings.min_snr,
        "rel_strength": settings.rel_strength,
        "min_contrast": settings.min_contrast,
        "contour": options["contour"],
        "timestamps": getattr(getattr(sequence, "report", None), "source", None),
    }


def track_fronts(
    sequence,
    *,
    lines: int = 3,
    width_px: int | None = None,
    strips: str = "auto",
    sigma_px: float = 2.0,
    method: str = "peak",
    min_snr: float = 6.0,
    rel_strength: float = 0.4,
    min_contrast: float = 0.1,
    contour: bool = False,
    calibration=None,
    progress=None,
    locator: LocatorSettings | None = None,
) -> FrontTrack:
    """Track the bonding front on every frame of a sequence.

    Parameters
    ----------
    sequence : bondlab.io.Sequence
        Oriented frames (front along +x), timestamps and pixel scale (``px_mm``). Any
        object with ``len``, integer indexing, ``times_s`` and ``frame_numbers`` works.
    lines : int, optional
        Measuring lines on a flat beam (3: w/4, w/2, 3w/4).
    width_px : int, optional
        Rows averaged per line (default: see :func:`measuring_lines`).
    strips : {"auto", "off"}, optional
        ``"auto"``: one line per bonded strip when cavity stripes are found.
    sigma_px, method, min_snr, rel_strength, min_contrast
        Front locator settings, see :class:`~bondlab.vision.front.LocatorSettings`.
    contour : bool, optional
        Also locate the front on every beam row (for the front shape).
    calibration : Calibration or float, optional
        Pixel scale (a float: pixels per mm) overriding the sequence's.
    progress : callable, optional
        Called with the number of frames done.
    locator : LocatorSettings, optional
        All the locator settings in one record; when given, it replaces ``sigma_px``,
        ``method``, ``min_snr``, ``rel_strength`` and ``min_contrast``.

    Returns
    -------
    FrontTrack

    Raises
    ------
    InputError
        No pixel scale, an empty sequence, bad options.

    Examples
    --------
    >>> import tempfile
    >>> from bondlab.io import open_sequence
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> d = tempfile.mkdtemp()
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=8, supersample=1), d)
    >>> tr = track_fronts(open_sequence(d, px_per_mm=10.0))
    >>> list(tr.fronts.columns), len(tr.fronts)
    (['frame', 't_s', 'line', 'y_m', 'x_m', 'quality'], 24)
    """
    if locator is None:
        if method not in FRONT_METHODS:
            raise InputError("--method", "method", f"one of {FRONT_METHODS}", got=method)
        locator = LocatorSettings(sigma_px=sigma_px, method=method, min_snr=min_snr,
                                  rel_strength=rel_strength, min_contrast=min_contrast)
    if strips not in ("auto", "off"):
        raise InputError("--strips", "strips", '"auto" or "off"', got=strips)
    n = len(sequence)
    if n == 0:
        raise InputError(getattr(sequence, "source", "sequence"), "frames", "at least one")
    px_x, px_y, u_rel, cal_record = _scale(sequence, calibration)
    first = np.asarray(sequence[0])
    last = np.asarray(sequence[n - 1]) if n > 1 else first
    if first.ndim != 2:
        raise InputError("track", "frame", "2D grayscale frames", got=first.shape)
    setup = _set_up(first, last, strips=strips, lines=lines, width_px=width_px, px_y=px_y,
                    settings=locator)
    rows_out, fractions, parts, times, numbers = _frame_loop(
        sequence, first, last, setup, locator, (px_x, px_y), contour, progress)
    contours = pd.concat(parts, ignore_index=True) if parts else (
        pd.DataFrame(columns=["frame", "t_s", "y_m", "x_m"]) if contour else None)
    interval = getattr(sequence, "frame_interval_s", None)
    options = {"lines": lines, "width_px": width_px, "strips": strips, "contour": contour}
    return FrontTrack(
        fronts=pd.DataFrame(rows_out, columns=_FRONT_COLUMNS), lines=setup.geometry,
        contours=contours, frame_numbers=numbers, times_s=times,
        dropped_frames=list(getattr(sequence, "dropped_frames", [])),
        frame_interval_s=None if interval is None else float(interval),
        field_m=(0.0, (first.shape[1] - 1) / px_x), px_per_m=(px_x, px_y),
        scale_u_rel=u_rel, reference_frame=first,
        metadata=_metadata(sequence, first, setup, cal_record, (px_x, px_y), locator,
                           options),
        bonded_fraction=np.array(fractions, dtype=np.float64),
    )
