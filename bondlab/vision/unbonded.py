"""Unbonded length of a stopped front on a blade, from one IR picture (thesis III.3).

Along several lines parallel to the beam (default at w/4, w/2, 3w/4 of the image height)
the band-averaged intensity profile is read from the blade towards the bonded area:

1. **blade edge** — the opaque blade is the dark end of the profile; its visible edge is the
   sub-pixel position of the step between the blade level and the level just in front of
   it, by the step's area (unbiased for any mass-preserving optical blur);
2. **fringe sequence** — starting from the bonded (bright) side, the alternating dark and
   bright fringes are the extrema of the transmission: extremum ``m = 1, 2, 3, ...`` sits at
   the gap ``m λ/4`` (odd ``m``: dark fringe ``k = (m−1)/2`` at ``(2k+1) λ/4``; even: bright).
   Each is located to sub-pixel precision by a local quadratic fit, less that fit's bias on
   chirped, blurred fringes (the locator run on a model of the line; fringes with a first
   half period under ``MIN_HALF_PERIOD_PX`` are refused);
3. **contact point** — the extrema positions are fitted with the DCB opening profile
   (eq. II.9) ``g(s) = (tb/2)(3 (s/L)² − (s/L)³)``, ``s = x − x_c``, ``L = x_load − x_c``,
   ``x_load = x_blade + b``: linear least squares for ``x_c`` given the exact cubic roots.
   A second, free fit of ``(x_c, L)`` tests the beam-theory profile (``L_fit`` vs ``L``).

Then ``Lc = |x_blade − x_1|`` (blade edge → first dark fringe), ``a = |x_1 − x_c|``,
``L = Lc + a + b``. Everything inside is SI; public results carry unit suffixes.

The steps live in :mod:`bondlab.vision._unbonded` (``edge``, ``fringes``, ``line`` for one
line, ``combine`` for the lines together, ``figure``); this module holds the public names.

References
----------
.. [1] D. Radisson, *Direct bonding of patterned surfaces*, thesis, Université de Grenoble
   (2014), eq. II.9 and section III.3.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bondlab._deprecated import renamed_keyword
from bondlab._validate import ARGUMENT, finite_number
from bondlab.energy.profile import fringe_offset
from bondlab.errors import InputError
from bondlab.io.images import read_image as _read_gray
from bondlab.vision._unbonded.combine import (
    combine_lines,
    first_fringe_u,
    line_record,
    significant_bow,
)
from bondlab.vision._unbonded.figure import annotate_unbonded
from bondlab.vision._unbonded.fringes import MIN_HALF_PERIOD_PX
from bondlab.vision._unbonded.line import LineFit, measure_line

__all__ = [
    "UnbondedLength",
    "annotate_unbonded",
    "measure_unbonded",
    "read_image",
]


@dataclass(frozen=True)
class UnbondedLength:
    """Unbonded length measured on a stopped-front picture (SI units).

    Attributes
    ----------
    Lc, Lc_u : float
        Visible blade edge → first dark fringe, mean over lines, and its uncertainty (m).
    a, a_u : float
        First dark fringe → contact point, from the fringe-sequence fit (m).
    a_model : float
        ``a`` predicted by the opening profile for the measured ``L`` (m), for comparison.
    b, b_u : float
        Bevel length, as given (m).
    L, L_u : float
        ``Lc + a + b`` and its standard uncertainty (m): the lines' own uncertainties
        combined as that of their mean (scaled by their χ² where they disagree beyond
        them, about a bow across the beam where that explains them), the fringe-shape
        systematic common to the lines, and ``b_u``.
    blade_side : str
        ``"right"`` or ``"left"``.
    lines : pandas.DataFrame
        One row per line: ``line``, ``y_m``, ``x_blade_m``, ``x_fringe_m``, ``x_contact_m``,
        ``Lc_m``, ``Lc_u_m``, ``a_m``, ``L_m``, ``L_u_m``, ``L_fit_m``, ``n_extrema``,
        ``profile_rms_m``.
    extrema : dict
        Per line index: array of fringe extrema positions ``x_m`` (m) in order m = 1, 2, ...
    m_per_px, tb, wavelength : float
        Pixel size (metres per pixel), blade thickness and wavelength used (m).
    """

    Lc: float
    Lc_u: float
    a: float
    a_u: float
    a_model: float
    b: float
    b_u: float
    L: float
    L_u: float
    blade_side: str
    lines: pd.DataFrame
    extrema: dict = field(default_factory=dict)
    m_per_px: float = math.nan
    tb: float = math.nan
    wavelength: float = math.nan

    @property
    def px_m(self) -> float:
        """Deprecated alias of :attr:`m_per_px` (metres per pixel)."""
        warnings.warn("UnbondedLength.px_m is deprecated and will be removed in the next "
                      "release; use m_per_px (metres per pixel)", DeprecationWarning,
                      stacklevel=2)
        return self.m_per_px

    def as_dict(self) -> dict:
        """Unit-suffixed plain dict (for JSON)."""
        return {
            "Lc_m": self.Lc, "Lc_u_m": self.Lc_u, "a_m": self.a, "a_u_m": self.a_u,
            "a_model_m": self.a_model, "b_m": self.b, "b_u_m": self.b_u,
            "L_m": self.L, "L_u_m": self.L_u, "blade_side": self.blade_side,
            "lines": self.lines.to_dict("records"),
        }


def read_image(path: str | os.PathLike, *, colour: str = "mean") -> np.ndarray:
    """Read a stopped-front picture: :func:`bondlab.io.read_image` with colour averaged.

    The one reader of bondlab (TIFF via tifffile, others via OpenCV; missing, corrupt or
    truncated files, and pixels other than 8- or 16-bit, are one InputError line). Its
    colour policy here is ``"mean"``: a picture saved with 3 or 4 channels (as some IR
    cameras and image editors save a gray level) is the unweighted mean of its first three
    channels, as float64, alpha dropped; ``colour="refuse"`` refuses it, as the frames of a
    sequence are.

    Parameters
    ----------
    path : str or path-like
        ``.tif``/``.tiff``/``.png``/``.bmp``/``.jpg`` file, 8- or 16-bit.
    colour : {"mean", "refuse"}
        What a colour picture gives.

    Returns
    -------
    ndarray
        2D array: uint8/uint16 as stored, float64 for an averaged colour picture.

    Examples
    --------
    >>> read_image("missing.tif")  # doctest: +IGNORE_EXCEPTION_DETAIL
    Traceback (most recent call last):
    InputError: missing.tif: file: expected an existing image file
    """
    return _read_gray(Path(path), colour=colour)


@dataclass(frozen=True)
class _Settings:
    """The physical inputs of one measurement, SI."""

    m_per_px: float
    tb: float
    b: float
    b_u: float
    wavelength: float


#: Keywords whose errors name the ``lc`` flag as their source (as before the renames).
_FLAG_NAMED = ("px_mm", "tb", "wavelength", "b_mm", "b_u_mm")


def _settings(scale: tuple[float, str], tb, bevel: tuple[float, str],
              bevel_u: tuple[float, str], wavelength) -> _Settings:
    """Check the numbers (each as given, under the name given) and convert them to SI.

    ``scale``, ``bevel``, ``bevel_u``: (value, keyword) from :func:`renamed_keyword`; the
    keywords ending in ``_mm`` are in mm (``mm_per_px`` and its alias ``px_mm`` alike).
    An error names the keyword as its field; its source is the ``lc`` flag for the names
    ``lc`` has always passed (``--px-mm``, ``--tb``, ...: unchanged messages), and
    ``"argument"`` for the new keywords (the CLI turns it into its flag: ``flag_error``).
    """
    checked = {}
    for (value, name), sign in ((scale, "positive"), ((tb, "tb"), "positive"),
                                ((wavelength, "wavelength"), "positive"),
                                (bevel, "non-negative"), (bevel_u, "non-negative")):
        source = f"--{name.replace('_', '-')}" if name in _FLAG_NAMED else ARGUMENT
        checked[name] = finite_number(value, source, name, positive=sign == "positive",
                                      non_negative=sign == "non-negative",
                                      expected=f"a {sign} number")
    mm = {"b_mm": 1e-3, "b_u_mm": 1e-3}
    return _Settings(m_per_px=checked[scale[1]] * 1e-3, tb=tb,
                     b=checked[bevel[1]] * mm.get(bevel[1], 1.0),
                     b_u=checked[bevel_u[1]] * mm.get(bevel_u[1], 1.0),
                     wavelength=wavelength)


def _picture(image, source: str) -> np.ndarray:
    """The picture as a finite float64 2D array of at least 3 × 30 pixels."""
    img = np.asarray(image)
    if img.ndim != 2 or min(img.shape) < 3 or img.shape[1] < 30:
        raise InputError(source, "image", "a 2D picture at least 3 × 30 pixels",
                         f"shape {img.shape}")
    img = img.astype(np.float64)
    if not np.all(np.isfinite(img)):
        raise InputError(source, "image", "finite pixel values")
    return img


@dataclass(frozen=True)
class _Bands:
    """The bands of rows averaged into the measuring lines, the blade turned to the right.

    ``work``: the picture, mirrored where the blade is on the left; ``half``: half-height of
    a band (rows); ``m_per_px``: pixel size (m).
    """

    work: np.ndarray
    blade_side: str
    half: int
    m_per_px: float

    def centres(self, lines: int) -> list[int]:
        """Centre rows of ``lines`` evenly spaced lines (w/4, w/2, 3w/4 for 3)."""
        rows = self.work.shape[0]
        return [round((i + 1) * rows / (lines + 1)) for i in range(lines)]

    def to_img(self, x: float) -> float:
        """Profile pixel → image x (m)."""
        px, cols = self.m_per_px, self.work.shape[1]
        return x * px if self.blade_side == "right" else (cols - 1 - x) * px

    def profile(self, yc: int) -> tuple[np.ndarray, np.ndarray]:
        """The band around row ``yc`` averaged, and ``(y − y₀)²`` of its rows (y₀: the
        mid-line)."""
        rows = self.work.shape[0]
        lo, hi = max(0, yc - self.half), min(rows, yc + self.half + 1)
        return self.work[lo:hi].mean(axis=0), (np.arange(lo, hi) - 0.5 * (rows - 1)) ** 2


def _bands(img: np.ndarray, blade_side: str, lines: int, band_px, m_per_px: float) -> _Bands:
    """The blade's side (``"auto"``: the darker end) and the bands' half-height."""
    rows, cols = img.shape
    if blade_side == "auto":
        k = max(3, cols // 50)
        blade_side = "right" if np.median(img[:, -k:]) <= np.median(img[:, :k]) else "left"
    half = band_px if band_px is not None else max(1, rows // (4 * lines))
    if int(half) != half or half < 0:
        raise InputError("--band-px", "band_px", "an integer ≥ 0", band_px)
    return _Bands(work=img if blade_side == "right" else img[:, ::-1],
                  blade_side=blade_side, half=half, m_per_px=m_per_px)


def _measure_bands(bands: _Bands, centres: list[int], s: _Settings, max_extrema: int,
                   source: str) -> list[tuple[int, int, LineFit, float]]:
    """Every line measured: ``(index, centre row, fit, band mean of (y − y₀)²)``.

    A front bowed across the beam: each band averages rows whose fringes are displaced,
    which moves the averaged extrema (second order in the bow); the lines are measured
    again with the bow c₂ of the contact points (``x_c = c₀ + c₂ (y − y₀)²``) in the
    locator's model. Lines that fail are left out; where all fail, the first error is
    raised.
    """
    def measure(yc: int, bow_px: float = 0.0) -> tuple[LineFit, float]:
        p, q = bands.profile(yc)
        fit = measure_line(p, tb=s.tb, wavelength=s.wavelength, b_px=s.b / s.m_per_px,
                           max_extrema=max_extrema, source=source,
                           offsets=None if bow_px == 0.0 else bow_px * (q - q.mean()))
        return fit, float(q.mean())

    fits, failures = [], []
    for i, yc in enumerate(centres):
        try:
            fits.append((i, yc, *measure(yc)))
        except InputError as exc:
            failures.append(exc)
    if not fits:
        raise failures[0]
    c2 = significant_bow([f[2].x_contact for f in fits], [f[2].u_contact for f in fits],
                         [f[3] for f in fits])
    if c2 == 0.0:
        return fits
    redone = []
    for i, yc, fit, q in fits:
        try:
            redone.append((i, yc, measure(yc, c2)[0], q))
        except InputError:  # the straight-front measurement stands
            redone.append((i, yc, fit, q))
    return redone


def _result(fits: list[tuple[int, int, LineFit, float]], bands: _Bands, s: _Settings,
            source: str) -> UnbondedLength:
    """The lines combined into ``Lc``, ``a``, ``L`` and their uncertainties."""
    px = s.m_per_px
    u_fringe = first_fringe_u([f[2] for f in fits])
    df = pd.DataFrame([line_record(fit, i, yc, px, bands.to_img, q, uf)
                       for (i, yc, fit, q), uf in zip(fits, u_fringe, strict=True)])
    extrema = {i: np.array([bands.to_img(x) for x in fit.extrema]) for i, _, fit, _ in fits}
    half_period = float(df.pop("_half_period").median())
    if half_period < MIN_HALF_PERIOD_PX:
        raise InputError(source, "fringe", "fringes resolved by the pixels (first half "
                         f"period {half_period:.1f} px, at least {MIN_HALF_PERIOD_PX} "
                         "px); the pixel is too coarse for this unbonded length")
    bow = df.pop("_bow").to_numpy()
    Lc, Lc_u = combine_lines(df["Lc_m"].to_numpy(), df["Lc_u_m"].to_numpy(), bow)
    L_meas, L_stat = combine_lines(df["L_m"].to_numpy(), df["L_u_m"].to_numpy(), bow)
    # the fringe-shape systematic is common to the lines (same fringes): not averaged down
    Lc_u = math.hypot(Lc_u, float(df["Lc_sys_u_m"].mean()))
    L_stat = math.hypot(L_stat, float(df["L_sys_u_m"].mean()))
    a_model = fringe_offset(L_meas, s.tb, s.wavelength) if s.tb < L_meas else math.nan
    return UnbondedLength(Lc=Lc, Lc_u=Lc_u, a=float(df["a_m"].mean()),
                          a_u=math.hypot(L_stat, Lc_u), a_model=a_model, b=s.b, b_u=s.b_u,
                          L=L_meas, L_u=math.hypot(L_stat, s.b_u),
                          blade_side=bands.blade_side, lines=df, extrema=extrema,
                          m_per_px=px, tb=float(s.tb), wavelength=float(s.wavelength))


def measure_unbonded(
    image,
    *,
    mm_per_px: float | None = None,
    tb: float,
    b: float | None = None,
    b_u: float | None = None,
    wavelength: float = 1.1e-6,
    lines: int = 3,
    band_px: int | None = None,
    blade_side: str = "auto",
    max_extrema: int = 40,
    source: str = "image",
    px_mm: float | None = None,
    b_mm: float | None = None,
    b_u_mm: float | None = None,
) -> UnbondedLength:
    """Measure ``Lc``, ``a`` and ``L = Lc + a + b`` on a stopped-front picture.

    Parameters
    ----------
    image : array_like, 2D
        Grayscale picture, rows = y, columns = x (the beam runs along x).
    mm_per_px : float
        Pixel size (mm per pixel). Required (or its deprecated alias ``px_mm``).
    tb : float
        Blade thickness (m).
    b, b_u : float, optional
        Bevelled blade edge length and its uncertainty (m, from microscopy; default
        1 mm ± 0.05 mm).
    wavelength : float
        IR wavelength λ (m); dark fringe k at the gap (2k+1) λ/4.
    lines : int
        Number of measurement lines, evenly spaced across the height (3: w/4, w/2, 3w/4).
    band_px : int, optional
        Half-height of the band of rows averaged for each line (default: height/(4·lines)).
    blade_side : {"auto", "right", "left"}
        End of the picture where the blade is (auto: the darker end).
    max_extrema : int
        Longest fringe sequence used in the fit.
    source : str
        File name reported in errors.
    px_mm, b_mm, b_u_mm : float, optional
        Deprecated aliases of ``mm_per_px`` (the same mm per pixel), ``b`` and ``b_u`` (in
        mm), kept for one release: a DeprecationWarning; passing one with its new keyword
        is an InputError.

    Returns
    -------
    UnbondedLength

    Raises
    ------
    InputError
        No blade (no dark end), no dark fringe, bad parameters.

    References
    ----------
    .. [1] D. Radisson, thesis (2014), eq. II.9 and section III.3.

    Examples
    --------
    >>> from bondlab.synth.blade import render_stopped_front
    >>> sf = render_stopped_front(0.04, rows=40)
    >>> r = measure_unbonded(sf.image, mm_per_px=0.05, tb=310e-6, b=1e-3)
    >>> abs(r.L - 0.04) < 1e-4
    True
    """
    scale = renamed_keyword("mm_per_px", mm_per_px, "px_mm", px_mm)
    bevel = renamed_keyword("b", b, "b_mm", b_mm, unit="in metres")
    bevel_u = renamed_keyword("b_u", b_u, "b_u_mm", b_u_mm, unit="in metres")
    if scale[0] is None:
        raise TypeError("measure_unbonded() missing required keyword argument: 'mm_per_px'")
    s = _settings(scale, tb, bevel if bevel[0] is not None else (1e-3, "b"),
                  bevel_u if bevel_u[0] is not None else (5e-5, "b_u"), wavelength)
    if blade_side not in ("auto", "right", "left"):
        raise InputError("--blade-side", "blade_side", "'auto', 'right' or 'left'", blade_side)
    if int(lines) != lines or lines < 1:
        raise InputError("--lines", "lines", "an integer ≥ 1", lines)
    img = _picture(image, source)
    bands = _bands(img, blade_side, int(lines), band_px, s.m_per_px)
    fits = _measure_bands(bands, bands.centres(int(lines)), s, max_extrema, source)
    return _result(fits, bands, s, source)
