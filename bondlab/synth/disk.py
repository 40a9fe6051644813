"""Synthetic calibration image: a disk of known diameter, blurred and noisy.

The disk of diameter D (mm) images as an axis-aligned ellipse of semi-axes
``D/2 · px_per_mm_x`` and ``D/2 · px_per_mm_y`` pixels (pixel centres at integer coordinates).
Edge pixels get their area coverage (signed-distance anti-aliasing, accurate to ~1e-3 px),
then Gaussian blur, noise and quantisation as in :mod:`bondlab.synth.render`.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bondlab._deprecated import renamed_argument
from bondlab._validate import finite_number
from bondlab.synth.render import quantize

__all__ = ["render_disk"]


def render_disk(
    shape: tuple[int, int],
    diameter_mm: float,
    px_per_mm_x: float | None = None,
    px_per_mm_y: float | None = None,
    *,
    center_px: tuple[float, float] | None = None,
    disk_level: float = 0.1,
    background_level: float = 1.0,
    blur_px: float = 1.5,
    noise_rel: float = 0.01,
    bit_depth: int = 16,
    rng=None,
    px_mm_x: float | None = None,
    px_mm_y: float | None = None,
) -> np.ndarray:
    """Render a calibration disk.

    Parameters
    ----------
    shape : (rows, cols)
        Image size.
    diameter_mm : float
        True disk diameter in mm.
    px_per_mm_x, px_per_mm_y : float
        Pixels per mm along x (columns) and y (rows); ``px_per_mm_y`` defaults to
        ``px_per_mm_x``.
    center_px : (x, y), optional
        Disk centre in pixels (default: image centre plus a fraction of a pixel).
    disk_level, background_level : float, optional
        Relative intensities (1 = bonded level of :func:`~bondlab.synth.render.quantize`).
    blur_px : float, optional
        Gaussian blur, pixels.
    noise_rel : float, optional
        Additive noise, relative to the bonded level.
    bit_depth : {8, 12, 16}, optional
        Camera depth.
    rng : Generator, int or None, optional
        Noise source (None: seed 0).
    px_mm_x, px_mm_y : float, optional
        Deprecated names of ``px_per_mm_x`` and ``px_per_mm_y`` (DeprecationWarning).

    Returns
    -------
    ndarray of uint8 or uint16

    Examples
    --------
    >>> img = render_disk((64, 64), diameter_mm=4.0, px_per_mm_x=10.0, noise_rel=0.0)
    >>> img.shape, img.dtype.name, int(img[32, 32]) < int(img[0, 0])
    ((64, 64), 'uint16', True)
    """
    rows, cols = (int(v) for v in shape)
    px_x = renamed_argument("render_disk", "px_mm_x", "px_per_mm_x", px_mm_x, px_per_mm_x)
    px_y = renamed_argument("render_disk", "px_mm_y", "px_per_mm_y", px_mm_y, px_per_mm_y)
    px_y = px_x if px_y is None else px_y
    for name, value in (("diameter_mm", diameter_mm), ("px_per_mm_x", px_x),
                        ("px_per_mm_y", px_y)):
        finite_number(value, "render_disk", name, positive=True, expected="a positive number")
    xc, yc = center_px if center_px is not None else (cols / 2 - 0.37, rows / 2 + 0.21)
    r_x = 0.5 * diameter_mm * px_x
    r_y = 0.5 * diameter_mm * px_y
    y, x = np.mgrid[0:rows, 0:cols].astype(np.float64)
    u, v = (x - xc) / r_x, (y - yc) / r_y
    rho = np.sqrt(u * u + v * v)
    # signed distance (px) to the ellipse, first order: (rho − 1) / |∇rho|
    safe = np.maximum(rho, 1e-9)
    grad = np.sqrt((u / r_x) ** 2 + (v / r_y) ** 2) / safe
    distance = (rho - 1.0) / np.maximum(grad, 1e-12)
    coverage = np.clip(0.5 - distance, 0.0, 1.0)
    intensity = background_level + (disk_level - background_level) * coverage
    if blur_px > 0:
        intensity = ndimage.gaussian_filter(intensity, blur_px, mode="nearest")
    return quantize(intensity, bit_depth=bit_depth, noise_rel=noise_rel, rng=rng)
