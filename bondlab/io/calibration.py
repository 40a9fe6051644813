"""Pixel scale of the camera: from an image of a disk of known diameter, or given by hand.

The disk method (sub-pixel edge + ellipse fit):

1. Otsu threshold; the disk is the largest connected region (bright or dark) that does
   not touch the image border.
2. Inside and outside grey levels are medians well inside and well outside the region;
   the edge is where the grey level crosses their mean.
3. Along one ray per pixel of perimeter from the rough centre, the crossing is found with
   sub-pixel (linear) interpolation of a bilinearly sampled, lightly smoothed profile.
4. An ellipse is fitted to the edge points with scikit-image's
   ``EllipseModel.from_estimate`` (total least squares, Halir & Flusser), points farther
   than 4 robust standard deviations are dropped and the fit is repeated once.
5. The half extents of the ellipse along x and y give ``px_per_mm_x = 2 r_x / D`` and
   ``px_per_mm_y = 2 r_y / D`` (the disk is a circle; unequal scales make it an ellipse).

6. Refinement by the pixels themselves (:func:`_edge_profile`): an edge model
   ``c₀ + c₁ Φ((δ(φ) − d)/σ)`` fitted to every pixel near the ellipse (``d`` its signed
   distance to it, φ its angle) gives the offsets of the pixels' half-level contour from
   the ellipse along x and y and the edge spread σ (blur and pixel area).
7. Curvature correction: the half-level contour of a blurred convex edge lies *inside*
   the edge by ``σ² κ / 2`` (κ the local curvature, 1/r for a circle): for a point of the
   edge, the blur kernel's tangential spread σ² puts ``σ² κ / 2`` of extra area of the
   kernel outside the curved edge, and the edge gradient is the kernel's radial density
   there, hence the shift. Uncorrected it is −σ²/(2 r²) on the scale, −0.28 % for the
   demo's 40 px disk blurred by 1.5 px.

Uncertainty (one standard deviation) of each half extent: the pixel fit's (white pixel
noise, fit covariance), that of the curvature correction (from u(σ²)), and a systematic
0.005 px (the residual bias on rendered disks); with the relative uncertainty of the
diameter: ``u_x = px_per_mm_x · sqrt((u_r / r_x)² + (u_D / D)²)``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.optimize import curve_fit
from scipy.special import ndtr
from skimage.filters import threshold_otsu
from skimage.measure import EllipseModel

from bondlab._deprecated import renamed_argument, renamed_fields
from bondlab._validate import finite_number
from bondlab.errors import InputError

__all__ = [
    "Calibration",
    "calibrate_disk",
    "calibrate_disk_file",
    "manual_calibration",
]

#: Systematic edge-location uncertainty (px) left after the blur-curvature correction:
#: the residual bias of the corrected half extents on rendered disks (blur 0–2.5 px,
#: radius 10–75 px, noise 0–3 %, 8–16 bit; ``tests/io/test_io_calibration.py``).
_EDGE_BIAS_PX = 0.005


@renamed_fields({"px_mm_x": "px_per_mm_x", "px_mm_y": "px_per_mm_y"})
@dataclass(frozen=True)
class Calibration:
    """The pixel scale of an image (bondlab's one pixel scale), stored with every result
    that uses it.

    The scale is stored as pixels per millimetre (what a disk fit measures); every other
    form is a property: :attr:`mm_per_px_x` (the ``--mm-per-px`` of the CLI and the
    ``mm_per_px`` of ``experiment.toml``), :attr:`m_per_px_x` and :attr:`px_per_m_x` (SI,
    inside the pipeline).

    Attributes
    ----------
    px_per_mm_x, px_per_mm_y : float
        Pixels per millimetre along image x (columns) and y (rows).
    u_x, u_y : float
        Standard uncertainties of ``px_per_mm_x`` and ``px_per_mm_y`` (pixels per mm).
    method : str
        ``"manual"`` or ``"disk-ellipse"``.
    source : str
        Where the scale came from (calibration image path, or the option given).
    details : dict
        Method details (fit centre, axes, number of edge points, residual), for provenance.
    px_mm_x, px_mm_y : float
        Deprecated names of ``px_per_mm_x`` and ``px_per_mm_y``, for one release.

    Examples
    --------
    >>> cal = Calibration(20.0, 20.5, 0.01, 0.01, "manual", "--mm-per-px")
    >>> cal.mm_per_px_x, round(cal.m_per_px_y, 10), cal.to_dict()["px_per_mm_y"]
    (0.05, 4.87805e-05, 20.5)
    """

    px_per_mm_x: float
    px_per_mm_y: float
    u_x: float = 0.0
    u_y: float = 0.0
    method: str = "manual"
    source: str = "manual"
    details: dict = field(default_factory=dict, compare=False)

    @property
    def mm_per_px_x(self) -> float:
        """Millimetres per pixel along x (the pixel size)."""
        return 1.0 / self.px_per_mm_x

    @property
    def mm_per_px_y(self) -> float:
        """Millimetres per pixel along y."""
        return 1.0 / self.px_per_mm_y

    @property
    def m_per_px_x(self) -> float:
        """Metres per pixel along x (SI, for use inside the pipeline)."""
        return 1e-3 / self.px_per_mm_x

    @property
    def m_per_px_y(self) -> float:
        """Metres per pixel along y."""
        return 1e-3 / self.px_per_mm_y

    @property
    def px_per_m_x(self) -> float:
        """Pixels per metre along x."""
        return 1e3 * self.px_per_mm_x

    @property
    def px_per_m_y(self) -> float:
        """Pixels per metre along y."""
        return 1e3 * self.px_per_mm_y

    def to_dict(self) -> dict:
        """Plain JSON-ready dict of every field, with the scale also in mm per pixel.

        ``px_mm_x``/``px_mm_y`` (pixels per mm, the names before ``px_per_mm_x``) are
        written too, for one release: ``track --json`` reports this record.
        """
        out = asdict(self)
        out.update(mm_per_px_x=self.mm_per_px_x, mm_per_px_y=self.mm_per_px_y,
                   px_mm_x=self.px_per_mm_x, px_mm_y=self.px_per_mm_y)
        return out

    @classmethod
    def from_dict(cls, data: dict) -> Calibration:
        """Rebuild a calibration written by :meth:`to_dict` (or by an earlier release)."""
        data = dict(data)
        for axis in ("x", "y"):
            old = data.pop(f"px_mm_{axis}", None)
            data.pop(f"mm_per_px_{axis}", None)
            data.setdefault(f"px_per_mm_{axis}", old)
        return cls(**data)


def _positive(value, source: str, name: str, allow_zero: bool = False) -> float:
    try:
        float(value)
    except (TypeError, ValueError):
        raise InputError(source, name, "a number", got=value) from None
    expected = "a finite number >= 0" if allow_zero else "a positive finite number"
    return finite_number(value, source, name, positive=not allow_zero, non_negative=allow_zero,
                         expected=expected, coerce=True)


def manual_calibration(
    px_per_mm_x: float | None = None,
    px_per_mm_y: float | None = None,
    *,
    mm_per_px_x: float | None = None,
    mm_per_px_y: float | None = None,
    u_x: float = 0.0,
    u_y: float | None = None,
    source: str = "manual",
    px_mm_x: float | None = None,
    px_mm_y: float | None = None,
) -> Calibration:
    """Calibration from a scale given by hand: pixels per mm, or the pixel size in mm.

    Parameters
    ----------
    px_per_mm_x, px_per_mm_y : float, optional
        Pixels per mm along x and y (y default: same as x).
    mm_per_px_x, mm_per_px_y : float, optional
        Or the pixel size, mm per pixel (``--mm-per-px``); exactly one of
        ``px_per_mm_x`` and ``mm_per_px_x``.
    u_x, u_y : float, optional
        Standard uncertainties of the pixels per mm (``u_y`` defaults to ``u_x``).
    source : str, optional
        Where the value came from (e.g. ``"--mm-per-px"``).
    px_mm_x, px_mm_y : float, optional
        Deprecated names of ``px_per_mm_x`` and ``px_per_mm_y`` (DeprecationWarning).

    Returns
    -------
    Calibration

    Raises
    ------
    InputError
        Neither or both scales, or a value that is not a positive finite number.

    Examples
    --------
    >>> manual_calibration(12.5, u_x=0.05).px_per_mm_y
    12.5
    >>> manual_calibration(mm_per_px_x=0.08).px_per_mm_x
    12.5
    """
    px_per_mm_x = renamed_argument("manual_calibration", "px_mm_x", "px_per_mm_x", px_mm_x,
                                   px_per_mm_x)
    px_per_mm_y = renamed_argument("manual_calibration", "px_mm_y", "px_per_mm_y", px_mm_y,
                                   px_per_mm_y)
    if (px_per_mm_x is None) == (mm_per_px_x is None):
        raise InputError(source, "px_per_mm_x", "exactly one of px_per_mm_x and mm_per_px_x",
                         "both" if px_per_mm_x is not None else "neither")
    if mm_per_px_x is not None:
        if px_per_mm_y is not None:
            raise InputError(source, "px_per_mm_y", "mm_per_px_y with mm_per_px_x", "both")
        px_x = 1.0 / _positive(mm_per_px_x, source, "mm_per_px_x")
        px_y = px_x if mm_per_px_y is None else 1.0 / _positive(mm_per_px_y, source,
                                                                 "mm_per_px_y")
    else:
        if mm_per_px_y is not None:
            raise InputError(source, "mm_per_px_y", "px_per_mm_y with px_per_mm_x", "both")
        px_x = _positive(px_per_mm_x, source, "px_per_mm_x")
        px_y = px_x if px_per_mm_y is None else _positive(px_per_mm_y, source, "px_per_mm_y")
    ux = _positive(u_x, source, "u_x", allow_zero=True)
    uy = ux if u_y is None else _positive(u_y, source, "u_y", allow_zero=True)
    return Calibration(px_x, px_y, ux, uy, "manual", str(source))


def _disk_region(image: np.ndarray, source: str) -> np.ndarray:
    threshold = threshold_otsu(image)
    best = None
    for mask in (image < threshold, image > threshold):
        labels, count = ndimage.label(mask)
        if count == 0:
            continue
        border = np.unique(
            np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
        )
        sizes = np.bincount(labels.ravel(), minlength=count + 1)
        sizes[0] = 0
        sizes[border] = 0
        k = int(np.argmax(sizes))
        if sizes[k] > 0 and (best is None or sizes[k] > best[1]):
            best = (labels == k, int(sizes[k]))
    if best is None or best[1] < 50:
        raise InputError(
            source, "image", "one disk fully inside the image, contrasting with the background"
        )
    return best[0]


def _edge_points(image: np.ndarray, region: np.ndarray) -> tuple[np.ndarray, float]:
    rows, cols = np.nonzero(region)
    yc, xc = rows.mean(), cols.mean()
    r_eq = math.sqrt(region.sum() / math.pi)
    dist = np.hypot(*np.meshgrid(np.arange(image.shape[0]) - yc,
                                 np.arange(image.shape[1]) - xc, indexing="ij"))
    r_max = float(np.hypot(rows - yc, cols - xc).max()) + 1.0
    r_min = max(float(r_eq * r_eq / r_max) - 1.0, 1.0)
    inner = dist < 0.5 * r_min
    outer = (dist > 1.3 * r_max) & (dist < 1.8 * r_max + 5)
    level_in = float(np.median(image[inner])) if inner.any() else float(image[region].mean())
    level_out = float(np.median(image[outer])) if outer.any() else float(image[~region].mean())
    mid = 0.5 * (level_in + level_out)
    sign = 1.0 if level_in > level_out else -1.0

    n_rays = max(90, int(2 * math.pi * r_eq))
    angles = np.linspace(0.0, 2 * math.pi, n_rays, endpoint=False)
    step = 0.25
    radii = np.arange(0.6 * r_min, 1.3 * r_max + 3.0, step)
    xs = xc + np.outer(np.cos(angles), radii)
    ys = yc + np.outer(np.sin(angles), radii)
    profiles = ndimage.map_coordinates(image, [ys, xs], order=1, mode="nearest")
    profiles = ndimage.gaussian_filter1d(profiles, 2.0, axis=1, mode="nearest")
    above = sign * (profiles - mid) > 0  # True inside the disk
    points = []
    for k in range(n_rays):
        crossings = np.flatnonzero(above[k, :-1] & ~above[k, 1:])
        if crossings.size == 0:
            continue
        j = int(crossings[0])
        p0, p1 = profiles[k, j], profiles[k, j + 1]
        frac = (p0 - mid) / (p0 - p1)
        r = radii[j] + frac * step
        points.append((xc + r * math.cos(angles[k]), yc + r * math.sin(angles[k])))
    return np.asarray(points, dtype=np.float64), 2 * math.pi * r_eq


def _fit_ellipse(points: np.ndarray, source: str) -> tuple[EllipseModel, np.ndarray]:
    model = EllipseModel.from_estimate(points)
    if not model:
        raise InputError(source, "disk edge", "edge points that fit an ellipse", got=str(model))
    residuals = model.residuals(points)
    sigma = 1.4826 * float(np.median(np.abs(residuals))) + 1e-12
    keep = np.abs(residuals) < 4 * sigma
    if keep.sum() >= 5 and not keep.all():
        refit = EllipseModel.from_estimate(points[keep])
        if refit:
            model, points = refit, points[keep]
            residuals = model.residuals(points)
    return model, residuals


def _edge_profile(image: np.ndarray, model) -> tuple[float, float, dict]:
    """The edge across the fitted ellipse: its spread σ² (px²) and the offsets of the
    pixels' half-level contour from the ellipse along x and y (px), with uncertainties.

    Every pixel within a band around the ellipse is placed at its signed distance ``d``
    (first order, ``(ρ − 1) / |∇ρ|``, positive outside) and polar angle φ about the
    centre; ``I = c₀ + c₁ Φ((δ(φ) − d) / σ)`` with ``δ(φ) = δ₀ + δ_c cos 2φ + δ_s sin 2φ``
    (a change of radius and of the two ellipse terms) is fitted to them by least squares,
    twice, the band being ``±(4 σ + 1.5)`` px of the first fit (≤ 16 px). The pixel noise is white,
    so the fit covariance gives the offsets' uncertainties; the ray crossings' own errors
    (the noise of the inside/outside medians that set their mid level is common to every
    ray; neighbouring rays share pixels) then do not enter: the ellipse is only the
    reference of ``d``. σ² (blur and pixel-area spread) is the second moment the
    curvature bias needs.

    Returns
    -------
    (s2, u_s2, {"x": (δ_x, u), "y": (δ_y, u)})
        ``δ_x = δ(0) = δ₀ + δ_c``, ``δ_y = δ(π/2) = δ₀ − δ_c``. All 0 when the fit fails.
    """
    (xc, yc), (a, b), theta = model.center, model.axis_lengths, model.theta
    # only the pixels of the disk's bounding box (with a margin for the widest band)
    reach = max(a, b) + min(0.8 * min(a, b), 16.0) + 2.0
    r0, r1 = max(int(yc - reach), 0), min(int(yc + reach) + 2, image.shape[0])
    c0, c1 = max(int(xc - reach), 0), min(int(xc + reach) + 2, image.shape[1])
    image = image[r0:r1, c0:c1]
    y, x = np.mgrid[r0:r1, c0:c1].astype(np.float64)
    c, s = math.cos(theta), math.sin(theta)
    xr = (x - xc) * c + (y - yc) * s
    yr = (y - yc) * c - (x - xc) * s
    rho = np.sqrt((xr / a) ** 2 + (yr / b) ** 2)
    grad = np.sqrt((xr / a**2) ** 2 + (yr / b**2) ** 2) / np.maximum(rho, 1e-9)
    d = (rho - 1.0) / np.maximum(grad, 1e-12)
    phi = np.arctan2(y - yc, x - xc)
    failed = (0.0, 0.0, {"x": (0.0, 0.0), "y": (0.0, 0.0)})

    def model_fn(dp, c0, c1, d0, dc, ds, sigma):
        dd, cos2, sin2 = dp
        offset = d0 + dc * cos2 + ds * sin2
        return c0 + c1 * ndtr((offset - dd) / np.maximum(np.abs(sigma), 1e-3))

    sigma, popt, cov = 2.0, None, None
    for _ in range(2):
        band = np.abs(d) < min(4.0 * sigma + 1.5, 0.8 * min(a, b), 16.0)
        dd, ii = d[band], image[band]
        data = (dd, np.cos(2 * phi[band]), np.sin(2 * phi[band]))
        p0 = [float(np.median(ii[dd > 0])),
              float(np.median(ii[dd < 0]) - np.median(ii[dd > 0])), 0.0, 0.0, 0.0, sigma]
        try:
            popt, cov = curve_fit(model_fn, data, ii, p0=p0, maxfev=4000)
        except RuntimeError:  # no convergence: no correction
            return failed
        sigma = abs(float(popt[5]))
    if popt is None or cov is None or not np.all(np.isfinite(cov)):  # (None: not fitted)
        return failed
    gx, gy = np.array([0, 0, 1, 1, 0, 0.0]), np.array([0, 0, 1, -1, 0, 0.0])
    offsets = {"x": (float(gx @ popt), float(np.sqrt(gx @ cov @ gx))),
               "y": (float(gy @ popt), float(np.sqrt(gy @ cov @ gy)))}
    return sigma * sigma, 2.0 * sigma * float(np.sqrt(cov[5, 5])), offsets


def calibrate_disk(
    image,
    diameter_mm: float,
    *,
    u_diameter_mm: float = 0.0,
    source: str = "<image>",
) -> Calibration:
    """Pixel scale from an image of a disk of known diameter (sub-pixel ellipse fit).

    Parameters
    ----------
    image : array_like, 2D
        Grayscale image with one disk (darker or brighter than the background) fully
        inside it.
    diameter_mm : float
        True diameter of the disk in mm.
    u_diameter_mm : float, optional
        Standard uncertainty of the diameter, in mm.
    source : str, optional
        Name of the image, recorded in the result and in error messages.

    Returns
    -------
    Calibration
        ``method="disk-ellipse"``; ``details`` holds the fit (centre, semi-axes, angle,
        extents, edge points, RMS residual in px).

    Raises
    ------
    InputError
        Not a 2D image, a non-positive diameter, no disk found, or no ellipse fit.

    Examples
    --------
    >>> from bondlab.synth import render_disk
    >>> img = render_disk((200, 220), diameter_mm=10.0, px_per_mm_x=15.0, px_per_mm_y=14.0,
    ...                   rng=1)
    >>> cal = calibrate_disk(img, 10.0)
    >>> round(cal.px_per_mm_x, 1), round(cal.px_per_mm_y, 1)
    (15.0, 14.0)
    """
    data = np.asarray(image)
    if data.ndim != 2 or data.size == 0:
        raise InputError(source, "image", "a 2D grayscale image", got=f"shape {data.shape}")
    diameter = _positive(diameter_mm, source, "diameter_mm")
    u_diameter = _positive(u_diameter_mm, source, "u_diameter_mm", allow_zero=True)
    data = data.astype(np.float64)
    if not np.all(np.isfinite(data)) or float(data.max() - data.min()) == 0.0:
        raise InputError(source, "image", "finite pixels with some contrast")
    region = _disk_region(data, source)
    points, _perimeter_px = _edge_points(data, region)
    if points.shape[0] < 20:
        raise InputError(source, "disk edge", "at least 20 edge points", got=points.shape[0])
    model, residuals = _fit_ellipse(points, source)
    a, b = (float(v) for v in model.axis_lengths)
    theta = float(model.theta)
    rms = float(np.sqrt(np.mean(residuals**2)))
    # the ray crossings refined by the pixels (their half-level contour), then corrected
    # for the curvature bias: the half-level contour of a blurred convex edge lies inside
    # it by σ² κ / 2 (κ: the local curvature, a/b² at the ends of the a axis, b/a² at
    # those of the b axis)
    s2, u_s2, offsets = _edge_profile(data, model)
    r_x = math.sqrt((a * math.cos(theta)) ** 2 + (b * math.sin(theta)) ** 2)
    r_y = math.sqrt((a * math.sin(theta)) ** 2 + (b * math.cos(theta)) ** 2)
    k_x = 1.0 / r_x * (r_x / r_y) ** 2      # curvature at the x ends (exact for θ = 0)
    k_y = 1.0 / r_y * (r_y / r_x) ** 2
    shift_x, shift_y = 0.5 * s2 * k_x, 0.5 * s2 * k_y
    r_x, r_y = r_x + offsets["x"][0] + shift_x, r_y + offsets["y"][0] + shift_y
    u_rx = math.sqrt(offsets["x"][1] ** 2 + _EDGE_BIAS_PX**2 + (0.5 * u_s2 * k_x) ** 2)
    u_ry = math.sqrt(offsets["y"][1] ** 2 + _EDGE_BIAS_PX**2 + (0.5 * u_s2 * k_y) ** 2)
    px_x, px_y = 2 * r_x / diameter, 2 * r_y / diameter
    rel_d = u_diameter / diameter
    details = {
        "diameter_mm": diameter,
        "u_diameter_mm": u_diameter,
        "center_px": [float(v) for v in model.center],
        "semi_axes_px": [a, b],
        "theta_rad": theta,
        "half_extent_x_px": r_x,
        "half_extent_y_px": r_y,
        "edge_points": int(residuals.size),
        "rms_residual_px": rms,
        "edge_spread_px": math.sqrt(s2),
        "edge_offset_px": [offsets["x"][0], offsets["y"][0]],
        "curvature_shift_px": [shift_x, shift_y],
    }
    return Calibration(
        px_per_mm_x=px_x,
        px_per_mm_y=px_y,
        u_x=px_x * math.hypot(u_rx / r_x, rel_d),
        u_y=px_y * math.hypot(u_ry / r_y, rel_d),
        method="disk-ellipse",
        source=str(source),
        details=details,
    )


def calibrate_disk_file(
    path: str | Path, diameter_mm: float, *, u_diameter_mm: float = 0.0
) -> Calibration:
    """Read a calibration image and run :func:`calibrate_disk` on it.

    Parameters
    ----------
    path : str or Path
        8- or 16-bit grayscale image of the disk.
    diameter_mm, u_diameter_mm : float
        True diameter and its standard uncertainty, in mm.

    Returns
    -------
    Calibration

    Examples
    --------
    >>> import tempfile, pathlib, tifffile
    >>> from bondlab.synth import render_disk
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "disk.tif"
    >>> tifffile.imwrite(p, render_disk((160, 160), 8.0, 15.0, rng=0))
    >>> round(calibrate_disk_file(p, 8.0).px_per_mm_x, 1)
    15.0
    """
    from bondlab.io.sequence import read_image

    return calibrate_disk(
        read_image(path), diameter_mm, u_diameter_mm=u_diameter_mm, source=str(path)
    )
