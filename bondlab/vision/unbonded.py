"""Unbonded length of a stopped front on a blade, from one IR picture (thesis III.3).

Along several lines parallel to the beam (default at w/4, w/2, 3w/4 of the image height)
the band-averaged intensity profile is read from the blade towards the bonded area:

1. **blade edge** — the opaque blade is the dark end of the profile; its visible edge is the
   sub-pixel 50 % crossing between the blade level and the level just in front of it
   (unbiased for a symmetric optical blur);
2. **fringe sequence** — starting from the bonded (bright) side, the alternating dark and
   bright fringes are the extrema of the transmission: extremum ``m = 1, 2, 3, ...`` sits at
   the gap ``m λ/4`` (odd ``m``: dark fringe ``k = (m−1)/2`` at ``(2k+1) λ/4``; even: bright).
   Each is located to sub-pixel precision by a local quadratic fit, less that fit's bias on
   chirped, blurred fringes (the locator run on a model of the line, :func:`_locator_bias`;
   fringes with a first half period under ``_MIN_HALF_PERIOD_PX`` are refused);
3. **contact point** — the extrema positions are fitted with the DCB opening profile
   (eq. II.9) ``g(s) = (tb/2)(3 (s/L)² − (s/L)³)``, ``s = x − x_c``, ``L = x_load − x_c``,
   ``x_load = x_blade + b``: linear least squares for ``x_c`` given the exact cubic roots.
   A second, free fit of ``(x_c, L)`` tests the beam-theory profile (``L_fit`` vs ``L``).

Then ``Lc = |x_blade − x_1|`` (blade edge → first dark fringe), ``a = |x_1 − x_c|``,
``L = Lc + a + b``. Everything inside is SI; public results carry unit suffixes.

References
----------
.. [1] D. Radisson, *Direct bonding of patterned surfaces*, thesis, Université de Grenoble
   (2014), eq. II.9 and section III.3.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks
from scipy.stats import chi2 as chi2_dist

from bondlab.energy.dcb import _cubic_fraction
from bondlab.errors import InputError

__all__ = [
    "UnbondedLength",
    "annotate_unbonded",
    "measure_unbonded",
    "read_image",
]

#: Coefficient of finesse ``4R/(1 − R)²`` of a Si/air surface, R = 0.31 (docs/physics.md §1).
FINESSE_SI = 4.0 * 0.31 / (1.0 - 0.31) ** 2

#: Shortest half period (px) of the first fringes, ``L (u₂ − u₁)``, that is measured.
#: Below it the fringes are sampled by fewer than ~4.5 pixels a period and the sequence
#: found is their beat with the pixel grid (rendered fronts at 0.1 mm/px: L off by up to
#: 1.9 mm at half periods 1.9–2.2 px, right from 2.4 px on). Empirical, not a theorem.
_MIN_HALF_PERIOD_PX = 2.3

_IMAGE_SUFFIXES = (".tif", ".tiff", ".png", ".bmp", ".jpg", ".jpeg")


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
    px_m, tb, wavelength : float
        Pixel size, blade thickness and wavelength used.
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
    px_m: float = math.nan
    tb: float = math.nan
    wavelength: float = math.nan

    def as_dict(self) -> dict:
        """Unit-suffixed plain dict (for JSON)."""
        return {
            "Lc_m": self.Lc, "Lc_u_m": self.Lc_u, "a_m": self.a, "a_u_m": self.a_u,
            "a_model_m": self.a_model, "b_m": self.b, "b_u_m": self.b_u,
            "L_m": self.L, "L_u_m": self.L_u, "blade_side": self.blade_side,
            "lines": self.lines.to_dict("records"),
        }


# ---------------------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------------------


def read_image(path: str | os.PathLike) -> np.ndarray:
    """Read a grayscale picture read-only (TIFF via tifffile, others via OpenCV).

    Parameters
    ----------
    path : str or path-like
        ``.tif``/``.tiff``/``.png``/``.bmp``/``.jpg`` file, 8- or 16-bit grayscale (colour
        pictures are averaged over their channels).

    Returns
    -------
    ndarray
        2D array as stored (uint8/uint16/float).

    Examples
    --------
    >>> read_image("missing.tif")  # doctest: +IGNORE_EXCEPTION_DETAIL
    Traceback (most recent call last):
    InputError: missing.tif: image: expected an existing image file
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(str(p), "image", "an existing image file")
    suffix = p.suffix.lower()
    if suffix not in _IMAGE_SUFFIXES:
        raise InputError(str(p), "image", f"one of {list(_IMAGE_SUFFIXES)}", suffix)
    try:
        if suffix in (".tif", ".tiff"):
            import tifffile

            img = tifffile.imread(str(p))
        else:
            import cv2

            img = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
    except Exception as exc:  # unreadable file: one clear line
        raise InputError(str(p), "image", "a readable grayscale picture",
                         type(exc).__name__) from None
    if img is None:
        raise InputError(str(p), "image", "a readable grayscale picture")
    img = np.asarray(img)
    if img.ndim == 3 and img.shape[-1] in (3, 4):
        img = img[..., :3].mean(axis=-1)
    if img.ndim != 2:
        raise InputError(str(p), "image", "a single 2D grayscale frame", f"shape {img.shape}")
    return img


