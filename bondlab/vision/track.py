"""Bonding-front tracking on an IR sequence, and the front velocity (docs/physics.md §1).

Two stages, like trackpy's locate → link → analyse, each a plain function:

* :func:`track_fronts` — sequence → :class:`FrontTrack`: a tidy table with one row per
  frame and measuring line (``frame``, ``t_s``, ``line``, ``y_m``, ``x_m``, ``quality``),
  the optional whole-front contour, and a metadata record of every parameter used. The
  beam's long edges are found on the frames; measuring lines lie at ``(i+1)/(n+1)`` of the
  width (w/4, w/2, 3w/4 for three lines); on a beam with cavity stripes parallel to the
  propagation, one line is put on every bonded strip. Each line is followed with a
  temporal prior: the next position is searched between the last one and its
  extrapolation at the recent velocity (using timestamps), so bubbles left behind the
  front and fringes ahead of it are not taken for it.
* :func:`front_velocity` — :class:`FrontTrack` → :class:`VelocityResult`: per line the
  slope of x against the *timestamps* (never the frame index) over the steady window
  (:func:`bondlab.steady.fit_steady_velocity`: end of the initiation transient → the front
  leaves the field or stops), outliers removed against a running median, an uncertainty,
  and a status:

  ``steady``          a velocity was measured, and the front was steady within its ``u``
                      over the window (the slopes of the window's two halves agree within
                      3 standard uncertainties);
  ``drifting``        a velocity was measured, but its local value still changes
                      significantly (the halves' slopes differ by more than 3 combined
                      standard uncertainties) across the shortest window allowed (a front still
                      relaxing from the initiation transient when it leaves the field or
                      the recording ends): the velocity is the mean speed over the window,
                      ``u`` its uncertainty, ``drift_rel`` the relative change of speed
                      between the window's halves (the steady speed lies beyond);
  ``stopped``         the front came to rest (``stop_x_m``, ``stop_t_s``); the velocity of
                      the moving part is given when it was seen on enough frames;
  ``too_fast``        the front crossed the field in fewer than 3 frames (it was gone on a
                      later frame, or the bonded length jumped by half the field in one
                      interval): only a lower bound (``velocity_lower_bound_m_s``) is
                      given, no velocity;
  ``too_few_frames``  the front was seen on too few frames to fit a velocity (fewer than 3,
                      and not because it was too fast: a single-frame sequence, or a front
                      that entered just before the recording ended);
  ``no_front``        no front was seen.

Uncertainty of a line velocity (k = 1): ``u = sqrt(u_stat² + u_cal²)`` with
``u_stat² = max(u_fit, |v| σ_t / sqrt(Σ (t − t̄)²))² + u_lock²``. ``u_fit`` is the fit
standard error (position noise and timestamp jitter both show in the residuals), for
residuals with a lag-1 autocorrelation ρ > 0 (detection errors that persist over
consecutive frames: fringes, bubbles, shading) the exact AR(1) slope variance, about
``(1 + ρ)/(1 − ρ)`` times the white one (:func:`bondlab.steady.correlated_slope_u`), with
ρ measured on the residuals of all the lines together
(:func:`bondlab.steady.pooled_autocorrelation`: one camera, one front, one error
process; a line's own 24 residuals give ρ̂ ± 0.25, and the mean's ``u`` then over-covers,
see :func:`bondlab.steady.pooled_autocorrelation`); for
heavy-tailed residuals (a few frames misdetected far beyond the noise, as on a bubble) the
cluster-robust sandwich (:func:`bondlab.steady.heteroscedastic_slope_u`); for a
``drifting`` window it comes from the residuals about a cubic (the noise, not the
curvature); where the residuals are too few to measure ρ, it is scaled by the Student
factor ``sqrt(ν/(ν − 2))`` (:func:`bondlab.steady.student_factor`). It is floored by the
slope error that the timestamp jitter σ_t alone would
cause (σ_t: robust scatter of the intervals between consecutive frames / √2). ``u_lock``
is the pixel-locking term of a front that steps a near-integer number of pixels per frame
(:func:`_pixel_locking_u`, 0 otherwise). ``u_cal = |v| u(px_mm)/px_mm`` from the
calibration. The overall velocity is the mean over lines,
``u² = max(u_mean², u_jitter²) + u_cal²`` with ``u_mean² = Σ u_stat,i² / n²``, or
the scatter between lines ``s² / n`` when a χ² test at 95 % says the lines scatter more
than their ``u`` allow (errors of one line that its residuals miss); the timestamp-jitter
and calibration terms are common to all lines and not averaged down.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter, median_filter
from scipy.stats import chi2

from bondlab.errors import InputError
from bondlab.steady import (
    DRIFT_NOISE_DEGREE,
    fit_residuals,
    fit_steady_velocity,
    pooled_autocorrelation,
)
from bondlab.vision.front import FRONT_METHODS, front_contour, front_position, line_profile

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

#: Status of a velocity measurement.
STATUSES = ("steady", "drifting", "stopped", "too_fast", "too_few_frames", "no_front")
#: Drift test of the steady window: the slopes of its two halves must agree within this
#: many combined standard uncertainties (:func:`bondlab.steady.fit_steady_velocity`).
DRIFT_Z = 3.0
_FRONT_COLUMNS = ["frame", "t_s", "line", "y_m", "x_m", "quality"]


# -- geometry: beam edges, bonded strips, measuring lines -------------------------------


def beam_edges(image) -> tuple[int, int]:
    """Rows of the beam's long edges (half-open ``top, bottom``) on an oriented frame.

    Off-beam rows (holder, background) are darker than the beam; the beam is the longest
    run of rows whose mean is above the midpoint between the background and beam levels.
    A frame filled by the beam gives ``(0, rows)``.

    Parameters
    ----------
    image : array_like, 2D
        Frame with the front along +x (beam along x).

    Returns
    -------
    (int, int)

    Examples
    --------
    >>> img = np.full((50, 80), 100.0); img[10:40] = 900.0
    >>> beam_edges(img)
    (10, 40)
    """
    img = np.asarray(image, dtype=np.float64)
    if img.ndim != 2:
        raise InputError("beam_edges", "image", "a 2D frame", got=f"shape {img.shape}")
    rows = img.mean(axis=1)
    low, high = np.percentile(rows, 2), np.percentile(rows, 80)
    if high <= 0 or (high - low) < 0.25 * high:
        return 0, img.shape[0]
    above = rows > 0.5 * (low + high)
    runs = _runs(above)
    if not runs:
        return 0, img.shape[0]
    top, bottom = max(runs, key=lambda r: r[1] - r[0])
    return int(top), int(bottom)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open (start, stop) of every run of True."""
    padded = np.concatenate(([False], np.asarray(mask, bool), [False]))
    change = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(change[::2], change[1::2], strict=True)]


