"""One frame → its fronts (docs/physics.md §1), the second stage of the tracker
(:mod:`~bondlab.vision.geometry` → locate → :mod:`~bondlab.vision.track` →
:mod:`~bondlab.vision.velocity`), like trackpy's ``locate``.

* :func:`locate` — the front on each measuring line of one frame, without a temporal
  prior (a quick look at one image);
* :class:`LineSet` — the same for every frame of a sequence, with the set-up done once:
  the band rows of the lines, their illumination (:func:`~bondlab.vision.geometry.
  shading_profile`) and blur correction, the Gaussian weights, and one temporal prior per
  line (:class:`_LineFollower`). All lines of a frame are sampled and filtered in one
  call; only the measuring lines' bands are read, never the whole frame;
* :func:`front_contour` — the front on every row of a frame (its shape).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import cast

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter1d

from bondlab.errors import InputError
from bondlab.vision.front import (
    _NO_FRONT,
    FrontPoint,
    LocatorSettings,
    _derivative_noise_gain,
    _filter_profiles,
    _locate_filtered,
)
from bondlab.vision.geometry import beam_edges, measuring_lines

__all__ = ["LineSet", "front_contour", "locate"]

_LOCATE_COLUMNS = ["line", "row", "x_px", "quality", "snr", "step"]


def _median(values: list[float]) -> float:
    """Median of a short list, as :func:`numpy.median` computes it (mean of the middle
    two for an even count), without numpy's per-call cost."""
    v = sorted(values)
    n = len(v)
    h = n // 2
    return v[h] if n % 2 else (v[h - 1] + v[h]) / 2.0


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
        tt, xx = self.t[-6:], self.x[-6:]
        slopes = [(xx[j + 1] - xx[j]) / max(tt[j + 1] - tt[j], 1e-300)
                  for j in range(len(xx) - 1)]
        v = max(0.0, _median(slopes))  # robust: one bad position does not stall it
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


def _shading_blur_fix(point, spread2: float, dln_shade: np.ndarray, columns=None):
    """Move a front found on a shading-divided profile by ``σ² (ln I)′`` (see
    :func:`~bondlab.vision.geometry.shading_profile`): ``G_σ * (I T) / I ≈ T_σ +
    σ² (I′/I) T_σ′``, an edge shifted by ``−σ² I′/I``, which the velocity would see as a
    relative error ``σ² (ln I)″``."""
    if spread2 <= 0:
        return point
    cols = np.arange(dln_shade.size) if columns is None else columns
    grad = float(np.interp(point.x_px, cols, dln_shade))
    return FrontPoint(point.x_px + spread2 * grad, point.quality, point.snr, point.step)


def _consensus(points, rows, followers, relocate) -> None:
    """Re-locate a line whose front lags far behind the other lines' (a particle bubble
    on the front took its place), expecting it where the others see the front.

    The front is nearly straight across the beam (tilt, bow: a few px between lines), so
    with at least one other line seeing it, a line more than ``back + 0.1 |Δrow|`` px
    behind their median is searched again with that median as the expected position (no
    plateau test: the bubble darkens it); the new point is kept only if found there.
    ``relocate(i, lo, consensus, tol)`` searches line ``i`` on ``[lo, consensus + tol]``.
    """
    xs = [p.x_px if (p is not None and p.found) else math.nan for p in points]
    rows = [float(r) for r in rows]
    for i, (point, follower) in enumerate(zip(points, followers, strict=True)):
        if point is None or follower.exited:
            continue
        others = [(x, r) for j, (x, r) in enumerate(zip(xs, rows, strict=True))
                  if j != i and math.isfinite(x)]
        if not others:
            continue
        consensus = _median([x for x, _ in others])
        tol = follower.back + 0.1 * _median([abs(r - rows[i]) for _, r in others])
        if point.found and point.x_px >= consensus - tol:
            continue
        retry = relocate(i, consensus - tol, consensus, tol)
        if retry.found and abs(retry.x_px - consensus) <= tol:
            points[i] = retry


