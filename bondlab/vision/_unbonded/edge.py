"""Levels of a band-averaged profile and the blade edge on it (pixel units, blade on the right).

The opaque blade is the dark end of the profile. Its visible edge is located by the area of
the step between the blade level and the level just in front of it (:func:`edge_by_area`,
unbiased whatever the blur and the edge's sub-pixel phase), and the same step gives the
optical blur every fringe went through (:func:`edge_variance`, thesis section III.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from bondlab.errors import InputError

__all__ = ["BladeEdge", "Levels", "edge_by_area", "edge_variance", "edge_variance_u",
           "locate_blade_edge", "pixel_noise", "profile_levels"]


@dataclass(frozen=True)
class Levels:
    """Intensity levels of one profile.

    Attributes
    ----------
    smooth : ndarray
        The profile smoothed by a 1 px Gaussian (for detection, not for positions).
    bonded, opaque : float
        Bright bonded level (maximum of a 3 px smoothing) and blade level (median of the
        last ``tail`` pixels).
    tail : int
        Pixels of the blade end used for its level.
    noise : float
        Detection noise from the blade's tail (0 on a profile too short for it).
    """

    smooth: np.ndarray
    bonded: float
    opaque: float
    tail: int
    noise: float

    @property
    def contrast(self) -> float:
        """Bonded minus blade level."""
        return self.bonded - self.opaque


@dataclass(frozen=True)
class BladeEdge:
    """The blade edge on one profile.

    Attributes
    ----------
    j : int
        Last pixel at or above the 50 % level in front of the edge.
    x : float
        Sub-pixel edge position (px), by the area of the step.
    level_front : float
        Level just in front of the edge (median of ``n_front`` pixels).
    n_front : int
        Pixels in that median.
    blur_var : float
        Smoothing variance of the fringes (px²): optical blur σ² plus the pixel's 1/12.
    """

    j: int
    x: float
    level_front: float
    n_front: int
    blur_var: float


def profile_levels(p: np.ndarray, source: str) -> Levels:
    """Bonded and blade levels of a profile; InputError where no dark blade ends it."""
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
    return Levels(smooth=ps, bonded=bonded, opaque=opaque, tail=tail, noise=noise)


def locate_blade_edge(p: np.ndarray, levels: Levels, source: str) -> BladeEdge:
    """The blade edge: the 50 % crossing between the blade level and the level in front of
    it, refined by :func:`edge_by_area`, and the blur measured on it."""
    ps, opaque, n = levels.smooth, levels.opaque, p.size
    above = np.nonzero(ps > opaque + 0.2 * levels.contrast)[0]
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
    # the position does not depend on the noise: its uncertainty is taken later, with the
    # pixel noise of pixel_noise (more pixels than the detection's tail estimate)
    x_edge, _ = edge_by_area(p, j, level_front, opaque, levels.noise, front.size)
    return BladeEdge(j=j, x=x_edge, level_front=level_front, n_front=front.size,
                     blur_var=edge_variance(p, j, x_edge))


def pixel_noise(p: np.ndarray, first: int, tail: int) -> float:
    """Pixel noise σ for the uncertainties.

    Second differences (slopes cancel) of the bonded plateau (up to half the first dark
    fringe's position ``first``) and of the blade's tail, pooled by their median absolute
    deviation: more pixels than the detection's tail estimate.
    """
    d2 = np.concatenate([np.diff(p[:first // 2], 2), np.diff(p[-tail * 3:], 2)])
    return 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / math.sqrt(6.0)


def edge_by_area(p: np.ndarray, j: int, level_front: float, opaque: float, noise: float,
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


def edge_variance(p: np.ndarray, j: int, x_edge: float, half_width: int = 6) -> float:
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


def edge_variance_u(p: np.ndarray, j: int, x_edge: float, noise: float, u_edge: float,
                    half_width: int = 6) -> float:
    """Standard uncertainty (px²) of :func:`edge_variance` from the pixel noise.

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