# ---------------------------------------------------------------------------------------
# One line
# ---------------------------------------------------------------------------------------


def _quadratic_vertex(x: np.ndarray, y: np.ndarray,
                      noise: float = 0.0) -> tuple[float, float]:
    """Vertex of a least-squares parabola and its standard uncertainty (px).

    With the pixel noise σ known (``noise`` > 0) the coefficients' covariance is
    ``σ² (AᵀA)⁻¹``; otherwise σ² is taken from the residuals, which on a window of 4–5
    pixels is an estimate on 1–2 degrees of freedom (and none on 3 pixels, where
    0.25 px is returned): too often far too small or too large.
    """
    xm = x.mean()
    A = np.vstack([(x - xm) ** 2, x - xm, np.ones_like(x)]).T
    coef, res, rank, _ = np.linalg.lstsq(A, y, rcond=None)
    c2, c1, _ = coef
    if rank < 3 or abs(c2) < 1e-300:
        return float("nan"), float("nan")
    v = xm - c1 / (2.0 * c2)
    dof = x.size - 3
    if noise > 0 or (dof > 0 and res.size):
        s2 = noise**2 if noise > 0 else float(res[0]) / dof
        cov = s2 * np.linalg.inv(A.T @ A)
        # v = xm − c1/(2 c2): gradient w.r.t. (c2, c1)
        g = np.array([c1 / (2.0 * c2**2), -1.0 / (2.0 * c2), 0.0])
        u = float(math.sqrt(max(g @ cov @ g, 0.0)))
    else:
        u = 0.25
    return float(v), u


def _edge_by_area(p: np.ndarray, j: int, level_front: float, opaque: float, noise: float,
                  n_front: int, half_width: int = 6,
                  n_opaque: int = 0) -> tuple[float, float]:
    """Sub-pixel blade edge by the area of the step, and its standard uncertainty (px).

    Pixel k integrates ``[k − ½, k + ½]``; a step from ``level_front`` to the blade's
    ``opaque`` level at ``x_e`` gives, over pixels ``k0 … k1`` spanning the transition,
    ``Σ (p_k − opaque) / (level_front − opaque) = x_e − (k0 − ½)`` exactly, whatever the
    (mass-preserving) blur and wherever the edge falls between pixels (a 50 %-crossing
    interpolation is biased with the sub-pixel phase). ``u² = σ² N / C² + W² (π/2) σ² /
    (n_front C²) + (N − W)² (π/2) σ² / (n_opaque C²)``, ``W = x_e − k0 + ½``: the noise σ
    of the N summed pixels, that of the front level (a median of ``n_front`` pixels) and
    that of the blade level (a median of ``n_opaque`` pixels; 0: taken as exact), C the
    step (``∂x_e/∂opaque = −(N − W)/C``).
    """
    n = p.size
    k0 = max(0, j - half_width)
    k1 = min(n - 1, j + 1 + half_width)
    contrast = level_front - opaque
    frac = (p[k0:k1 + 1] - opaque) / contrast
    x_edge = (k0 - 0.5) + float(np.sum(frac))
    width = x_edge - (k0 - 0.5)
    u2 = noise**2 * frac.size / contrast**2
    u2 += (width * noise / contrast) ** 2 * (math.pi / 2) / max(n_front, 1)
    if n_opaque > 0:
        u2 += ((frac.size - width) * noise / contrast) ** 2 * (math.pi / 2) / n_opaque
    return x_edge, math.sqrt(u2)


def _edge_variance(p: np.ndarray, j: int, x_edge: float, half_width: int = 6) -> float:
    """Variance (px²) of the fringes' smoothing: optical blur σ² plus the pixel's 1/12.

    The blade edge is a step integrated over the pixels and blurred, the same smoothing
    every fringe went through. The first difference ``p_k − p_{k+1}`` of the pixels of a
    sharp step at ``x_edge`` is a two-point distribution (weights ``f``, ``1 − f``, ``f``
    the edge's sub-pixel phase) of variance ``f (1 − f)``; blurred, the blur's variance adds
    to it. So ``σ² = M₂ − f (1 − f)`` from the difference's second moment ``M₂`` (taking
    off the phase-averaged 1/6 instead would be biased by up to 1/12 px² with the phase),
    and the fringes, integrated over the pixel box, are smoothed by ``σ² + 1/12``.
    """
    k0 = max(0, j - half_width)
    k1 = min(p.size - 1, j + 1 + half_width)
    dp = -np.diff(p[k0:k1 + 1])  # not clipped: zero-mean noise leaves the moments unbiased
    if not dp.sum() > 0:
        return 1.0 / 12.0
    x = np.arange(k0, k1) + 0.5
    m = float(np.sum(x * dp) / dp.sum())
    second_moment = float(np.sum((x - m) ** 2 * dp) / dp.sum())
    f = (x_edge + 0.5) - math.floor(x_edge + 0.5)  # pixel ⌊x_e + ½⌋ is covered over 1 − f
    return max(second_moment - f * (1.0 - f), 0.0) + 1.0 / 12.0