def _consensus_fix(points, profiles, rows, followers, locate) -> None:
    """:func:`_consensus` on raw ``profiles`` (``(profile, window)`` per line) with the
    locator settings ``locate`` (a :class:`LocatorSettings` or a dict of its fields)."""
    retry_settings = replace(LocatorSettings.coerce(locate), expect_plateau=0.0)

    def relocate(i, lo, consensus, tol):
        from bondlab.vision.front import front_position

        profile, window = profiles[i]
        lo = lo if window is None else max(window[0], lo)
        return front_position(profile, retry_settings, search_px=(lo, consensus + tol),
                              expect_px=consensus, expect_tol_px=tol)

    _consensus(points, rows, followers, relocate)


class LineSet:
    """The measuring lines of one sequence, set up once and located frame after frame.

    Per frame, the bands of all lines are averaged in one call (only their rows are
    read), divided by the lines' illumination, filtered in one call, and each line's front
    searched where its temporal prior expects it; a line held back by a bubble on the
    front is searched again where the other lines see the front; each front is then
    corrected for the blur acting on the illumination (:func:`_shading_blur_fix`).

    Parameters
    ----------
    geometry : DataFrame
        ``row`` and ``width_px`` of each line (:func:`~bondlab.vision.geometry.
        measuring_lines`).
    shape : (int, int)
        Frame shape (rows, columns).
    settings : LocatorSettings, optional
    shading : ndarray (lines, columns), optional
        Illumination of each line (:func:`~bondlab.vision.geometry.shading_profile`):
        the profiles are divided by it.
    spread2 : float, optional
        Blur variance (px²) for the shading blur correction (0: none).

    Examples
    --------
    >>> from bondlab.vision.geometry import measuring_lines
    >>> img = np.full((60, 200), 900.0); img[:, 120:] = 300.0
    >>> ls = LineSet(measuring_lines([(0, 60)], 3), img.shape)
    >>> [round(p.x_px, 1) for p in ls.locate(img, 0.0)[0]]
    [119.5, 119.5, 119.5]
    """

    def __init__(self, geometry, shape, settings=None, *, shading=None, spread2=0.0):
        self.settings = LocatorSettings.coerce(settings)
        self._retry = replace(self.settings, expect_plateau=0.0)
        n_rows, n_cols = int(shape[0]), int(shape[1])
        self.rows = [int(r) for r in geometry["row"]]
        widths = [max(1, int(w)) for w in geometry["width_px"]]
        self.followers = [_LineFollower(n_cols, self.settings.sigma_px) for _ in self.rows]
        # the bands exactly as line_profile clips them
        starts = [min(max(round(r - (w - 1) / 2), 0), max(n_rows - w, 0))
                  for r, w in zip(self.rows, widths, strict=True)]
        self._bands = list(zip(starts, widths, strict=True))
        self._index = None
        if len(set(widths)) == 1 and widths[0] <= n_rows:
            self._index = np.asarray(starts)[:, None] + np.arange(widths[0])
        self.shading = None if shading is None else np.asarray(shading, dtype=np.float64)
        self.spread2 = float(spread2)
        self._dln = None
        if self.shading is not None and self.spread2 > 0:
            self._dln = [np.gradient(np.log(sh)) for sh in self.shading]
        self._cols = np.arange(n_cols)
        self._buffers = (np.empty((len(self.rows), n_cols)), np.empty((len(self.rows), n_cols)))

    def profiles(self, frame) -> np.ndarray:
        """Band-averaged profiles (lines, columns) of a frame, float64, as
        :func:`~bondlab.vision.front.line_profile` gives them."""
        if self._index is not None:
            bands = frame[self._index]
            if bands.dtype.kind in "ub" and bands.dtype.itemsize <= 2:
                # integer sums are exact in float64 too: the same means, faster
                return bands.sum(axis=1, dtype=np.uint32) / np.float64(bands.shape[1])
            return bands.mean(axis=1, dtype=np.float64)
        return np.stack([frame[r0:r0 + w].mean(axis=0, dtype=np.float64)
                         for r0, w in self._bands])

    def locate(self, frame, t_s: float) -> tuple[list[FrontPoint], np.ndarray]:
        """The front on every line of a frame at time ``t_s``, and the raw profiles.

        The priors advance: call it once per frame, in time order. A line whose front
        was not found (or has left the field) gets a point with NaN ``x_px``.
        """
        raw = self.profiles(np.asarray(frame))
        f = _filter_profiles(raw if self.shading is None else raw / self.shading,
                             self.settings, out=self._buffers)
        points: list[FrontPoint | None] = []
        windows = []
        for i, follower in enumerate(self.followers):
            window, expect, tol = follower.window(t_s)
            windows.append(window)
            points.append(None if follower.exited else _locate_filtered(
                f, i, self.settings, window, expect, tol))

        def relocate(i, lo, consensus, tol):
            lo = lo if windows[i] is None else max(windows[i][0], lo)
            return _locate_filtered(f, i, self._retry, (lo, consensus + tol), consensus, tol)

        _consensus(points, self.rows, self.followers, relocate)
        for i, (follower, point) in enumerate(zip(self.followers, points, strict=True)):
            if point is None or not point.found:
                points[i] = _NO_FRONT
                continue
            if self._dln is not None:
                point = _shading_blur_fix(point, self.spread2, self._dln[i], self._cols)
            follower.add(t_s, point.x_px)
            points[i] = point
        return cast("list[FrontPoint]", points), raw  # every None replaced above


