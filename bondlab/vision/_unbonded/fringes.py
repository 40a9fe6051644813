"""Fringe extrema between the bonded area and the blade, and the bias of their locator.

Starting from the bonded (bright) side, the alternating dark and bright fringes are the
extrema of the transmission: extremum ``m = 1, 2, 3, ...`` sits at the gap ``m λ/4`` (odd
``m``: dark fringe ``k = (m−1)/2`` at ``(2k+1) λ/4``; even: bright), on the opening profile
``g = (tb/2)(3u² − u³)`` (eq. II.9) at ``u_m`` (:func:`extremum_fractions`). Each is located
by a local quadratic fit (:func:`subpixel_extrema`), less that fit's bias on chirped,
blurred fringes (:class:`FringeModel`, the locator run on a model of the line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

from bondlab.energy.profile import _cubic_fraction
from bondlab.errors import InputError
from bondlab.vision._unbonded.edge import Levels

__all__ = ["FINESSE_SI", "MIN_HALF_PERIOD_PX", "FringeModel", "detect_extrema",
           "extremum_fractions", "first_half_period", "fringe_sequence", "quadratic_vertex",
           "subpixel_extrema"]

#: Coefficient of finesse ``4R/(1 − R)²`` of a Si/air surface, R = 0.31 (docs/physics.md §1).
FINESSE_SI = 4.0 * 0.31 / (1.0 - 0.31) ** 2

#: Shortest half period (px) of the first fringes, ``L (u₂ − u₁)``, that is measured.
#: Below it the fringes are sampled by fewer than ~4.5 pixels a period and the sequence
#: found is their beat with the pixel grid (rendered fronts at 0.1 mm/px: L off by up to
#: 1.9 mm at half periods 1.9–2.2 px, right from 2.4 px on). Empirical, not a theorem.
MIN_HALF_PERIOD_PX = 2.3


def quadratic_vertex(x: np.ndarray, y: np.ndarray,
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


def detect_extrema(levels: Levels, x_edge: float,
                   source: str) -> tuple[np.ndarray, np.ndarray]:
    """Minima and maxima (pixel indices) of the smoothed profile in front of the blade.

    A minimum needs a prominence of 8 % of the contrast (at least 6 noise σ), a maximum
    half that. InputError where there is no dark fringe, or no bright bonded area before
    the first one.
    """
    ps = levels.smooth
    seg = ps[:math.floor(x_edge) - 3]
    thr = max(0.08 * levels.contrast, 6.0 * levels.noise)
    mins, _ = find_peaks(-seg, prominence=thr)
    maxs, _ = find_peaks(seg, prominence=0.5 * thr)
    if mins.size == 0:
        raise InputError(source, "fringe", "a dark interference fringe between the bonded "
                         "area and the blade")
    if ps[:int(mins[0])].max() < 0.8 * levels.bonded:
        raise InputError(source, "fringe", "a bonded (bright) area before the first dark "
                         "fringe")
    return mins, maxs


def fringe_sequence(mins: np.ndarray, maxs: np.ndarray, max_extrema: int) -> list[int]:
    """The alternating extrema from the first dark fringe towards the blade (pixels).

    The sequence stops where the alternation breaks or the spacing stops shrinking
    (chirped fringes: each spacing at most 1.6 × the previous + 1 px): there the fringes
    are no longer resolved.
    """
    first = int(mins[0])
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
    return seq


def subpixel_extrema(p: np.ndarray, seq: list[int],
                     noise: float) -> tuple[np.ndarray, np.ndarray, list[tuple[int, int]]]:
    """Sub-pixel extrema, their uncertainties (px) and the parabola windows used.

    Each extremum's parabola spans a third of its distance to the nearer neighbour on
    either side (1 to 8 px). A vertex outside its window is replaced by the pixel itself
    (u = 0.5 px, empty window: no locator bias to take off); u is at least 0.05 px.
    """
    n = p.size
    xs, us, windows = [], [], []
    for i, pos in enumerate(seq):
        left = pos - seq[i - 1] if i > 0 else seq[1] - pos if len(seq) > 1 else 8
        right = seq[i + 1] - pos if i + 1 < len(seq) else left
        hw = int(np.clip(round(min(left, right) / 3.0), 1, 8))
        lo, hi = max(0, pos - hw), min(n, pos + hw + 1)
        xv, uv = quadratic_vertex(np.arange(lo, hi, dtype=float), p[lo:hi], noise)
        windows.append((lo, hi))
        if not (math.isfinite(xv) and abs(xv - pos) <= hw):
            xv, uv = float(pos), 0.5
            windows[-1] = (pos, pos)  # no parabola: no locator bias to take off
        xs.append(xv)
        us.append(max(uv, 0.05))
    return np.asarray(xs), np.asarray(us), windows


def extremum_fractions(count: int, tb: float, wavelength: float, source: str) -> np.ndarray:
    """``u_m`` of extrema ``m = 1 … count``: ``3u² − u³ = m λ/(2 tb)`` (eq. II.9).

    InputError where a gap ``m λ/4`` reaches the blade thickness.
    """
    orders = np.arange(1, count + 1)
    if np.any(orders * wavelength / 4.0 >= tb):
        raise InputError(source, "wavelength", "fringe gaps m·λ/4 below the blade thickness",
                         wavelength)
    return np.array([_cubic_fraction(m * wavelength / (2.0 * tb)) for m in orders])


def first_half_period(L_px: float, tb: float, wavelength: float) -> float:
    """Half period (px) of the first, widest fringes: ``L (u₂ − u₁)``."""
    return L_px * (_cubic_fraction(wavelength / tb) - _cubic_fraction(wavelength / (2.0 * tb)))


@dataclass(frozen=True)
class FringeModel:
    """A model of one line's fringes, to run the extremum locator on.

    Attributes
    ----------
    tb, wavelength : float
        Blade thickness and wavelength (m).
    blur_var : float
        Smoothing variance (px²) measured on the blade edge (optical blur + 1/12).
    offsets : ndarray or None
        Contact point of each row of the band relative to the band's mean (px), or None
        for a straight front.
    """

    tb: float
    wavelength: float
    blur_var: float
    offsets: np.ndarray | None = None

    def bias(self, windows: list[tuple[int, int]], ufrac: np.ndarray, x_c: float,
             L_px: float, *, blur_var: float | None = None,
             finesse: float = FINESSE_SI) -> np.ndarray:
        """:func:`locator_bias` of this model (``blur_var`` overrides the measured one)."""
        return locator_bias(windows, ufrac, x_c, L_px, tb=self.tb, wavelength=self.wavelength,
                            blur_var=self.blur_var if blur_var is None else blur_var,
                            finesse=finesse, offsets=self.offsets)


def locator_bias(windows: list[tuple[int, int]], ufrac: np.ndarray, x_c: float,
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
        v, _ = quadratic_vertex(np.arange(lo, hi, dtype=float),
                                model[lo - lo_all:hi - lo_all])
        if math.isfinite(v):
            bias[i] = v - (x_c + L_px * um)
    return bias