def bonded_strips(image, edges: tuple[int, int], *, min_rows: int = 3,
                  bonded_rel: float = 0.75) -> list[tuple[int, int]]:
    """Bonded strips of a beam with cavity stripes parallel to the propagation.

    On a frame where part of the beam is bonded (use the last one), a pixel is bonded when
    it is brighter than ``bonded_rel`` × the beam's bright level (99th percentile): a
    cavity never bonds, so its rows stay darker. Rows bonded over at least half as many
    columns as the best row form the strips.

    Parameters
    ----------
    image : array_like, 2D
        Oriented frame.
    edges : (top, bottom)
        Beam rows, from :func:`beam_edges`.
    min_rows : int, optional
        Narrower runs are ignored.
    bonded_rel : float, optional
        Bonded threshold relative to the bright level.

    Returns
    -------
    list of (row0, row1)
        Half-open row ranges; ``[edges]`` for a flat beam (or when nothing is bonded yet).

    Examples
    --------
    >>> img = np.full((60, 100), 500.0); img[:, :50] = 1000.0   # bonded left half
    >>> img[20:30, :50] = 550.0                                 # a cavity stripe
    >>> bonded_strips(img, (0, 60))
    [(0, 20), (30, 60)]
    """
    top, bottom = int(edges[0]), int(edges[1])
    beam = gaussian_filter(np.asarray(image, dtype=np.float64)[top:bottom], 1.5,
                           mode="nearest")
    bright = float(np.percentile(beam, 99))
    if bright <= 0:
        return [(top, bottom)]
    frac = (beam > bonded_rel * bright).mean(axis=1)
    if frac.max() < 0.03:
        return [(top, bottom)]
    runs = [(a + top, b + top) for a, b in _runs(frac >= 0.5 * frac.max())
            if b - a >= min_rows]
    covered = sum(b - a for a, b in runs)
    if len(runs) <= 1 or covered >= 0.95 * (bottom - top):
        return [(top, bottom)]
    return runs


