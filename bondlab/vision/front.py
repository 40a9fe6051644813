"""Sub-pixel position of a bonding front on one IR frame (docs/physics.md §1).

The bonded area is bright; the unbonded gap ahead of the contact line shows interference
fringes of equal thickness that fade into the mean transmission of the air cushion. Along a
line parallel to the propagation (+x after :func:`bondlab.io.open_sequence` has turned the
frame) the intensity therefore *falls* across the front. The front is located in three
steps:

1. **profile** — the intensity averaged across a band of rows (``width_px``), as a wide-line
   kymograph does: noise and small particles average out;
2. **candidates** — local minima of the Gaussian-smoothed derivative (scale ``sigma_px``).
   Smoothing at ``sigma_px`` ≈ 2 px wipes out the fine fringes ahead of the front and the
   slow vignetting; a candidate must exceed ``min_snr`` times the derivative noise
   (estimated from the profile itself), and falls closer than ``4 sigma_px`` to a stronger
   one (a fringe next to the edge) are suppressed. The front is the **rightmost** strong
   fall (strength ≥ ``rel_strength`` × the strongest): particle bubbles, which also
   darken the bonded area, are behind it. A search window (the temporal prior from the
   previous frames, see :mod:`bondlab.vision.locate`) restricts the candidates;
3. **sub-pixel** — a parabola through the derivative minimum (``method="peak"``, the
   default), optionally refined (``method="erf"``) by a Gauss–Newton fit of a blurred
   step ``I(x) = a − b Φ((x − x0)/s)`` to the raw profile around it. Measured on rendered
   fronts, the refinement is *less* accurate (the fringes right after the edge are not a
   blurred step): it is kept for comparison only.

The intensity edge sits a constant distance ahead of the true contact line (the first dark
fringe is at g = λ/4): that offset cancels in a velocity, and is reported, not corrected.

:func:`bondlab.vision.locate.front_contour` locates the front on every row of a frame (the
front shape) with the same derivative filter, vectorised over rows.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from functools import lru_cache

import numpy as np
from scipy.ndimage import correlate1d
from scipy.ndimage._filters import _gaussian_kernel1d  # the weights gaussian_filter1d uses
from scipy.special import ndtr

from bondlab.errors import InputError

__all__ = [
    "FRONT_METHODS",
    "FrontPoint",
    "LocatorSettings",
    "front_position",
    "line_profile",
]

#: Sub-pixel methods of :func:`front_position`.
FRONT_METHODS = ("peak", "erf")
_SQRT_2PI = math.sqrt(2.0 * math.pi)


@dataclass(frozen=True)
class FrontPoint:
    """One front position on one profile.

    Attributes
    ----------
    x_px : float
        Sub-pixel position of the intensity edge (column, pixel centres at integers);
        NaN when no front was found.
    quality : float
        Edge contrast ``(I_bonded − I_ahead) / I_bonded`` in [0, 1] (0 when no front).
    snr : float
        Derivative peak over the derivative noise.
    step : float
        Intensity step across the edge (counts).
    """

    x_px: float
    quality: float
    snr: float
    step: float

    @property
    def found(self) -> bool:
        """True when a front was located."""
        return math.isfinite(self.x_px)

    def to_dict(self) -> dict:
        """Plain dict of the fields."""
        return asdict(self)


_NO_FRONT = FrontPoint(float("nan"), 0.0, 0.0, 0.0)


def line_profile(image, row: float, width_px: int = 9) -> np.ndarray:
    """Mean intensity across a band of ``width_px`` rows centred on ``row``.

    Parameters
    ----------
    image : array_like, 2D
        Frame, rows = y, columns = x (front along +x).
    row : float
        Centre row of the line.
    width_px : int, optional
        Rows averaged (clipped to the image).

    Returns
    -------
    ndarray of float64, shape (cols,)

    Examples
    --------
    >>> img = np.arange(12, dtype=np.uint16).reshape(4, 3)
    >>> line_profile(img, 1, 3).tolist()
    [3.0, 4.0, 5.0]
    """
    image = np.asarray(image)
    if image.ndim != 2:
        raise InputError("line_profile", "image", "a 2D frame", got=f"shape {image.shape}")
    width = max(1, int(width_px))
    r0 = round(row - (width - 1) / 2)
    r0 = min(max(r0, 0), max(image.shape[0] - width, 0))
    band = image[r0:r0 + width]
    return band.mean(axis=0, dtype=np.float64)


def _derivative_noise_gain(sigma_px: float) -> float:
    """RMS of the Gaussian-derivative response to unit white noise."""
    radius = int(4 * sigma_px + 0.5)
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    kernel = -x / sigma_px**2 * np.exp(-0.5 * (x / sigma_px) ** 2)
    kernel /= np.exp(-0.5 * (x / sigma_px) ** 2).sum()
    return float(np.sqrt(np.sum(kernel * kernel)))


def _parabola_vertex(ym: float, y0: float, yp: float) -> float:
    ym, y0, yp = float(ym), float(y0), float(yp)
    den = ym - 2.0 * y0 + yp
    if den == 0.0:
        return 0.0
    return min(max(0.5 * (ym - yp) / den, -0.5), 0.5)


def _bonded_plateau(smooth, eligible, n_k, idx, sigma_px, bonded_level,
                    min_fraction: float = 0.8) -> bool:
    """True when the fall ``eligible[n_k]`` has the bonded area's bright plateau behind it.

    A fall inside a fringe train has a bright *fringe* behind it, shorter than the fringe
    spacing; the front has the whole bonded area. The window behind the fall is
    ``max(6 sigma, 1.5 × distance to the next fall ahead)`` long and at least
    ``min_fraction`` of it must stay in the upper quarter of the fall (bubbles may cover
    the rest). The bright side must also reach ``bonded_level`` (70 % of the brightest
    part of the profile): the far edge of the fringe zone, where the gap becomes
    constant, is a darker fall. ``smooth``: a list of floats (a finite profile: Python's
    reductions, faster on these few values) or an array (numpy's, NaN-propagating).
    """
    i = int(idx[eligible[n_k]])
    n = len(smooth)
    reach = max(round(4 * sigma_px), 2)
    as_array = isinstance(smooth, np.ndarray)
    left, right = smooth[max(i - reach, 0):i + 1], smooth[i:min(i + reach, n - 1) + 1]
    bright = float(left.max()) if as_array else max(left)
    dark = float(right.min()) if as_array else min(right)
    if bright <= dark or bright < bonded_level:
        return False
    length = 6.0 * sigma_px
    if n_k + 1 < len(eligible):
        length = max(length, 1.5 * float(idx[eligible[n_k + 1]] - i))
    lo = max(round(i - length), 0)
    hi = max(round(i - 2 * sigma_px), 0)
    if hi - lo < 3:
        return False
    level = dark + 0.75 * (bright - dark)
    window = smooth[lo:hi]
    above = np.count_nonzero(window > level) if as_array else sum(v > level for v in window)
    return above / (hi - lo) >= min_fraction


def _erf_refine(profile: np.ndarray, x_start: float, sigma_px: float) -> float:
    """Gauss–Newton fit of ``a − b Φ((x − x0)/s)`` around ``x_start``; returns x0."""
    n = profile.size
    lo = max(math.floor(x_start - 3.0 * sigma_px - 2), 0)
    hi = min(math.ceil(x_start + 2.0 * sigma_px + 2) + 1, n)
    if hi - lo < 6:
        return x_start
    x = np.arange(lo, hi, dtype=np.float64)
    y = profile[lo:hi]
    a = float(y[:2].mean())
    b = a - float(y[-2:].mean())
    if b <= 0:
        return x_start
    x0, s = float(x_start), max(0.8 * sigma_px, 0.5)
    for _ in range(8):
        z = np.clip((x - x0) / s, -8.0, 8.0)
        cdf = ndtr(z)
        pdf = np.exp(-0.5 * z * z) / _SQRT_2PI
        r = y - (a - b * cdf)
        jac = np.column_stack((np.ones_like(x), -cdf, b * pdf / s, b * pdf * z / s))
        step, *_ = np.linalg.lstsq(jac, r, rcond=None)
        a += step[0]
        b += step[1]
        x0 += float(np.clip(step[2], -1.0, 1.0))
        s = float(np.clip(s + step[3], 0.3, 4.0 * sigma_px))
        if abs(step[2]) < 1e-4:
            break
    if not (math.isfinite(x0) and abs(x0 - x_start) < 1.5 and b > 0):
        return x_start
    return x0


@dataclass(frozen=True)
class LocatorSettings:
    """Settings of the front locator (:func:`front_position`), one record per run.

    Attributes
    ----------
    sigma_px : float
        Scale of the Gaussian derivative (px); ≈ 2 px wipes out fine fringes.
    method : {"peak", "erf"}
        ``"peak"``: parabola through the derivative minimum (default); ``"erf"``: refined
        by a blurred-step fit. On rendered IR fronts ``"peak"`` is the more accurate: the
        fringes just ahead of the edge are not a blurred step, and the fit's result
        wanders with the vignetting (see BENCHMARKS.md, "Front tracking").
    min_snr : float
        A candidate's derivative must exceed this many derivative-noise sigmas.
    rel_strength : float
        The front is the rightmost candidate at least this fraction of the strongest.
    min_contrast : float
        Smallest edge contrast ``(I_bonded − I_ahead) / I_bonded`` of a front (vignetting
        and slow shading are weaker).
    expect_plateau : float
        Fraction of the window behind an expected fall that must still look bonded
        (the relaxed plateau test; 0 turns it off).
    edge_margin_px : float or None
        Falls closer than this to either end of the profile are ignored (None:
        ``3 sigma_px + 2``): the filter is not trustworthy there.

    Examples
    --------
    >>> LocatorSettings(method="erf").margin_px
    8.0
    """

    sigma_px: float = 2.0
    method: str = "peak"
    min_snr: float = 6.0
    rel_strength: float = 0.4
    min_contrast: float = 0.1
    expect_plateau: float = 0.25
    edge_margin_px: float | None = None

    def __post_init__(self):
        if self.method not in FRONT_METHODS:
            raise InputError("front_position", "method", f"one of {FRONT_METHODS}",
                             got=self.method)
        if not (math.isfinite(self.sigma_px) and self.sigma_px > 0):
            raise InputError("front_position", "sigma_px", "a positive number of pixels",
                             got=self.sigma_px)

    @property
    def margin_px(self) -> float:
        """Edge margin in use (px)."""
        if self.edge_margin_px is None:
            return 3.0 * self.sigma_px + 2.0
        return float(self.edge_margin_px)

    @classmethod
    def coerce(cls, settings=None, **overrides) -> LocatorSettings:
        """Settings from a :class:`LocatorSettings`, a dict of its fields or None, with
        keyword ``overrides`` (the old loose keyword arguments)."""
        if isinstance(settings, LocatorSettings) and not overrides:
            return settings
        base = asdict(settings) if isinstance(settings, LocatorSettings) else dict(
            settings or {})
        base.update(overrides)
        unknown = sorted(set(base) - {f.name for f in fields(cls)})
        if unknown:
            raise TypeError(f"unknown locator setting(s): {', '.join(unknown)}")
        return cls(**base)


@lru_cache(maxsize=16)
def _kernels(sigma_px: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Correlation weights of ``gaussian_filter1d(·, sigma_px, order=1)`` and
    ``order=0`` (radius ``int(4 σ + 0.5)``, reversed as scipy does), and the derivative's
    noise gain: computed once per σ instead of on every profile."""
    radius = int(4.0 * float(sigma_px) + 0.5)
    deriv = np.ascontiguousarray(_gaussian_kernel1d(sigma_px, 1, radius)[::-1])
    smooth = np.ascontiguousarray(_gaussian_kernel1d(sigma_px, 0, radius)[::-1])
    deriv.setflags(write=False)
    smooth.setflags(write=False)
    return deriv, smooth, _derivative_noise_gain(sigma_px)


def _row_median(a: np.ndarray) -> np.ndarray:
    """Median of each row, the values :func:`numpy.median` gives (the middle element, or
    the mean of the middle two), by one partition (numpy.median's own path where a row
    holds a NaN)."""
    m = a.shape[1]
    h = m // 2
    if not np.isfinite(a).all():
        return np.median(a, axis=1)
    if m % 2:
        return np.partition(a, h, axis=1)[:, h]
    part = np.partition(a, (h - 1, h), axis=1)
    return (part[:, h - 1] + part[:, h]) / 2.0


class _Filtered:
    """What the locator reads of a stack of profiles (one per row): the profiles, their
    Gaussian derivative and smoothing, the derivative noise, the candidate floor and the
    bonded level, each computed for all rows in one call (:func:`_filter_profiles`)."""

    __slots__ = ("bonded", "deriv", "minima", "neg", "noise", "p", "smooth", "smooth_rows")

    def __init__(self, p, deriv, smooth, noise, minima, bonded):
        self.p, self.deriv, self.smooth = p, deriv, smooth
        self.noise, self.minima, self.bonded = noise, minima, bonded
        self.neg = -deriv
        # a row as Python floats where finite (see _bonded_plateau), else the array
        self.smooth_rows = [row.tolist() if np.isfinite(row).all() else row
                            for row in smooth]


def _filter_profiles(p: np.ndarray, settings: LocatorSettings, out=None) -> _Filtered:
    """Filter a (rows, n) float64 stack of profiles for :func:`_locate_filtered`
    (``out``: two float64 arrays of its shape to filter into, reused frame after frame)."""
    w_deriv, w_smooth, gain = _kernels(settings.sigma_px)
    n = p.shape[1]
    deriv = correlate1d(p, w_deriv, axis=1, mode="nearest", output=out and out[0])
    smooth = correlate1d(p, w_smooth, axis=1, mode="nearest", output=out and out[1])
    if n >= 5:  # robust pixel noise from second differences (edges barely count)
        d2 = p[:, 2:] - 2.0 * p[:, 1:-1] + p[:, :-2]
        mad = _row_median(np.abs(d2 - _row_median(d2)[:, None]))
        noise = (1.4826 * mad / math.sqrt(6.0)) * gain
    else:
        noise = np.zeros(p.shape[0])
    floor = (1e-12 * np.abs(p).max(axis=1)).tolist() if n else [0.0] * p.shape[0]
    # a candidate: a local minimum of the derivative that falls faster than the noise
    threshold = [max(settings.min_snr * nz, fl) for nz, fl in zip(noise, floor, strict=True)]
    minima = np.zeros(p.shape, dtype=bool)
    if n >= 3:
        core = deriv[:, 1:-1]
        minima[:, 1:-1] = ((core < deriv[:, :-2]) & (core <= deriv[:, 2:]) & (core < 0)
                           & (-core > np.array(threshold)[:, None]))
    m = int(settings.margin_px)
    bonded = 0.7 * smooth[:, m:n - m].max(axis=1) if n - m > m else np.full(p.shape[0],
                                                                           np.nan)
    return _Filtered(p, deriv, smooth, noise.tolist(), minima, bonded.tolist())


def _candidates(f: _Filtered, row: int, n, margin, search_px):
    """The candidates (:func:`_filter_profiles`) inside the margins and the search
    window: (columns, strengths), or None."""
    lo, hi = margin, n - 1 - margin
    if search_px is not None:
        lo, hi = max(lo, float(search_px[0])), min(hi, float(search_px[1]))
    if hi < lo:
        return None
    i0, i1 = max(math.ceil(lo), 1), min(math.floor(hi), n - 2)
    if i1 < i0:
        return None
    idx = f.minima[row, i0:i1 + 1].nonzero()[0] + i0
    return (idx, f.neg[row, idx]) if idx.size else None


def _suppress(idx, strength, radius, rel_strength) -> list[int]:
    """Non-maximum suppression (a weaker fall within ``radius`` of a stronger one is a
    fringe), then the falls at least ``rel_strength`` × the strongest, left to right."""
    cols, s = idx.tolist(), strength.tolist()
    if len(s) == 1:
        return [0] if s[0] >= rel_strength * s[0] else []
    chosen: list[int] = []
    for k in sorted(range(len(s)), key=lambda j: -s[j]):  # stable, strongest first
        if all(abs(cols[k] - cols[j]) > radius for j in chosen):
            chosen.append(k)
    chosen.sort(key=lambda j: cols[j])
    best = s[max(chosen, key=lambda j: s[j])]
    return [k for k in chosen if s[k] >= rel_strength * best]


def _contrast(smooth, i: int, reach: int) -> tuple[float, float]:
    """Edge contrast ``(bright − dark)/bright`` in [0, 1] and step of the fall at ``i``."""
    bright = float(smooth[max(i - reach, 0)])
    dark = float(smooth[min(i + reach, len(smooth) - 1)])
    step = bright - dark
    return (min(max(step / bright, 0.0), 1.0) if bright > 0 else 0.0), step


def _choose(smooth, eligible, idx, s: LocatorSettings, bonded_level, expect_px,
            expect_tol_px):
    """The front among the eligible falls: the one nearest the expected position passing
    the relaxed plateau test, else the rightmost with a full bonded plateau (or None)."""
    if expect_px is not None:
        near = [(abs(float(idx[j]) - expect_px), j) for n_k, j in enumerate(eligible)
                if abs(float(idx[j]) - expect_px) <= expect_tol_px
                and (s.expect_plateau <= 0
                     or _bonded_plateau(smooth, eligible, n_k, idx, s.sigma_px, 0.0,
                                        min_fraction=s.expect_plateau))]
        if near:
            return min(near)[1]
    plateau = [j for n_k, j in enumerate(eligible)
               if _bonded_plateau(smooth, eligible, n_k, idx, s.sigma_px, bonded_level)]
    return plateau[-1] if plateau else None


def _locate_filtered(f: _Filtered, row: int, s: LocatorSettings, search_px=None,
                     expect_px=None, expect_tol_px: float = 8.0) -> FrontPoint:
    """The front on row ``row`` of filtered profiles (the steps of :func:`front_position`)."""
    deriv, smooth = f.deriv[row], f.smooth_rows[row]
    n = deriv.size
    margin = s.margin_px
    if n < 2 * margin + 3:
        return _NO_FRONT
    noise = f.noise[row]
    found = _candidates(f, row, n, margin, search_px)
    if found is None:
        return _NO_FRONT
    idx, strength = found
    eligible = _suppress(idx, strength, 4.0 * s.sigma_px, s.rel_strength)
    reach = round(3 * s.sigma_px)
    eligible = [k for k in eligible
                if _contrast(smooth, int(idx[k]), reach)[0] >= s.min_contrast]
    k = _choose(smooth, eligible, idx, s, f.bonded[row], expect_px, expect_tol_px)
    if k is None:
        return _NO_FRONT
    i = int(idx[k])
    x_px = i + _parabola_vertex(deriv[i - 1], deriv[i], deriv[i + 1])
    if s.method == "erf":
        x_px = _erf_refine(f.p[row], x_px, s.sigma_px)
    quality, step = _contrast(smooth, i, reach)
    snr = float(strength[k] / noise) if noise > 0 else float("inf")
    return FrontPoint(float(x_px), quality, snr, step)


def front_position(profile, settings: LocatorSettings | None = None, *,
                   search_px: tuple[float, float] | None = None,
                   expect_px: float | None = None, expect_tol_px: float = 8.0,
                   **legacy) -> FrontPoint:
    """Sub-pixel position of the bonding front (bright → dark fall) on one profile.

    Parameters
    ----------
    profile : array_like, 1D
        Intensity along the line (e.g. from :func:`line_profile`), front along +x.
    settings : LocatorSettings, optional
        The locator's settings (default: ``LocatorSettings()``).
    search_px : (lo, hi), optional
        Only falls with lo ≤ x ≤ hi are candidates (the temporal prior).
    expect_px, expect_tol_px : float, optional
        Where the temporal prior expects the front, and how far from it a fall may be to
        be preferred: the candidate closest to ``expect_px`` within ``expect_tol_px`` is
        taken if it passes a relaxed plateau test (a bubble just behind the front darkens
        part of its bonded plateau, maybe all of its bright side); otherwise the
        rightmost candidate with a full bonded plateau.
    **legacy
        The settings as loose keywords (``sigma_px=``, ``method=``, ``min_snr=``,
        ``rel_strength=``, ``min_contrast=``, ``expect_plateau=``, ``edge_margin_px=``),
        as before :class:`LocatorSettings`; they override ``settings``.

    Returns
    -------
    FrontPoint
        ``x_px`` is NaN when no fall passes the tests.

    Examples
    --------
    >>> x = np.arange(200.0)
    >>> p = 1000.0 - 600.0 * (x > 80.3)   # bright bonded | dark gap
    >>> round(front_position(p).x_px, 2)
    80.5
    >>> front_position(p, LocatorSettings(sigma_px=1.5)).found
    True
    """
    s = LocatorSettings.coerce(settings, **legacy)
    p = np.asarray(profile, dtype=np.float64)
    if p.ndim != 1:
        raise InputError("front_position", "profile", "a 1D profile", got=f"shape {p.shape}")
    if p.size < 2 * s.margin_px + 3:
        return _NO_FRONT
    return _locate_filtered(_filter_profiles(p[None, :], s), 0, s, search_px, expect_px,
                            expect_tol_px)


def __getattr__(name: str):
    # front_contour (one frame, every row) lives with the frame locator now; it stays
    # importable from here
    if name == "front_contour":
        from bondlab.vision.locate import front_contour

        return front_contour
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