def _edge_variance_u(p: np.ndarray, j: int, x_edge: float, noise: float, u_edge: float,
                     half_width: int = 6) -> float:
    """Standard uncertainty (px²) of :func:`_edge_variance` from the pixel noise.

    ``M₂ = Σ (x_k − m)² d_k / C`` with ``d_k = p_k − p_{k+1}`` and the step ``C = Σ d_k``
    is, to first order (``∂M₂/∂m = 0``), linear in the pixels: with
    ``ã_k = (x_k − m)² − M₂``, ``∂M₂/∂p_k = (ã_k − ã_{k−1})/C``. Each pixel carries the
    noise σ; the phase term ``f (1 − f)`` moves by ``(1 − 2f) u(x_edge)``.
    """
    k0 = max(0, j - half_width)
    k1 = min(p.size - 1, j + 1 + half_width)
    dp = -np.diff(p[k0:k1 + 1])
    contrast = float(dp.sum())
    if not contrast > 0:
        return 0.0
    x = np.arange(k0, k1) + 0.5
    m = float(np.sum(x * dp) / contrast)
    a = (x - m) ** 2 - float(np.sum((x - m) ** 2 * dp) / contrast)
    grad = (np.r_[a, 0.0] - np.r_[0.0, a]) / contrast
    f = (x_edge + 0.5) - math.floor(x_edge + 0.5)
    return math.hypot(noise * float(np.sqrt(np.sum(grad**2))), (1.0 - 2.0 * f) * u_edge)


def _locator_bias(windows: list[tuple[int, int]], ufrac: np.ndarray, x_c: float,
                  L_px: float, *, tb: float, wavelength: float, blur_var: float,
                  finesse: float = FINESSE_SI, subsamples: int = 16,
                  offsets: np.ndarray | None = None) -> np.ndarray:
    """Bias of the extremum locator on each fringe (px): located − true position.

    The locator is run on a model of the line: the Fabry–Perot fringes of the air gap
    between the two Si surfaces (docs/physics.md §1) ``T = 1/(1 + F sin²(2π g/λ))``,
    ``F = 4R/(1 − R)²``, of the opening profile (eq. II.9) ``g = (tb/2)(3u² − u³)``,
    ``u = (x − x_c)/L``, integrated over each pixel ``[k − ½, k + ½]`` and blurred by the
    optical blur measured on the blade edge (``blur_var`` − the pixel's 1/12), with the
    same parabola windows as the data. The true extremum ``m`` is at ``x_c + L u_m``. The
    chirp of the fringes makes both the blur and the parabola fit move the vertices towards
    the contact point; this is that shift to all orders in (blur, window)/fringe spacing
    (to first order ``(β + 3σ²) φ″/(2φ′)`` with ``φ″/φ′ = g″/g′``, ``β = Σd⁴/Σd²`` over
    the window; that first order missed ~0.05–0.1 px on narrow fringes). The
    vertex of a parabola does not depend on the profile's offset or scale, so the model
    needs no intensities. To first order the shift does not depend on the fringe shape;
    beyond, the Airy shape matters (its dark fringes are broader than a cosine's, its
    bright ones narrower: a cosine model leaves ∓0.05 px on them).

    ``offsets`` (px, zero mean): the contact point of each row of the band averaged into
    the line, relative to the band's mean ``x_c`` (a front bowed across the beam; the
    load point is the same for every row). The model is then the mean of the rows'
    fringes, and the true position the rows' mean ``x_c + L u_m``: averaging fringes
    displaced by δ moves the averaged extremum by about ``−½ (f‴/f″) Var(δ)`` (f: the
    chirped, asymmetric fringe), which is +0.04–0.07 px on the first dark fringe of the
    outer bands of a front bowed by 6 px (0.3 mm at 0.05 mm/px).
    """
    lo_all = min(lo for lo, _ in windows) - 8
    hi_all = max(hi for _, hi in windows) + 8
    k = np.arange(lo_all, hi_all, dtype=float)
    sub = (np.arange(subsamples) + 0.5) / subsamples - 0.5
    shift = np.zeros(1) if offsets is None else np.asarray(offsets, dtype=float)
    xc_rows = (x_c + shift)[:, None, None]
    u = np.clip((k[None, :, None] + sub[None, None, :] - xc_rows)
                / (L_px - shift)[:, None, None], 0.0, 1.0)
    half_phase = (math.pi * tb / wavelength) * (3.0 * u**2 - u**3)  # 2π g/λ
    model = (1.0 / (1.0 + finesse * np.sin(half_phase) ** 2)).mean(axis=(0, 2))
    optical = blur_var - 1.0 / 12.0
    if optical > 1e-6:
        model = gaussian_filter1d(model, math.sqrt(optical), mode="nearest")
    bias = np.zeros(len(windows))
    for i, ((lo, hi), um) in enumerate(zip(windows, ufrac, strict=True)):
        if hi - lo < 3:
            continue
        v, _ = _quadratic_vertex(np.arange(lo, hi, dtype=float),
                                 model[lo - lo_all:hi - lo_all])
        if math.isfinite(v):
            bias[i] = v - (x_c + L_px * um)
    return bias