def measuring_lines(strips: list[tuple[int, int]], n_lines: int = 3,
                    width_px: int | None = None) -> pd.DataFrame:
    """Rows and widths of the measuring lines.

    One strip (a flat beam): ``n_lines`` lines at ``top + round(w (i+1)/(n+1))`` (w/4,
    w/2, 3w/4 for three). Several strips (cavities): one line at the centre of each strip,
    as wide as the strip less 2 px on each side.

    Parameters
    ----------
    strips : list of (row0, row1)
        From :func:`bonded_strips`.
    n_lines : int, optional
        Lines on a flat beam.
    width_px : int, optional
        Rows averaged per line (default: w / (2 (n + 1)), at most 15, at least 1).

    Returns
    -------
    DataFrame
        ``line``, ``strip``, ``row``, ``width_px``.

    Examples
    --------
    >>> measuring_lines([(20, 180)], 3)["row"].tolist()
    [60, 100, 140]
    """
    if int(n_lines) < 1:
        raise InputError("--lines", "lines", "at least one measuring line", got=n_lines)
    records = []
    if len(strips) == 1:
        top, bottom = strips[0]
        w = bottom - top
        default = max(1, min(15, int(w / (2 * (n_lines + 1)))))
        width = default if width_px is None else max(1, int(width_px))
        for i in range(int(n_lines)):
            records.append((i, 0, int(top + round(w * (i + 1) / (n_lines + 1))), width))
    else:
        for s, (r0, r1) in enumerate(strips):
            width = max(1, min(r1 - r0 - 4, 15 if width_px is None else int(width_px)))
            records.append((s, s, int((r0 + r1 - 1) // 2), width))
    return pd.DataFrame(records, columns=["line", "strip", "row", "width_px"])


# -- tracking ---------------------------------------------------------------------------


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


class _LineFollower:
    """Temporal prior of one measuring line: where to search on the next frame."""

    def __init__(self, n_cols: int, sigma_px: float):
        self.t: list[float] = []
        self.x: list[float] = []
        self.n_cols = n_cols
        self.back = 3.0 * sigma_px + 2.0
        self.ahead_min = max(10.0, 6.0 * sigma_px)
        self.exited = False

    def window(self, t_s: float) -> tuple[tuple[float, float] | None, float | None, float]:
        """Search window, expected position (or None) and its tolerance at ``t_s``."""
        if not self.x:
            return None, None, 0.0
        x_last, t_last = self.x[-1], self.t[-1]
        if len(self.x) == 1:
            return (x_last - self.back, float(self.n_cols)), None, 0.0
        tt, xx = np.array(self.t[-6:]), np.array(self.x[-6:])
        slopes = np.diff(xx) / np.maximum(np.diff(tt), 1e-300)
        v = max(0.0, float(np.median(slopes)))  # robust: one bad position does not stall it
        dt = t_s - t_last
        x_pred = x_last + v * dt
        if x_pred - self.back > self.n_cols:
            self.exited = True
        tol = self.back + 0.3 * v * dt
        return (x_last - self.back, x_pred + max(self.ahead_min, 0.5 * v * dt + self.back)), (
            x_pred), tol

    def add(self, t_s: float, x_px: float) -> None:
        self.t.append(t_s)
        self.x.append(x_px)


def shading_profile(last_profile, bonded_level: float, *, min_fraction: float = 0.2,
                    clip: float = 3.0) -> np.ndarray:
    """Relative illumination along a measuring line, from the bonded part of the last frame.

    Behind the front the wafers are bonded (transmission 1), so the last frame's profile
    there is the illumination (lamp, vignetting) times a constant. A shading gradient
    ``I'(x)`` shifts an edge located by its gradient by about ``σ² I'/I`` (σ: the edge's
    width), a bias that changes with x and so biases the velocity (a few 1e-4 for 20 %
    corner vignetting on 10-px-wide edges). The tracked fronts never go past the last
    frame's, so dividing every profile by this illumination removes the bias where the
    front is seen.

    A parabola is fitted to the columns brighter than ``bonded_level`` (iteratively
    clipping darker outliers: bubbles, dust), normalised to 1 at their mean, and
    continued linearly beyond the fitted span; ones when fewer than ``min_fraction`` of
    the columns are bonded.

    Parameters
    ----------
    last_profile : ndarray
        Band-averaged profile of the last frame.
    bonded_level : float
        Threshold above which a column is bonded.
    min_fraction : float, optional
        Fewest bonded columns (fraction of the line) for a correction.
    clip : float, optional
        The correction stays within ``[1/clip, clip]``.

    Returns
    -------
    ndarray
        Divide the line's profiles by it.

    Examples
    --------
    >>> x = np.arange(200.0)
    >>> lamp = 1.0 - 0.2 * ((x - 100) / 100) ** 2
    >>> p = 1000.0 * lamp * np.where(x < 120, 1.0, 0.3)
    >>> s = shading_profile(p, 700.0)
    >>> bool(np.allclose(s[:120] / s[0], lamp[:120] / lamp[0], rtol=1e-9))
    True
    """
    p = np.asarray(last_profile, dtype=np.float64)
    n = p.size
    x = np.arange(n, dtype=np.float64)
    keep = p > bonded_level
    if keep.sum() < max(8, min_fraction * n):
        return np.ones(n)
    for _ in range(4):
        c = np.polyfit(x[keep], p[keep], 2)
        r = p - np.polyval(c, x)
        sigma = 1.4826 * float(np.median(np.abs(r[keep])))
        new = keep & (r > -4.0 * sigma - 1e-12)
        if new.sum() == keep.sum() or new.sum() < 8:
            break
        keep = new
    lo, hi = float(x[keep][0]), float(x[keep][-1])
    fit = np.polyval(c, np.clip(x, lo, hi))
    slope = np.polyval(np.polyder(c), np.clip(x, lo, hi))
    fit = fit + slope * (x - np.clip(x, lo, hi))  # linear continuation outside the span
    mean = float(np.mean(np.polyval(c, x[keep])))
    if not mean > 0:
        return np.ones(n)
    return np.clip(fit / mean, 1.0 / clip, clip)


def _beam_edge_variance(image, edges: tuple[int, int], half_width: int = 6) -> float:
    """Spread (px²) of the beam's long edges: optical blur σ² plus the pixel's 1/12.

    Each long edge is a step between the background and the beam, smoothed by the same
    blur and pixel integration as the front; the second moment of its derivative across
    ``2 half_width`` rows is that variance. 0 when no edge lies inside the frame.
    """
    img = np.asarray(image, dtype=np.float64)
    rows = img.mean(axis=1)
    out = []
    for edge, sign in ((edges[0], 1.0), (edges[1], -1.0)):
        k0, k1 = edge - half_width, edge + half_width
        if k0 < 0 or k1 >= rows.size or edges[1] - edges[0] < 2 * half_width + 2:
            continue
        d = sign * np.diff(rows[k0:k1 + 1])
        if not d.sum() > 0:
            continue
        y = np.arange(k0, k1) + 0.5
        m = float(np.sum(y * d) / d.sum())
        out.append(float(np.sum((y - m) ** 2 * d) / d.sum()))
    return float(np.clip(np.mean(out), 0.0, 25.0)) if out else 0.0


def _shading_blur_fix(point, spread2: float, dln_shade: np.ndarray):
    """Move a front found on a shading-divided profile by ``σ² (ln I)′`` (see
    :func:`shading_profile`): ``G_σ * (I T) / I ≈ T_σ + σ² (I′/I) T_σ′``, an edge shifted
    by ``−σ² I′/I``, which the velocity would see as a relative error ``σ² (ln I)″``."""
    if spread2 <= 0:
        return point
    from dataclasses import replace

    grad = float(np.interp(point.x_px, np.arange(dln_shade.size), dln_shade))
    return replace(point, x_px=point.x_px + spread2 * grad)


def _consensus_fix(points, profiles, rows, followers, locate) -> None:
    """Re-locate a line whose front lags far behind the other lines' (a particle bubble
    on the front took its place), expecting it where the others see the front.

    The front is nearly straight across the beam (tilt, bow: a few px between lines), so
    with at least one other line seeing it, a line more than ``back + 0.1 |Δrow|`` px
    behind their median is searched again with that median as the expected position (no
    plateau test: the bubble darkens it); the new point is kept only if found there.
    """
    xs = np.array([p.x_px if (p is not None and p.found) else np.nan for p in points])
    for i, (point, follower) in enumerate(zip(points, followers, strict=True)):
        if point is None or follower.exited:
            continue
        others = np.delete(xs, i)
        other_rows = np.delete(rows, i)
        ok = np.isfinite(others)
        if ok.sum() < 1:
            continue
        consensus = float(np.median(others[ok]))
        tol = follower.back + 0.1 * float(np.median(np.abs(other_rows[ok] - rows[i])))
        if point.found and point.x_px >= consensus - tol:
            continue
        profile, window = profiles[i]
        lo = consensus - tol if window is None else max(window[0], consensus - tol)
        retry = front_position(profile, search_px=(lo, consensus + tol), expect_px=consensus,
                               expect_tol_px=tol, expect_plateau=0.0, **locate)
        if retry.found and abs(retry.x_px - consensus) <= tol:
            points[i] = retry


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
        Front locator settings, see :func:`bondlab.vision.front.front_position`.
    contour : bool, optional
        Also locate the front on every beam row (for the front shape).
    calibration : Calibration or float, optional
        Pixel scale (a float: pixels per mm) overriding the sequence's.
    progress : callable, optional
        Called with the number of frames done.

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
    >>> tr = track_fronts(open_sequence(d, px_mm=10.0))
    >>> list(tr.fronts.columns), len(tr.fronts)
    (['frame', 't_s', 'line', 'y_m', 'x_m', 'quality'], 24)
    """
    if method not in FRONT_METHODS:
        raise InputError("--method", "method", f"one of {FRONT_METHODS}", got=method)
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
    edges = beam_edges(0.5 * (first.astype(np.float64) + last))
    strip_rows = bonded_strips(last, edges) if strips == "auto" else [edges]
    bonded_ref = 0.75 * float(np.percentile(last[edges[0]:edges[1]], 99))
    geometry = measuring_lines(strip_rows, lines, width_px)
    geometry["y_m"] = geometry["row"] / px_y
    n_cols = first.shape[1]
    followers = [_LineFollower(n_cols, sigma_px) for _ in range(len(geometry))]
    shading = [shading_profile(line_profile(last, line.row, line.width_px), bonded_ref)
               for line in geometry.itertuples(index=False)]
    # the blur acts on illumination × transmission: dividing by the illumination leaves
    # an edge shift −σ² (ln I)′ (σ²: blur + pixel variance, from the beam's long edges)
    spread2 = _beam_edge_variance(first, edges)
    dln_shade = [np.gradient(np.log(sh)) for sh in shading]
    times = np.asarray(sequence.times_s, dtype=np.float64)
    numbers = np.asarray(sequence.frame_numbers, dtype=np.int64)
    rows_out = []
    contour_parts = []
    bonded_fraction: list[list[float]] = []
    beam_rows = np.arange(edges[0], edges[1])
    in_strip = np.zeros(beam_rows.size, dtype=bool)
    for r0, r1 in strip_rows:
        in_strip[(beam_rows >= r0) & (beam_rows < r1)] = True
    for k in range(n):
        frame = first if k == 0 else (last if k == n - 1 else np.asarray(sequence[k]))
        t = float(times[k])
        locate = {"sigma_px": sigma_px, "method": method, "min_snr": min_snr,
                  "rel_strength": rel_strength, "min_contrast": min_contrast}
        profiles, points = [], []
        fractions = []
        for line, follower, shade in zip(geometry.itertuples(index=False), followers,
                                         shading, strict=True):
            window, expect, tol = follower.window(t)
            raw = line_profile(frame, line.row, line.width_px)
            profile = raw / shade
            point = None
            if not follower.exited:
                point = front_position(profile, search_px=window, expect_px=expect,
                                       expect_tol_px=tol, **locate)
            profiles.append((profile, window))
            fractions.append(float(np.mean(raw > bonded_ref)))
            points.append(point)
        bonded_fraction.append(fractions)
        _consensus_fix(points, profiles, geometry["row"].to_numpy(float), followers, locate)
        found = []
        for line, follower, point in zip(geometry.itertuples(index=False), followers, points,
                                         strict=True):
            if point is not None and point.found:
                point = _shading_blur_fix(point, spread2, dln_shade[int(line.line)])
                follower.add(t, point.x_px)
                found.append(point.x_px)
                rows_out.append((int(numbers[k]), t, int(line.line), float(line.y_m),
                                 point.x_px / px_x, point.quality))
            else:
                rows_out.append((int(numbers[k]), t, int(line.line), float(line.y_m),
                                 float("nan"), 0.0))
        if contour and found:
            spread = max(found) - min(found)
            margin = max(20.0, spread)
            x_rows = front_contour(
                frame, sigma_px=sigma_px, rows=edges, min_snr=min_snr,
                search_px=(min(found) - margin, max(found) + margin),
            )
            x_rows[~in_strip] = np.nan
            contour_parts.append(pd.DataFrame({
                "frame": int(numbers[k]), "t_s": t, "y_m": beam_rows / px_y,
                "x_m": x_rows / px_x,
            }))
        if progress is not None:
            progress(k + 1)
    fronts = pd.DataFrame(rows_out, columns=_FRONT_COLUMNS)
    contours = pd.concat(contour_parts, ignore_index=True) if contour_parts else (
        pd.DataFrame(columns=["frame", "t_s", "y_m", "x_m"]) if contour else None)
    interval = getattr(sequence, "frame_interval_s", None)
    metadata = {
        "source": str(getattr(sequence, "source", "")),
        "frames": n,
        "shape": list(first.shape),
        "dtype": str(first.dtype),
        "direction": getattr(sequence, "direction", "+x"),
        "roi": None if getattr(sequence, "roi", None) is None else list(sequence.roi),
        "calibration": cal_record,
        "px_per_m_x": px_x,
        "px_per_m_y": px_y,
        "beam_edges_px": list(edges),
        "strips_px": [list(s) for s in strip_rows],
        "lines": geometry[["line", "strip", "row", "width_px", "y_m"]].to_dict("records"),
        "n_lines": int(lines),
        "width_px": width_px,
        "strips": strips,
        "sigma_px": sigma_px,
        "method": method,
        "min_snr": min_snr,
        "rel_strength": rel_strength,
        "min_contrast": min_contrast,
        "contour": contour,
        "timestamps": getattr(getattr(sequence, "report", None), "source", None),
    }
    return FrontTrack(
        fronts=fronts, lines=geometry, contours=contours, frame_numbers=numbers,
        times_s=times, dropped_frames=list(getattr(sequence, "dropped_frames", [])),
        frame_interval_s=None if interval is None else float(interval),
        field_m=(0.0, (n_cols - 1) / px_x), px_per_m=(px_x, px_y), scale_u_rel=u_rel,
        reference_frame=first, metadata=metadata,
        bonded_fraction=np.array(bonded_fraction, dtype=np.float64),
    )


# -- velocity ---------------------------------------------------------------------------


@dataclass(frozen=True)
class LineVelocity:
    """Velocity of the front on one measuring line (SI units).

    Attributes
    ----------
    line : int
    y_m : float
        Line position across the beam.
    status : str
        One of :data:`STATUSES`.
    velocity_m_s, velocity_u_m_s : float or None
        Steady velocity and its standard uncertainty (None when not measurable).
    t_start_s, t_end_s : float or None
        Steady window.
    n_points : int
        Positions in the fit.
    frames_seen : int
        Frames on which the front was located.
    outliers : int
        Positions rejected as inconsistent with their neighbours (bubble, fringe).
    outlier_frames : tuple of int
        Their frame numbers.
    residual_rms_m : float or None
        RMS of the fit residuals.
    velocity_lower_bound_m_s : float or None
        ``too_fast`` only: the front moved at least this fast.
    stop_x_m, stop_t_s : float or None
        ``stopped`` only: where and from when the front rested.
    drift_rel : float or None
        Relative change of the local speed between the two halves of the window
        (``drifting`` when significant).
    """

    line: int
    y_m: float
    status: str
    velocity_m_s: float | None = None
    velocity_u_m_s: float | None = None
    t_start_s: float | None = None
    t_end_s: float | None = None
    n_points: int = 0
    frames_seen: int = 0
    outliers: int = 0
    residual_rms_m: float | None = None
    velocity_lower_bound_m_s: float | None = None
    stop_x_m: float | None = None
    stop_t_s: float | None = None
    outlier_frames: tuple = ()
    drift_rel: float | None = None
    frames_fitted: tuple = field(default=(), repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict (``frames_fitted`` left out)."""
        out = asdict(self)
        out.pop("frames_fitted")
        out["outlier_frames"] = list(self.outlier_frames)
        return out


@dataclass(frozen=True)
class VelocityResult:
    """Front velocity of a sequence: per line and overall (output of
    :func:`front_velocity`).

    Attributes
    ----------
    velocity_m_s, velocity_u_m_s : float or None
        Mean over the lines with a velocity, and its standard uncertainty.
    status : str
        ``no_front`` if no line saw a front; else ``too_fast`` if any line was
        ``too_fast``; else ``too_few_frames`` if every line that saw a front was; else
        ``stopped`` if every other line saw it stop; else ``drifting`` if any line's window drifted;
        else ``steady`` (see the module docstring). No velocity with ``too_fast`` and
        ``too_few_frames``.
    lines : list of LineVelocity
    frames_used : int
        Frames whose positions entered a velocity fit.
    dropped_frames : list of int
    velocity_lower_bound_m_s : float or None
        Largest lower bound over ``too_fast`` lines.
    stop_x_m, stop_t_s : float or None
        Mean stop position and earliest stop time over ``stopped`` lines.
    timestamp_jitter_s : float
        Estimated timestamp jitter σ_t.
    metadata : dict
        Tracking parameters plus the velocity settings.
    """

    velocity_m_s: float | None
    velocity_u_m_s: float | None
    status: str
    lines: list
    frames_used: int
    dropped_frames: list
    velocity_lower_bound_m_s: float | None = None
    stop_x_m: float | None = None
    stop_t_s: float | None = None
    timestamp_jitter_s: float = 0.0
    metadata: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict: SI units, unit-suffixed keys, ``lines`` as a list of dicts."""
        return {
            "velocity_m_s": self.velocity_m_s,
            "velocity_u_m_s": self.velocity_u_m_s,
            "status": self.status,
            "lines": [ln.to_dict() for ln in self.lines],
            "frames_used": self.frames_used,
            "dropped_frames": list(self.dropped_frames),
            "velocity_lower_bound_m_s": self.velocity_lower_bound_m_s,
            "stop_x_m": self.stop_x_m,
            "stop_t_s": self.stop_t_s,
            "timestamp_jitter_s": self.timestamp_jitter_s,
            "metadata": self.metadata,
        }


def _timestamp_jitter(frame_numbers: np.ndarray, times_s: np.ndarray) -> float:
    """Robust scatter of consecutive-frame intervals / √2 (σ of one timestamp)."""
    if frame_numbers.size < 4:
        return 0.0
    dn = np.diff(frame_numbers)
    dt = np.diff(times_s)[dn == 1]
    if dt.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(dt - np.median(dt))) / math.sqrt(2.0))


def _theil_sen_predict(tt: np.ndarray, xx: np.ndarray, t0: float) -> float:
    dt = tt[:, None] - tt[None, :]
    dx = xx[:, None] - xx[None, :]
    upper = np.triu(np.ones_like(dt, dtype=bool), 1) & (dt != 0)
    slope = float(np.median(dx[upper] / dt[upper])) if upper.any() else 0.0
    return float(np.median(xx - slope * tt)) + slope * t0


def _outliers(t: np.ndarray, x: np.ndarray, floor: float, side: int = 4) -> np.ndarray:
    """Positions inconsistent with the Theil–Sen lines through both their ``side`` previous
    and ``side`` next neighbours (one side at the ends of the record): a misdetection on a
    bubble or a fringe. A kink (the front stops) agrees with one side and is kept."""
    n = x.size
    if n < 5:
        return np.zeros(n, dtype=bool)
    resid = np.full(n, np.inf)
    for i in range(n):
        for lo, hi in ((max(i - side, 0), i), (i + 1, min(i + 1 + side, n))):
            if hi - lo >= 3:
                r = abs(x[i] - _theil_sen_predict(t[lo:hi], x[lo:hi], t[i]))
                resid[i] = min(resid[i], r)
    finite = np.isfinite(resid)
    sigma = 1.4826 * float(np.median(resid[finite])) if finite.any() else 0.0
    return finite & (resid > max(floor, 5.0 * sigma))


def _lower_bound(t, x, t_all, x_end, growth=None) -> float | None:
    """Lower bound of the speed of a front seen on fewer than 3 frames.

    The largest of: the mean speed between its sightings; the rest of the field crossed
    before the next frame (it was gone then); the bonded length grown between two
    consecutive frames (``growth``: (Δt, Δlength) pairs, for a front never caught)."""
    bounds = []
    if t.size >= 2 and t[-1] > t[0]:
        bounds.append((x[-1] - x[0]) / (t[-1] - t[0]))
    later = t_all[t_all > t[-1]] if t.size else t_all[:0]
    if t.size and later.size:  # gone on the next frame: it crossed the rest of the field
        bounds.append((x_end - x[-1]) / (later[0] - t[-1]))
    if growth is not None:
        bounds.extend(dl / dt for dt, dl in growth if dt > 0)
    bounds = [b for b in bounds if b > 0]
    return float(max(bounds)) if bounds else None


def _pixel_locking_u(x_m: np.ndarray, m_per_px: float, t_s: np.ndarray,
                     degree: int = 2) -> float:
    """Slope uncertainty from the sub-pixel locator error when it cannot average out.

    A sub-pixel locator has an error ``b(φ)`` that depends on where the edge falls between
    pixels (φ: the sub-pixel phase; pixel locking). When the front moves a near-integer
    number of pixels per frame the phase creeps through less than one pixel over the
    window: ``b`` then varies slowly and smoothly in time, the residuals look like a
    gentle curve (not noise) and the error enters the slope, up to ``~(b_end − b_start)/T``.
    The phase sweep ``S = |Σ w_i|`` (``w_i``: the frame-to-frame steps less their nearest
    integers) tells: for ``S < 1`` the slope error ``√2 · rms / T`` is added (rms: of the
    residuals about a parabola, the scale of ``b`` without a drift's curvature; T: the
    window); 0 otherwise.

    The whole RMS is taken, white part included. Taking only its smooth part (variance
    less the white part that first differences measure) was tried: at 4 % noise it
    lifts the 3-line mean's pull std from 0.77 to 0.81 (the term fires on the 8–9 % of
    lines whose steps happen to be near-integer, and there the RMS is the noise), but at
    "8-bit, noise 1 %" it drops coverage (0.90 → 1.14 at 160 recordings, 1.34 at 40; per
    line 0.90 → 1.00): there the locking error is common to the lines (one front, one
    sub-pixel phase), which the mean's ``Σ u_i²/n²`` averages down as if independent;
    the whole RMS happens to cover that. The right model (the lines' common residual
    part as a term not averaged down) is not done yet.
    """
    if x_m.size < 4:
        return 0.0
    d = t_s - t_s.mean()
    degree = min(degree, x_m.size - 2)
    rms_m = float(np.sqrt(np.mean((x_m - np.polyval(np.polyfit(d, x_m, degree), d)) ** 2)))
    steps = np.diff(x_m) / m_per_px
    sweep = abs(float(np.sum(steps - np.round(steps))))
    span = float(t_s[-1] - t_s[0])
    if sweep >= 1.0 or span <= 0:
        return 0.0
    return math.sqrt(2.0) * rms_m / span


def _line_velocity(line, y_m, t, x, t_all, frames, *, x_end, m_per_px, window, tol_rel,
                   jitter_s, scale_u_rel, fraction=None, rho=None,
                   residuals=None) -> LineVelocity:
    seen = np.isfinite(x)
    t, x, frames = t[seen], x[seen], frames[seen]
    n_seen = int(t.size)
    growth = None
    if fraction is not None and fraction.size >= 2:
        # bonded length swept between consecutive frames; a jump of half the field or
        # more in one interval is a front too fast to be caught
        jumps = np.diff(fraction) * x_end
        growth = [(dt, dl) for dt, dl in zip(np.diff(t_all), jumps, strict=True)
                  if dl > 0.5 * x_end]
    if n_seen == 0:
        if growth:
            return LineVelocity(line, y_m, "too_fast",
                                velocity_lower_bound_m_s=_lower_bound(t, x, t_all, x_end,
                                                                      growth))
        return LineVelocity(line, y_m, "no_front")
    if n_seen < 3:
        # too fast only if it was gone on a later frame (it crossed the rest of the field
        # in one interval) or swept half the field in one; otherwise the recording simply
        # holds too few frames of it (a single frame, a front entering at the very end)
        gone_later = bool(np.any(t_all > t[-1]))
        if gone_later or growth:
            return LineVelocity(line, y_m, "too_fast", frames_seen=n_seen,
                                velocity_lower_bound_m_s=_lower_bound(t, x, t_all, x_end,
                                                                      growth))
        return LineVelocity(line, y_m, "too_few_frames", frames_seen=n_seen)
    bad = _outliers(t, x, 3.0 * m_per_px)
    outlier_frames = tuple(int(f) for f in frames[bad])
    t, x, frames = t[~bad], x[~bad], frames[~bad]
    n_out = int(bad.sum())
    # stopped: a trailing block of >= 3 positions at rest, where a moving front would
    # clearly have advanced
    resid_sigma = 0.0
    if x.size >= 5:
        r = x - median_filter(x, size=5, mode="nearest")
        resid_sigma = 1.4826 * float(np.median(np.abs(r)))
    tol = max(1.5 * m_per_px, 4.0 * resid_sigma)
    x_final = float(np.median(x[-3:]))
    k_stop = x.size
    while k_stop > 0 and abs(x[k_stop - 1] - x_final) <= tol:
        k_stop -= 1
    stopped = False
    if x.size - k_stop >= 3:
        if k_stop < 2:
            stopped = True
        else:
            v_move = (x[k_stop - 1] - x[0]) / max(t[k_stop - 1] - t[0], 1e-300)
            stopped = v_move * (t[-1] - t[k_stop]) > 4.0 * tol
    stop_x = stop_t = None
    if stopped:
        stop_x, stop_t = x_final, float(t[k_stop])
        t, x, frames = t[:k_stop], x[:k_stop], frames[:k_stop]
    if t.size < 3:
        return LineVelocity(line, y_m, "stopped" if stopped else "too_few_frames",
                            frames_seen=n_seen, outliers=n_out, stop_x_m=stop_x,
                            stop_t_s=stop_t, outlier_frames=outlier_frames)
    if t.size >= 8:
        fit = fit_steady_velocity(t, x, window, tol_rel=tol_rel, min_points=5,
                                  source=f"line {line}", correlated=True,
                                  drift_z=DRIFT_Z, rho=rho)
    else:
        win = (float(t[0]), float(t[-1])) if isinstance(window, str) else window
        fit = fit_steady_velocity(t, x, win, tol_rel=tol_rel, min_points=3,
                                  source=f"line {line}", correlated=True,
                                  drift_z=DRIFT_Z, rho=rho)
    if residuals is not None:
        part = fit_residuals(t, x, fit)
        if part is not None:
            residuals.append(part)
    status = "stopped" if stopped else ("drifting" if fit.drifting else "steady")
    v = fit.velocity_m_s
    sel = (t >= fit.t_start_s) & (t <= fit.t_end_s)
    ts = t[sel]
    sxx = float(np.sum((ts - ts.mean()) ** 2))
    u_jitter = abs(v) * jitter_s / math.sqrt(sxx) if sxx > 0 else 0.0
    u_stat = math.hypot(max(fit.velocity_u_m_s, u_jitter),
                        _pixel_locking_u(x[sel], m_per_px, ts,
                                         DRIFT_NOISE_DEGREE if fit.drifting else 2))
    u = math.hypot(u_stat, abs(v) * scale_u_rel)
    return LineVelocity(
        line, y_m, status, velocity_m_s=v, velocity_u_m_s=u, t_start_s=fit.t_start_s,
        t_end_s=fit.t_end_s, n_points=fit.n_points, frames_seen=n_seen, outliers=n_out,
        residual_rms_m=fit.residual_rms_m, stop_x_m=stop_x, stop_t_s=stop_t,
        outlier_frames=outlier_frames, drift_rel=fit.drift_rel,
        frames_fitted=tuple(int(f) for f in frames[sel]),
    )


def _mean_u2(u_lines: np.ndarray, scatter2: float, level: float = 0.95) -> float:
    """Variance of the mean of the line velocities.

    ``Σ u_i² / n²`` when the lines are independent and their ``u_i`` right; the scatter
    between lines ``s² / n`` instead when it is larger than they allow: ``s² / (Σ u_i² / n)``
    is χ²(n − 1)/(n − 1) for calibrated lines, so the scatter is used when the ratio exceeds
    its ``level`` quantile (a line error that the line's residuals miss: a bubble row,
    a misdetection).
    """
    n = u_lines.size
    independent = float(np.sum(u_lines**2)) / n**2
    if n < 2 or independent <= 0:
        return max(independent, scatter2)
    ratio = scatter2 / independent
    return scatter2 if ratio > chi2.ppf(level, n - 1) / (n - 1) else independent


def _jitter_slope_u(v: float, jitter_s: float, track: FrontTrack, lines) -> float:
    """Slope uncertainty that the timestamp jitter alone causes, ``|v| σ_t / √Σ(t − t̄)²``,
    over the frames every line fitted (the smallest such Σ, the least favourable)."""
    if jitter_s <= 0:
        return 0.0
    time_of = dict(zip(track.frame_numbers.tolist(), track.times_s.tolist(), strict=True))
    sxx = []
    for ln in lines:
        t = np.array([time_of[f] for f in ln.frames_fitted if f in time_of])
        if t.size >= 2:
            sxx.append(float(np.sum((t - t.mean()) ** 2)))
    return v * jitter_s / math.sqrt(min(sxx)) if sxx and min(sxx) > 0 else 0.0


def _overall_status(lines: list[LineVelocity]) -> str:
    """Status of a sequence from its lines' (see :attr:`VelocityResult.status`)."""
    seen = [ln.status for ln in lines if ln.status != "no_front"]
    if not seen:
        return "no_front"
    if "too_fast" in seen:
        return "too_fast"
    measured = [ln.status for ln in lines if ln.status not in ("no_front", "too_few_frames")]
    if not measured:
        return "too_few_frames"
    if all(s == "stopped" for s in measured):
        return "stopped"
    return "drifting" if "drifting" in seen else "steady"


def front_velocity(track: FrontTrack, *, window="auto", tol_rel: float = 0.03) -> VelocityResult:
    """Front velocity per line and overall, from the timestamps.

    Parameters
    ----------
    track : FrontTrack
        From :func:`track_fronts`.
    window : "auto", "thesis" or (t0, t1), optional
        Steady window (see :func:`bondlab.steady.fit_steady_velocity`); "auto" starts at
        the end of the initiation transient and ends where the front leaves the field or
        stops.
    tol_rel : float, optional
        Relative band that defines "steady".

    Returns
    -------
    VelocityResult

    Examples
    --------
    >>> import tempfile
    >>> from bondlab.io import open_sequence
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> d = tempfile.mkdtemp()
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=12, supersample=1,
    ...                              velocity_m_s=0.01), d)
    >>> res = front_velocity(track_fronts(open_sequence(d, px_mm=10.0)))
    >>> res.status, round(res.velocity_m_s * 1e3, 1)
    ('steady', 10.0)
    """
    fronts = track.fronts
    m_per_px = 1.0 / track.px_per_m[0]
    jitter = _timestamp_jitter(track.frame_numbers, track.times_s)
    calls = []
    for geom in track.lines.itertuples(index=True):
        d = fronts[fronts["line"] == geom.line].sort_values("t_s")
        calls.append(((int(geom.line), float(geom.y_m), d["t_s"].to_numpy(float),
                       d["x_m"].to_numpy(float), track.times_s,
                       d["frame"].to_numpy(np.int64)), {
            "x_end": track.field_m[1], "m_per_px": m_per_px, "window": window,
            "tol_rel": tol_rel, "jitter_s": jitter, "scale_u_rel": track.scale_u_rel,
            "fraction": None if track.bonded_fraction is None
            or track.bonded_fraction.size == 0
            else track.bonded_fraction[:, int(geom.Index)]}))
    # the lines' detection errors are one process: their residuals' lag-1
    # autocorrelation is measured on all of them together, then each line's u redone
    # with it (window, velocity and status do not depend on it)
    residuals: list = []
    per_line = [_line_velocity(*a, **k, residuals=residuals) for a, k in calls]
    rho = pooled_autocorrelation(residuals)
    if rho is not None and len(residuals) > 1:
        per_line = [_line_velocity(*a, **k, rho=rho) if ln.velocity_m_s is not None else ln
                    for (a, k), ln in zip(calls, per_line, strict=True)]
    with_v = [ln for ln in per_line if ln.velocity_m_s is not None]
    v = u = None
    if with_v:
        vs = np.array([ln.velocity_m_s for ln in with_v])
        us = np.array([ln.velocity_u_m_s for ln in with_v])
        u_cal = np.abs(vs) * track.scale_u_rel   # common to every line: not averaged down
        u_stat = np.sqrt(np.maximum(us**2 - u_cal**2, 0.0))
        v = float(vs.mean())
        scatter2 = float(np.var(vs, ddof=1)) / vs.size if vs.size > 1 else 0.0
        # the timestamps are the same for every line: their jitter is not averaged down
        u_jit = _jitter_slope_u(abs(v), jitter, track, with_v)
        u = math.sqrt(max(_mean_u2(u_stat, scatter2), u_jit**2)
                      + (abs(v) * track.scale_u_rel) ** 2)
    status = _overall_status(per_line)
    bounds = [ln.velocity_lower_bound_m_s for ln in per_line
              if ln.velocity_lower_bound_m_s is not None]
    stops = [ln for ln in per_line if ln.status == "stopped"]
    if status in ("too_fast", "too_few_frames"):
        v = u = None
    frames_used = len({f for ln in per_line for f in ln.frames_fitted})
    metadata = dict(track.metadata)
    metadata.update({"window": window if isinstance(window, str) else list(window),
                     "tol_rel": tol_rel})
    return VelocityResult(
        velocity_m_s=v, velocity_u_m_s=u, status=status, lines=per_line,
        frames_used=frames_used, dropped_frames=list(track.dropped_frames),
        velocity_lower_bound_m_s=max(bounds) if bounds else None,
        stop_x_m=float(np.mean([s.stop_x_m for s in stops])) if stops else None,
        stop_t_s=float(min(s.stop_t_s for s in stops)) if stops else None,
        timestamp_jitter_s=jitter, metadata=metadata,
    )
