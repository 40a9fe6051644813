"""Physically based IR transmission pictures from an air-gap field (docs/physics.md §1).

Light at normal incidence crosses the two silicon wafers and the air gap g between them.
The gap is a Fabry–Perot cavity between two Si/air surfaces of reflectance R::

    T_coh(g) = 1 / (1 + F sin²(2π g / λ)),   F = 4R / (1 − R)²       (docs/physics.md §1)

Bonded (g = 0) is bright (T = 1); the first dark fringe is at g = λ/4; one fringe period is
λ/2 of gap. A finite source bandwidth washes the fringes out at large gaps. We model that
with a Gaussian visibility envelope V(g) = exp(−(g / g_c)²) (g_c = ``coherence_gap_m``)
around the incoherent mean ⟨T⟩ = 1/sqrt(1 + F) (the average of T_coh over one period)::

    T(g) = ⟨T⟩ + V(g) (T_coh(g) − ⟨T⟩)

The envelope is a modelling choice of bondlab (not from the thesis); it keeps T(0) = 1 and
the dark fringes at g = (2k + 1) λ/4 (the first one moves by ~1e-4 relative for
g_c = 20 µm).

Image formation: intensity = illumination × T; the blade (``opaque_mask``) is
:data:`OPAQUE_LEVEL`, off-beam pixels (``outside_mask``) are :data:`BACKGROUND_LEVEL`;
Gaussian optical blur; additive Gaussian noise of standard deviation ``noise_rel`` × the
bonded level; the bonded level maps to :data:`BONDED_FRACTION` of full scale; 8-bit in
uint8, 12- and 16-bit in uint16.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from bondlab._validate import finite_number
from bondlab.errors import InputError

__all__ = [
    "BACKGROUND_LEVEL",
    "BONDED_FRACTION",
    "OPAQUE_LEVEL",
    "REFLECTANCE_SI",
    "WAVELENGTH_M",
    "expose",
    "finesse_coefficient",
    "pixel_transmission",
    "quantize",
    "render_gap_image",
    "transmission",
]

#: Reflectance of a Si/air surface at normal incidence (n_Si ≈ 3.5), docs/physics.md §1.
REFLECTANCE_SI = 0.31
#: Default IR wavelength, docs/physics.md §1 (λ ≈ 1–1.1 µm).
WAVELENGTH_M = 1.1e-6
#: Intensity (relative to bonded, unit illumination) of the opaque blade.
OPAQUE_LEVEL = 0.03
#: Intensity of off-beam pixels (no wafer in the light path: holder / background).
BACKGROUND_LEVEL = 0.15
#: Fraction of full scale that the bonded level (T = 1, illumination 1) maps to.
BONDED_FRACTION = 0.85
_MAX_EXPONENT = 50.0  # exp(-50) ≈ 2e-22: beyond, the fringe visibility is taken as 0


def finesse_coefficient(reflectance: float = REFLECTANCE_SI) -> float:
    """Coefficient of finesse F = 4R/(1 − R)² (docs/physics.md §1).

    Examples
    --------
    >>> round(finesse_coefficient(0.31), 4)
    2.6045
    """
    if not (0.0 <= reflectance < 1.0):
        raise InputError("transmission", "reflectance", "0 <= R < 1", got=reflectance)
    return 4.0 * reflectance / (1.0 - reflectance) ** 2


def transmission(
    gap_m,
    wavelength_m: float = WAVELENGTH_M,
    reflectance: float = REFLECTANCE_SI,
    coherence_gap_m: float = 20e-6,
):
    """IR transmission through an air gap between two Si surfaces, with fringe fading.

    Parameters
    ----------
    gap_m : array_like
        Air gap in metres (≥ 0).
    wavelength_m : float, optional
        Wavelength λ in metres.
    reflectance : float, optional
        Reflectance R of one Si/air surface.
    coherence_gap_m : float, optional
        Gap g_c over which fringe visibility falls by 1/e (``inf``: no fading).

    Returns
    -------
    ndarray
        T(g) in (0, 1], same shape as ``gap_m``; 1 where bonded.

    Examples
    --------
    >>> float(transmission(0.0))
    1.0
    >>> t = transmission(1.1e-6 / 4, coherence_gap_m=float("inf"))
    >>> round(float(t), 4) == round(1 / (1 + finesse_coefficient(0.31)), 4)
    True
    """
    finite_number(wavelength_m, "transmission", "wavelength_m", positive=True,
                  expected="a positive wavelength")
    if not coherence_gap_m > 0:
        raise InputError("transmission", "coherence_gap_m", "> 0", got=coherence_gap_m)
    gap = np.asarray(gap_m, dtype=np.float64)
    if not np.all(np.isfinite(gap)) or np.any(gap < 0):
        raise InputError("transmission", "gap_m", "finite gaps >= 0 (metres)")
    finesse = finesse_coefficient(reflectance)
    phase = (2.0 * math.pi / wavelength_m) * gap
    t_coherent = 1.0 / (1.0 + finesse * np.sin(phase) ** 2)
    if math.isinf(coherence_gap_m):
        return t_coherent
    t_mean = 1.0 / math.sqrt(1.0 + finesse)  # average of T_coh over one fringe period
    exponent = np.minimum(gap / coherence_gap_m, math.sqrt(_MAX_EXPONENT)) ** 2
    visibility = np.where(exponent < _MAX_EXPONENT, np.exp(-exponent), 0.0)
    return t_mean + visibility * (t_coherent - t_mean)


def _full_scale(bit_depth: int) -> tuple[int, type]:
    if bit_depth == 8:
        return 255, np.uint8
    if bit_depth in (12, 16):
        return (1 << bit_depth) - 1, np.uint16
    raise InputError("render", "bit_depth", "8, 12 or 16", got=bit_depth)


def _check_camera(source: str, bit_depth: int, noise_rel: float, blur_px: float) -> None:
    """Refuse a bad camera (depth, noise, blur) before any pixel is computed."""
    finite_number(blur_px, source, "blur_px", non_negative=True)
    finite_number(noise_rel, source, "noise_rel", non_negative=True)
    _full_scale(bit_depth)


def _as_rng(rng) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(0 if rng is None else rng)


def quantize(intensity, *, bit_depth: int = 16, noise_rel: float = 0.01, rng=None) -> np.ndarray:
    """Add noise and convert a relative intensity (bonded = 1) to camera counts.

    Parameters
    ----------
    intensity : ndarray
        Relative intensity; 1 maps to :data:`BONDED_FRACTION` of full scale.
    bit_depth : {8, 12, 16}, optional
        Camera depth (12-bit is stored in uint16).
    noise_rel : float, optional
        Standard deviation of additive Gaussian noise, relative to the bonded level.
    rng : Generator, int or None, optional
        Random source (None: seed 0, so the output is deterministic).

    Returns
    -------
    ndarray of uint8 or uint16

    Examples
    --------
    >>> quantize(np.ones((1, 2)), bit_depth=8, noise_rel=0.0)
    array([[217, 217]], dtype=uint8)
    """
    full, dtype = _full_scale(bit_depth)
    finite_number(noise_rel, "render", "noise_rel", non_negative=True)
    signal = np.asarray(intensity, dtype=np.float64)
    if noise_rel > 0:
        signal = signal + noise_rel * _as_rng(rng).standard_normal(signal.shape)
    counts = np.clip(signal * (BONDED_FRACTION * full), 0.0, float(full))
    return np.rint(counts).astype(dtype)


def _mask(mask, shape, name: str) -> np.ndarray | None:
    if mask is None:
        return None
    m = np.asarray(mask, dtype=bool)
    if m.shape != shape:
        raise InputError("render_gap_image", name, f"a boolean array of shape {shape}",
                         got=m.shape)
    return m


def render_gap_image(
    gap_m,
    *,
    wavelength_m: float = WAVELENGTH_M,
    reflectance: float = REFLECTANCE_SI,
    coherence_gap_m: float = 20e-6,
    bit_depth: int = 16,
    noise_rel: float = 0.01,
    blur_px: float = 1.0,
    illumination=None,
    opaque_mask=None,
    outside_mask=None,
    rng=None,
    supersample: int = 1,
) -> np.ndarray:
    """IR camera picture of an air-gap field (docs/physics.md §1).

    Parameters
    ----------
    gap_m : array_like, 2D
        Air gap in metres; rows = y, columns = x.
    wavelength_m, reflectance, coherence_gap_m : float, optional
        Optics, see :func:`transmission`.
    bit_depth : {8, 12, 16}, optional
        Camera depth; 8-bit → uint8, 12/16-bit → uint16.
    noise_rel : float, optional
        Additive Gaussian noise, standard deviation relative to the bonded level.
    blur_px : float, optional
        Standard deviation of the Gaussian optical blur in pixels (0: none).
    illumination : array_like, optional
        Relative illumination (vignetting), broadcastable to the image; default 1.
    opaque_mask : array_like of bool, optional
        Blade pixels: dark and opaque.
    outside_mask : array_like of bool, optional
        Off-beam pixels: background level.
    rng : Generator, int or None, optional
        Noise source (None: seed 0, deterministic).
    supersample : int, optional
        ``gap_m`` is sampled ``supersample`` times finer than the pixels along both axes;
        the transmission is averaged over each pixel (pixel integration: fringes finer
        than a pixel wash out instead of aliasing into moiré). Masks and illumination are
        at pixel resolution.

    Returns
    -------
    ndarray of uint8 or uint16, shape ``gap_m.shape // supersample``

    Raises
    ------
    InputError
        Not 2D, non-finite or negative gaps, bad masks or bit depth.

    Examples
    --------
    >>> gap = np.zeros((4, 8)); gap[:, 4:] = 1.1e-6 / 4  # bonded | first dark fringe
    >>> img = render_gap_image(gap, noise_rel=0.0, blur_px=0.0, bit_depth=8)
    >>> int(img[0, 0]), int(img[0, 7])
    (217, 60)
    """
    gap = np.asarray(gap_m, dtype=np.float64)
    if gap.ndim != 2:
        raise InputError("render_gap_image", "gap_m", "a 2D array (rows = y, cols = x)",
                         got=f"shape {gap.shape}")
    _check_camera("render_gap_image", bit_depth, noise_rel, blur_px)
    k = int(supersample)
    if k < 1 or gap.shape[0] % k or gap.shape[1] % k:
        raise InputError("render_gap_image", "supersample",
                         f"an integer >= 1 dividing the gap shape {gap.shape}", got=supersample)
    intensity = pixel_transmission(gap, k, wavelength_m, reflectance, coherence_gap_m)
    return expose(
        intensity, bit_depth=bit_depth, noise_rel=noise_rel, blur_px=blur_px,
        illumination=illumination, opaque_mask=opaque_mask, outside_mask=outside_mask,
        rng=rng,
    )


def pixel_transmission(
    gap_m,
    supersample: int = 1,
    wavelength_m: float = WAVELENGTH_M,
    reflectance: float = REFLECTANCE_SI,
    coherence_gap_m: float = 20e-6,
) -> np.ndarray:
    """Transmission averaged over each pixel of a ``supersample``-times finer gap field.

    Examples
    --------
    >>> pixel_transmission(np.zeros((4, 6)), 2).shape
    (2, 3)
    """
    intensity = transmission(gap_m, wavelength_m, reflectance, coherence_gap_m)
    k = int(supersample)
    if k > 1:
        rows, cols = intensity.shape[0] // k, intensity.shape[1] // k
        intensity = intensity.reshape(rows, k, cols, k).mean(axis=(1, 3))
    return intensity


def expose(
    intensity,
    *,
    bit_depth: int = 16,
    noise_rel: float = 0.01,
    blur_px: float = 1.0,
    illumination=None,
    opaque_mask=None,
    outside_mask=None,
    rng=None,
) -> np.ndarray:
    """Camera exposure of a relative transmission map: illumination, masks, blur, noise.

    Parameters are those of :func:`render_gap_image`; ``intensity`` is the transmission
    at pixel resolution.

    Returns
    -------
    ndarray of uint8 or uint16

    Examples
    --------
    >>> expose(np.ones((2, 2)), bit_depth=8, noise_rel=0.0, blur_px=0.0)[0, 0]
    np.uint8(217)
    """
    _check_camera("expose", bit_depth, noise_rel, blur_px)
    intensity = np.asarray(intensity, dtype=np.float64)
    if illumination is not None:
        intensity = intensity * np.asarray(illumination, dtype=np.float64)
    outside = _mask(outside_mask, intensity.shape, "outside_mask")
    opaque = _mask(opaque_mask, intensity.shape, "opaque_mask")
    if outside is not None:
        intensity = np.where(outside, BACKGROUND_LEVEL, intensity)
    if opaque is not None:
        intensity = np.where(opaque, OPAQUE_LEVEL, intensity)
    if blur_px > 0:
        intensity = ndimage.gaussian_filter(intensity, blur_px, mode="nearest")
    return quantize(intensity, bit_depth=bit_depth, noise_rel=noise_rel, rng=rng)