def _line_measure(p: np.ndarray, *, tb: float, wavelength: float, b_px: float,
                  max_extrema: int, source: str, offsets: np.ndarray | None = None) -> dict:
    """Measure one band-averaged profile with the blade on the right (pixel units)."""
    n = p.size
    ps = gaussian_filter1d(p, 1.0, mode="nearest")
    bonded = float(gaussian_filter1d(p, 3.0, mode="nearest").max())
    tail = max(3, n // 100)
    opaque = float(np.median(p[-tail:]))
    noise = float(np.std(np.diff(p[-tail * 3:])) / math.sqrt(2.0)) if n > 9 * tail else 0.0
    if not (bonded > 0 and opaque < 0.35 * bonded):
        raise InputError(source, "blade", "an opaque (dark) blade at one end of the image",
                         f"end level {opaque / bonded if bonded > 0 else math.nan:.2f} "
                         "of the bonded level")
    contrast = bonded - opaque

    # --- blade edge: 50 % crossing between the blade level and the level in front of it
    above = np.nonzero(ps > opaque + 0.2 * contrast)[0]
    if above.size == 0 or above[-1] < 10:
        raise InputError(source, "blade", "a blade edge with an unbonded gap in front of it")
    j1 = int(above[-1])
    front = ps[max(0, j1 - 30): max(1, j1 - 4)]
    level_front = float(np.median(front))
    half = 0.5 * (level_front + opaque)
    j = j1
    while j + 1 < n and ps[j + 1] >= half:
        j += 1
    while j > 0 and ps[j] < half:
        j -= 1
    slope = float(ps[j] - ps[j + 1]) if j + 1 < n else 0.0
    if not slope > 0:
        raise InputError(source, "blade", "a sharp blade edge")
    x_edge, u_edge = _edge_by_area(p, j, level_front, opaque, noise, front.size)
    blur2 = _edge_variance(p, j, x_edge)

    # --- fringe extrema between the bonded area and the blade
    stop = math.floor(x_edge) - 3
    seg = ps[:stop]
    thr = max(0.08 * contrast, 6.0 * noise)
    mins, _ = find_peaks(-seg, prominence=thr)
    maxs, _ = find_peaks(seg, prominence=0.5 * thr)
    if mins.size == 0:
        raise InputError(source, "fringe", "a dark interference fringe between the bonded "
                         "area and the blade")
    first = int(mins[0])
    if ps[:first].max() < 0.8 * bonded:
        raise InputError(source, "fringe", "a bonded (bright) area before the first dark "
                         "fringe")
    # the pixel noise for the uncertainties, from more pixels than the detection's tail
    # estimate: second differences (slopes cancel) of the bonded plateau and of the
    # blade's tail, pooled by their median absolute deviation
    d2 = np.concatenate([np.diff(p[:first // 2], 2), np.diff(p[-tail * 3:], 2)])
    noise_u = 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / math.sqrt(6.0)
    _, u_edge = _edge_by_area(p, j, level_front, opaque, noise_u, front.size,
                              n_opaque=tail)
    seq = [first]
    kinds = [0]  # 0 = minimum, 1 = maximum
    cand = sorted([(int(m), 0) for m in mins if m > first] + [(int(m), 1) for m in maxs
                                                              if m > first])
    for pos, kind in cand:
        if kind == kinds[-1]:
            break  # alternation broken: fringes no longer resolved
        spacing = pos - seq[-1]
        if spacing < 2:
            break
        if len(seq) >= 2 and spacing > 1.6 * (seq[-1] - seq[-2]) + 1:
            break  # spacing must shrink towards the blade (chirped fringes)
        seq.append(pos)
        kinds.append(kind)
        if len(seq) >= max_extrema:
            break

    # sub-pixel positions
    xs, us, windows = [], [], []
    for i, pos in enumerate(seq):
        left = pos - seq[i - 1] if i > 0 else seq[1] - pos if len(seq) > 1 else 8
        right = seq[i + 1] - pos if i + 1 < len(seq) else left
        hw = int(np.clip(round(min(left, right) / 3.0), 1, 8))
        lo, hi = max(0, pos - hw), min(n, pos + hw + 1)
        xv, uv = _quadratic_vertex(np.arange(lo, hi, dtype=float), p[lo:hi], noise_u)
        windows.append((lo, hi))
        if not (math.isfinite(xv) and abs(xv - pos) <= hw):
            xv, uv = float(pos), 0.5
            windows[-1] = (pos, pos)  # no parabola: no locator bias to take off
        xs.append(xv)
        us.append(max(uv, 0.05))
    xs = np.asarray(xs)
    us = np.asarray(us)
    orders = np.arange(1, xs.size + 1)
    if np.any(orders * wavelength / 4.0 >= tb):
        raise InputError(source, "wavelength", "fringe gaps m·λ/4 below the blade thickness",
                         wavelength)
    ufrac = np.array([_cubic_fraction(m * wavelength / (2.0 * tb)) for m in orders])

    # --- contact point: x_m = x_c + (x_load − x_c) u_m, linear in x_c (eq. II.9)
    x_load = x_edge + b_px
    w = 1.0 / us**2
    c = 1.0 - ufrac
    raw = xs
    for _ in range(3):  # the locator bias depends on x_c and L = x_load − x_c: iterate
        x_c = float(np.sum(w * c * (xs - x_load * ufrac)) / np.sum(w * c * c))
        xs = raw - _locator_bias(windows, ufrac, x_c, max(x_load - x_c, 1.0), tb=tb,
                                 wavelength=wavelength, blur_var=blur2, offsets=offsets)
    # the first fringes are the widest: half period L (u₂ − u₁), tested against
    # _MIN_HALF_PERIOD_PX on the whole picture (in measure_unbonded: one line's wrong fit
    # must not keep its own wrong fringes while the others are refused)
    half_period = max(x_load - x_c, 1.0) * (_cubic_fraction(wavelength / tb)
                                            - _cubic_fraction(wavelength / (2.0 * tb)))
    if np.any(np.diff(raw) <= 0.0):
        raise InputError(source, "fringe", "resolved fringes (their sub-pixel extrema in "
                         "order); the pixel may be too coarse for this unbonded length")
    x_c = float(np.sum(w * c * (xs - x_load * ufrac)) / np.sum(w * c * c))
    # what the locator-bias correction leaves, propagated to x_c through its linear fit
    # (δx_c = Σ K_m δx_m, K_m = w_m c_m / Σ w c²) and to the first dark fringe x_1:
    # * the blur σ² measured on this line's own edge, with its noise (independent per line);
    # * the fringe shape: the Airy fringes of the model against the two-beam cosine that
    #   partially coherent light tends to at larger gaps (common to the lines; the true
    #   shape is anywhere between, a uniform spread of that difference: /√12)
    K = w * c / float(np.sum(w * c * c))
    L_now = max(x_load - x_c, 1.0)
    bias = raw - xs
    d_var = 0.05
    dbias = (_locator_bias(windows, ufrac, x_c, L_now, tb=tb, wavelength=wavelength,
                           blur_var=blur2 + d_var, offsets=offsets) - bias) / d_var
    u_var = _edge_variance_u(p, j, x_edge, noise_u, u_edge)
    u_blur_contact = abs(float(K @ dbias)) * u_var
    u_blur_fringe = abs(float(dbias[0])) * u_var
    shape = _locator_bias(windows, ufrac, x_c, L_now, tb=tb, wavelength=wavelength,
                          blur_var=blur2, finesse=1e-3 * FINESSE_SI, offsets=offsets) - bias
    sys_contact = abs(float(K @ shape)) / math.sqrt(12.0)
    sys_fringe = abs(float(shape[0])) / math.sqrt(12.0)
    model = x_c + (x_load - x_c) * ufrac
    resid = xs - model
    rms = float(math.sqrt(np.mean(resid**2)))
    var_c = 1.0 / float(np.sum(w * c * c))
    chi2, orders_wrong = 1.0, False
    if xs.size >= 2:  # one parameter (x_c): any second extremum tests the fringe orders
        chi2 = max(float(np.sum(w * resid**2)) / (xs.size - 1), 1.0)
        var_c *= chi2
        orders_wrong = bool(chi2_dist.sf(chi2 * (xs.size - 1), xs.size - 1) < _LINES_ALPHA)
    # the first dark fringe's vertex curvature (intensity/px²): its u is ∝ 1/|c₂|, shared
    # with the other lines' (measure_unbonded)
    lo0, hi0 = windows[0]
    c2_first = (float(np.polyfit(np.arange(lo0, hi0) - 0.5 * (lo0 + hi0 - 1), p[lo0:hi0],
                                 2)[0]) if hi0 - lo0 >= 3 else math.nan)
    dxc_dload = -float(np.sum(w * c * ufrac) / np.sum(w * c * c))
    u_c = math.sqrt(var_c + (dxc_dload * u_edge) ** 2 + u_blur_contact**2)
    L_fit = math.nan
    if xs.size >= 3:
        A = np.vstack([np.ones_like(ufrac), ufrac]).T * np.sqrt(w)[:, None]
        sol = np.linalg.lstsq(A, xs * np.sqrt(w), rcond=None)[0]
        L_fit = float(sol[1])
    return {
        "x_edge": x_edge, "u_edge": u_edge, "x_fringe": float(xs[0]),
        # wrong fringe orders show in χ², and move the first fringe too; a smaller excess
        # is the narrow fringes' (near the blade), not the first fringe's
        "u_fringe_scale": math.sqrt(chi2) if orders_wrong else 1.0,
        "c2_fringe": c2_first,
        "x_contact": x_c, "u_contact": u_c, "x_load": x_load, "extrema": xs,
        "sys_contact": sys_contact, "sys_fringe": sys_fringe, "blur_var": blur2,
        "rms": rms, "L_fit": L_fit, "n": int(xs.size), "half_period": half_period,
        "u_fringe_noise": float(us[0]), "chi2": chi2, "u_blur_fringe": u_blur_fringe,
        "u_blur_var": u_var,
    }


def _first_fringe_u(ms: list[dict]) -> list[float]:
    """Standard uncertainty (px) of each line's first dark fringe.

    The parabola vertex's u from the pixel noise is ``∝ 1/|c₂|`` (c₂: the fitted
    curvature). At high noise one line's c₂ is off by ±30 %, and a noisy u is a
    miscalibrated one: the lines with u too small have heavy-tailed pulls, and the mean
    over the lines, whose u² = Σ u_i²/n² is dominated by those with u too large,
    over-covers. The lines read the same fringe (a bow changes its curvature only to
    second order), so the vertex u uses the lines' mean |c₂|. With the
    blur's error (``u_blur_fringe``) and, where the fringe orders may be wrong (χ² test),
    the χ² scale.
    """
    c2 = np.array([abs(m["c2_fringe"]) for m in ms])
    ok = np.isfinite(c2) & (c2 > 0)
    mean_c2 = float(c2[ok].mean()) if ok.any() else math.nan
    out = []
    for m, c, good in zip(ms, c2, ok, strict=True):
        u = m["u_fringe_noise"] * (c / mean_c2 if good else 1.0)
        out.append(math.hypot(u * m["u_fringe_scale"], m["u_blur_fringe"]))
    return out


# ---------------------------------------------------------------------------------------
# Whole picture
# ---------------------------------------------------------------------------------------


#: Probability below which the lines' χ² says they disagree beyond their uncertainties.
_LINES_ALPHA = 0.01
#: Probability below which the lines' scatter scales the uncertainty of their mean.
_BIRGE_ALPHA = 0.05


def _chi2_about(values: np.ndarray, u: np.ndarray, design: np.ndarray) -> tuple[float, int]:
    """χ² of ``values`` (uncertainties ``u``) about their weighted fit by ``design``."""
    w = 1.0 / u**2
    sol = np.linalg.lstsq(design * np.sqrt(w)[:, None], values * np.sqrt(w), rcond=None)[0]
    return float(np.sum(w * (values - design @ sol) ** 2)), values.size - design.shape[1]


def _combine_lines(values: np.ndarray, u: np.ndarray, bow: np.ndarray) -> tuple[float, float]:
    """Mean over the lines and its uncertainty (statistical part).

    Each line has its own noise, so the mean's uncertainty is ``√(Σ u_i²)/n``. The lines
    also test their ``u_i``: where their χ² about the mean (``n − 1`` degrees of freedom)
    says they disagree (probability under ``_BIRGE_ALPHA``), it scales ``u`` by
    ``√(χ²/dof)`` (Birge ratio). Not where it is merely above 1: ``max(χ²/dof, 1)`` with
    two degrees of freedom widens calibrated lines' ``u²`` by 1.37 on average (the mean's
    pulls: std 0.92 at best). A front bowed across the beam (symmetric about its
    mid-line) makes the lines differ for real: the mean still
    measures the mean over the bands, and that scatter is shape, not uncertainty. So where
    the lines disagree about their mean (χ² probability under ``_LINES_ALPHA``), the bow
    ``c₀ + c₂ (y − y₀)²`` (``bow``: the band's mean of ``(y − y₀)²``) is fitted, and if it
    explains them, the scatter about the bow (``n − 2`` dof) scales ``u`` instead.
    """
    n = values.size
    mean = float(values.mean())
    u_mean = float(np.sqrt(np.sum(u**2))) / n
    if n < 2:
        return mean, u_mean
    chi2, dof = _chi2_about(values, u, np.ones((n, 1)))
    if n >= 3 and chi2_dist.sf(chi2, dof) < _LINES_ALPHA and np.ptp(bow) > 0:
        chi2_b, dof_b = _chi2_about(values, u, np.vstack([np.ones(n), bow]).T)
        if chi2_dist.sf(chi2_b, dof_b) >= _LINES_ALPHA:
            chi2, dof = chi2_b, dof_b
    if chi2_dist.sf(chi2, dof) >= _BIRGE_ALPHA:
        return mean, u_mean
    return mean, u_mean * math.sqrt(max(chi2 / dof, 1.0))


def _line_record(m: dict, i: int, yc: int, px: float, to_img, bow: float,
                 u_fringe: float) -> dict:
    """One line's row of :attr:`UnbondedLength.lines` from :func:`_line_measure`."""
    return {
        "line": i, "y_m": yc * px,
        "x_blade_m": to_img(m["x_edge"]), "x_fringe_m": to_img(m["x_fringe"]),
        "x_contact_m": to_img(m["x_contact"]),
        "Lc_m": (m["x_edge"] - m["x_fringe"]) * px,
        "Lc_u_m": math.hypot(m["u_edge"], u_fringe) * px,
        "a_m": (m["x_fringe"] - m["x_contact"]) * px,
        "L_m": (m["x_load"] - m["x_contact"]) * px,
        "L_u_m": math.hypot(m["u_edge"], m["u_contact"]) * px,
        "Lc_sys_u_m": m["sys_fringe"] * px, "L_sys_u_m": m["sys_contact"] * px,
        "L_fit_m": m["L_fit"] * px if math.isfinite(m["L_fit"]) else None,
        "n_extrema": m["n"], "profile_rms_m": m["rms"] * px,
        "_half_period": m["half_period"],
        # (y − y₀)² over the band, y₀ the beam's mid-line (image centre), for the bow
        "_bow": bow,
    }


def _significant_bow(x_contact, u_contact, bow) -> float:
    """Bow ``c₂`` (px/px²) of the lines' contact points, 0 unless it is needed.

    The test of :func:`_combine_lines`: the lines disagree about a straight front
    (χ² probability under ``_LINES_ALPHA``) and ``c₀ + c₂ (y − y₀)²`` explains them.
    """
    x, u, q = (np.asarray(a, dtype=float) for a in (x_contact, u_contact, bow))
    if x.size < 3 or np.ptp(q) <= 0 or not np.all(u > 0):
        return 0.0
    chi2, dof = _chi2_about(x, u, np.ones((x.size, 1)))
    design = np.vstack([np.ones(x.size), q]).T
    chi2_b, dof_b = _chi2_about(x, u, design)
    if chi2_dist.sf(chi2, dof) >= _LINES_ALPHA or chi2_dist.sf(chi2_b, dof_b) < _LINES_ALPHA:
        return 0.0
    w = 1.0 / u**2
    sol = np.linalg.lstsq(design * np.sqrt(w)[:, None], x * np.sqrt(w), rcond=None)[0]
    return float(sol[1])


def measure_unbonded(
    image,
    *,
    px_mm: float,
    tb: float,
    b_mm: float = 1.0,
    b_u_mm: float = 0.05,
    wavelength: float = 1.1e-6,
    lines: int = 3,
    band_px: int | None = None,
    blade_side: str = "auto",
    max_extrema: int = 40,
    source: str = "image",
) -> UnbondedLength:
    """Measure ``Lc``, ``a`` and ``L = Lc + a + b`` on a stopped-front picture.

    Parameters
    ----------
    image : array_like, 2D
        Grayscale picture, rows = y, columns = x (the beam runs along x).
    px_mm : float
        Pixel size (mm).
    tb : float
        Blade thickness (m).
    b_mm, b_u_mm : float
        Bevelled blade edge length and its uncertainty (mm, from microscopy).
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
    >>> r = measure_unbonded(sf.image, px_mm=0.05, tb=310e-6, b_mm=1.0)
    >>> abs(r.L - 0.04) < 1e-4
    True
    """
    for name, value in (("px_mm", px_mm), ("tb", tb), ("wavelength", wavelength)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"--{name.replace('_', '-')}", name, "a positive number", value)
    for name, value in (("b_mm", b_mm), ("b_u_mm", b_u_mm)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise InputError(f"--{name.replace('_', '-')}", name, "a non-negative number",
                             value)
    if blade_side not in ("auto", "right", "left"):
        raise InputError("--blade-side", "blade_side", "'auto', 'right' or 'left'", blade_side)
    if int(lines) != lines or lines < 1:
        raise InputError("--lines", "lines", "an integer ≥ 1", lines)
    img = np.asarray(image)
    if img.ndim != 2 or min(img.shape) < 3 or img.shape[1] < 30:
        raise InputError(source, "image", "a 2D picture at least 3 × 30 pixels",
                         f"shape {img.shape}")
    img = img.astype(np.float64)
    if not np.all(np.isfinite(img)):
        raise InputError(source, "image", "finite pixel values")
    px = px_mm * 1e-3
    b = b_mm * 1e-3
    rows, cols = img.shape
    if blade_side == "auto":
        k = max(3, cols // 50)
        blade_side = "right" if np.median(img[:, -k:]) <= np.median(img[:, :k]) else "left"
    work = img if blade_side == "right" else img[:, ::-1]
    lines = int(lines)
    half = band_px if band_px is not None else max(1, rows // (4 * lines))
    if int(half) != half or half < 0:
        raise InputError("--band-px", "band_px", "an integer ≥ 0", band_px)
    centres = [round((i + 1) * rows / (lines + 1)) for i in range(lines)]

    def to_img(x: float) -> float:
        return x * px if blade_side == "right" else (cols - 1 - x) * px

    def measure(yc: int, bow_px: float = 0.0) -> tuple[dict, float]:
        lo, hi = max(0, yc - half), min(rows, yc + half + 1)
        q = (np.arange(lo, hi) - 0.5 * (rows - 1)) ** 2  # (y − y₀)², y₀ the mid-line
        m = _line_measure(work[lo:hi].mean(axis=0), tb=tb, wavelength=wavelength,
                          b_px=b / px, max_extrema=max_extrema, source=source,
                          offsets=None if bow_px == 0.0 else bow_px * (q - q.mean()))
        return m, float(q.mean())

    fits, failures = [], []
    for i, yc in enumerate(centres):
        try:
            fits.append((i, yc, *measure(yc)))
        except InputError as exc:
            failures.append(exc)
    # a front bowed across the beam: each band averages rows whose fringes are displaced,
    # which moves the averaged extrema (second order in the bow); measured again with the
    # bow c₂ of the contact points (x_c = c₀ + c₂ (y − y₀)²) in the locator's model
    c2 = _significant_bow([f[2]["x_contact"] for f in fits],
                          [f[2]["u_contact"] for f in fits], [f[3] for f in fits])
    if c2 != 0.0:
        redone = []
        for i, yc, m0, q in fits:
            try:
                redone.append((i, yc, measure(yc, c2)[0], q))
            except InputError:  # the straight-front measurement stands
                redone.append((i, yc, m0, q))
        fits = redone
    u_fringe = _first_fringe_u([f[2] for f in fits])
    records = [_line_record(m, i, yc, px, to_img, q, uf)
               for (i, yc, m, q), uf in zip(fits, u_fringe, strict=True)]
    extrema = {i: np.array([to_img(x) for x in m["extrema"]]) for i, _, m, _ in fits}
    if not records:
        raise failures[0]
    df = pd.DataFrame(records)
    half_period = float(df.pop("_half_period").median())
    if half_period < _MIN_HALF_PERIOD_PX:
        raise InputError(source, "fringe", "fringes resolved by the pixels (first half "
                         f"period {half_period:.1f} px, at least {_MIN_HALF_PERIOD_PX} "
                         "px); the pixel is too coarse for this unbonded length")
    bow = df.pop("_bow").to_numpy()
    Lc, Lc_u = _combine_lines(df["Lc_m"].to_numpy(), df["Lc_u_m"].to_numpy(), bow)
    L_meas, L_stat = _combine_lines(df["L_m"].to_numpy(), df["L_u_m"].to_numpy(), bow)
    # the fringe-shape systematic is common to the lines (same fringes): not averaged down
    Lc_u = math.hypot(Lc_u, float(df["Lc_sys_u_m"].mean()))
    L_stat = math.hypot(L_stat, float(df["L_sys_u_m"].mean()))
    a = float(df["a_m"].mean())
    a_u = math.hypot(L_stat, Lc_u)
    b_u = b_u_mm * 1e-3
    from bondlab.energy.dcb import fringe_offset

    a_model = fringe_offset(L_meas, tb, wavelength) if tb < L_meas else math.nan
    return UnbondedLength(Lc=Lc, Lc_u=Lc_u, a=a, a_u=a_u, a_model=a_model, b=b, b_u=b_u,
                          L=L_meas, L_u=math.hypot(L_stat, b_u), blade_side=blade_side,
                          lines=df, extrema=extrema, px_m=px, tb=float(tb),
                          wavelength=float(wavelength))


def annotate_unbonded(image, result: UnbondedLength, path: str | os.PathLike) -> Path:
    """Write a PNG of the picture with the blade edge, fringes and contact point marked.

    The file is written to a temporary name in the same folder and renamed, so a failed
    write leaves nothing behind.

    Parameters
    ----------
    image : array_like, 2D
        The measured picture.
    result : UnbondedLength
        Output of :func:`measure_unbonded`.
    path : str or path-like
        Output PNG path.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.figure import Figure  # no backend needed (none is chosen)

    img = np.asarray(image, dtype=np.float64)
    out = Path(path)
    rows, cols = img.shape
    px_mm = result.px_m * 1e3
    fig = Figure(figsize=(10, max(2.5, 10 * rows / cols + 1.2)))
    ax = fig.add_subplot()
    ax.imshow(img, cmap="gray", extent=(-0.5 * px_mm, (cols - 0.5) * px_mm,
                                        (rows - 0.5) * px_mm, -0.5 * px_mm))
    for rec in result.lines.to_dict("records"):
        y = rec["y_m"] * 1e3
        ax.axhline(y, color="tab:blue", lw=0.5, alpha=0.6)
        ex = result.extrema.get(rec["line"], np.array([]))
        ax.plot(ex * 1e3, np.full(ex.shape, y), "|", color="tab:orange", ms=6)
        ax.plot(rec["x_blade_m"] * 1e3, y, "v", color="tab:red", ms=7)
        ax.plot(rec["x_fringe_m"] * 1e3, y, "o", mfc="none", color="yellow", ms=7)
        ax.plot(rec["x_contact_m"] * 1e3, y, "x", color="cyan", ms=7)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"L = {result.L * 1e3:.3f} ± {result.L_u * 1e3:.3f} mm   "
                 f"(Lc = {result.Lc * 1e3:.3f}, a = {result.a * 1e3:.3f}, "
                 f"b = {result.b * 1e3:.3f} mm)   ▼ blade  ○ 1st fringe  × contact")
    out.parent.mkdir(parents=True, exist_ok=True)
    from bondlab._files import atomic_write  # temp name, 0644, cleaned up on failure

    return atomic_write(out, lambda p: fig.savefig(p, dpi=120, format="png"))