def locate(frame, lines=3, *, width_px: int | None = None,
           settings: LocatorSettings | None = None, search_px=None,
           **legacy) -> pd.DataFrame:
    """The front on each measuring line of one frame (no temporal prior).

    Parameters
    ----------
    frame : array_like, 2D
        Oriented frame (front along +x).
    lines : int or DataFrame, optional
        Lines on the beam found on the frame (:func:`~bondlab.vision.geometry.
        measuring_lines`: 3 → w/4, w/2, 3w/4), or a geometry table (``line``, ``row``,
        ``width_px``).
    width_px : int, optional
        Rows averaged per line (with an int ``lines``).
    settings : LocatorSettings, optional
    search_px : (lo, hi), optional
        Column window for every line.
    **legacy
        The settings as loose keywords (``sigma_px=``, ``method=``, …).

    Returns
    -------
    DataFrame
        ``line``, ``row``, ``x_px`` (NaN: none), ``quality``, ``snr``, ``step``.

    Examples
    --------
    >>> img = np.full((60, 200), 100.0); img[10:50] = 900.0; img[10:50, 120:] = 300.0
    >>> locate(img)[["row", "x_px"]].round(1).values.tolist()
    [[20.0, 119.5], [30.0, 119.5], [40.0, 119.5]]
    """
    img = np.asarray(frame)
    if img.ndim != 2:
        raise InputError("locate", "frame", "a 2D frame", got=f"shape {img.shape}")
    geometry = lines if isinstance(lines, pd.DataFrame) else measuring_lines(
        [beam_edges(img)], lines, width_px)
    s = LocatorSettings.coerce(settings, **legacy)
    ls = LineSet(geometry, img.shape, s)
    f = _filter_profiles(ls.profiles(img), s)
    points = [_locate_filtered(f, i, s, search_px) for i in range(len(geometry))]
    return pd.DataFrame([(int(ln), int(row), p.x_px, p.quality, p.snr, p.step)
                         for ln, row, p in zip(geometry["line"], geometry["row"], points,
                                               strict=True)], columns=_LOCATE_COLUMNS)


def front_contour(
    image,
    *,
    sigma_px: float = 2.0,
    sigma_rows_px: float = 1.0,
    rows: tuple[int, int] | None = None,
    search_px=None,
    min_snr: float = 6.0,
) -> np.ndarray:
    """Front position on every row of a frame (the front shape), sub-pixel.

    The frame is smoothed across rows (``sigma_rows_px``) and differentiated along x with a
    Gaussian derivative; on each row the strongest fall inside the search window is taken
    and refined by a parabola.

    Parameters
    ----------
    image : array_like, 2D
        Frame, front along +x.
    sigma_px : float, optional
        Scale of the Gaussian derivative along x (px).
    sigma_rows_px : float, optional
        Smoothing across rows (px, 0: none).
    rows : (r0, r1), optional
        Rows to process (half-open, default all): e.g. the beam.
    search_px : (lo, hi) or (lo_array, hi_array), optional
        Column window, the same for every row or one per row (length ``r1 − r0``). Only
        the columns inside the overall window are filtered, so a tight prior is fast.
    min_snr : float, optional
        Rows whose fall is weaker than this many derivative-noise sigmas get NaN.

    Returns
    -------
    ndarray of float64, shape (r1 − r0,)
        Column of the front on each row (NaN where none).

    Examples
    --------
    >>> y, x = np.mgrid[0:40, 0:120]
    >>> img = 600.0 - 300.0 * np.tanh((x - 50.0 - 0.2 * y) / 1.5)   # tilted front
    >>> c = front_contour(img)
    >>> bool(np.all(np.abs(c[5:-5] - (50.0 + 0.2 * np.arange(5, 35))) < 0.05))
    True
    """
    img = np.asarray(image)
    if img.ndim != 2:
        raise InputError("front_contour", "image", "a 2D frame", got=f"shape {img.shape}")
    n_rows, n_cols = img.shape
    r0, r1 = (0, n_rows) if rows is None else (int(rows[0]), int(rows[1]))
    if not (0 <= r0 < r1 <= n_rows):
        raise InputError("front_contour", "rows", f"0 <= r0 < r1 <= {n_rows}", got=rows)
    m = r1 - r0
    margin = math.ceil(3.0 * sigma_px + 2.0)
    if search_px is None:
        lo_r = np.full(m, float(margin))
        hi_r = np.full(m, float(n_cols - 1 - margin))
    else:
        lo_r = np.broadcast_to(np.asarray(search_px[0], dtype=np.float64), (m,)).copy()
        hi_r = np.broadcast_to(np.asarray(search_px[1], dtype=np.float64), (m,)).copy()
        lo_r = np.maximum(lo_r, margin)
        hi_r = np.minimum(hi_r, n_cols - 1 - margin)
    valid_rows = hi_r >= lo_r
    out = np.full(m, np.nan)
    if not valid_rows.any():
        return out
    pad = math.ceil(4.0 * sigma_px) + 2
    c0 = max(math.floor(lo_r[valid_rows].min()) - pad, 0)
    c1 = min(math.ceil(hi_r[valid_rows].max()) + pad + 1, n_cols)
    block = img[r0:r1, c0:c1].astype(np.float32)
    if sigma_rows_px > 0:
        block = gaussian_filter1d(block, sigma_rows_px, axis=0, mode="nearest")
    deriv = gaussian_filter1d(block, sigma_px, axis=1, order=1, mode="nearest")
    cols = np.arange(c0, c1)
    inside = (cols[None, :] >= lo_r[:, None]) & (cols[None, :] <= hi_r[:, None])
    masked = deriv if inside.all() else np.where(inside, deriv, np.float32(np.inf))
    j = np.argmin(masked, axis=1)
    j = np.clip(j, 1, c1 - c0 - 2)
    r = np.arange(m)
    ym, y0, yp = (deriv[r, j - 1].astype(np.float64), deriv[r, j].astype(np.float64),
                  deriv[r, j + 1].astype(np.float64))
    den = ym - 2.0 * y0 + yp
    safe = np.where(den > 0, den, 1.0)
    offset = np.where(den > 0, np.clip(0.5 * (ym - yp) / safe, -0.5, 0.5), 0.0)
    # pixel noise from raw second differences (robust, as in front_position), on a
    # subsample of every 2nd row and 4th column: one value for the frame
    raw = img[r0:r1:2, c0:c1]
    mid = np.arange(1, c1 - c0 - 1, 4)
    d2 = (raw[:, mid - 1].astype(np.float32) - 2.0 * raw[:, mid].astype(np.float32)
          + raw[:, mid + 1].astype(np.float32)).ravel()
    mad = float(np.median(np.abs(d2 - np.median(d2)))) if d2.size else 0.0
    row_gain = 1.0 / math.sqrt(1.0 + 2.0 * math.sqrt(math.pi) * sigma_rows_px) if (
        sigma_rows_px > 0) else 1.0
    noise = 1.4826 * mad / math.sqrt(6.0) * _derivative_noise_gain(sigma_px) * row_gain
    ok = valid_rows & np.isfinite(y0) & (-y0 > min_snr * noise) & (y0 < 0)
    out[ok] = (c0 + j + offset)[ok]
    return out
